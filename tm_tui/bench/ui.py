"""UI figures: redraw of every view at 160x50, key press to updated screen, start to first
frame, resident memory and idle CPU of a real ``tm-tui`` in a pseudo-terminal.

The app is driven through its public names only (the session, the panes' views, Textual's
public API), so a refactor inside the UI does not break the benchmark. The pseudo-terminal
figures need POSIX (``pty``, ``termios``, ``/proc``): elsewhere (Windows) they are reported as
skipped, and the modules that only POSIX has are imported only where they are used.
"""

from __future__ import annotations

import asyncio
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tm_tui.bench import Figure, median_time

# Each tab and the key that shows it, as an xterm sends it: idle CPU is measured on every tab
# in turn (a focused text box, a chart or a log can each keep a timer alive on its own tab).
TABS = (
    ("Command", b"\x1bOQ"),  # F2
    ("D-H Assist", b"\x1bOR"),  # F3
    ("Waypoints", b"\x1bOS"),  # F4
    ("Serial", b"\x1b[15~"),  # F5
)


def run(quick: bool = False) -> list[Figure]:
    figures = asyncio.run(_headless(quick))
    why_not = pty_missing()
    if why_not:
        figures.append(Figure("tm-tui in a pseudo-terminal", float("nan"), "", skipped=why_not))
    else:
        figures += _real_terminal(quick)
    return figures


def pty_missing() -> str:
    """Why the pseudo-terminal figures cannot be measured here ("" when they can)."""
    if os.name != "posix":
        return "needs a POSIX pseudo-terminal (not on Windows)"
    if not Path("/proc/self/stat").is_file():
        return "needs /proc for memory and CPU (Linux)"
    return ""


async def _headless(quick: bool) -> list[Figure]:
    from tm_tui.ui.app import TmTuiApp
    from tm_tui.ui.command.pane import CommandPane

    app = TmTuiApp(connect=False)
    figures = []
    async with app.run_test(size=(160, 50)) as pilot:
        await pilot.pause()
        pane = app.query_one(CommandPane)
        session = app.session
        session.set_target(300, 0, 200, -30, 0)
        await pilot.pause()
        views = [*pane.views.values(), pane.pitch_gauge, pane.roll_gauge]

        def redraw() -> None:
            for v in views:
                v.draw()

        t = median_time(redraw, number=5 if quick else 20, repeat=5 if quick else 9)
        figures.append(Figure("redraw all views at 160x50 (4 views + 2 gauges)", t * 1e3, "ms", 10))

        def jog_and_redraw() -> None:
            session.jog_axis("x", 0.5)
            session.jog_axis("x", -0.5)
            redraw()

        t = median_time(jog_and_redraw, number=5 if quick else 20, repeat=5 if quick else 9)
        figures.append(Figure("two jogs (IK, safety, scene) and one redraw", t * 1e3, "ms"))
        figures.append(
            Figure(
                "key press to updated screen (headless, 160x50)",
                await _key_latency(app, quick),
                "ms",
                33,
            )
        )
    return figures


async def _key_latency(app, quick: bool) -> float:
    """Median time from a key event to the end of the screen refresh that shows its effect:
    the key goes to the app as a terminal's key would; when the session hears of the jog, a
    callback is asked for after the next refresh (Textual's ``call_after_refresh``)."""
    from textual import events

    frames: list[float] = []

    def changed(_topics) -> None:
        app.call_after_refresh(lambda: frames.append(time.perf_counter()))

    unsubscribe = app.session.subscribe(changed)
    latencies = []
    n = 8 if quick else 30
    try:
        for i in range(n):
            await asyncio.sleep(0.05)  # about key-repeat pace
            frames.clear()
            key = "x" if i % 2 == 0 else "X"
            t0 = time.perf_counter()
            app.post_message(events.Key(key, key))
            deadline = t0 + 1.0
            while not frames and time.perf_counter() < deadline:
                await asyncio.sleep(0.0005)
            if frames:
                latencies.append(frames[0] - t0)
    finally:
        unsubscribe()
    return statistics.median(latencies) * 1e3 if latencies else float("nan")


def _real_terminal(quick: bool) -> list[Figure]:
    """Start ``python -m tm_tui`` in a 120x40 pty, as a user would, with the virtual arm."""
    runs = 1 if quick else 3
    first, rss = [], []
    cpu: dict[str, float] = {}
    for i in range(runs):
        f, r, c = _one_start(idle_seconds=2.0 if quick else 5.0, measure_idle=(i == runs - 1))
        first.append(f)
        rss.append(r)
        cpu.update(c or {})
    figures = [
        Figure("start to first frame (tm-tui in a pty)", statistics.median(first) * 1e3, "ms", 800),
        Figure("resident memory after start (virtual arm up)", max(rss), "MB", 80),
    ]
    for tab, percent in cpu.items():
        figures.append(Figure(f"idle CPU, {tab} tab (virtual arm connected)", percent, "%", 1))
    return figures


def _one_start(
    idle_seconds: float, measure_idle: bool
) -> tuple[float, float, dict[str, float] | None]:
    """Start to first frame (s), resident memory (MB) and, if ``measure_idle``, the CPU (%) of
    ``idle_seconds`` left alone on each tab, by tab name. POSIX only (see ``pty_missing``)."""
    import fcntl
    import pty
    import struct
    import termios

    from tm_tui.ui.app import FIRST_FRAME_ENV

    root = Path(__file__).resolve().parents[2]
    with tempfile.TemporaryDirectory() as tmp:
        marker = Path(tmp) / "first-frame"
        env = dict(os.environ, TERM="xterm-256color", COLUMNS="120", LINES="40")
        env[FIRST_FRAME_ENV] = str(marker)
        env["PYTHONPATH"] = str(root) + os.pathsep + env.get("PYTHONPATH", "")
        master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
        t0 = time.monotonic()
        proc = subprocess.Popen(
            [sys.executable, "-m", "tm_tui"],
            stdin=slave,
            stdout=slave,
            stderr=slave,
            env=env,
            cwd=root,
            start_new_session=True,
        )
        os.close(slave)
        try:
            first = _wait_for_marker(master, marker, proc, 20.0)
            first_s = first - t0
            # let the virtual arm connect and the screen settle, then look at the process
            _drain(master, 1.5)
            rss = _rss_mb(proc.pid)
            cpu = None
            if measure_idle:
                cpu = {}
                for tab, key in TABS:
                    os.write(master, key)
                    _drain(master, 0.5)  # the tab is drawn and its focus has moved
                    a = _cpu_seconds(proc.pid)
                    _drain(master, idle_seconds)
                    cpu[tab] = (_cpu_seconds(proc.pid) - a) / idle_seconds * 100
                os.write(master, TABS[0][1])  # back to Command, where q quits
                _drain(master, 0.5)
            os.write(master, b"q")
            _drain(master, 0.5)
            proc.wait(timeout=5)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            os.close(master)
    return first_s, rss, cpu


def _drain(fd: int, seconds: float) -> None:
    """Read (and drop) what the app writes for ``seconds``, as a terminal would."""
    import select

    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        r, _, _ = select.select([fd], [], [], left)
        if r:
            try:
                os.read(fd, 65536)
            except OSError:
                return


def _wait_for_marker(fd: int, marker: Path, proc, timeout: float) -> float:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        _drain(fd, 0.01)
        if marker.exists() and marker.read_text().strip():
            return float(marker.read_text())
        if proc.poll() is not None:
            raise RuntimeError(f"tm-tui exited early with code {proc.returncode}")
    raise RuntimeError("tm-tui drew no first frame within 20 s")


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    ticks = os.sysconf("SC_CLK_TCK")
    return (int(fields[11]) + int(fields[12])) / ticks  # utime + stime
