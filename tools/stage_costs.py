"""Measure what each stage of the main job did, against what robustqual/data/stage_costs.toml
planned: per campaign and stage, the trajectories flown, the steps per trajectory, the engine
calls, and the host units (the stage's time less the engine's steps and calls at this
machine's rates, over the host unit's time), beside the planned steps, calls and host units.

The counts and coefficients of ``stage_costs.toml`` are medians of these figures over the
shipped campaigns and variants of their sizes; after a change that moves them (a new stage,
a faster fit), run this and update the file::

    python tools/stage_costs.py campaigns/default.toml campaigns/robust_envelope.toml

Each campaign runs in its own process with a fresh estimate cache; the engine's calls are
counted by wrapping its kernel launch.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path


def _child(out_json: str, campaign: str) -> int:
    """Run ``campaign`` as the main job, counting each stage's engine calls."""
    import robustqual.jobs.stage_clock as sc
    import robustqual.sim.engine as engine
    from robustqual.cli.main import main
    from robustqual.flighttest.run_costs import current_rates

    current = ["(none)"]
    counts = defaultdict(lambda: {"calls": 0, "trajectories": 0, "steps": 0, "kernel_s": 0.0})
    launch = engine.launch

    def counted(P, valid, tab, opt, out, status, steps, *rest):
        t = time.perf_counter()
        r = launch(P, valid, tab, opt, out, status, steps, *rest)
        c = counts[current[0]]
        c["calls"] += 1
        c["trajectories"] += len(P)
        c["steps"] += int(steps[:, :2].sum())
        c["kernel_s"] += time.perf_counter() - t
        return r

    engine.launch = counted
    planned, stage = {}, sc.StageClock.stage
    expect = sc.StageClock.expect

    def expecting(self, estimates):
        for e in estimates:
            if e.work is not None:
                planned[e.what] = {"steps": e.work.steps, "calls": e.work.calls,
                                   "host": e.work.host}
        return expect(self, estimates)

    @contextlib.contextmanager
    def timed(self, name, *a, **k):
        before, current[0] = current[0], name
        try:
            with stage(self, name, *a, **k):
                yield
        finally:
            current[0] = before

    sc.StageClock.expect, sc.StageClock.stage = expecting, timed
    with tempfile.TemporaryDirectory() as d, contextlib.redirect_stdout(io.StringIO()):
        rc = main(["run", campaign, "--out", str(Path(d) / "run"), "--no-progress"])
        clock_times = _last_clock_times()
    r = current_rates()
    rows = {}
    for name, t in clock_times.items():
        c = counts.get(name, {"calls": 0, "trajectories": 0, "steps": 0, "kernel_s": 0.0})
        host = (t - c["steps"] * r.step_s - c["calls"] * r.call_s) / r.host_s
        rows[name] = {**c, "time_s": t, "host": host, "planned": planned.get(name)}
    Path(out_json).write_text(json.dumps({"rc": rc, "rates": [r.step_s, r.call_s, r.host_s],
                                          "stages": rows}))
    return rc


_CLOCKS = []


def _last_clock_times() -> dict:
    return dict(_CLOCKS[-1].times) if _CLOCKS else {}


def _remember_clocks():
    import robustqual.jobs.stage_clock as sc

    init = sc.StageClock.__init__

    def remembering(self, *a, **k):
        init(self, *a, **k)
        _CLOCKS.append(self)

    sc.StageClock.__init__ = remembering


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("campaigns", nargs="+")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        _remember_clocks()
        return _child(args.child, args.campaigns[0])
    print(f"{'campaign':28s} {'stage':27s} {'time':>5s} {'traj':>8s} {'st/tr':>5s} "
          f"{'calls':>5s} {'host':>6s} | planned {'steps':>9s} {'calls':>6s} {'host':>6s}")
    for campaign in args.campaigns:
        with tempfile.TemporaryDirectory() as d:
            out = Path(d) / "stages.json"
            env = {**os.environ, "ROBUSTQUAL_CACHE_DIR": str(Path(d) / "cache")}
            subprocess.run([sys.executable, __file__, "--child", str(out), campaign],
                           env=env, check=True)
            res = json.loads(out.read_text())
        for name, s in res["stages"].items():
            p = s["planned"] or {}
            spt = s["steps"] / s["trajectories"] if s["trajectories"] else 0.0
            print(f"{Path(campaign).stem[:28]:28s} {name[:27]:27s} {s['time_s']:5.1f} "
                  f"{s['trajectories']:8d} {spt:5.1f} {s['calls']:5d} {s['host']:6.0f} | "
                  f"{'':7s} {p.get('steps', float('nan')):9.3g} "
                  f"{p.get('calls', float('nan')):6.0f} {p.get('host', float('nan')):6.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
