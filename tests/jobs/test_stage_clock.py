"""Each stage says when it starts and ends; the job's line adds the stages up."""
import time

import pytest

from robustqual.jobs.stage_clock import StageClock


def test_stage_lines_and_the_jobs_line():
    said = []
    clock = StageClock(said.append)
    with clock.stage("a"):
        time.sleep(0.05)
    with clock.stage("b", quiet_start=True):
        time.sleep(0.02)
    with pytest.raises(RuntimeError), clock.stage("c"):
        raise RuntimeError("a failing stage is timed, and says nothing more")
    assert said[:4] == ["\na ...", said[1], said[2], "\nc ..."] and len(said) == 4
    assert said[1].startswith("a: done in 0.") and said[2].startswith("b: done in 0.")
    assert list(clock.times) == ["a", "b", "c"]
    assert clock.times["a"] >= 0.05 and clock.times["b"] >= 0.02
    assert sum(clock.times.values()) <= clock.total
    line = clock.line()
    assert line.startswith("job: ") and "a 0." in line and "b 0." in line and "c 0." in line
    assert "between them" in line and max(len(x) for x in line.splitlines()) <= 100


def test_run_quiet_prints_only_the_decision_and_the_folder(tmp_path, capsys):
    from robustqual.cli.main import main

    from ..campaign_text import two_inputs
    f = tmp_path / "q.toml"
    f.write_text('[campaign]\nname = "q"\n[uncertainty]\nmethod = "montecarlo"\nn = 16\n'
                 'dispersions = "none"\npce_max_degree = 1\n' + two_inputs("0.0", cx=False))
    assert main(["run", str(f), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("Decision: ") and out[-1] == f"run folder: {tmp_path / 'o'}/"
    assert len(out) <= 4 and not any("estimate" in x or "done in" in x for x in out)


def test_a_silent_stage_says_it_goes_on():
    said = []
    clock = StageClock(said.append)
    clock.HEARTBEAT_S = 0.1
    with clock.stage("calibration"):
        time.sleep(0.45)
    beats = [x for x in said if x.startswith("  calibration: still working (")]
    assert 2 <= len(beats) <= 5 and said[-1].startswith("calibration: done in 0.")
    said.clear()
    with clock.stage("sampling", heartbeat=False):          # a stage with its own bar
        time.sleep(0.3)
    assert not any("still working" in x for x in said)


def test_a_stage_that_speaks_often_enough_gets_no_heartbeat_of_the_clock():
    # the engine's compile says "still compiling" every 3.5 s under the clock's 4 s: the
    # clock's heartbeat stays silent (scaled down here: 0.05 s under 0.3 s), and no two
    # lines run into one another
    import threading

    from robustqual.sim import warmup

    assert warmup.HEARTBEAT_S < StageClock.HEARTBEAT_S
    said = []
    clock = StageClock(said.append)
    clock.HEARTBEAT_S = 0.3
    stop = threading.Event()

    def own_heartbeat():
        while not stop.wait(0.05):
            clock.say("  still compiling")
    with clock.stage("engine", quiet_start=True):
        t = threading.Thread(target=own_heartbeat)
        t.start()
        time.sleep(1.0)
        stop.set()
        t.join()
    assert not any("still working" in x for x in said)
    assert set(said[:-1]) == {"  still compiling"} and said[-1].startswith("engine: done in ")
