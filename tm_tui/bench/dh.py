"""D-H Assist figures: one edit (or one joint move) of a 12-frame chain, redrawn.

"Redrawn" is what the pane does after every key: the table model's edit, a new scene, the
matrices panel, the table's cell texts, and the four views rasterised (120x40 layout: four
38 x 15 cell views). The last figure runs the real pane in a headless app and times a nudge's
whole path through Textual, layout and compositor included, until every view has drawn again.
"""

from __future__ import annotations

import asyncio
import os
import statistics
import subprocess
import sys
import time

from tm_tui.bench import Figure, median_time

FRAMES = 12
VIEW_CELLS = (38, 15)  # one of the four views at 120x40


def twelve_frames():
    """A 12-frame chain with every kind of parameter in use (twists, offsets, a slider)."""
    from tm_tui.core.dhtable import DHRow, DHTable

    rows = []
    for i in range(FRAMES):
        if i == 6:
            rows.append(DHRow(name="slide", joint="prismatic", d=20, a=30, q_min=0, q_max=150))
        else:
            rows.append(
                DHRow(name=f"j{i + 1}", d=40 + 5 * i, a=60, alpha=90 if i % 2 else -45, theta=10)
            )
    return DHTable(rows)


def redraw(table, box, canvases) -> int:
    """What the pane recomputes after one change; returns a count so nothing is optimised out."""
    from tm_tui.core.dhtable import COLUMNS
    from tm_tui.ui.dh.panels import matrices_panel
    from tm_tui.ui.dh.scene import PROJECTIONS, VIEWS, build_dh_scene, grow_box, view_bounds
    from tm_tui.ui.widgets.views import ViewTransform, render_scene

    box = grow_box(box, table)
    scene = build_dh_scene(table, box=box)
    panel = matrices_panel(table, 40)
    cells = [table.cell_text(i, k) for i in range(table.n) for k in COLUMNS]
    drawn = 0
    for kind, canvas in zip(VIEWS, canvases, strict=True):
        canvas.clear()
        w, h = VIEW_CELLS
        render_scene(
            canvas,
            scene,
            PROJECTIONS[kind],
            ViewTransform(w, h, view_bounds(box, PROJECTIONS[kind])),
        )
        drawn += len(canvas.segment_rows())
    return drawn + len(panel) + len(cells)


def run(quick: bool = False) -> list[Figure]:
    from tm_tui.core.dhtable import MOVE
    from tm_tui.ui.widgets.canvas import BrailleCanvas

    table = twelve_frames()
    canvases = [BrailleCanvas(*VIEW_CELLS) for _ in range(4)]
    box = None
    n = 30 if quick else 200
    state = {"k": 0}

    def edit():
        state["k"] += 1
        table.set_cell(5, "a", str(60 + state["k"] % 7))  # a new value every time
        redraw(table, box, canvases)

    edit_ms = median_time(edit, number=n) * 1e3
    table.set_mode(MOVE)

    def move():
        state["k"] += 1
        table.set_q(3, float(state["k"] % 90))
        redraw(table, box, canvases)

    move_ms = median_time(move, number=n) * 1e3
    figures = [
        Figure("D-H edit a cell, 12 frames: model, scene, matrices, 4 views", edit_ms, "ms", 10),
        Figure("D-H move a joint, 12 frames: model, scene, matrices, 4 views", move_ms, "ms", 10),
    ]
    presses = 10 if quick else 40
    figures.append(
        Figure(
            "D-H nudge to redrawn pane, headless app 120x40 (Textual at 60 fps)",
            asyncio.run(_pane_nudge_ms(presses)),
            "ms",
        )
    )
    figures.append(
        Figure(
            "D-H nudge to redrawn pane, headless app 120x40 (frame pacing 1 ms)",
            _pane_nudge_ms_unpaced(presses),
            "ms",
            10,
        )
    )
    return figures


def _pane_nudge_ms_unpaced(count: int) -> float:
    """The same in a fresh interpreter with TEXTUAL_FPS=1000: Textual then composes a frame as
    soon as the pane has changed, so the figure is the work (ours and Textual's), not the wait
    for the next 60 fps tick."""
    code = f"import asyncio, tm_tui.bench.dh as b; print(asyncio.run(b._pane_nudge_ms({count})))"
    env = {**os.environ, "TEXTUAL_FPS": "1000"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    return float(out.stdout.strip().splitlines()[-1])


async def _pane_nudge_ms(count: int) -> float:
    """Median wall time from the nudge action to all four views having drawn again, in the
    real pane inside a headless app: our code plus Textual's layout and compositing (which
    paces frames, so this is not a figure of our code alone)."""
    from textual.app import App
    from textual.widgets import Footer

    from tm_tui.ui.dh.grid import DHGrid
    from tm_tui.ui.dh.pane import DHAssistPane

    class Host(App):
        def compose(self):
            yield DHAssistPane(twelve_frames(), ascii=False, journal=False)  # no files
            yield Footer()

        def on_mount(self):
            self.query_one(DHGrid).focus()

    app = Host()
    times = []
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(5, "a")
        await pilot.pause()
        views = pane.views()
        for k in range(count):
            before = [v.render_count for v in views]
            t0 = time.perf_counter()
            pane.action_nudge(1 if k % 2 else -1, False)
            while any(v.render_count == b for v, b in zip(views, before, strict=True)):
                await asyncio.sleep(0)
            times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3
