"""The animation's frame timer runs only while it plays, and no frame is made while the screen
cannot show it (the app holds its updates: the terminal is still busy)."""

from pathlib import Path

from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.pane import WaypointsPane

EXAMPLE = Path("programs/waypoints/pick_and_place.toml")


async def animating(pilot) -> WaypointsPane:
    app = pilot.app
    app.session.open_program(EXAMPLE)
    await pilot.press("f4")
    await pilot.pause()
    pane = app.query_one(WaypointsPane)
    await pilot.press("m")
    assert pane.playback is not None and pane._timer is not None
    return pane


def timers_running(pane: WaypointsPane) -> list:
    """The pane's timers that will still fire (a stopped or spent one has no live task)."""
    return [t for t in pane._timers if t._task is not None and not t._task.done()]


async def wait_for(pilot, condition, turns: int = 200) -> bool:
    for _ in range(turns):
        if condition():
            return True
        await pilot.pause(0.02)
    return condition()


async def test_the_frame_timer_ends_with_the_animation():
    async with TmTuiApp(connect=False).run_test(size=(120, 40)) as pilot:
        pane = await animating(pilot)
        pane.playback.t = pane.playback.timeline.duration - 0.05  # the last moments
        assert await wait_for(pilot, lambda: pane.playback is None)
        assert "animation done" in pilot.app.session.message.text
        assert pane._timer is None and timers_running(pane) == []


async def test_the_frame_timer_ends_when_the_animation_is_stopped_or_paused():
    async with TmTuiApp(connect=False).run_test(size=(120, 40)) as pilot:
        pane = await animating(pilot)
        await pilot.pause(0.15)  # a few frames
        await pilot.press("space")  # paused: no timer, no CPU
        assert pane.playback is not None and timers_running(pane) == []
        await pilot.press("space")
        assert timers_running(pane) != []
        await pilot.press("x")
        assert pane.playback is None and pane._timer is None and timers_running(pane) == []


async def test_no_frame_is_made_while_the_screen_cannot_show_it():
    async with TmTuiApp(connect=False).run_test(size=(120, 40)) as pilot:
        app = pilot.app
        pane = await animating(pilot)
        await pilot.pause(0.1)
        pb = pane.playback
        with app.batch_update():  # what the app does while the terminal takes the last frame
            held_at, pose = pb.t, app.session.q_deg
            await pilot.pause(0.3)
            # frames were due; none was made: the model stands where the screen last saw it
            assert pb.t == held_at and app.session.q_deg == pose
            assert pane._pacer.frames_dropped > 0
        # the terminal is free: the next frame shows where the arm is by now (wall-clock)
        assert await wait_for(pilot, lambda: pb.t > held_at)
        assert app.session.q_deg != pose
        assert pane._pacer.interval > 0.05  # and frames come less often for a while
