"""PARAMS.toml: fleet-wide plant values with their uncertainty and provenance.

Written by `driftdoe calibrate`, read by every tool that takes `--params` (simulate, run, fmu
build, validate). The file:

    [provenance]            # where the values come from: data hash, train ids, objective, ...
    [fixed]                 # values set, not estimated:  name = value
    [parameters.NAME]       # estimated: value, sd, unit, bounds = [lo, hi], physical_range,
                            # physical_source, physical_value (where physics gives one), flag
    [road]                  # the road's random pull (not a plant variable): value, sd, unit
    [covariance]            # order = [names], matrix = [[...]] (of everything estimated)
    [posterior]             # noise model, names, x0, draws = [[...]] (calibration.posterior)

Every name under [fixed] and [parameters] is an FMU variable (parameter or input) of the plant;
values are checked against the variable's min/max in the FMU's modelDescription before anything
runs.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

from driftdoe.errors import InputError
from driftdoe.tomlio import read_toml


@dataclass(frozen=True)
class ParamSet:
    """Values to set on the plant, and where they came from."""

    values: dict[str, float | bool]  # fixed and estimated together, as set on the FMU
    estimated: dict[str, dict] = field(default_factory=dict)  # name -> value, sd, unit, bounds
    covariance: dict = field(default_factory=dict)  # order, matrix
    provenance: dict = field(default_factory=dict)
    road: dict = field(default_factory=dict)  # road_noise_pull: value, sd, unit
    source: str | None = None
    posterior: dict = field(default_factory=dict)  # the posterior sample (scalars and lists)

    def to_toml(self) -> str:
        lines = ["# driftdoe plant parameters (fleet-wide). Set with --params on simulate, run,",
                 "# validate and fmu build. Written by `driftdoe calibrate`.", "",
                 "[provenance]"]
        lines += [f"{k} = {_toml_value(v)}" for k, v in self.provenance.items()]
        fixed = {k: v for k, v in self.values.items() if k not in self.estimated}
        lines += ["", "[fixed]"] + [f"{k} = {_toml_value(v)}" for k, v in fixed.items()]
        for name, info in self.estimated.items():
            lines += ["", f"[parameters.{name}]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in info.items()]
        if self.road:
            lines += ["", "[road]"] + [f"{k} = {_toml_value(v)}" for k, v in self.road.items()]
        if self.covariance:
            lines += ["", "[covariance]", f"order = {_toml_value(self.covariance['order'])}",
                      "matrix = ["]
            lines += [f"  {_toml_value(row)}," for row in self.covariance["matrix"]]
            lines += ["]"]
        if self.posterior:
            lines += ["", "[posterior]"]
            for k, v in self.posterior.items():
                if k == "draws":
                    lines += ["draws = ["] + [f"  {_toml_value(row)}," for row in v] + ["]"]
                else:
                    lines.append(f"{k} = {_toml_value(v)}")
        return "\n".join(lines) + "\n"


def flags(params: ParamSet) -> dict[str, str]:
    """The calibration's flags by parameter (at a search bound, outside its physical range,
    and what that means), as `driftdoe calibrate` wrote them: for reports."""
    out = {n: str(info["flag"]) for n, info in params.estimated.items() if info.get("flag")}
    if params.road.get("flag"):
        out["road_noise_pull"] = str(params.road["flag"])
    return out


_FLAG_HEAD = re.compile(r"(?:^|; )(?P<name>\S+) = (?P<value>[^;]+?) is outside its physical "
                        r"range (?P<range>\[[^\]]*\])")
_AT_BOUND = "is at its search bound"


def fitted_terms_sentence(fitted: dict[str, str], source: str = "",
                          what: str = "These answers") -> str:
    """One line naming the calibration's flagged terms that an answer rests on, each with its
    value and physical range ('' when there are none): for check's and window's outputs, which
    rest on them as the report's summary says. The file `source` says why each is flagged."""
    if not fitted:
        return ""
    heads = []
    for name, flag in fitted.items():
        m = _FLAG_HEAD.search(flag)  # a term at a bound too: "X is at its search bound; X ..."
        bound = ", at its search bound" if _AT_BOUND in flag else ""
        heads.append(f"{name} = {m['value']} (physical {m['range']}{bound})" if m
                     else flag.split(":", 1)[0])
    n = len(fitted)
    where = f"; {source} says why" if source else ""
    return (f"{what} rest on {n} fitted term{'s' if n > 1 else ''} outside "
            f"{'their' if n > 1 else 'its'} physical range{where}: " + "; ".join(heads) + ".")


EMPIRICAL_COUPLING = "rear_axle_steer_coupling"


def with_physical_values(params: ParamSet, names: tuple[str, ...] = (EMPIRICAL_COUPLING,)
                         ) -> ParamSet:
    """The same calibration with `names` at the physical value its file records for them (the
    rear axle coupling at the leaf geometry's 0.066 deg/deg), the rest as calibrated: the plant
    "with the coupling at its physical value", to set beside the calibrated answer."""
    values, estimated = dict(params.values), dict(params.estimated)
    for name in names:
        info = params.estimated.get(name) or {}
        if "physical_value" not in info:
            raise InputError(f"{params.source or 'params'}, key parameters.{name}: no "
                             "physical_value recorded (recalibrate with `driftdoe calibrate`)")
        values[name] = float(info["physical_value"])
        estimated[name] = {**info, "value": values[name], "sd": 0.0,
                           "flag": f"set to its physical value {values[name]:g} (calibrated: "
                                   f"{info['value']:.3g})"}
    provenance = {**params.provenance, "physical_values": list(names)}
    return replace(params, values=values, estimated=estimated, provenance=provenance)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int,)):
        return str(v)
    if isinstance(v, float):
        return repr(float(v)) if math.isfinite(v) else ("nan" if math.isnan(v) else
                                                        ("inf" if v > 0 else "-inf"))
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return '"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"'


def write_params(params: ParamSet, path: str | Path) -> Path:
    """Write atomically (temporary file, then rename): a failed write leaves nothing."""
    path = Path(path)
    if not path.parent.is_dir():
        raise InputError(f"--out {path}: folder {path.parent} does not exist")
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(params.to_toml(), encoding="utf-8")
    tmp.replace(path)
    return path


def load_params(path: str | Path, *, fmu: str | Path | None = None) -> ParamSet:
    """Read a PARAMS.toml and check every name and value against the plant FMU. `path` may be
    "driftdoe:data/calibration/roadtest.toml" (the shipped fleet calibration)."""
    from driftdoe import resources

    path = resources.resolve(path)
    raw = read_toml(path, "params")
    unknown = set(raw) - {"provenance", "fixed", "parameters", "road", "covariance", "posterior"}
    if unknown:
        raise InputError(f"{path}, key {sorted(unknown)[0]}: unknown table (expected provenance, "
                         "fixed, parameters, road, covariance, posterior)")
    _check_posterior(raw.get("posterior") or {}, path)
    road = raw.get("road") or {}
    if road and not (isinstance(road.get("value"), (int, float))
                     and math.isfinite(road["value"]) and road["value"] >= 0):
        raise InputError(f"{path}, key road.value: expected a number >= 0 (m/s^2)")
    values: dict[str, float | bool] = {}
    for name, v in (raw.get("fixed") or {}).items():
        values[name] = _scalar(v, path, f"fixed.{name}")
    estimated = {}
    for name, info in (raw.get("parameters") or {}).items():
        if not isinstance(info, dict) or "value" not in info:
            raise InputError(f"{path}, key parameters.{name}: expected a table with a value")
        if name in values:
            raise InputError(f"{path}, key parameters.{name}: also given in [fixed]")
        values[name] = _scalar(info["value"], path, f"parameters.{name}.value")
        estimated[name] = dict(info)
    check_values(values, source=str(path), fmu=fmu, prefix=lambda n: (
        f"parameters.{n}.value" if n in estimated else f"fixed.{n}"))
    return ParamSet(values=values, estimated=estimated, covariance=raw.get("covariance") or {},
                    provenance=raw.get("provenance") or {}, road=road, source=str(path),
                    posterior=raw.get("posterior") or {})


def _check_posterior(table: dict, path: Path) -> None:
    """A [posterior] needs its names, linearisation point and draws, all of one width."""
    if not table:
        return
    for key in ("noise_model", "names", "x0", "draws"):
        if key not in table:
            raise InputError(f"{path}, key posterior.{key}: missing")
    width = len(table["names"])
    if len(table["x0"]) != width - 1:
        raise InputError(f"{path}, key posterior.x0: expected {width - 1} values (the names "
                         "but the noise scale)")
    for i, row in enumerate(table["draws"], start=1):
        if not (isinstance(row, list) and len(row) == width and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in row)):
            raise InputError(f"{path}, key posterior.draws, row {i}: expected {width} finite "
                             "numbers")


def _scalar(v, path: Path, key: str) -> float | bool:
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float)) and math.isfinite(float(v)):
        return float(v)
    raise InputError(f"{path}, key {key}: {v!r} is not a finite number")


def plant_variables(fmu: str | Path | None = None) -> dict:
    """The FMU's settable variables (parameters and inputs) by name."""
    from fmpy import read_model_description

    from driftdoe.fmu import build_fmu

    md = read_model_description(str(fmu or build_fmu()))
    return {v.name: v for v in md.modelVariables
            if v.causality in ("parameter", "input") and v.variability != "constant"}


def check_values(values: dict, *, source: str, fmu: str | Path | None = None,
                 prefix=lambda name: name) -> None:
    """Refuse names that are not settable FMU variables and values outside their min/max."""
    variables = plant_variables(fmu)
    for name, value in values.items():
        var = variables.get(name)
        if var is None:
            raise InputError(f"{source}, key {prefix(name)}: {name!r} is not a parameter or "
                             "input of the plant FMU")
        if var.type == "Boolean":
            if not isinstance(value, bool):
                raise InputError(f"{source}, key {prefix(name)}: {name} is Boolean, got {value!r}")
            continue
        if isinstance(value, bool):
            raise InputError(f"{source}, key {prefix(name)}: {name} is a number, got {value!r}")
        lo = float(var.min) if var.min is not None else -math.inf
        hi = float(var.max) if var.max is not None else math.inf
        if not lo <= value <= hi:
            raise InputError(f"{source}, key {prefix(name)}: {value:g} is outside the range of "
                             f"{name}, [{lo:g}, {hi:g}]")
