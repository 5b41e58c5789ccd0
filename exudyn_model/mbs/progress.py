"""Progress of the long phases of a program (shaft reduction, static preload, each run) and an overall ETA.

A :class:`Reporter` shows each phase in one of three modes:

* ``"bars"``: a tqdm bar per phase on a terminal (the default when the stream is one), plus an overall bar with
  the ETA of all runs; the bars keep ticking during a long blocking step (a refresh thread), and message lines
  print above them;
* ``"lines"``: plain, sparse lines for a log or CI: a phase with a known total prints one line per
  ``LINE_FRACTION`` of it and at least one per ``LINE_EVERY_S`` of wall time (so ~10 lines per run); a phase
  without a total prints its messages and one line when it ends;
* ``"quiet"``: nothing (``--quiet``).

The overall ETA counts the phases opened with ``overall=True`` (the time integrations): remaining simulated
time / the simulated time per wall second measured inside those phases, so the time of reductions and builds
does not distort it (it is not included either: the ETA is the runs' own).

A Reporter is also a callable ``reporter(message)``, so it can go wherever a ``say``/``progress`` callback of
one string goes; :func:`callback_phase` turns such a callback into a phase where the callee knows what it is
doing (``shafts.reduce``).
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field
import math
import sys
import threading
import time
from typing import Callable

from tqdm import tqdm

MODES = ("auto", "bars", "lines", "quiet")
LINE_FRACTION = 0.1   # lines mode: one line per 10 % of a phase with a total
LINE_EVERY_S = 60.0   # lines mode: and at least one line per minute of a long phase
REFRESH_S = 0.5       # bars mode: redraw interval of the open bars (elapsed time, ETA) while a step blocks


def duration(seconds: float) -> str:
    """'12 s', '3:05', '1:02:07' (h:mm:ss) for a time span [s]; '?' if unknown."""
    if seconds is None or not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    h, rest = divmod(s, 3600)
    m, sec = divmod(rest, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"


@dataclass
class _Shared:
    """What the reporters of one program share: the stream, the open phases, the overall account, the
    refresh thread."""

    mode: str
    stream: object
    say: Callable[[str], None] | None
    lock: threading.RLock = field(default_factory=threading.RLock)
    open: list = field(default_factory=list)
    overall_total: float = 0.0
    overall_done: float = 0.0      # of closed overall phases
    overall_wall: float = 0.0      # wall time spent inside closed overall phases [s]
    overall_bar: object = None
    thread: threading.Thread | None = None

    def current_overall(self) -> tuple[float, float]:
        """(done, wall) of all overall phases, the open ones included."""
        done, wall = self.overall_done, self.overall_wall
        now = time.perf_counter()
        for ph in self.open:
            if ph.overall:
                done += ph.done
                wall += now - ph.t0
        return done, wall

    def overall_eta(self) -> float | None:
        if self.overall_total <= 0:
            return None
        done, wall = self.current_overall()
        if done <= 0 or wall <= 0:
            return None
        return max(self.overall_total - done, 0.0) * wall / done

    def overall_text(self) -> str:
        if self.overall_total <= 0:
            return ""
        done, _ = self.current_overall()
        return f"all runs {100 * min(done / self.overall_total, 1.0):.0f} %, ETA {duration(self.overall_eta())}"


class Phase:
    """One phase of a program: `label`; `total` (None: unknown, the elapsed time is shown) in `unit`;
    overall: its progress counts towards the overall ETA. Use as a context manager or call close()."""

    def __init__(self, shared: _Shared, label: str, total: float | None, unit: str, overall: bool, lazy: bool,
                 prefix: str = ""):
        self.shared, self.label, self.total, self.unit, self.overall = shared, prefix + label, total, unit, overall
        self.prefix = prefix
        self.done = 0.0
        self.t0 = time.perf_counter()
        self.note_text = ""
        self.bar = None
        self.started = False
        self.closed = False
        self.next_fraction = LINE_FRACTION
        self.last_line = self.t0
        if not lazy:
            self._start()

    def _start(self) -> None:
        sh = self.shared
        with sh.lock:
            self.started = True
            self.t0 = self.last_line = time.perf_counter()
            sh.open.append(self)
            if sh.mode == "bars":
                position = 1 if sh.overall_bar is not None else 0
                fmt = ("{desc}: {percentage:3.0f}%|{bar}| {n:.4g}/{total:.4g} " + self.unit
                       + " [{elapsed}<{remaining}]{postfix}") if self.total else "{desc}: {elapsed}{postfix}"
                self.bar = tqdm(total=self.total, desc=self.label, file=sh.stream, position=position, leave=False,
                                bar_format=fmt, dynamic_ncols=True, mininterval=0.2)
            _ensure_thread(sh)

    def update(self, done: float) -> None:
        """The phase has reached `done` (absolute, in its unit)."""
        if self.closed:
            return
        if not self.started:
            self._start()
        self.done = float(done)
        sh = self.shared
        if sh.mode == "bars":
            with sh.lock:
                self.bar.n = min(self.done, self.total) if self.total else self.done
                self.bar.refresh()
                _refresh_overall(sh)
        elif sh.mode == "lines" and self.total:
            frac = self.done / self.total
            now = time.perf_counter()
            if frac + 1e-12 >= self.next_fraction or now - self.last_line >= LINE_EVERY_S:
                with sh.lock:  # the refresh thread's once-a-minute line may be due at the same moment
                    while self.next_fraction <= frac + 1e-12:
                        self.next_fraction += LINE_FRACTION
                    self._line(now)

    def note(self, text: str) -> None:
        """A message of the phase: printed as a line; on a bar, its last clause after '; ' (what the phase does
        now, e.g. "Craig-Bampton reduction") becomes the bar's suffix."""
        if self.closed:
            return
        if not self.started:
            self._start()
        self.note_text = text
        sh = self.shared
        _message(sh, self.prefix + text)
        if sh.mode == "bars":
            now = text.rpartition("; ")[2] if "; " in text else ""
            with sh.lock:
                self.bar.set_postfix_str(_short(now), refresh=True)

    def _line(self, now: float) -> None:
        self.last_line = now
        wall = now - self.t0
        if self.total:
            frac = min(self.done / self.total, 1.0)
            eta = wall * (1 - frac) / frac if frac > 0 else None
            text = (f"{self.label}: {self.done:.4g} / {self.total:.4g} {self.unit} ({100 * frac:.0f} %), "
                    f"{wall:.1f} s, ETA {duration(eta)}")
            more = self.shared.overall_text() if self.overall else ""
            _write(self.shared, text + (f"; {more}" if more else ""))
        else:
            note = f" ({self.note_text})" if self.note_text else ""
            _write(self.shared, f"{self.label}: {wall:.0f} s so far{note}")

    def tick(self) -> None:
        """From the refresh thread: redraw the bar (its elapsed time) or, in a log, the once-a-minute line."""
        sh = self.shared
        if sh.mode == "bars":
            self.bar.refresh()
        elif sh.mode == "lines" and time.perf_counter() - self.last_line >= LINE_EVERY_S:
            self._line(time.perf_counter())

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if not self.started:
            return
        sh = self.shared
        wall = time.perf_counter() - self.t0
        with sh.lock:
            sh.open.remove(self)
            if self.overall:
                sh.overall_done += self.done
                sh.overall_wall += wall
            if self.bar is not None:
                self.bar.close()
                _refresh_overall(sh)
        if sh.mode == "lines" and not self.total:
            _write(sh, f"{self.label}: done in {wall:.1f} s")

    def __enter__(self) -> Phase:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Reporter:
    """Where a program's progress goes (module docstring). mode: one of MODES ("auto": "bars" if `stream` is a
    terminal, else "lines"); stream: default sys.stdout at the time of the call; say: where message lines go
    instead of the stream (in every mode). prefix: put before every message and phase label (:meth:`child`)."""

    def __init__(self, mode: str = "auto", stream=None, say: Callable[[str], None] | None = None, prefix: str = "",
                 _shared: _Shared | None = None):
        if _shared is None:
            if mode not in MODES:
                raise ValueError(f"progress mode must be one of {MODES}, got {mode!r}")
            stream = stream if stream is not None else sys.stdout
            if mode == "auto":
                mode = "bars" if _is_terminal(stream) else "lines"
            _shared = _Shared(mode, stream, say)
        self.shared, self.prefix = _shared, prefix

    @property
    def mode(self) -> str:
        return self.shared.mode

    def child(self, prefix: str) -> Reporter:
        """A reporter on the same display whose messages and phases carry `prefix` in front of this one's."""
        return Reporter(prefix=self.prefix + prefix, _shared=self.shared)

    def say(self, message: str) -> None:
        """One message line (above the bars on a terminal); nothing when quiet."""
        _message(self.shared, self.prefix + message)

    __call__ = say

    def phase(self, label: str, total: float | None = None, unit: str = "", overall: bool = False,
              lazy: bool = False) -> Phase:
        """A new phase (see Phase); lazy: shown only from its first update or note (a cache hit shows nothing)."""
        return Phase(self.shared, label, total, unit, overall, lazy, self.prefix)

    @contextmanager
    def overall(self, total: float, unit: str = "s"):
        """While inside: an overall account of `total` (e.g. the simulated time of all runs) that the phases
        opened with overall=True fill; on a terminal an overall bar with the ETA."""
        sh = self.shared
        with sh.lock:
            sh.overall_total, sh.overall_done, sh.overall_wall = float(total), 0.0, 0.0
            if sh.mode == "bars":
                sh.overall_bar = tqdm(total=float(total), desc="all runs", file=sh.stream, position=0, leave=False,
                                      bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.4g}/{total:.4g} " + unit
                                      + " simulated [{elapsed}{postfix}]", dynamic_ncols=True)
                sh.overall_bar.set_postfix_str("ETA ?", refresh=True)
        try:
            yield self
        finally:
            with sh.lock:
                if sh.overall_bar is not None:
                    sh.overall_bar.close()
                sh.overall_bar, sh.overall_total = None, 0.0


def as_reporter(progress, say: Callable[[str], None] | None = None, stream=None) -> Reporter:
    """`progress` if it is a Reporter; else a new one: progress true -> "auto" on `stream`, false -> "quiet";
    `say` receives the messages (the earlier say/progress arguments of the library functions)."""
    if isinstance(progress, Reporter):
        return progress
    return Reporter("auto" if progress else "quiet", stream=stream, say=say)


@contextmanager
def callback_phase(progress: Callable[[str], None] | None, label: str):
    """For a callee that reports through a one-string callback: yields the callback to pass it. If `progress`
    is a Reporter, its messages become the notes of a lazy phase `label` (a bar with the elapsed time on a
    terminal, shown from the callee's first message, so a cache hit shows nothing); else `progress` itself."""
    if not isinstance(progress, Reporter):
        yield progress
        return
    phase = progress.phase(label, lazy=True)
    try:
        yield phase.note
    finally:
        phase.close()


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


def _short(text: str, n: int = 60) -> str:
    text = text.strip()
    return text if len(text) <= n else text[: n - 3] + "..."


def _write(sh: _Shared, text: str) -> None:
    if sh.mode == "quiet":
        return
    if sh.mode == "bars":
        with sh.lock:
            tqdm.write(text, file=sh.stream)
    else:
        print(text, file=sh.stream, flush=True)


def _message(sh: _Shared, text: str) -> None:
    if sh.say is not None:
        sh.say(text)
    else:
        _write(sh, text)


def _refresh_overall(sh: _Shared) -> None:
    if sh.overall_bar is None:
        return
    done, _ = sh.current_overall()
    sh.overall_bar.n = min(done, sh.overall_total)
    sh.overall_bar.set_postfix_str(f"ETA {duration(sh.overall_eta())}", refresh=True)


def _ensure_thread(sh: _Shared) -> None:
    """Start the refresh thread if it is not running; it ends by itself when no phase is open."""
    if sh.mode == "quiet" or (sh.thread is not None and sh.thread.is_alive()):
        return

    def loop():
        while True:
            time.sleep(REFRESH_S)
            with sh.lock:
                if not sh.open:
                    sh.thread = None
                    return
                for ph in list(sh.open):
                    ph.tick()
                _refresh_overall(sh)

    sh.thread = threading.Thread(target=loop, name="progress-refresh", daemon=True)
    sh.thread.start()
