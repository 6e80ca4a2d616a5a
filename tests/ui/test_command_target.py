"""The Command pane's typed target (``t``): the same IK, limits and safety check as a jog, the
same yellow / red X and reason, and with the live link on the virtual arm (over its pty) goes
there."""

import pytest

from tests.ui.serial_helpers import arm_connected, until
from tm_tui.core.steps import steps_from_joints
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.command.pane import CommandPane

SPEEDUP = 40.0


async def type_target(pilot, text: str) -> None:
    await pilot.press("t", *[c if c != " " else "space" for c in text], "enter")
    await pilot.pause()


def status_mark(pane: CommandPane) -> tuple[str, str]:
    """The target line's mark (X or dot) and its colour, as drawn."""
    text = pane.target_line.render()
    line = text.plain.split("\n")[1]
    start = text.plain.index(line)
    styles = [str(s.style) for s in text.spans if s.start == start]
    return line[0], styles[0] if styles else ""


@pytest.mark.parametrize(
    "typed, colour, words",
    [
        ("x=700 z=195 pitch=0", "yellow", ["unreachable", "too far"]),
        ("q2=150", "yellow", ["joint limit", "shoulder would be 150.0 deg"]),
        ("x=300 y=0 z=3 pitch=-90", "red", ["collision", "table"]),
    ],
)
async def test_a_typed_target_that_cannot_be_reached_shows_the_x_and_why(typed, colour, words):
    app = TmTuiApp(port="/dev/nonexistent-h7")  # no arm needed: the model alone
    async with app.run_test(size=(100, 32)) as pilot:
        pane = app.query_one(CommandPane)
        q_before = app.session.q
        await type_target(pilot, typed)
        mark, style = status_mark(pane)
        assert mark == "✗" and colour in style
        line = pane.target_line.render().plain
        for word in words:
            assert word in line
        assert app.session.q == q_before  # the model stays at its last valid pose
        # the line stays open with the reason, so it can be corrected
        assert pane.target_prompt.display and words[-1] in str(
            pane.target_prompt.query_one("#target-hint").render()
        )


async def test_a_bad_word_is_named_and_esc_closes_the_line():
    app = TmTuiApp(port="/dev/nonexistent-h7")
    async with app.run_test(size=(100, 32)) as pilot:
        pane = app.query_one(CommandPane)
        await type_target(pilot, "x=300 q2=30")
        hint = str(pane.target_prompt.query_one("#target-hint").render())
        assert "x is a Cartesian key" in hint and "q2 a joint key" in hint
        assert app.session.q_deg == (0, 0, 0, 0, 0)
        await pilot.press("escape")
        assert not pane.target_prompt.display and pane.has_focus


async def test_a_typed_target_moves_the_model_and_with_the_live_link_the_arm():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(100, 32)) as pilot:
        s = app.session
        assert await arm_connected(app)
        pane = app.query_one(CommandPane)
        await type_target(pilot, "x=300 y=50 z=100 pitch=-90 grip=20")
        assert s.target.ok and not pane.target_prompt.display
        p = s.pose
        assert (p.x, p.y, p.z) == pytest.approx((300, 50, 100), abs=1e-6) and s.grip_mm == 20
        assert status_mark(pane)[0] == "●"
        assert app.controller.server.arm.counters == (0,) * 6  # live link off: the arm stays
        await pilot.press("l")
        assert s.live_link
        await type_target(pilot, "q1=-20 q2=40 q3=-70")  # joints: the others stay
        assert s.q_deg[:3] == pytest.approx((-20, 40, -70))
        ctl = app.controller
        want = steps_from_joints(s.profile, s.q_deg, s.grip_mm)
        assert await until(lambda: not ctl.lane.busy and ctl.server.arm.counters == want)
