"""`driftdoe fmu build`: compile the plant FMU (fmus/DriftVehicle.fmu) from fmus/DriftVehicle."""

from __future__ import annotations

import click

from driftdoe.cli._output import emit, format_option


@click.group("fmu")
def fmu() -> None:
    """The plant FMU (fmus/DriftVehicle.fmu): build it from its C sources.

    Example: driftdoe fmu build
    """


@fmu.command("build")
@click.option("--force", is_flag=True, help="Rebuild even if no source changed.")
@click.option("--params", "params_file", type=click.Path(dir_okay=False, path_type=str),
              default=None, help="PARAMS.toml whose values become the FMU's start values "
                                 "(needs --out).")
@click.option("--out", type=click.Path(dir_okay=False, path_type=str), default=None,
              help="FMU file to write with --params (the default FMU is never overwritten).")
@format_option
def build(force: bool, params_file: str | None, out: str | None, fmt: str) -> None:
    """Compile fmus/DriftVehicle.fmu with the system C compiler (only if a source changed).
    With --params and --out, build a calibrated copy: the file's values are its start values.

    Example: driftdoe fmu build --params data/calibration/roadtest.toml --out van.fmu
    """
    from driftdoe.fmu import build_fmu, source_digest
    from driftdoe.fmu.build import STAMP, build_fmu_with_starts, fmu_path

    if (params_file is None) != (out is None):
        raise click.UsageError("--params and --out go together")
    if params_file:
        from driftdoe.calibration.params import load_params

        params = load_params(params_file)
        path = build_fmu_with_starts(params.values, out)
        emit({"fmu": str(path), "params": params_file, "start_values": params.values}, fmt)
        return

    before = STAMP.read_text().strip() if STAMP.exists() and fmu_path().exists() else None
    path = build_fmu(force=force)
    digest = source_digest()
    emit({"fmu": str(path), "rebuilt": force or before != digest, "sources_sha256": digest}, fmt)


def register(group: click.Group) -> None:
    group.add_command(fmu)
