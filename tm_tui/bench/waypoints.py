"""Waypoints pane figures, headless at 120x40 with a full memory's worth of waypoints (53): one
grid edit from the typed value to the updated grid, title, chart and view (the safety check of
every move and the journal's fsync included); one animation frame (the model's pose, the scene,
the row highlight, the pane's 3D view drawn); the chart drawn by plotext."""

from __future__ import annotations

import asyncio
import os
import tempfile
from pathlib import Path

from tm_tui.bench import Figure, median_time


def run(quick: bool = False) -> list[Figure]:
    # every edit is journaled: into a folder of our own, never the user's unsaved work
    saved = os.environ.get("XDG_STATE_HOME")
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["XDG_STATE_HOME"] = tmp
        try:
            return asyncio.run(_headless(quick))
        finally:
            if saved is None:
                os.environ.pop("XDG_STATE_HOME", None)
            else:
                os.environ["XDG_STATE_HOME"] = saved


# the checkout's example; an installed tm-tui (no programs/ folder) makes a program of its own
EXAMPLE = Path(__file__).resolve().parents[2] / "programs" / "waypoints" / "pick_and_place.toml"


def _long_program(session):
    """The pick and place example repeated up to the arm's 53 steps (from any folder)."""
    from tm_tui.core.program import Waypoint, load_program

    if EXAMPLE.is_file():
        example = load_program(EXAMPLE, session.profile)
    else:  # a sweep of the trunk with the arm folded over the table: safe, like the example
        sweep = [Waypoint((t, 30.0, -60.0, 0.0, 0.0), 10.0) for t in range(-40, 41, 10)]
        example = session.program.with_waypoints([session.program.waypoints[0], *sweep])
    rows = list(example.waypoints)
    while len(rows) < session.profile.program_steps:
        rows += example.waypoints[1:]
    return example.with_waypoints(rows[: session.profile.program_steps])


async def _headless(quick: bool) -> list[Figure]:
    from tm_tui.ui.app import TmTuiApp
    from tm_tui.ui.waypoints.chart import chart_text
    from tm_tui.ui.waypoints.pane import WaypointsPane

    app = TmTuiApp(connect=False)
    figures = []
    n, r = (3, 3) if quick else (10, 7)
    async with app.run_test(size=(120, 40)) as pilot:
        s = app.session
        s.editor.replace_program(_long_program(s), "a long program")
        await pilot.press("f4")
        await pilot.pause()
        pane = app.query_one(WaypointsPane)
        values = iter(range(10**6))

        def edit() -> None:  # alternate the shoulder of waypoint 20 between two values
            v = 35.0 + (next(values) % 2)
            assert pane.commit_cell(20, "shoulder", str(v)) is None

        t = median_time(edit, number=n, repeat=r)
        figures.append(
            Figure("grid edit, 53 waypoints: value to updated grid, chart, view", t * 1e3, "ms", 50)
        )

        pane.action_animate(0)
        pb = pane.playback
        times = iter(i * 0.05 for i in range(10**6))

        view = pane.query_one("#wp-view")

        def frame() -> None:
            pb.t = next(times) % pb.timeline.duration
            pane.show_frame()
            view.draw()  # the pane's 3D view (the Command pane's are hidden meanwhile)

        t = median_time(frame, number=n * 2, repeat=r)
        pane.action_stop_animation()
        figures.append(
            Figure("animation frame: pose, scene, row highlight, 3D view drawn", t * 1e3, "ms", 25)
        )

        program = s.program
        t = median_time(lambda: chart_text(program, 20, 80, 12), number=n, repeat=r)
        figures.append(Figure("joint chart, 53 waypoints, 80x12 (plotext)", t * 1e3, "ms", 50))
        s.end_program(keep_unsaved=False)
    return figures
