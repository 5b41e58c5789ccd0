"""exudyn_model.mbs.progress: sparse lines in a log (one per 10 % of a run, a heartbeat per minute), bars on a
terminal, nothing when quiet, an overall ETA from the runs' own rate; and the line count of a real program in a
pipe (the issue: a CI log got ~80 progress lines per run)."""
import io
import os
from pathlib import Path
import subprocess
import sys

import pytest

from exudyn_model.mbs import progress as pg
from exudyn_model.mbs.progress import Reporter, callback_phase, duration

ROOT = Path(__file__).resolve().parents[2]


class Clock:
    """A fake perf_counter: advance(dt) moves time."""

    def __init__(self):
        self.t = 1000.0

    def __call__(self):
        return self.t

    def advance(self, dt):
        self.t += dt


@pytest.fixture()
def clock(monkeypatch):
    c = Clock()
    monkeypatch.setattr(pg.time, "perf_counter", c)
    monkeypatch.setattr(pg, "REFRESH_S", 3600.0)  # no refresh thread interference in these tests
    return c


def test_lines_mode_prints_one_line_per_ten_percent(clock):
    out = io.StringIO()
    rep = Reporter("lines", stream=out)
    with rep.phase("run", total=0.5, unit="s") as ph:
        for k in range(1, 5001):  # 5000 steps of 1e-4 s, 1 ms of wall time each (5 s in all)
            clock.advance(1e-3)
            ph.update(k * 1e-4)
    lines = out.getvalue().splitlines()
    assert len(lines) == 10, lines
    assert lines[0].startswith("run: 0.05 / 0.5 s (10 %), 0.5 s, ETA 4 s") and "(100 %)" in lines[-1]


def test_lines_mode_heartbeat_and_phases_without_a_total(clock):
    out = io.StringIO()
    rep = Reporter("lines", stream=out)
    with rep.phase("slow", total=1.0, unit="s") as ph:
        for k in range(1, 301):  # 300 s of wall time for 1 % of the run: one line per minute, no more
            clock.advance(1.0)
            ph.update(k * 1e-5)
    assert len(out.getvalue().splitlines()) == 5
    out.seek(0), out.truncate()
    with rep.phase("preload"):
        clock.advance(2.5)
    assert out.getvalue() == "preload: done in 2.5 s\n"


def test_quiet_prints_nothing_and_bad_modes_are_refused(clock):
    out = io.StringIO()
    rep = Reporter("quiet", stream=out)
    rep.say("hello")
    with rep.phase("run", total=1.0) as ph:
        ph.update(0.5)
        ph.note("half")
    assert out.getvalue() == ""
    with pytest.raises(ValueError, match="progress mode must be one of"):
        Reporter("loud")


def test_auto_mode_follows_the_stream():
    class Tty(io.StringIO):
        def isatty(self):
            return True

    assert Reporter(stream=io.StringIO()).mode == "lines" and Reporter(stream=Tty()).mode == "bars"


def test_overall_eta_counts_only_the_runs(clock):
    """Two runs of 1 s simulated; the first takes 10 s of wall time after a 100 s reduction: the overall ETA
    halfway is the second run's 10 s, not (100 + 10) s."""
    out = io.StringIO()
    rep = Reporter("lines", stream=out)
    with rep.overall(2.0):
        with rep.phase("reduction"):
            clock.advance(100.0)
        with rep.phase("run 1", total=1.0, unit="s", overall=True) as ph:
            for k in range(1, 11):
                clock.advance(1.0)
                ph.update(k * 0.1)
        assert rep.shared.overall_eta() == pytest.approx(10.0)
        assert rep.shared.overall_text() == "all runs 50 %, ETA 10 s"
        with rep.phase("run 2", total=1.0, unit="s", overall=True) as ph:
            clock.advance(5.0)
            ph.update(0.25)
            assert rep.shared.overall_eta() == pytest.approx(0.75 * 15.0 / 1.25)
    assert "; all runs 50 %, ETA 10 s" in out.getvalue().splitlines()[-2]  # the first run's 100 % line


def test_callback_phase_shows_a_reduction_only_when_it_runs(clock):
    out = io.StringIO()
    rep = Reporter("lines", stream=out).child("[case] ")
    with callback_phase(rep, "shaft reduction") as say:  # a cache hit: the callee says nothing
        pass
    assert out.getvalue() == ""
    with callback_phase(rep, "shaft reduction") as say:
        say("meshed")
        clock.advance(20.0)
        say("reduced")
    assert out.getvalue().splitlines() == ["[case] meshed", "[case] reduced",
                                           "[case] shaft reduction: done in 20.0 s"]
    seen = []
    with callback_phase(seen.append, "x") as say:  # a plain callback passes through
        say("m")
    assert seen == ["m"]


def test_bars_mode_draws_bars_and_prints_messages_above_them(clock):
    out = io.StringIO()
    rep = Reporter("bars", stream=out)
    with rep.overall(1.0):
        rep.say("building")
        with rep.phase("run", total=1.0, unit="s", overall=True) as ph:
            ph.update(0.5)
    text = out.getvalue()
    assert "building\n" in text and "\r" in text and "run:  50%|" in text and "all runs:" in text


def test_duration():
    assert [duration(x) for x in (None, float("nan"), 4.4, 65, 3725)] == ["?", "?", "4 s", "1:05", "1:02:05"]


def test_a_program_in_a_pipe_prints_a_few_lines_per_run(tmp_path):
    """The engine alone (rigid crankshaft, 3 cycles, 5e-5 s steps: 3600 steps) through a pipe: its time
    integration prints at most 10 progress lines (one per 10 %), the whole program fewer than 20."""
    r = subprocess.run([sys.executable, "-m", "exudyn_model.cli.main", "engine", "--cycles", "3", "--step", "5e-5",
                        "--no-figures", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    progress = [s for s in lines if "time integration:" in s]
    assert 1 <= len(progress) <= 10 and "(100 %)" in progress[-1], lines
    assert len(lines) < 20 and "\r" not in r.stdout, lines
    quiet = subprocess.run([sys.executable, "-m", "exudyn_model.cli.main", "engine", "--cycles", "1", "--step",
                            "5e-5", "--no-figures", "--quiet", "--out", str(tmp_path / "q")], capture_output=True,
                           text=True, timeout=300, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert quiet.returncode == 0 and quiet.stdout == "", quiet.stdout
