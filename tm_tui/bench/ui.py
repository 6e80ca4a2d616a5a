"""UI figures: redraw of every view at 160x50, key press to updated screen, start to first
frame, resident memory and idle CPU of a real ``tm-tui`` in a pseudo-terminal.

The app is driven through its public names only (the session, the panes' views, Textual's
public API), so a refactor inside the UI does not break the benchmark. The pseudo-terminal
figures need POSIX (``pty``, ``termios``, ``/proc``): elsewhere (Windows) they are reported as
skipped. The pty driver is the one the terminal suite uses (``_pty``).
"""

from __future__ import annotations

import asyncio
import statistics
import sys
import time
from pathlib import Path

from tm_tui.bench import Figure, median_time
from tm_tui.bench._pty import PtyProcess, pty_missing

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
    root = Path(__file__).resolve().parents[2]
    argv = [sys.executable, "-m", "tm_tui"]
    with PtyProcess(argv, cols=120, rows=40, env={"PYTHONPATH": str(root)}) as p:
        first_s = p.wait_first_frame(timeout=20.0)
        # let the virtual arm connect and the screen settle, then look at the process
        p.read_for(1.5)
        rss = p.rss_mb()
        cpu = None
        if measure_idle:
            cpu = {}
            for tab, key in TABS:
                p.write(key)
                p.read_for(0.5)  # the tab is drawn and its focus has moved
                a = p.cpu_seconds()
                p.read_for(idle_seconds)
                cpu[tab] = (p.cpu_seconds() - a) / idle_seconds * 100
    return first_s, rss, cpu
