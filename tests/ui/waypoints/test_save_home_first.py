"""Save to TeachMover as the report's program does it: the arm goes home first, its counters
are read to confirm it stands there, and only then are the steps written. On the virtual arm,
every prompt to press a pendant key offers to press it."""

from pathlib import Path

from tests.ui.serial_helpers import arm_connected, until
from tests.wire import SPEEDUP
from tm_tui.core.plan import plan_download
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.commands import QWriteRecord
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.widgets.dialogs import ConfirmScreen

EXAMPLE = Path("programs/waypoints/pick_and_place.toml")
AWAY = (300, -200, 150, 40, -40, 150)  # where the pendant left the arm


async def start(pilot, app) -> WaypointsPane:
    assert await arm_connected(app)
    app.session.open_program(EXAMPLE)
    await pilot.press("f4")
    await pilot.pause()
    return app.query_one(WaypointsPane)


def words(history) -> list[str]:
    return [line[1:].split(b" ")[0].strip(b"\r").decode() for line in history]


def records(session):
    return [
        QWriteRecord(d.step, d.speed, d.positions)
        for d in plan_download(session.profile, session.program)
    ]


def offer_shown(app, title: str) -> bool:
    """That dialog is on screen, drawn (pushing it is not enough)."""
    screen = app.screen
    return getattr(screen, "title_text", "") == title and bool(screen.query("#confirm-body"))


def body(app) -> str:
    return str(app.screen.query_one("#confirm-body").render())


async def test_save_brings_the_arm_home_and_reads_it_there_before_writing_a_step():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await start(pilot, app)
        server, s = app.controller.server, app.session
        server.arm.pendant.jog(1, 300, wait=True)  # jogged away with the pendant
        since = len(server.history)
        await pilot.press("w")
        assert "the arm first goes home" in body(app)
        await pilot.press("enter")  # home, then download
        assert await until(lambda: pane.job is None)
        assert "stored and verified: 9 steps" in s.message.text
        sent = words(server.history[since:])
        first_write = sent.index("QWRITE")
        # read, the move home, a read that confirms it, and only then the steps
        assert sent[:first_write] == ["READ", "STEP", "READ"]
        since = len(server.history)
        await pilot.press("w", "c")  # at home already: read, and no move
        assert await until(lambda: pane.job is None and len(server.history) > since)
        assert await until(lambda: "stored and verified" in s.message.text)
        sent = words(server.history[since:])
        assert sent[: sent.index("QWRITE")] == ["READ"]
        assert server.arm.counters == (0,) * 6 and server.arm.memory == records(s)
        assert not s.ghost_differs  # the ghost followed it home


async def test_save_where_it_stands_moves_nothing_and_says_where_step_1_starts():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await start(pilot, app)
        server, s = app.controller.server, app.session
        server.arm.counters = AWAY
        since = len(server.history)
        await pilot.press("w", "w")  # download where it stands
        assert await until(lambda: pane.job is None)
        assert "STEP" not in words(server.history[since:])
        assert server.arm.counters == AWAY and server.arm.memory == records(s)
        said = [m.text for m in s.messages]
        assert any("stands away from home" in m and "MODE+RUN plays step 1" in m for m in said)


async def test_a_home_move_stopped_on_the_way_writes_nothing():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await start(pilot, app)
        server, s = app.controller.server, app.session
        server.arm.counters = AWAY
        server.arm.stop_next_move_at(0.5)  # STOP on the pendant half-way home
        since = len(server.history)
        await pilot.press("w", "enter")
        assert await until(lambda: pane.job is None)
        assert "not downloaded" in s.message.text
        assert "QWRITE" not in words(server.history[since:]) and server.arm.memory == []


async def test_leftover_steps_on_the_virtual_arm_offer_the_mode_clear_asked_for():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await start(pilot, app)
        server, s = app.controller.server, app.session
        longer = [*records(s), *[QWriteRecord(i, 190, (0,) * 6) for i in (10, 11, 12)]]
        server.arm.load_memory(longer)
        await pilot.press("w", "enter")
        offered = "Steps left from an earlier program"
        assert await until(lambda: offer_shown(app, offered)), s.message.text
        assert "holds 3 more steps" in body(app) and "tm-tui can press it" in body(app)
        await pilot.press("c")  # clear the virtual arm and download again
        assert await until(lambda: pane.job is None and "stored and verified" in s.message.text)
        assert server.arm.memory == records(s)
        assert "F7 then r on the virtual arm" in s.message.text


async def test_a_real_arm_gets_the_message_and_no_offer():
    with start_virtual_arm(speedup=SPEEDUP) as server:  # a port: to the app, a real arm
        app = TmTuiApp(port=server.port, speedup=SPEEDUP)
        async with app.run_test(size=(120, 40)) as pilot:
            pane = await start(pilot, app)
            s = app.session
            longer = [*records(s), *[QWriteRecord(i, 190, (0,) * 6) for i in (10, 11, 12)]]
            server.arm.load_memory(longer)
            await pilot.press("w")
            assert "MODE+CLEAR the virtual arm" not in str(
                app.screen.query_one("#confirm-keys").render()
            )
            await pilot.press("enter")
            assert await until(lambda: pane.job is None)
            await pilot.pause()
            assert not isinstance(app.screen, ConfirmScreen)
            assert "Press MODE+CLEAR on the pendant" in s.message.text
            assert len(server.arm.memory) == 12  # nobody pressed it for the student


async def test_the_stored_run_says_where_the_virtual_arms_stop_key_is():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        await start(pilot, app)
        await pilot.press("p")
        assert "F7 then Space on the virtual arm" in body(app)
