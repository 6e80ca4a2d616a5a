"""The Waypoints pane on the virtual TeachMover, end to end: the app starts the virtual arm on
a real pty and talks to it through the same serial code a real arm uses. An online run, a
download read back and run stored, and Esc stopping a run: each ends with the arm's counters
and memory exactly as core.plan says."""

import asyncio
from pathlib import Path

import pytest

from tests.ui.serial_helpers import arm_connected, connected_session, until, wait_for
from tm_tui.core.plan import plan_download, plan_moves
from tm_tui.core.program import Program, Waypoint
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.widgets.dialogs import ConfirmScreen

EXAMPLE = Path("programs/waypoints/pick_and_place.toml")
SPEEDUP = 200.0  # the virtual arm moves 200 times faster than a real one


async def start(pilot, app) -> WaypointsPane:
    assert await arm_connected(app)
    app.session.open_program(EXAMPLE)
    await pilot.press("f4")
    await pilot.pause()
    return app.query_one(WaypointsPane)


def steps_sent(server, since: int) -> list[bytes]:
    return [h for h in server.history[since:] if h.startswith(b"@STEP")]


async def test_an_online_run_moves_waypoint_by_waypoint_and_ends_exactly_as_planned():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await start(pilot, app)
        ctl = app.controller
        program = app.session.program
        progress = []
        real = pane._run_progress

        def spy(done, total):
            real(done, total)
            progress.append((done, pane.job_row))

        pane._run_progress = spy
        await pilot.press("I")
        assert isinstance(app.screen, ConfirmScreen)  # a real arm moves: asked first
        since = len(ctl.server.history)
        await pilot.press("enter")
        assert await until(lambda: pane.job is None and progress)
        planned = plan_moves(app.session.profile, program)
        assert ctl.server.arm.counters == planned[-1].target
        sent = steps_sent(ctl.server, since)
        assert len(sent) == len(program.waypoints)  # home first, then one @STEP each
        assert [done for done, _ in progress] == list(range(1, len(program.waypoints) + 1))
        # the highlighted row followed the arm: after move k it heads for row k (0-based)
        n = len(program.waypoints)
        assert [row for _, row in progress] == [*range(1, n), n - 1]
        assert "done: 9 moves" in app.session.message.text
        assert not pane.query_one("#wp-progress").display


async def test_escape_stops_a_run_between_moves_and_sends_nothing_further():
    app = TmTuiApp(speedup=20.0)  # slow enough to press Esc during the run
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await start(pilot, app)
        ctl = app.controller
        since = len(ctl.server.history)
        pane._start_run()  # what Enter in the confirmation does
        assert await until(lambda: len(steps_sent(ctl.server, since)) >= 2)
        await pilot.press("escape")
        assert await until(lambda: pane.job is None)
        count = len(steps_sent(ctl.server, since))
        assert 2 <= count < len(app.session.program.waypoints)
        planned = plan_moves(app.session.profile, app.session.program)
        assert await until(lambda: not ctl.server.arm.moving)
        assert ctl.server.arm.counters == planned[count - 1].target  # it stays where it got to
        await asyncio.sleep(0.3)  # nothing further goes out, even later
        assert len(steps_sent(ctl.server, since)) == count
        assert "STOPPED" in app.session.message.text and "nothing further" in (
            app.session.message.text
        )


async def test_one_run_time_estimate_everywhere_it_is_shown(capsys):
    from tm_tui.cli import main
    from tm_tui.core.plan import run_seconds

    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await start(pilot, app)
        s = app.session
        # the speed model over every move (home first), to a tenth of a second
        want = f"{run_seconds(plan_moves(s.profile, s.program)):.1f} s"
        assert f"9 waypoints, {want}," in str(pane.query_one("#wp-title").render())
        await pilot.press("I")  # the run dialog
        assert f"about {want}." in str(app.screen.query_one("#confirm-body").render())
        await pilot.press("escape")
        await pilot.press("m")  # the animation: the same figure, and its clock ends on it
        assert f"({want} on the arm)" in s.message.text
        pane.playback.t = pane.playback.timeline.duration
        pane.show_frame()
        assert f"{want} of {want}" in pane.query_one("#wp-bar").render().plain
    assert main(["check", str(EXAMPLE)]) in (0, 1)
    assert f"run time about {want} " in capsys.readouterr().out


async def test_save_to_teachmover_verifies_the_memory_then_runs_it_stored():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await start(pilot, app)
        ctl = app.controller
        s = app.session
        # an earlier, longer program is in the arm: the read-back must say so
        ctl.server.arm.load_memory(plan_records(s, _longer(s)))
        await pilot.press("w")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("enter")
        assert await until(lambda: pane.job is None)
        assert "does not hold what was written" in s.message.text
        assert "MODE+CLEAR" in s.message.text
        # the virtual arm: tm-tui offers the MODE+CLEAR asked for, and downloads again
        assert await until(lambda: isinstance(app.screen, ConfirmScreen))
        await pilot.press("c")
        assert await until(lambda: pane.job is None)
        assert "stored and verified: 9 steps" in s.message.text
        assert ctl.server.arm.memory == plan_records(s, s.program)
        assert ctl.server.arm.counters == (0,) * 6  # a download moves nothing
        await pilot.press("p", "enter")  # run stored (@RUN)
        assert await until(lambda: pane.job is None)
        assert "stored program ran" in s.message.text
        assert ctl.server.arm.counters == plan_download(s.profile, s.program)[-1].positions
        # where it ended, in words: the waypoint and its joint angles and grip, not counters
        last = s.program.waypoints[-1]
        said = s.message.text
        assert f"waypoint {len(s.program.waypoints)} of {s.program.name}" in said
        assert f"trunk {last.q_deg[0]:.1f}°" in said and "grip" in said and "counters" not in said


async def test_a_program_too_long_for_the_memory_is_refused_before_anything_is_sent():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await start(pilot, app)
        s = app.session
        wp = Waypoint((10, 30, -60, -10, 0), 20)
        rows = [s.program.waypoints[0], *[wp] * s.profile.program_steps]
        s.editor.replace_program(s.program.with_waypoints(rows), "a long program")
        since = len(app.controller.server.history)
        await pilot.press("w")
        assert not isinstance(app.screen, ConfirmScreen)
        assert "memory holds 53 steps" in s.message.text and "nothing was sent" in s.message.text
        assert app.controller.server.history[since:] == []
        assert pane.job is None


def plan_records(session, program: Program):
    from tm_tui.protocol.commands import QWriteRecord

    return [
        QWriteRecord(d.step, d.speed, d.positions) for d in plan_download(session.profile, program)
    ]


def _longer(session) -> Program:
    p = session.program
    return p.with_waypoints([*p.waypoints, *p.waypoints[1:4]])


@pytest.fixture
def linked():
    with connected_session(SPEEDUP) as pair:
        yield pair


def test_controller_download_and_run_stored_report_through_done(linked):
    session, ctl = linked
    session.open_program(EXAMPLE)
    rows = [
        Waypoint(w.q_deg, w.grip_mm, session.program.speed_of(i))
        for i, w in enumerate(session.program.waypoints)
    ]
    results = []
    progress = []
    ctl.download(rows, progress=lambda i, n: progress.append(i), done=results.append)
    ctl.run_stored(done=results.append)
    ctl.read_position(done=results.append)
    wait_for(lambda: len(results) == 3, 10, "the download, the run and the read to report")
    assert ctl.lane.idle.wait(10), "the lane stays busy after its three jobs reported"
    report, stored_end, read = results
    assert report.ok and len(report.written) == 9 and progress == list(range(1, 10))
    last = plan_download(session.profile, session.program)[-1].positions
    assert stored_end.steps == last and read.steps == last == ctl.server.arm.counters
