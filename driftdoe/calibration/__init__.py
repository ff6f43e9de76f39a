"""Calibration of the plant against the road tests, and its honest out-of-sample validation.

    from driftdoe.calibration import calibrate_roadtest, load_params
    params = calibrate_roadtest()              # all 65 vehicles -> ParamSet (fleet-wide values)
    params = load_params("data/calibration/roadtest.toml")

Modules: fleet (the road-tested vans on the plant), fit (least squares, covariance), params
(PARAMS.toml), validate (cross-validation, baselines), run (the entry points used by the CLI and
the pipeline).
"""

from driftdoe.calibration.params import ParamSet, check_values, load_params, write_params
from driftdoe.calibration.run import (CALIBRATION_TOML, calibrate_roadtest,
                                      validate_roadtest)

__all__ = ["CALIBRATION_TOML", "ParamSet", "calibrate_roadtest", "check_values", "load_params",
           "validate_roadtest", "write_params"]
