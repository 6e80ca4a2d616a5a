"""The app headless: layout at 80x24 and 120x40, jogging by key, target status, help, palette.

No arm here (``connect=False``); tests/ui/test_arm.py drives the virtual arm end to end.
"""

import math

import pytest

from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.command.pane import CommandPane
from tm_tui.ui.widgets.help import HelpScreen
from tm_tui.ui.widgets.views import ProjectedView
from tm_tui.workbench.session import GRIP, TargetStatus

SIZES = [(80, 24), (120, 40)]


def app_offline(**kw):
    return TmTuiApp(connect=False, **kw)


def view_text(view: ProjectedView) -> str:
    return "\n".join(s.text for s in view.draw())


@pytest.mark.parametrize("size", SIZES)
async def test_every_part_of_the_command_pane_fits(size):
    app = app_offline()
    async with app.run_test(size=size) as pilot:
        await pilot.pause()
        pane = app.query_one(CommandPane)
        screen = app.screen.region
        parts = [*pane.views.values(), pane.joint_panel, pane.cartesian_panel, pane.target_line]
        for part in parts:
            r = part.region
            assert r.width > 0 and r.height > 0, part
            assert screen.contains_region(r), (part, r)
        # every joint row and every axis row is on screen, not clipped
        assert pane.joint_panel.region.height >= 7 and pane.cartesian_panel.region.height >= 6
        for view in pane.views.values():
            assert view.size.width >= 18 and view.size.height >= 7
            assert any(ch not in " " for ch in view_text(view))
        gauges_shown = pane.pitch_gauge.region.height > 0
        assert gauges_shown == (size[1] >= 34)  # the gauges give way at 24 rows
        assert pane.has_focus


async def test_select_each_joint_and_jog_it():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        s = app.session
        pane = app.query_one(CommandPane)
        s.set_joints((0, 30, -60, 10, 0), 20)  # away from every limit
        for row, joint in ((1, 0), (2, 1), (3, 2), (4, 3), (5, 4), (6, GRIP)):
            before = (*s.q_deg, s.grip_mm)
            await pilot.press(str(row), "right")
            after = (*s.q_deg, s.grip_mm)
            step = s.step.mm if joint == GRIP else s.step.deg
            assert after[joint] == pytest.approx(before[joint] + step)
            others = [i for i in range(6) if i != joint]
            assert [after[i] for i in others] == [before[i] for i in others]
            assert f"{after[joint]:.1f}" in str(pane.joint_panel.render())
        await pilot.press("left", "up", "left")  # grip back, then the roll row
        assert s.grip_mm == pytest.approx(20) and s.q_deg[4] == pytest.approx(0)


async def test_axis_keys_move_the_tip():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        s = app.session
        s.set_target(300, 0, 200, -30, 0)
        for key, axis, delta in (
            ("x", 0, 0.5),
            ("X", 0, -0.5),
            ("Y", 1, -0.5),
            ("z", 2, 0.5),
            ("p", 3, 0.5),
            ("P", 3, -0.5),
            ("o", 4, 0.5),
        ):
            before = s.target.values
            await pilot.press(key)
            t = s.target
            assert t.ok, t.reason
            assert t.values[axis] == pytest.approx(before[axis] + delta), key
            p = s.pose
            model = (p.x, p.y, p.z, math.degrees(p.pitch), math.degrees(p.roll))
            assert model == pytest.approx(t.values, abs=1e-6)  # the arm follows the target
        # the Cartesian rows jog with the arrows too: select z (row 8) from the pitch row
        app.query_one(CommandPane).action_select_row(9)
        z = s.target.z
        await pilot.press("up", "right")
        assert s.target.z == pytest.approx(z + 0.5)


async def test_step_size_cycles_from_the_keyboard():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        s = app.session
        s.set_target(300, 0, 200, -30, 0)
        await pilot.press("s", "z")
        assert s.step.name == "medium" and s.target.z == pytest.approx(202)
        await pilot.press("s", "z")
        assert s.step.name == "coarse" and s.target.z == pytest.approx(212)
        await pilot.pause()
        assert "coarse" in str(app.query_one(CommandPane).target_line.render())


async def test_unreachable_target_shows_a_yellow_x_and_the_reason():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        s = app.session
        s.set_target(448, 0, 195, 0, 0)
        s.set_step("coarse")
        q = s.q
        await pilot.press("x")
        await pilot.pause()
        assert s.target.status is TargetStatus.UNREACHABLE and s.q == q
        pane = app.query_one(CommandPane)
        line = str(pane.target_line.render())
        assert "unreachable" in line and "too far" in line
        lateral = pane.views["lateral"].paint(38, 16)
        assert "yellow" in lateral.styles_used() and "green" not in lateral.styles_used()
        await pilot.press("X")  # one step back: reachable again
        assert s.target.ok


async def test_colliding_target_shows_a_red_x_and_the_arm_stays():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        s = app.session
        s.set_target(300, 0, 40, -90, 0)
        s.set_step("coarse")
        q = s.q
        await pilot.press("Z", "Z", "Z", "Z")  # down to 0 mm, fingertips on the table
        await pilot.pause()
        assert s.target.status is TargetStatus.COLLISION and "table" in s.target.reason
        assert s.pose.z == pytest.approx(10) and s.q != q  # stopped at the last valid pose
        pane = app.query_one(CommandPane)
        assert "red" in pane.views["front"].paint(38, 16).styles_used()
        assert "collision" in str(pane.target_line.render())


async def test_record_home_and_help():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        s = app.session
        await pilot.press("2", "right", "r", "h", "r")
        assert [w.q_deg[1] for w in s.waypoints] == [0.5, 0.0]
        assert "recorded waypoint 3" in s.message.text  # 1 is home
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        rows = [r for _, section in app.screen.rows() for r in section]
        text = " ".join(f"{k} {what}" for k, what in rows)
        assert len(app.screen.query(".help-section")) == len(app.screen.rows())
        for words in ("implement the current pose", "live link", "record", "emergency stop"):
            assert words in text
        await pilot.press("f1")
        assert not isinstance(app.screen, HelpScreen)


async def test_palette_offers_every_command_pane_action():
    app = app_offline()
    async with app.run_test(size=(120, 40)):
        titles = [c.title for c in app.get_system_commands(app.screen)]
        pane_actions = [b for b in CommandPane.BINDINGS if b.description]
        for b in pane_actions:
            assert f"Command: {b.tooltip or b.description}" in titles
        assert any("Emergency stop" in t for t in titles)


async def test_palette_runs_an_action():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        cmd = next(
            c for c in app.get_system_commands(app.screen) if "record the current pose" in c.title
        )
        await cmd.callback()
        await pilot.pause()
        assert len(app.session.waypoints) == 1


async def test_escape_stops_and_says_so():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("escape")
        assert "STOPPED" in app.session.message.text


async def test_tabs_switch_with_function_keys_and_back():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f4")
        assert app.active_tab == "waypoints"
        await pilot.press("f2")
        assert app.active_tab == "command"
        assert app.query_one(CommandPane).has_focus


async def test_a_click_on_the_open_tab_or_tab_key_leaves_the_keys_with_the_pane():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        for how in ("click", "tab"):
            x0 = app.session.pose.x
            if how == "click":
                await pilot.click("#tab-command")  # the tab already open
            else:
                await pilot.press("tab")
            await pilot.press("X")
            assert app.query_one(CommandPane).has_focus, how
            assert app.session.pose.x < x0, how  # X moved the target: the keys reach the pane


async def test_ascii_mode_draws_no_braille():
    app = app_offline(ascii=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        pane = app.query_one(CommandPane)
        for view in pane.views.values():
            text = view_text(view)
            assert text.strip() and all(ord(ch) < 128 for ch in text), view.id
        assert all(ord(ch) < 128 for ch in str(pane.joint_panel.render()))


async def test_ascii_mode_draws_every_pane_in_plain_ascii():
    # the whole screen as the terminal gets it: the lines between the views too
    app = app_offline(ascii=True)
    async with app.run_test(size=(80, 24)) as pilot:
        for key in ("f2", "f3", "f4", "f5"):
            await pilot.press(key)
            await pilot.pause()
            lines = [strip.text for strip in app.screen._compositor.render_strips()]
            odd = {ch for line in lines for ch in line if ord(ch) > 127}
            assert not odd, (key, odd)


async def test_view_layout_key_shows_one_view_large():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        pane = app.query_one(CommandPane)
        small = pane.views["lateral"].size
        await pilot.press("v")
        await pilot.pause()
        big = pane.views["lateral"].size
        assert big.width > small.width and big.height > small.height
        assert not pane.views["top"].display
        for _ in range(4):  # front, top, 3D, then all four again
            pane.action_cycle_layout()
        await pilot.pause()
        assert all(v.display for v in pane.views.values())


async def test_click_in_the_top_view_sets_x_and_y():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        s = app.session
        s.set_target(300, 0, 200, -30, 0)
        view = app.query_one(CommandPane).views["top"]
        await pilot.click(view, offset=(28, 6))
        await pilot.pause()
        t = s.target
        assert t.ok and t.z == pytest.approx(200)
        tf = view.transform
        x, y = tf.to_plane((28 - view.gutter.left + 0.5) * 2, (6 - view.gutter.top + 0.5) * 4)
        assert (t.x, t.y) == pytest.approx((x, y))


async def test_clicks_in_the_gauges_set_pitch_roll_and_grip():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        s = app.session
        s.set_target(300, 0, 350, -30, 0)
        pane = app.query_one(CommandPane)
        g = pane.pitch_gauge
        w, h = g.size
        # up and to the right of the gauge's centre: the hand pitches up
        await pilot.click(g, offset=(g.gutter.left + w // 2 + 4, g.gutter.top + 1))
        await pilot.pause()
        assert s.target.ok and 20 < s.target.pitch < 80
        assert s.pose.pitch > 0
        r = pane.roll_gauge
        w, h = r.size
        # straight up from the centre, near the ring: roll 90, gripper far open
        await pilot.click(r, offset=(r.gutter.left + w // 2, r.gutter.top + 1))
        await pilot.pause()
        # the fingers are symmetric: +90 and -90 are the same roll picture
        assert abs(s.target.roll) == pytest.approx(90, abs=25) and s.grip_mm > 40
        assert s.q_deg[4] == pytest.approx(s.target.roll)


async def test_views_follow_a_theme_change():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        view = app.query_one(CommandPane).views["lateral"]
        await pilot.pause()
        dark = list(view.render_line(2))[0].style.bgcolor
        app.theme = "textual-light"
        await pilot.pause()
        light = list(view.render_line(2))[0].style.bgcolor
        assert dark != light


async def test_a_joint_jog_into_the_table_shows_a_red_collision():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        s = app.session
        s.set_joints((0, -20, 0, 0, 0), 0)
        s.set_step("coarse")
        await pilot.press("2", "left")  # the shoulder 10 deg down: the hand into the table
        await pilot.pause()
        assert s.target.status is TargetStatus.COLLISION and s.q_deg[1] == pytest.approx(-20)
        line = app.query_one(CommandPane).target_line.render()
        assert "collision" in line.plain and "joint limit" not in line.plain
        assert any("red" in str(span.style) for span in line.spans)
