"""`driftdoe simulate`: run every row of a design file on the plant FMU, resumably."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from driftdoe.cli._output import emit, format_option
from driftdoe.cli._progress import writable_output


@click.command("simulate")
@click.argument("design", type=click.Path(dir_okay=False, path_type=str))
@click.option("--out", required=True, type=click.Path(dir_okay=False, path_type=str),
              help="Results file (.parquet). Rerunning the same command resumes into it.")
@click.option("--workers", type=int, default=None,
              help="Worker processes (default: all cores).")
@click.option("--executor", type=click.Choice(["local", "dask"]), default="local",
              show_default=True, help="local process pool, or Dask distributed.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Dask scheduler to use instead of starting a LocalCluster.")
@click.option("--lane-width", "lane_width_m", type=float, default=3.5, show_default=True,
              help="Lane width in m: drift time is the first time |y| reaches it.")
@click.option("--horizon", "horizon_s", type=float, default=30.0, show_default=True,
              help="Simulated seconds per run; a run not out of the lane by then is censored.")
@click.option("--full-horizon", is_flag=True,
              help="Run every run to the horizon instead of stopping at the lane crossing; "
                   "the end figures (y_end_m, heading) are then those at the horizon.")
@click.option("--step", "step_s", type=float, default=None,
              help="Communication step in s (default 0.05; the plant integrates internally).")
@click.option("--trace", is_flag=True,
              help="Also store each run's lateral displacement, decimated to --trace-step.")
@click.option("--trace-step", "trace_step_s", type=float, default=0.5, show_default=True,
              help="Time step of the stored trace in s.")
@click.option("--params", "params_file", type=click.Path(dir_okay=False, path_type=str),
              default=None, help="PARAMS.toml (driftdoe calibrate): values set on every run "
                                 "whose design does not set them.")
@click.option("--fmu", "fmu_file", type=click.Path(dir_okay=False, path_type=str),
              default=None, help="FMU to drive instead of the built DriftVehicle.fmu, with the "
                                 "same variable names: FMI 2.0 or 3.0 Co-Simulation (e.g. "
                                 "DriftVehicle-fmi3.fmu or a copy from fmu build --out).")
@click.option("--mapping", "mapping_file", type=click.Path(dir_okay=False, path_type=str),
              default=None, help="TOML file mapping our names to another FMU's variables.")
@format_option
def simulate(design: str, out: str, workers: int | None, executor: str, fmt: str,
             **options) -> None:
    """Simulate every run of DESIGN (CSV or Parquet with run_id and FMU parameter columns)
    and write one result row per run to --out, with drift time, direction and censoring.

    Columns named like FMU parameters or inputs are set for the run; the others are passed
    through. Interrupted batches resume where they stopped when the same command is rerun.

    Example: driftdoe simulate design.csv --out results.parquet --workers 2
    """
    import os

    from driftdoe.sim.process import start_launcher  # standard library only

    writable_output(out, "--out")  # before any work: the workers' launcher is work too
    # The workers' launcher starts first, so that their imports (numpy, fmpy) run while this
    # process imports pandas and reads the plant and the design.
    launcher = (start_launcher(workers if workers is not None else os.cpu_count() or 1)
                if executor == "local" else None)
    try:
        summary, params = _simulate(design, out, workers=workers, executor=executor, fmt=fmt,
                                    launcher=launcher, **options)
    finally:
        if launcher is not None:
            launcher.close()
    result = summary.to_dict()
    if params is not None:  # runs on a calibration's values rest on its flagged terms
        from driftdoe.calibration.params import fitted_terms_sentence, flags
        from driftdoe.calibration.run import relative_to_repo

        if fitted := flags(params):  # JSON: name -> the file's flag; text: one line
            src = relative_to_repo(Path(params.source)) if params.source else ""
            result["fitted_terms"] = (fitted if fmt == "json" else
                                      fitted_terms_sentence(fitted, src, "These runs"))
    emit(result, fmt)


def _simulate(design: str, out: str, *, workers: int | None, executor: str,
              scheduler: str | None, lane_width_m: float, horizon_s: float, full_horizon: bool,
              step_s: float | None, trace: bool, trace_step_s: float, params_file: str | None,
              fmu_file: str | None, mapping_file: str | None, fmt: str, launcher):
    from driftdoe.errors import InputError
    from driftdoe.sim import SimSettings, load_mapping, simulate as run_batch
    from driftdoe.sim.plant import default_mapping

    if fmu_file and mapping_file:
        raise click.UsageError("--fmu and --mapping exclude each other (a mapping file names "
                               "its FMU in its `fmu` key)")

    kwargs = {"lane_width_m": lane_width_m, "horizon_s": horizon_s, "trace": trace,
              "trace_step_s": trace_step_s, "stop_at_crossing": not full_horizon}
    if step_s is not None:
        kwargs["step_s"] = step_s
    settings = SimSettings(**kwargs)
    if fmu_file and not Path(fmu_file).is_file():
        raise InputError(f"--fmu {fmu_file}: no such FMU file")
    mapping = (load_mapping(mapping_file) if mapping_file
               else default_mapping(fmu_file) if fmu_file else None)
    params = None
    if params_file:
        from driftdoe.calibration import load_params

        params = load_params(params_file)
    progress = fmt != "json" and sys.stdout.isatty() and sys.stderr.isatty()
    return run_batch(design, out, settings, mapping=mapping, executor=executor,
                     workers=workers, scheduler=scheduler, progress=progress, params=params,
                     launcher=launcher), params
