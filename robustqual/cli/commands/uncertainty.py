"""``robustqual run`` (the main job: uncertainty campaign, optionally after the optimizer
and followed by the robust stage and the report) and ``robustqual robust``."""
from __future__ import annotations

import sys
from pathlib import Path

from ...runs.executors import EXECUTORS, WORKER_TIMEOUT_S
from ..parsing import int_at_least, positive_float, scheduler_address
from . import Command


def _say(text: str):
    print(text, flush=True)


def _run_arguments(r):
    r.add_argument("campaign", help="campaign TOML file")
    r.add_argument("--out", help="run folder (default out/<campaign name>)")
    r.add_argument("--executor", default="serial", choices=list(EXECUTORS),
                   help="where the uncertainty run's chunks are flown: serial (this process; "
                        "the engine runs on every core), a process pool, or dask (results do "
                        "not depend on it)")
    r.add_argument("--scheduler", type=scheduler_address,
                   help="address of a running dask scheduler (with --executor dask)")
    r.add_argument("--workers", type=int_at_least(1, 256), default=2,
                   help="local worker processes (process, local dask)")
    how = r.add_mutually_exclusive_group()
    how.add_argument("--resume", action="store_true",
                     help="continue the run in --out (every finished chunk is checked)")
    how.add_argument("--force", action="store_true",
                     help="start afresh in a non-empty --out (its earlier run is removed)")
    r.add_argument("--worker-timeout", type=positive_float, default=WORKER_TIMEOUT_S,
                   help="dask: seconds to wait for a worker when none is alive "
                        "(default %(default)g)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("--quiet", action="store_true",
                   help="print only the decision and the run folder (errors still show)")
    r.add_argument("--report", action="store_true", help="also write report.pdf")
    r.add_argument("--check", action="store_true",
                   help="check the campaign and print every stage's estimate, then stop "
                        "(nothing is simulated or written)")


def _run(args) -> int:
    from ...campaign import load_campaign
    from ...runs.executors import ExecutorError
    from ...jobs.main_job import (RunFailed, RunInterrupted, default_out, preflight,
                                  run_main_job)

    if args.scheduler and args.executor != "dask":
        raise ValueError(f"--scheduler {args.scheduler}: expected --executor dask with it "
                         f"(the executor is {args.executor})")
    c = load_campaign(args.campaign)
    if args.check:
        preflight(c, args.executor, args.workers, _say, every=True, report=args.report)
        _say(f"{c.file}: every check passed; nothing was run (drop --check to run it)")
        return 0
    say = (lambda text: None) if args.quiet else _say
    try:
        r = run_main_job(c, args.out, executor=args.executor, scheduler=args.scheduler,
                         workers=args.workers, resume=args.resume,
                         progress=not (args.no_progress or args.quiet), report=args.report,
                         force=args.force, worker_timeout=args.worker_timeout, say=say)
    except RunInterrupted as exc:
        print(f"robustqual run: interrupted; finished chunks are kept in {exc.out}/chunks; "
              f"continue with --resume", file=sys.stderr)
        return 130
    except (ExecutorError, RunFailed) as exc:
        print(f"robustqual run: error: {exc}", file=sys.stderr)
        return 1
    if args.quiet:
        from ...report.text.decision_text import decision_lines

        d = r.summary.get("decision")
        for line in decision_lines(d) if d else ["no decision (see the summary)"]:
            _say(line)
        _say(f"run folder: {args.out or default_out(c)}/"
             + (f"; report {r.report}" if r.report else ""))
    return 0


def _robust_arguments(ro):
    ro.add_argument("campaign", help="campaign TOML file")
    ro.add_argument("--out", help="output folder (default out/<campaign name>)")
    ro.add_argument("--force", action="store_true",
                    help="write into a non-empty --out (its robust_* files are replaced)")


def _robust(args) -> int:
    from ...campaign import load_campaign
    from ...report.text.robust_text import format_robust
    from ...jobs.main_job import default_out, run_robust_job

    c = load_campaign(args.campaign)
    out = Path(args.out) if args.out else default_out(c)
    r = run_robust_job(c, out, force=args.force, say=_say)
    print(format_robust(r))
    print(f"robust optimum and comparison in {out}/ ({r['time_s']:.0f} s)")
    if r["status"] != "converged":
        print(f"robustqual robust: {r['status']}: {r['message']}", file=sys.stderr)
    return 0 if r["status"] == "converged" else 1


RUN = Command("run", "run an uncertainty campaign (samples, Sobol indices, exceedance "
              "probabilities)", _run_arguments, _run)
ROBUST = Command("robust", "robust-optimal test conditions under the campaign's dispersions",
                 _robust_arguments, _robust)
