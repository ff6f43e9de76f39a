"""`driftdoe window WINDOW.toml`: what share of production drifts, and which tolerance to tighten."""

from __future__ import annotations

import click

from driftdoe.cli._output import emit, format_option
from driftdoe.cli._progress import progress_bar, progress_enabled, quiet_option, writable_output


@click.command("window")
@click.argument("window_file", metavar="WINDOW", type=click.Path(dir_okay=False, path_type=str))
@click.option("--params", "params_file", type=click.Path(dir_okay=False, path_type=str),
              default=None, help="Calibration (default data/calibration/roadtest.toml).")
@click.option("--verdicts", "verdicts_file", type=click.Path(dir_okay=False, path_type=str),
              default=None, help="Verdict bands (default data/thesis/verdicts.toml).")
@click.option("--n", "n", type=int, default=100_000, show_default=True,
              help="Vans in the Monte Carlo.")
@click.option("--seed", type=int, default=1, show_default=True, help="Random seed.")
@click.option("--direct", is_flag=True, help="Run every van on the plant (no surrogate).")
@click.option("--executor", type=click.Choice(["local", "dask"]), default="local",
              show_default=True, help="Where plant runs go: local processes or Dask.")
@click.option("--scheduler", default=None, help="Dask scheduler address (default: a "
              "LocalCluster of --workers processes).")
@click.option("--workers", type=int, default=None, help="Worker processes (default: all cores).")
@click.option("--fmu", "fmu_file", type=click.Path(dir_okay=False, path_type=str), default=None,
              help="FMU to drive instead of the built DriftVehicle.fmu, with the same variable "
                   "names: FMI 2.0 or 3.0 Co-Simulation.")
@click.option("--sobol-n", type=int, default=4096, show_default=True,
              help="Base samples of the Sobol indices (a power of two).")
@click.option("--fixed-parameters", is_flag=True,
              help="Hold the fleet parameters at the calibration's estimate: the road shares "
                   "then carry the road's scatter only (with --direct each van runs once "
                   "instead of six times: its pull and its Jacobian to the fleet parameters).")
@click.option("--optimize", is_flag=True, help="Find the cheapest window meeting --target-good.")
@click.option("--target-good", type=float, default=None,
              help="With --optimize: the share of good vans to reach, in (0, 1).")
@click.option("--resolution", type=float, default=None,
              help="With --optimize: the recommended tolerances in whole steps of this many "
                   "degrees (default 0.01, an alignment machine's reading).")
@click.option("--per-side", is_flag=True,
              help="With --optimize: let left and right tolerances differ (default: equal).")
@click.option("--cost", "cost_file", type=click.Path(dir_okay=False, path_type=str),
              default=None, help="COST.toml: [weights] NAME = w, min_scale, max_scale.")
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False, path_type=str),
              default=None, help="Write the figures to this SVG file (one figure, a panel each).")
@quiet_option
@format_option
def window(window_file: str, params_file: str | None, verdicts_file: str | None, n: int,
           seed: int, direct: bool, executor: str, scheduler: str | None, workers: int | None,
           fmu_file: str | None, sobol_n: int, fixed_parameters: bool, optimize: bool,
           target_good: float | None, resolution: float | None, per_side: bool,
           cost_file: str | None, plot_file: str | None, quiet: bool, fmt: str) -> None:
    """Predict the share of produced vans the road test would put in each verdict class (the
    road's scatter and the calibration's posterior; 90 % intervals) under a tolerance window,
    beside the shares by expected road time (95 % intervals), by Monte Carlo through the
    calibrated plant (via a validated surrogate, or --direct), the Sobol sensitivity of the
    drift to each tolerance and the probability that each is the one to tighten first. With --optimize,
    the cheapest window that meets --target-good on the --resolution grid (left and right
    alike unless --per-side), its cost as a multiple of the given window's, and the cost-share
    trade-off.

    WINDOW: a WINDOW.toml (data/windows/table-3.10.toml is the thesis' Table 3.10).

    Example: driftdoe window data/windows/table-3.10.toml --optimize --target-good 0.95
    """
    from pathlib import Path

    from driftdoe.calibration import CALIBRATION_TOML, load_params
    from driftdoe.data import load_verdicts
    from driftdoe.errors import InputError
    from driftdoe.quality.check import Calibrated
    from driftdoe.quality.window import (Study, fixed_notes, load_cost, physical_calibration,
                                         score_window, stored_posterior)
    from driftdoe.quality.window_options import grid_problem, window_option_problem
    from driftdoe.quality.windowspec import load_window

    problem = window_option_problem(n=n, sobol_n=sobol_n, workers=workers,
                                    target_good=target_good, optimize=optimize, cost=cost_file,
                                    executor=executor, scheduler=scheduler,
                                    resolution=resolution, per_side=per_side)
    if problem is not None:
        raise InputError(problem.for_cli())
    writable_output(plot_file, "--plot")
    if fmu_file is not None and not Path(fmu_file).is_file():
        raise InputError(f"--fmu {fmu_file}: FMU not found")
    spec = load_window(window_file)
    opt = None
    if optimize:
        opt = load_cost(cost_file, spec)
        opt.update(target_good=target_good, resolution=resolution, per_side=per_side)
        if (problem := grid_problem(spec, opt)) is not None:
            raise InputError(problem.for_cli())
    params = load_params(params_file or CALIBRATION_TOML)
    cal = Calibrated.from_params(params)
    bands = load_verdicts(verdicts_file) if verdicts_file else load_verdicts()
    for note in fixed_notes(spec):  # said before the work, not found in the output after it
        click.echo(f"warning: {window_file}, parameters.{note}", err=True)
    with progress_bar(progress_enabled(fmt, quiet), "window") as bar:
        study = Study(cal=cal, bands=bands, seed=seed, n=n, direct=direct, sobol_n=sobol_n,
                      workers=workers, executor=executor, scheduler=scheduler, fmu=fmu_file,
                      posterior=stored_posterior(params),
                      parameter_uncertainty=not fixed_parameters,
                      physical_cal=physical_calibration(params), on_run=bar.update,
                      calibration=str(params.source or ""),
                      on_step=bar.set_postfix_str)
        result = score_window(spec, study, optimize=opt)
    if plot_file:
        result.figure().savefig(plot_file, format="svg")
    emit(result, fmt)
