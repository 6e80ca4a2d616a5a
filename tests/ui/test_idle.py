"""Idle means no CPU: when nothing moves, no interval timer of the app or of any widget is
running, on every tab, and none outlives an animation. (The CPU figures themselves are in
``tm-tui bench --only ui``; this checks the cause, which a test can see exactly.)"""

from pathlib import Path

from textual.app import App

from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.pane import WaypointsPane

TABS = ("f2", "f3", "f4", "f5")


def running_timers(app: App) -> list[str]:
    """Every timer of the app, its screens and their widgets that is neither stopped nor
    paused (a paused timer's task sleeps on an event and costs nothing)."""
    nodes = [app, *app.screen_stack]
    for screen in app.screen_stack:
        nodes += list(screen.walk_children(with_self=False))
    return [
        f"{type(node).__name__}#{node.id}: {timer.name} every {timer._interval} s"
        for node in nodes
        for timer in list(node._timers)
        if timer._task is not None and timer._active.is_set()
    ]


async def test_no_timer_runs_on_any_tab_left_idle():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        for key in TABS:
            await pilot.press(key)
            await pilot.pause()
            await pilot.pause(0.05)
            # the focused widget of each tab (the Serial command line too) is idle
            assert running_timers(app) == [], (key, app.focused)


async def test_no_timer_runs_while_a_dialog_waits_for_typing():
    # a dialog left open with its text box focused is idle too (the log-file and open prompts)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        for tab, key in (("f5", "ctrl+l"), ("f4", "ctrl+o")):
            await pilot.press(tab)
            await pilot.pause()
            await pilot.press(key)
            await pilot.pause(0.05)
            assert app.screen is not app.screen_stack[0]  # the dialog is up
            assert running_timers(app) == [], (key, app.focused)
            await pilot.press("escape")
            await pilot.pause()


async def test_no_timer_outlives_an_animation():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        app.session.open_program(Path("programs/waypoints/pick_and_place.toml"))
        await pilot.press("f4")
        await pilot.pause()
        pane = app.query_one(WaypointsPane)
        await pilot.press("m")
        pb = pane.playback
        assert pb is not None and running_timers(app)  # the animation's frame timer ticks
        pb.t = pb.t0 + pb.duration - 0.05  # near the end, without waiting for the clock
        for _ in range(100):
            if pane.playback is None:
                break
            await pilot.pause(0.02)
        assert pane.playback is None
        assert running_timers(app) == []
