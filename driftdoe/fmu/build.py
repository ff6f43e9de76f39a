"""Build fmus/DriftVehicle.fmu from the C sources with the system C compiler.

The build generates modelDescription.xml and model_variables.h from variables.toml (see
generate.py), compiles model.c, tyre.c and fmi2Functions.c against the FMI 2.0 headers of the
installed fmpy package into a shared library, and zips an FMI 2.0 FMU with Model Exchange and
Co-Simulation, the binary for this platform and sources/ for rebuilding elsewhere. A hash stamp
over every input makes a rebuild happen only when something changed.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
import zipfile
from dataclasses import replace
from pathlib import Path

try:
    import fcntl  # POSIX; elsewhere builds are not serialised
except ImportError:  # pragma: no cover
    fcntl = None

from driftdoe.errors import InputError, RunFailure
from driftdoe.fmu import generate

FMU_NAME = "DriftVehicle"
FMUS_DIR = generate.REPO / "fmus"
BUILD_DIR = FMUS_DIR / "build"
STAMP = BUILD_DIR / "DriftVehicle.stamp"
C_SOURCES = ("model.c", "tyre.c", "fmi2Functions.c")
C_HEADERS = ("model.h", "tyre.h")
GENERATED_HEADER = "model_variables.h"
# Optimisation flags of the plant (also the C limit driver of benchmarks/bench_simulate.py).
# None changes a result: no -ffast-math; -fno-math-errno only stops sqrt setting errno, so it is
# inlined; -fno-semantic-interposition lets the shared library inline dv_derivatives and friends
# into the RK4 loop. Against -O2 they cut the C time of a run by about 6 %.
OPT_FLAGS = ("-O3", "-fno-math-errno", "-fno-semantic-interposition")


def fmu_path() -> Path:
    """Where the built FMU lives (fmus/DriftVehicle.fmu); build it with build_fmu()."""
    return FMUS_DIR / f"{FMU_NAME}.fmu"


def _fmi_headers_dir() -> Path:
    try:
        import fmpy
    except ImportError:  # pragma: no cover - fmpy is a dependency
        raise RunFailure("fmpy is not installed; it provides the FMI 2.0 headers") from None
    path = Path(fmpy.__file__).parent / "c-code"
    if not (path / "fmi2Functions.h").exists():
        raise RunFailure(f"{path}: no fmi2Functions.h in the installed fmpy package")
    return path


def _platform_dir() -> str:
    system, machine = platform.system(), platform.machine().lower()
    bits = "64" if machine in ("x86_64", "amd64", "aarch64", "arm64") else "32"
    if system == "Linux":
        return f"linux{bits}"
    if system == "Darwin":
        return "darwin64"
    if system == "Windows":
        return f"win{bits}"
    raise RunFailure(f"cannot build the FMU on platform {system}/{machine}")


def _compiler() -> str:
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return name
    raise RunFailure("no C compiler found (tried $CC, cc, gcc, clang); install one, e.g. "
                     "'apt-get install gcc', to build fmus/DriftVehicle.fmu")


def _inputs() -> list[Path]:
    model = generate.MODEL_DIR
    return ([model / f for f in C_SOURCES + C_HEADERS] + [generate.VARIABLES_TOML,
            generate.TOLERANCES_CSV, Path(generate.__file__), Path(__file__)])


def source_digest() -> str:
    """SHA-256 over every input of the build (sources, variable list, tolerances, generator)."""
    h = hashlib.sha256()
    for path in _inputs():
        if not path.exists():
            raise RunFailure(f"{path}: missing; it is needed to build the FMU")
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    h.update((_fmi_headers_dir() / "fmi2Functions.h").read_bytes())
    return h.hexdigest()


def build_fmu(force: bool = False) -> Path:
    """Build fmus/DriftVehicle.fmu if any input changed (or force); return its path.

    Builds in one checkout are serialised by a lock on fmus/build/.lock: a second build waits
    for the first and then finds the FMU current (the FMU itself is replaced atomically)."""
    digest = source_digest()
    target = fmu_path()

    def current() -> bool:
        return target.exists() and STAMP.exists() and STAMP.read_text().strip() == digest

    if not force and current():
        return target
    BUILD_DIR.mkdir(parents=True, exist_ok=True)
    with open(BUILD_DIR / ".lock", "w") as lock:
        if fcntl is not None:
            fcntl.flock(lock, fcntl.LOCK_EX)
        if force or not current():
            _compile_and_pack(generate.load_model(), generate.guid_for(digest), BUILD_DIR,
                              target)
            STAMP.write_text(digest + "\n")
    return target


def build_fmu_with_starts(starts: dict[str, float | bool], out: str | Path) -> Path:
    """Build a copy of the plant whose start values are `starts` (a calibrated van that any FMI
    tool runs with no set-up). Names and values must have been checked (params.check_values).
    Its GUID is tied to the sources and the values, so it never passes for the default FMU."""
    out = Path(out)
    if out.suffix.lower() != ".fmu":
        raise InputError(f"--out {out}: the FMU file must end in .fmu")
    if not out.parent.is_dir():
        raise InputError(f"--out {out}: folder {out.parent} does not exist")
    model = generate.load_model()
    known = {v.name for v in model.variables}
    for name in starts:
        if name not in known:
            raise InputError(f"start value for {name!r}: not a variable of {FMU_NAME}")
    variables = tuple(replace(v, start=starts[v.name]) if v.name in starts else v
                      for v in model.variables)
    model = replace(model, variables=variables)
    h = hashlib.sha256(source_digest().encode())
    for name in sorted(starts):
        h.update(f"{name}={starts[name]!r};".encode())
    with tempfile.TemporaryDirectory(prefix="driftvehicle-build-") as tmp:
        _compile_and_pack(model, generate.guid_for(h.hexdigest()), Path(tmp), out)
    return out


def _compile_and_pack(model, guid: str, build_dir: Path, target: Path) -> None:
    build_dir.mkdir(parents=True, exist_ok=True)
    sources = list(C_SOURCES)
    gen_dir = build_dir / "gen"
    gen_dir.mkdir(exist_ok=True)
    (gen_dir / GENERATED_HEADER).write_text(generate.c_header(model, guid))
    xml = generate.model_description_xml(model, guid, sources)
    (gen_dir / "modelDescription.xml").write_text(xml)

    lib_ext = {"linux": ".so", "darw": ".dylib", "win": ".dll"}
    plat = _platform_dir()
    ext = next(v for k, v in lib_ext.items() if plat.startswith(k))
    lib = build_dir / f"{FMU_NAME}{ext}"
    cc = _compiler()
    cmd = [cc, *OPT_FLAGS, "-shared", "-fPIC", "-std=c99", "-D_DEFAULT_SOURCE", "-Wall",
           f"-I{gen_dir}", f"-I{generate.MODEL_DIR}", f"-I{_fmi_headers_dir()}",
           *[str(generate.MODEL_DIR / s) for s in C_SOURCES], "-o", str(lib), "-lm"]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as exc:
        raise RunFailure(f"cannot run the C compiler {cc}: {exc}") from None
    if proc.returncode != 0:
        first = next((ln for ln in proc.stderr.splitlines() if "error" in ln), proc.stderr.strip())
        raise RunFailure(f"compiling {FMU_NAME} failed ({cc} exit {proc.returncode}): {first}")

    with tempfile.NamedTemporaryFile(dir=target.parent, suffix=".fmu.partial",
                                     delete=False) as tmp:
        tmp_path = Path(tmp.name)
    try:
        with zipfile.ZipFile(tmp_path, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", xml)
            z.write(lib, f"binaries/{plat}/{FMU_NAME}{ext}")
            for name in C_SOURCES + C_HEADERS:
                z.write(generate.MODEL_DIR / name, f"sources/{name}")
            z.write(gen_dir / GENERATED_HEADER, f"sources/{GENERATED_HEADER}")
            z.write(generate.VARIABLES_TOML, "documentation/variables.toml")
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)
