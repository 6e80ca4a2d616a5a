"""Serial console figures: decoding and logging lines, searching the scrollback, drawing a screen
of the log deep in 20,000 lines, and a burst of 10,000 lines from the link's thread to the screen
(how long, and how many hops to the UI thread it took).

At 9600 baud the arm sends at most about 100 lines a second, so anything near a millisecond per
line would keep up; the targets are far below that so the console never costs the UI a frame.
"""

from __future__ import annotations

import asyncio
import threading
import time

from tm_tui.bench import Figure, median_time

LINES = 10_000
SCROLLBACK = 20_000


def _conversation(n: int) -> list[tuple[str, bytes, float]]:
    """n lines of a realistic exchange: @READ and its two reply lines, @STEP and its status."""
    out: list[tuple[str, bytes, float]] = []
    t = 1_700_000_000.0
    i = 0
    while len(out) < n:
        out.append(("tx", b"@READ\r", t))
        out.append(("rx", b"1\r", t + 0.01))
        out.append(("rx", f"{i % 900},-589,-346,-128,-128,-346,0\r".encode(), t + 0.03))
        out.append(("tx", f"@STEP 240,{i % 97},0,0,0,0,0\r".encode(), t + 0.04))
        out.append(("rx", b"1\r", t + 0.3))
        t += 0.5
        i += 1
    return out[:n]


def _filled_log(n: int):
    from tm_tui.core.arm import default_profile
    from tm_tui.protocol.decode import Decoder
    from tm_tui.ui.serial.log import ConsoleLog

    log = ConsoleLog(Decoder(default_profile()), capacity=max(n, 1))
    for kind, data, ts in _conversation(n):
        log.feed(kind, data, ts)
    return log


def model_figures(quick: bool) -> list[Figure]:
    from tm_tui.core.arm import default_profile
    from tm_tui.protocol.decode import Decoder
    from tm_tui.ui.serial.log import ConsoleLog

    lines = _conversation(LINES)
    profile = default_profile()

    def feed() -> None:
        log = ConsoleLog(Decoder(profile), capacity=SCROLLBACK)
        for kind, data, ts in lines:
            log.feed(kind, data, ts)

    t = median_time(feed, number=1, repeat=3 if quick else 7)
    figures = [Figure(f"decode + log {LINES:,} lines", t / LINES * 1e6, "us/line", 50)]
    log = _filled_log(SCROLLBACK)
    t = median_time(lambda: log.search("no such text"), number=1, repeat=3 if quick else 7)
    figures.append(
        Figure(f"search {SCROLLBACK:,} lines (no match: every line read)", t * 1e3, "ms", 150)
    )
    return figures


async def _view_figures(quick: bool) -> list[Figure]:
    from tm_tui.ui.app import TmTuiApp
    from tm_tui.ui.serial.pane import SerialPane

    app = TmTuiApp(connect=False)
    figures = []
    async with app.run_test(size=(120, 40)) as pilot:
        app.action_show_tab("serial")
        await pilot.pause()
        pane = app.query_one(SerialPane)
        for kind, data, ts in _conversation(SCROLLBACK):
            pane.hear(kind, data, ts)  # as the link's listener would
        pane.drain()
        await pilot.pause()
        view = pane.view
        view.scroll_to(y=SCROLLBACK // 2, animate=False, immediate=True)
        rows = view.scrollable_content_region.height

        def draw_screen() -> None:
            view.forget_drawn_rows()  # every row rendered afresh, as after a page jump
            for y in range(rows):
                view.render_line(y)

        t = median_time(draw_screen, number=3 if quick else 10, repeat=5 if quick else 9)
        figures.append(
            Figure(
                f"draw a screen of the log ({rows} rows) amid {SCROLLBACK:,} lines",
                t * 1e3,
                "ms",
                10,
            )
        )

        # a burst from the link's thread, through the listener, to the screen
        pane.console = pane.view.console = _filled_log(1)
        pane.view.update_lines()
        wakes = pane.wakes
        burst = _conversation(LINES)
        start = time.perf_counter()

        def link_thread() -> None:
            for kind, data, ts in burst:
                pane.hear(kind, data, ts)

        threading.Thread(target=link_thread).start()
        while pane.console.total < LINES + 1:
            await pilot.pause(0.005)
        await pilot.pause()
        t = time.perf_counter() - start
        figures.append(Figure(f"{LINES:,} lines from the link thread to the screen", t, "s", 1.0))
        hops = pane.wakes - wakes
        figures.append(Figure("  hops to the UI thread for them (coalesced)", hops, "", 100))
    return figures


def run(quick: bool = False) -> list[Figure]:
    return model_figures(quick) + asyncio.run(_view_figures(quick))
