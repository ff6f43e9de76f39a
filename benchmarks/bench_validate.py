"""How long `driftdoe validate --cv loo` (65 whole calibrations) takes, and what it finds; also
3-fold cross-validation under both readings of the rear tables' LH/RH. Figures for README
"Does the plant predict the road?" and "Benchmarks".

    .venv/bin/python benchmarks/bench_validate.py [--skip-loo]

Writes benchmarks/bench_validate_results.json (the figures and each scheme's JSON output).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent


def _validate(*args: str) -> tuple[float, dict]:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "driftdoe", "validate", *args, "--format",
                           "json"], cwd=REPO, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, json.loads(proc.stdout)


def _summary(seconds: float, out: dict) -> dict:
    keep = ("test_r2", "cv_r2", "r2_trend", "rmse_s", "bias_s", "spearman_rho", "coverage_90",
            "folds", "plant_runs", "rear_sides")
    return {"seconds": round(seconds, 1), **{k: out[k] for k in keep if k in out},
            "baselines": out["baselines"], "params": out.get("params")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-loo", action="store_true", help="only the 3-fold runs")
    args = ap.parse_args()
    results: dict = {}
    for rear in ("mirrored", "as-printed"):
        s, out = _validate("--cv", "kfold:3", "--rear-sides", rear)
        results[f"kfold3_{rear}"] = _summary(s, out)
    s, out = _validate("--train", "1-43", "--test", "44-65")
    results["split_1-43_44-65"] = _summary(s, out)
    if not args.skip_loo:
        s, out = _validate("--cv", "loo")
        results["loo_mirrored"] = _summary(s, out)
        results["loo_mirrored"]["vehicles"] = out["vehicles"]
    (HERE / "bench_validate_results.json").write_text(json.dumps(results, indent=2) + "\n")
    print(json.dumps({k: {kk: vv for kk, vv in v.items() if kk not in ("baselines", "vehicles")}
                      for k, v in results.items()}, indent=2))


if __name__ == "__main__":
    main()
