"""Physics worth calibrating: each side-to-side factor pulls its own way, the way the textbook
rules say (plant.md check 3, on the whole van with the steering released), and the calibrated
plant (data/calibration/roadtest.toml, crown, driver and trail asymmetry left out: the alignment
alone) drifts
one lane (3.5 m) at 80 km/h at the corners of Table 3.10's windows in the seconds the thesis'
road tests show (4-18 s, chapter 3.3), not in minutes and not in fractions of a second."""

from __future__ import annotations

import numpy as np
import pytest

from driftdoe.calibration import CALIBRATION_TOML, load_params
from driftdoe.calibration.effects import (COMMON_PULL, EFFECTS_SETTINGS, corner_drift_times,
                                          single_factor_effects)
from driftdoe.fmu import build_fmu
from driftdoe.sim.session import PlantSession


@pytest.fixture(scope="module")
def bench():
    with PlantSession(fmu=build_fmu(), settings=EFFECTS_SETTINGS) as plant:
        yield plant


@pytest.fixture(scope="module")
def calibrated():
    # the alignment alone: the fleet's common pull (the fitted crown, the driver, the trail
    # asymmetry that turns the nominal toe-in into a pull) left out
    return {k: v for k, v in load_params(CALIBRATION_TOML).values.items()
            if k not in COMMON_PULL}


@pytest.mark.parametrize("which", ["defaults", "calibrated"])
def test_each_difference_pulls_the_textbook_way(bench, calibrated, which):
    base = calibrated if which == "calibrated" else None
    rows = {(r["factor"], r["difference_deg"] > 0): r
            for r in single_factor_effects(bench, base=base)}
    # a mirror pair drifts the same time to opposite sides
    for factor in {f for f, _ in rows}:
        a, b = rows[factor, True], rows[factor, False]
        assert a["y_end_m"] == pytest.approx(-b["y_end_m"], rel=1e-9)
    # more toe-in on the left (F1 > 0) points the front axle right; more positive camber on
    # the left (F2 > 0) pulls left; more caster on the left (F3 > 0) pulls right, to the side
    # with less caster; rear toe-in more on the left (F4 > 0) points the rear axle right, so
    # the nose goes left; more rear camber on the left (F5 > 0) pushes the rear left (camber
    # thrust, and the calibrated axle steer), so the nose goes right
    assert rows["F1 front toe", True]["y_end_m"] < 0
    assert rows["F2 front camber", True]["y_end_m"] > 0
    assert rows["F3 front caster", True]["y_end_m"] < 0
    assert rows["F4 rear toe", True]["y_end_m"] > 0
    assert rows["F5 rear camber", True]["y_end_m"] < 0


def test_calibrated_window_corners_drift_in_road_test_range(bench, calibrated):
    rows = single_factor_effects(bench, base=calibrated)
    # front toe is the weakest difference (the road test's own regression on F1..F5 cannot tell
    # its effect from zero: -1.4 +- 3.7 s per degree, README "Does the plant predict the
    # road?"); since the steering kinematics were fixed (issue 17) its full window alone takes
    # the van 3-4.5 m in 30 s, about a lane (the six-parameter calibration crosses at 27 s): the
    # other four cross well inside 30 s
    toe = [r for r in rows if r["factor"].startswith("F1")]
    assert all(2.0 < abs(r["y_end_m"]) for r in toe)
    times = np.array([r["drift_time_s"] for r in rows if not r["factor"].startswith("F1")])
    assert np.all(np.isfinite(times)) and np.all((times > 4.0) & (times < 30.0))
    corners = np.abs(np.array(corner_drift_times(bench, n=16, seed=3, base=calibrated)))
    assert np.all(np.isfinite(corners))                       # every corner leaves its lane
    assert np.all((corners > 4.0) & (corners < 30.0))
    assert np.mean(corners <= 18.0) >= 0.8
    assert 7.0 <= np.median(corners) <= 14.0


def test_the_calibrated_plant_answers_the_total_front_toe_as_the_road_test_does(bench):
    # The road test: +7.0 s per degree of total toe-in (t 7.8; README "The total front toe").
    # A mirror-symmetric plant cannot answer it; the calibration's front trail asymmetry does
    # (fmus/README.md, "Front trail asymmetry"): with the fleet's common pull to the right, more
    # toe-in on both wheels turns the free steering left, against the drift, and the van takes
    # longer to leave its lane; with the asymmetry at 0 the same change does little. The van: a
    # caster split to the window's ends (F3 +0.5 deg, a pull to the right), so that it drifts in
    # the road test's seconds (at nominal it drifts so slowly that any change moves its time a
    # lot: the time goes as the pull to the -1/2).
    full = {**load_params(CALIBRATION_TOML).values, "caster_fl": 1.85, "caster_fr": 1.35}
    assert full["front_trail_asymmetry"] > 0.1

    def times(values):
        runs = bench.run([{**values, "toe_fl": 0.11 + d, "toe_fr": 0.11 + d}
                          for d in (0.0, 0.05)])
        assert all(r["drift_direction"] == "right" for r in runs)
        return [float(r["drift_time_s"]) for r in runs]

    base, raised = times(full)
    per_degree = (raised - base) / 0.1
    assert 5.0 < base < 12.0 and 3.0 < per_degree < 20.0
    flat_base, flat_raised = times({**full, "front_trail_asymmetry": 0.0})
    assert abs(flat_raised - flat_base) / 0.1 < per_degree / 3
