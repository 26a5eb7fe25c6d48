"""Each stage's estimate against its measured time, for campaign files run as the main job.

Every campaign runs twice into a temporary folder with a fresh estimate cache: the first
run's estimates come from the stages' planned work at this machine's rates, measured by that
run's engine stage (:mod:`robustqual.runs.machine_rates`); the second's are corrected by
the first run's measured times (:mod:`robustqual.runs.stage_times`), as a user's second run
is.  Prints one row per campaign and stage: both estimates, the measured times and the
ratios estimate / measured, and exits 1 when a ratio is outside ``1 / --factor`` to
``--factor`` for a stage longer than ``--floor`` seconds::

    python tools/estimates.py campaigns/default.toml campaigns/uq_gamma_m30_fixed_3sigma.toml
    python tools/estimates.py --threads 1 campaigns/default.toml     # a machine half as fast
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

PAIR = re.compile(r"([A-Za-z][\w' -]*?) ([\d.]+) s / ([\d.]+) s")


def _run(campaign: Path, out: Path, cache: Path, threads: int | None) -> dict:
    """``{stage: (estimated, measured)}`` [s] of one main job."""
    env = {**os.environ, "ROBUSTQUAL_CACHE_DIR": str(cache)}
    if threads:
        env["NUMBA_NUM_THREADS"] = str(threads)
    p = subprocess.run([sys.executable, "-m", "robustqual.cli.main", "run", str(campaign),
                        "--out", str(out), "--force", "--no-progress"], env=env,
                       capture_output=True, text=True, check=False)
    if p.returncode:
        raise SystemExit(f"{campaign}: exit {p.returncode}\n{p.stderr[-2000:]}")
    text = p.stdout.split("estimated against measured:", 1)
    if len(text) < 2:
        return {}
    block = " ".join(text[1].split("\njob:", 1)[0].split())
    return {m.group(1).strip(" ,"): (float(m.group(2)), float(m.group(3)))
            for m in PAIR.finditer(block)}


def _ok(est: float, meas: float, factor: float, floor: float) -> bool:
    return max(est, meas) < floor or (meas > 0 and 1 / factor <= est / meas <= factor)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("campaigns", nargs="+", type=Path)
    ap.add_argument("--threads", type=int, default=None,
                    help="the engine's threads (NUMBA_NUM_THREADS; default: all cores)")
    ap.add_argument("--factor", type=float, default=1.5)
    ap.add_argument("--floor", type=float, default=1.0,
                    help="stages shorter than this in both estimate and measurement are not "
                         "judged [s]")
    args = ap.parse_args(argv)
    print(f"{'campaign':31s} {'stage':27s} {'1st est':>7s} {'1st':>6s} {'ratio':>5s} "
          f"{'2nd est':>7s} {'2nd':>6s} {'ratio':>5s}")
    bad = 0
    for c in args.campaigns:
        with tempfile.TemporaryDirectory() as d:
            d = Path(d)
            first = _run(c, d / "run", d / "cache", args.threads)
            second = _run(c, d / "run", d / "cache", args.threads)
        for stage, (e2, m2) in second.items():
            e1, m1 = first.get(stage, (float("nan"), float("nan")))
            flags = "".join("" if _ok(e, m, args.factor, args.floor) else f" <- {k}"
                            for k, e, m in (("1st", e1, m1), ("2nd", e2, m2)))
            bad += bool(flags)
            print(f"{c.stem[:31]:31s} {stage[:27]:27s} {e1:7.1f} {m1:6.1f} {e1 / m1:5.2f} "
                  f"{e2:7.1f} {m2:6.1f} {e2 / m2:5.2f}{flags}")
    print(f"{bad} stage(s) outside a factor {args.factor:g} (stages under {args.floor:g} s "
          "not judged)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
