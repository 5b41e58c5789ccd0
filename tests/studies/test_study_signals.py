"""A study stopped by a signal (studies.runner.StopSignals, studies.executors.stop): SIGTERM or SIGINT to
the main process of a two-worker study ends it within seconds, with no worker process left running, the
store written (the finished runs "complete", the others "interrupted" or "pending", none half written),
and the next call runs only what is not complete (checked after SIGTERM). Reference: the same study
before the change kept its workers running its queued runs for tens of seconds after SIGTERM, with the
store never written."""
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
import study_tasks

from exudyn_model.studies.runner import run_study
from exudyn_model.studies.store import RECORD, RUNS, open_store

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def _children(pid):
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout.split()
    return [int(p) for p in out]


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_stops_the_study_its_workers_and_writes_the_store(tmp_path, sig):
    out = tmp_path / "study"
    code = f"import sys; sys.path[:0] = [{str(HERE)!r}, {str(ROOT)!r}]; import study_tasks; " \
           f"study_tasks.run_signal_study({str(out)!r})"
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)  # its own group: only the main gets the signal
    deadline = time.monotonic() + 240
    while not list((out / RUNS).glob(f"*/{RECORD}")):  # the first run finished
        assert proc.poll() is None, proc.stdout.read()
        assert time.monotonic() < deadline, "no run finished"
        time.sleep(0.2)
    workers = _children(proc.pid)
    t0 = time.monotonic()
    proc.send_signal(sig)
    log, _ = proc.communicate(timeout=60)
    took = time.monotonic() - t0
    assert proc.returncode == 130, log
    assert took < 30, (took, log)
    assert "study: interrupted" in log, log
    end = time.monotonic() + 10  # the pool's workers (and multiprocessing's resource tracker) are gone
    while [p for p in workers if _alive(p)] and time.monotonic() < end:
        time.sleep(0.2)
    assert workers and not [p for p in workers if _alive(p)], log
    status = list(open_store(out)["status"].values)
    assert status.count("complete") >= 1 and status.count("complete") < len(status), status
    assert set(status) <= {"complete", "interrupted", "pending"}, status
    # a run folder has its record only if the run finished or was stopped in its solve (partial results kept)
    for rec in (out / RUNS).glob(f"*/{RECORD}"):
        assert (rec.parent / "results.nc").exists() and (rec.parent / "metadata.json").exists()
    if sig != signal.SIGTERM:
        return
    done_before = status.count("complete")
    again = run_study(study_tasks.signal_study_specs(), out, workers=1, say=lambda m: None)
    assert list(again.dataset["status"].values) == ["complete"] * len(status)
    assert len(again.executed) == len(status) - done_before  # only what was not complete


@pytest.mark.parametrize("command", ["speed_sweep", "ablation"])
def test_the_study_commands_say_what_is_kept_and_exit_130_when_interrupted(command, tmp_path, monkeypatch, capsys):
    from importlib import import_module

    mod = import_module(f"exudyn_model.cli.{command}")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt("SIGTERM")

    monkeypatch.setattr(mod, "run_sweep" if command == "speed_sweep" else "run_study", interrupted)
    out = tmp_path / "out"
    assert mod.main(["--out", str(out), "--quiet"]) == 130
    err = capsys.readouterr().err
    assert f"interrupted: the runs that finished are in {out}" in err and "run the same command again" in err
