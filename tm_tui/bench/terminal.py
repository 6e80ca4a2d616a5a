"""Terminal figures, the way a user feels them (issue 14): the real ``python -m tm_tui`` in a
real pseudo-terminal, keys sent as a terminal sends them, the output stream read and timed:
bytes per jog key, bytes per second and CPU while animating a program, key press to updated
screen, start to first frame, memory, a classroom of sessions started at once (some jogging),
and jog keys over a slow link. A minimal Textual app (Header + Static + Footer) runs in the
same run through the same driver, and each ratio to it is printed.

``python`` (``--python``) is the interpreter that runs ``-m tm_tui`` and the minimal app: that
of another checkout measures that checkout's app. ``link_kbps`` (``--link-kbps``) is the rate
of the slow link row; ``sessions`` (``--sessions``) the size of the classroom.
"""

from __future__ import annotations

import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from tm_tui.bench import Figure
from tm_tui.bench._pty import AppFailed, Link, PtyProcess, pty_missing, read_all

OPTIONS = ("link_kbps", "sessions", "python")
ROOT = Path(__file__).resolve().parents[2]
MINIMAL_APP = Path(__file__).with_name("_minimal_app.py")
# a program long enough to animate through the whole measuring window (19.7 s at 1x)
EXAMPLE = ROOT / "programs" / "waypoints" / "pick_and_place.toml"
F2, F3, F4, F5 = b"\x1bOQ", b"\x1bOR", b"\x1bOS", b"\x1b[15~"  # as an xterm sends them
JOG = (b"x", b"X")  # the target one step (0.5 mm) along x and back: the pose stays reachable
# Between keys the screen must have been still this long: the output for a key is complete
# when a frame has ended and nothing more comes for this gap (never counted in a latency).
GAP_S = 0.2
KEY_REPEAT_S = 1 / 30  # a held key, as a terminal repeats it
NAN = float("nan")


@dataclass(frozen=True)
class Apps:
    """How to start the two apps with ``python``; its own checkout when it is this one's."""

    python: str = sys.executable

    def tm_tui(self, *args: str) -> list[str]:
        return [self.python, "-m", "tm_tui", *args]

    def minimal(self) -> list[str]:
        return [self.python, str(MINIMAL_APP)]

    def env(self, truecolor: bool = False) -> dict[str, str | None]:
        # this interpreter runs this checkout (also from an installed copy); another one runs
        # its own: then nothing of this checkout may be on its path. Paths, not the binaries
        # they link to, tell them apart: every venv's python links to the same binary.
        own = os.path.abspath(self.python) == os.path.abspath(sys.executable)
        env: dict[str, str | None] = {"PYTHONPATH": str(ROOT) if own else None}
        if truecolor:
            env["COLORTERM"] = "truecolor"
        return env


def app_home(python: str) -> str:
    """The folder of the tm_tui package that ``python -m tm_tui`` runs (what is measured)."""
    code = "import tm_tui, os; print(os.path.dirname(os.path.dirname(tm_tui.__file__)))"
    env = Apps(python).env()
    done = subprocess.run(
        [python, "-c", code],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tempfile.gettempdir(),  # not this folder: it may hold a tm_tui of its own
        env={k: v for k, v in {**os.environ, **env}.items() if v is not None},
    )
    return done.stdout.strip() or "?"


def python_problem(python: str) -> str:
    """Why ``python`` cannot run the benchmark's apps ("" when it can)."""
    if not Path(python).is_file():
        return f"no such interpreter: {python}"
    try:
        done = subprocess.run(
            [python, "-c", "import tm_tui, textual"],
            capture_output=True,
            text=True,
            timeout=60,
            cwd=tempfile.gettempdir(),  # the interpreter's own tm_tui, not one in this folder
        )
    except OSError as exc:
        return f"{python} does not run: {exc.strerror}"
    if done.returncode != 0:
        return f"{python} cannot import tm_tui and textual (is it a tm-tui checkout's venv?)"
    return ""


@dataclass
class Visit:
    """What one start of an app showed: its figures, before they are summarised."""

    first_frame_s: float = NAN
    key_s: list[float] = field(default_factory=list)
    key_bytes: list[int] = field(default_factory=list)
    key_frames: list[int] = field(default_factory=list)  # frames the app drew for each key
    key_first_s: list[float] = field(default_factory=list)  # the key to its first frame's end
    tabs_mb: float = NAN
    animating_bytes_s: float = NAN
    animating_cpu: float = NAN
    animating_mb: float = NAN


def run(
    quick: bool = False,
    *,
    link_kbps: float = 256.0,
    sessions: int | None = None,
    python: str | None = None,
) -> list[Figure]:
    why_not = pty_missing()
    if why_not:
        return [Figure("tm-tui in a pseudo-terminal", NAN, "", skipped=why_not)]
    apps = Apps(python or sys.executable)
    starts = 1 if quick else 3
    keys = 4 if quick else 20
    animate_s = 1.0 if quick else 5.0
    program = str(EXAMPLE) if EXAMPLE.is_file() else None

    # the two apps started in turn, so that the machine's load weighs on both alike
    _say(f"the app of {app_home(apps.python)} (with {apps.python}) beside the minimal app")
    small, small_min, big, big_min, plain = [], [], [], [], []
    for i in range(starts):
        _say(f"start {i + 1} of {starts} of each app at 80x24 and 160x50")
        small_min.append(_minimal(apps, 80, 24, keys))
        plain.append(_start(apps))
        small.append(_tm_tui(apps, 80, 24, keys, program, animate_s, tabs=True))
        big_min.append(_minimal(apps, 160, 50, keys))
        big.append(_tm_tui(apps, 160, 50, keys, program, animate_s, tabs=True))
    _say("truecolor")
    true = _tm_tui(apps, 80, 24, keys, program, animate_s, tabs=False, truecolor=True)

    figures = [
        *_bytes_per_key(small, small_min, true),
        *_animating(small, true, big, program),
        *_latency("80x24", small, small_min, 1.8),
        *_latency("160x50", big, big_min, 2.0),
        *_first_frame(plain, small_min),
        *_memory(small, small_min, big),
    ]
    n = sessions or (3 if quick else 30)
    jogging = min(5, n)
    _say(f"{n} sessions started at once, {jogging} of them jogging")
    room = classroom(apps, n, jogging, keys_each=3 if quick else 20)
    figures += _classroom_figures(n, jogging, room)
    keys_on_link = 10 if quick else 40
    _say(f"{keys_on_link} jog keys on a {link_kbps:g} kbit/s link")
    figures.append(_slow_link(apps, link_kbps, keys=keys_on_link))
    return figures


def _say(what: str) -> None:
    """Progress on stderr: the run takes minutes, and stdout is the table (or the JSON)."""
    print(f"bench terminal: {what} ...", file=sys.stderr, flush=True)


# -- one start of each app ---------------------------------------------------------------------


def _minimal(apps: Apps, cols: int, rows: int, keys: int) -> Visit:
    with PtyProcess(apps.minimal(), cols=cols, rows=rows, env=apps.env()) as p:
        visit = Visit(first_frame_s=p.wait_first_frame())
        _jog(p, keys, visit)
        visit.tabs_mb = p.rss_mb()  # it has no tabs: its memory once it has drawn and jogged
    return visit


def _start(apps: Apps) -> Visit:
    """``tm-tui`` as a student starts it, no file given: its first frame at 80x24."""
    with PtyProcess(apps.tm_tui(), env=apps.env()) as p:
        return Visit(first_frame_s=p.wait_first_frame())


def _tm_tui(
    apps: Apps,
    cols: int,
    rows: int,
    keys: int,
    program: str | None,
    animate_s: float,
    *,
    tabs: bool,
    truecolor: bool = False,
) -> Visit:
    argv = apps.tm_tui(*([program] if program else []))
    with PtyProcess(argv, cols=cols, rows=rows, env=apps.env(truecolor)) as p:
        visit = Visit(first_frame_s=p.wait_first_frame())
        p.settle(0.5)  # the virtual arm connects and the header says so
        _jog(p, keys, visit)
        if tabs:
            for key in (F2, F3, F4, F5, F2):
                p.write(key)
                p.settle(GAP_S)
            visit.tabs_mb = p.rss_mb()
        if program:
            _animate(p, animate_s, visit)
    return visit


def _jog(p: PtyProcess, keys: int, visit: Visit) -> None:
    p.press(JOG[1])  # the first jog warms the caches up (and a later one undoes it)
    for i in range(keys):
        out = p.press(JOG[i % 2], GAP_S)
        visit.key_s.append(out.seconds)
        visit.key_bytes.append(out.bytes)
        visit.key_frames.append(out.frames)
        visit.key_first_s.append(out.first_frame_s)


def _animate(p: PtyProcess, seconds: float, visit: Visit) -> None:
    """Animate the program from the Waypoints pane (``m``), as a user does, and measure the
    stream and the CPU over ``seconds`` of it (the animation runs longer than that)."""
    p.write(F4)
    p.settle(GAP_S)
    p.write(b"m")
    p.read_for(0.5)  # under way
    b0, c0, t0 = p.bytes, p.cpu_seconds(), time.monotonic()
    p.read_for(seconds)
    dt = time.monotonic() - t0
    visit.animating_bytes_s = (p.bytes - b0) / dt
    visit.animating_cpu = (p.cpu_seconds() - c0) / dt * 100
    visit.animating_mb = p.rss_mb()


# -- the classroom and the slow link -----------------------------------------------------------


@dataclass
class Classroom:
    """``first_frames``: each session's start to first frame (s) from the moment they all
    started; ``key_s``: each jog key's key press to updated screen (s; NaN: nothing drawn)."""

    first_frames: list[float]
    key_s: list[float]


def classroom(apps: Apps, n: int, jogging: int, keys_each: int) -> Classroom:
    """``n`` sessions started at once (a class arriving), then ``jogging`` of them jog, each
    key after the last one's screen and a moment to look at it, while the others idle."""
    procs: list[PtyProcess] = []
    try:
        t0 = time.monotonic()
        for _ in range(n):
            procs.append(PtyProcess(apps.tm_tui(), env=apps.env()))
        firsts = _first_frames(procs, t0)
        _settle_all(procs, 1.0)
        return Classroom(firsts, _jog_together(procs, procs[:jogging], keys_each))
    finally:
        for p in procs:
            p.close()


def _classroom_figures(n: int, jogging: int, room: Classroom) -> list[Figure]:
    done = [s for s in room.key_s if s == s]
    where = f"{n} sessions, {jogging} jogging"
    firsts = room.first_frames
    return [
        _sample_figure(f"{where}: key to screen, median", [s * 1e3 for s in done], "ms", 50),
        Figure(f"{where}: key to screen, worst", max(done, default=NAN) * 1e3, "ms", 150),
        Figure(f"{where}: keys that drew nothing in 10 s", len(room.key_s) - len(done), "keys", 0),
        Figure(f"{n} sessions started at once: last first frame", max(firsts), "s", 6),
        _sample_figure(f"{n} sessions started at once: first frame, median", firsts, "s"),
    ]


def _first_frames(procs: list[PtyProcess], t0: float, timeout: float = 120.0) -> list[float]:
    firsts: dict[int, float] = {}
    end = time.monotonic() + timeout
    while len(firsts) < len(procs) and time.monotonic() < end:
        read_all(procs, 0.05)
        for i, p in enumerate(procs):
            at = p.first_frame_at()
            if i not in firsts and at is not None:
                firsts[i] = at - t0
    if len(firsts) < len(procs):
        raise AppFailed(f"{len(procs) - len(firsts)} of {len(procs)} sessions drew no first frame")
    return list(firsts.values())


def _settle_all(procs: list[PtyProcess], gap: float, timeout: float = 60.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        read_all(procs, 0.05)
        now = time.monotonic()
        if all(now - p.last_read >= gap and not p.in_frame for p in procs):
            return


def _jog_together(procs: list[PtyProcess], joggers: list[PtyProcess], keys: int) -> list[float]:
    rng = random.Random(14)  # the same think times in every run
    latencies: list[float] = []
    next_at = {p.fd: time.monotonic() + rng.uniform(0, 0.3) for p in joggers}
    left = {p.fd: keys for p in joggers}
    waiting: dict[int, tuple[float, int]] = {}  # fd: (sent at, frames before)
    while any(left.values()) or waiting:
        now = time.monotonic()
        for p in joggers:
            if p.fd in waiting:
                sent, frames = waiting[p.fd]
                done = p.frames > frames and not p.in_frame and now - p.last_read >= GAP_S
                if done or now - sent > 10:
                    latencies.append(p.last_frame_end - sent if done else NAN)
                    del waiting[p.fd]
                    next_at[p.fd] = now + rng.uniform(0.1, 0.3)  # a look at the screen
            elif left[p.fd] and now >= next_at[p.fd]:
                left[p.fd] -= 1
                waiting[p.fd] = (p.write(JOG[left[p.fd] % 2]), p.frames)
        read_all(procs, 0.005)
    return latencies


def _slow_link(apps: Apps, kbps: float, keys: int) -> Figure:
    """``keys`` jog keys at key-repeat pace, the terminal read at ``kbps`` kbit/s: from the last
    key to the end of the last frame the terminal receives (the final screen)."""
    name = f"{keys} jog keys on a {kbps:g} kbit/s link: last key to final screen"
    with PtyProcess(apps.tm_tui(), env=apps.env(), link=Link(kbps)) as p:
        p.wait_first_frame()
        p.settle(1.0, timeout=120)
        last = 0.0
        for _ in range(keys):
            last = p.write(b"x")
            read_all([p], KEY_REPEAT_S)
        if not p.settle(1.0, timeout=300):
            return Figure(name, NAN, "s", 0.5, skipped="the screen did not settle in 5 min")
        return Figure(name, p.last_frame_end - last, "s", 0.5)


# -- the rows of the table -----------------------------------------------------------------------


def _bytes_per_key(small: list[Visit], small_min: list[Visit], true: Visit) -> list[Figure]:
    per_key = _all(small, "key_bytes")
    return [
        _sample_figure("bytes per jog key, 80x24, 256 colours", per_key, "B", 3000),
        _sample_figure("bytes per jog key, 80x24, truecolor", true.key_bytes, "B", 3000),
        _sample_figure("bytes per jog key, minimal app", _all(small_min, "key_bytes"), "B"),
    ]


def _animating(
    small: list[Visit], true: Visit, big: list[Visit], program: str | None
) -> list[Figure]:
    rows = [
        ("bytes per second animating, 80x24, 256 colours", small, "animating_bytes_s", 15),
        ("bytes per second animating, 80x24, truecolor", [true], "animating_bytes_s", 15),
        ("bytes per second animating, 160x50", big, "animating_bytes_s", 15),
        ("CPU while animating, 80x24", small, "animating_cpu", 6),
    ]
    figures = []
    for name, visits, what, target in rows:
        unit = "%" if what == "animating_cpu" else "kB/s"
        scale = 1 if unit == "%" else 1e-3
        if program is None:
            why = f"needs the checkout's example program {EXAMPLE.relative_to(ROOT)}"
            figures.append(Figure(name, NAN, unit, target, skipped=why))
        else:
            values = [getattr(v, what) * scale for v in visits]
            figures.append(_sample_figure(name, values, unit, target))
    return figures


def _latency(size: str, app: list[Visit], minimal: list[Visit], ratio: float) -> list[Figure]:
    ms = [s * 1e3 for s in _all(app, "key_s")]
    base = [s * 1e3 for s in _all(minimal, "key_s")]
    # where the time goes: the first frame a key draws, and how many it draws
    first = [s * 1e3 for s in _all(app, "key_first_s")]
    frames = _all(app, "key_frames")
    return [
        _sample_figure(f"key to screen, {size}: tm-tui median", ms, "ms"),
        _sample_figure(f"key to screen, {size}: minimal app", base, "ms"),
        _ratio_figure(f"key to screen, {size}: ratio to minimal", ms, base, ratio),
        _sample_figure(f"key to its first frame, {size}: tm-tui", first, "ms"),
        _sample_figure(f"frames per jog key, {size}: tm-tui", frames, "frames"),
    ]


def _first_frame(app: list[Visit], minimal: list[Visit]) -> list[Figure]:
    """tm-tui started with no file (the other starts open the example, to animate it)."""
    ms = [v.first_frame_s * 1e3 for v in app]
    base = [v.first_frame_s * 1e3 for v in minimal]
    return [
        _sample_figure("start to first frame, 80x24: tm-tui", ms, "ms"),
        _sample_figure("start to first frame, 80x24: minimal app", base, "ms"),
        _ratio_figure("start to first frame, 80x24: ratio to minimal", ms, base, 1.6),
    ]


def _memory(small: list[Visit], small_min: list[Visit], big: list[Visit]) -> list[Figure]:
    return [
        _sample_figure("memory after visiting all four tabs", [v.tabs_mb for v in small], "MB", 62),
        _sample_figure("memory animating at 160x50", [v.animating_mb for v in big], "MB", 68),
        _sample_figure("memory of the minimal app", [v.tabs_mb for v in small_min], "MB"),
    ]


def _all(visits: list[Visit], what: str) -> list:
    return [x for v in visits for x in getattr(v, what) if x == x]  # NaN: drew nothing


def _sample_figure(
    name: str, values: list[float], unit: str, target: float | None = None
) -> Figure:
    values = [v for v in values if v == v]
    if not values:
        return Figure(name, NAN, unit, target, skipped="nothing was drawn")
    return Figure(name, statistics.median(values), unit, target, low=min(values), high=max(values))


def _ratio_figure(name: str, app: list[float], minimal: list[float], target: float) -> Figure:
    if not app or not minimal:
        return Figure(name, NAN, "x", target, skipped="nothing was drawn")
    return Figure(name, statistics.median(app) / statistics.median(minimal), "x", target)
