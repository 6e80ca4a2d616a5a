"""The Serial pane headless, against the app's own virtual arm over a real pty: every command by
hand with its decoded reply, a refused @STEP and its confirmed override, a busy port, a disconnect
mid-command with the UI still answering, the log file, 10,000 lines of scrollback, keys; and
snapshots at 80x24 and 120x40."""

import os
import threading
import time

import pytest

from tests.ui.serial_helpers import SPEEDUP, into_the_table
from tm_tui.core.steps import steps_from_joints
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.link import LineSettings, Link
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.serial.dialogs import (
    ConfirmOverrideScreen,
    PortChoice,
    PortPickerScreen,
    PromptScreen,
)
from tm_tui.ui.serial.log import HEX, NOTE, OVERRIDE, RAW, RX, TX
from tm_tui.ui.serial.pane import SerialPane
from tm_tui.ui.widgets.help import HelpScreen
from tm_tui.workbench.session import ArmState

NOON = time.mktime((2025, 5, 1, 12, 0, 0, 0, 0, -1))


async def until(pilot, predicate, timeout=5.0, what="the condition"):
    """Let the app run until ``predicate()`` holds (fail after ``timeout`` s)."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        await pilot.pause(0.01)


async def open_serial(pilot, app):
    """The Serial tab, with the virtual arm connected."""
    await until(pilot, lambda: app.session.connection.state is ArmState.IDLE, what="connect")
    await pilot.press("f5")
    pane = app.query_one(SerialPane)
    assert pane.command_input.has_focus
    return pane


def lines(pane, kind=None):
    return [e for e in pane.console if kind is None or e.kind == kind]


async def send_and_wait(pilot, pane, text, reply_lines=1):
    """Send a typed line; wait until ``reply_lines`` lines came back. Returns the lines
    received since (their meanings are what the decoded view shows)."""
    first = pane.console.total
    pane.command_input.value = text
    await pilot.press("enter")

    def received():
        return [e for e in pane.console if e.seq >= first and e.kind == RX]

    await until(pilot, lambda: len(received()) >= reply_lines, what=text)
    await until(pilot, lambda: not pane.controller.lane.busy, what=f"{text} done")
    await pilot.pause()
    return received()


async def test_every_command_by_hand_with_its_decoded_reply():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_serial(pilot, app)
        arm = app.controller.server.arm
        await pilot.press(*"@read", "enter")  # typed key by key, lower case
        await until(pilot, lambda: len(lines(pane, RX)) >= 4)  # connect's read and this one
        assert lines(pane, TX)[-1].data == b"@READ\r"
        assert lines(pane, RX)[-1].meaning.startswith("trunk 0.0°, shoulder 0.0°")

        target = steps_from_joints(app.profile, (10, 30, -60, 0, 0), 20)
        step = await send_and_wait(pilot, pane, "@STEP 240, " + ", ".join(map(str, target)))
        assert step[-1].meaning == "done: the move has finished" and arm.counters == target
        sent = [e.data for e in lines(pane, TX)][-2:]
        assert sent == [b"@READ\r", ("@STEP 240," + ",".join(map(str, target))).encode() + b"\r"]
        assert lines(pane, TX)[-1].meaning.startswith("move by trunk +10.0°, shoulder +30.0°")
        q, grip = app.session.actual  # the ghost in the Command pane follows
        assert q[0] == pytest.approx(10, abs=0.05) and grip == pytest.approx(20, abs=0.1)

        close = await send_and_wait(pilot, pane, "@CLOSE", 5)  # read, close, read back
        assert close[2].meaning == "closed fully: nothing gripped"
        record = f"@QWRITE 1,{(255 - 190) << 8 | 1},0,0,0,0,0,0"
        assert (await send_and_wait(pilot, pane, record))[-1].meaning == "done"
        dump = await send_and_wait(pilot, pane, "@QDUMP", 2)
        assert dump[-1].meaning.startswith("stored step 1, speed 190, move to 0,0,0,0,0,0")
        run = await send_and_wait(pilot, pane, "@RUN", 5)  # read, dump, run
        assert run[-1].meaning == "done" and arm.counters == (0,) * 6
        await send_and_wait(pilot, pane, "@SET")
        assert arm.pendant_mode
        await send_and_wait(pilot, pane, "@RESET")
        assert lines(pane, TX)[-1].meaning.startswith("zero the counters")
        await send_and_wait(pilot, pane, "@DELAY 1")
        assert arm.char_delay == 1
        await send_and_wait(pilot, pane, "@ARM #")
        assert arm.symbol == "#" and pane.symbol == "#"
        assert "arm #" in str(pane.query_one("#serial-status").render())
        await send_and_wait(pilot, pane, "READ", 2)  # no symbol typed: the arm's own
        assert lines(pane, TX)[-1].data == b"#READ\r"


async def test_a_line_the_arm_cannot_take_is_not_sent_and_stays_to_be_fixed():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_serial(pilot, app)
        history = list(app.controller.server.history)
        pane.command_input.value = "@STEP 240,1.5,0,0,0,0,0"
        await pilot.press("enter")
        assert pane.command_input.value == "@STEP 240,1.5,0,0,0,0,0"
        assert "decimals" in lines(pane, NOTE)[-1].note_text
        await pilot.pause(0.05)
        assert app.controller.server.history == history


async def test_a_blocked_step_is_never_sent_until_the_override_is_confirmed(tmp_path):
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_serial(pilot, app)
        pane.start_log_file(str(tmp_path / "serial.log"))
        arm = app.controller.server.arm
        rel = into_the_table(app.profile)
        line = "@STEP 240," + ",".join(map(str, rel))
        pane.command_input.value = line
        await pilot.press("enter")
        await until(pilot, lambda: isinstance(app.screen, ConfirmOverrideScreen), what="dialog")
        assert arm.counters == (0,) * 6 and app.controller.server.history[-1] == b"@READ\r"
        refused = lines(pane, NOTE)[-1]
        assert refused.level == "error" and "table" in refused.note_text
        assert "Nothing was sent" in refused.note_text
        dialog = app.screen
        assert "table" in str(dialog.query_one("#override-reason").render())
        dialog.query_one("#override-answer").value = "no"  # anything but yes: not sent
        await pilot.press("enter")
        assert not isinstance(app.screen, ConfirmOverrideScreen)
        assert "cancelled" in lines(pane, NOTE)[-1].note_text and arm.counters == (0,) * 6

        pane.command_input.value = line
        await pilot.press("enter")
        await until(pilot, lambda: isinstance(app.screen, ConfirmOverrideScreen), what="dialog")
        app.screen.query_one("#override-answer").value = "yes"
        await pilot.press("enter")
        await until(pilot, lambda: arm.counters == rel, what="the override move")
        overrides = [e for e in lines(pane, NOTE) if e.level == OVERRIDE]
        assert len(overrides) == 1 and line in overrides[0].note_text
        await until(pilot, lambda: lines(pane, RX)[-1].meaning.startswith("done"))
        logged = (tmp_path / "serial.log").read_text(encoding="utf-8")
        assert "\tOVERRIDE\tOVERRIDE confirmed by the user: sending " + line in logged
        assert f"\tTX\t{line}\\r\tmove by shoulder -35.0°" in logged


async def test_busy_port_is_reported_and_the_app_stays_usable():
    app = TmTuiApp(speedup=SPEEDUP)
    with start_virtual_arm(speedup=SPEEDUP) as other:
        holder = Link.open(other.port)  # someone else on the lab machine holds it
        try:
            async with app.run_test(size=(120, 40)) as pilot:
                pane = await open_serial(pilot, app)
                await pilot.press("ctrl+o")
                assert isinstance(app.screen, PortPickerScreen)
                path = app.screen.query_one("#port-path")
                path.focus()
                path.value = other.port  # typed: it is not a port pyserial lists
                await pilot.press("enter")
                await until(pilot, lambda: app.session.connection.state is ArmState.ERROR)
                note = lines(pane, NOTE)[-1]
                assert "port busy" in note.note_text and other.port in note.note_text
                assert "error" in str(pane.query_one("#serial-status").render())
                pane.command_input.value = "@READ"
                await pilot.press("enter")
                assert "not sent: no arm connected" in lines(pane, NOTE)[-1].note_text
                await pilot.press("ctrl+r")  # connect again: still busy, still says so

                def busy_notes():
                    return [e for e in lines(pane, NOTE) if "port busy" in e.note_text]

                await until(pilot, lambda: len(busy_notes()) == 2, what="busy again")
                holder.close()
                await pilot.press("ctrl+r")
                await until(pilot, lambda: app.session.connection.state is ArmState.IDLE)
                assert app.session.connection.device == other.port
        finally:
            holder.close()


async def test_disconnect_mid_command_is_reported_without_freezing_the_ui():
    app = TmTuiApp(speedup=2)  # slow enough to type during the move
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_serial(pilot, app)
        server = app.controller.server
        server.disconnect_mid_move(0.6)  # the cable comes out 60% into the move
        pane.command_input.value = "@STEP 240,1500,0,0,0,0,0"  # 3 s at speed 240, 1.5 s here
        await pilot.press("enter")
        await until(pilot, lambda: server.arm.moving, what="the move")
        assert app.session.connection.state is ArmState.MOVING
        await pilot.press(*"@re")  # the UI answers while the command is out
        assert pane.command_input.value == "@re" and app.controller.lane.busy
        await until(pilot, lambda: app.session.connection.state is ArmState.ERROR, timeout=3)
        failure = [e for e in lines(pane, NOTE) if e.level == "error"][-1]
        assert failure.note_text.startswith("@STEP 240,1500,0,0,0,0,0: lost the connection")
        assert "unplugged" in failure.note_text
        assert "lost the connection" in str(pane.query_one("#serial-status").render()) or (
            app.session.connection.message.startswith("lost the connection")
        )
        await pilot.press("ctrl+r")  # connect again: a fresh virtual arm
        await until(pilot, lambda: app.session.connection.state is ArmState.IDLE)


async def test_log_file_toggles_and_holds_both_directions(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_serial(pilot, app)
        await pilot.press("ctrl+l")
        assert isinstance(app.screen, PromptScreen)
        await pilot.press("enter")  # the default: tm-tui-serial-<time>.log here
        (path,) = tmp_path.glob("tm-tui-serial-*.log")
        assert "log → tm-tui-serial-" in str(pane.query_one("#serial-status").render())
        await send_and_wait(pilot, pane, "@READ", 2)
        await pilot.press("ctrl+l")  # stop
        await send_and_wait(pilot, pane, "@READ", 2)  # not in the file
        rows = path.read_text(encoding="utf-8").splitlines()
    assert rows[0].startswith("# tm-tui serial log, opened ") and "9600 8N1" in rows[0]
    body = [r.split("\t") for r in rows[1:-1]]
    kinds = [f[1] for f in body]
    assert kinds == ["INFO", "TX", "RX", "RX"]  # "logging to ...", then the exchange
    assert body[1][2:] == ["@READ\\r", "read the six step counters"]
    assert body[2][2:] == ["1\\r", "ok: the counters follow"]
    assert body[3][2] == "0,0,0,0,0,0,0\\r" and body[3][3].startswith("trunk 0.0°")
    assert all(len(f[0]) == len("2025-05-01 12:00:00.000") for f in body)
    assert rows[-1].startswith("# closed ") and "stopped by the user" in rows[-1]


async def test_ten_thousand_lines_scroll_back_and_arrive_coalesced():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f5")
        pane = app.query_one(SerialPane)

        def link_thread():  # what the link's listener does, from the link's thread
            for i in range(5000):
                pane.hear(TX, f"@STEP 240,{i},0,0,0,0,0\r".encode(), NOON + i)
                pane.hear(RX, b"1\r", NOON + i + 0.5)

        t = threading.Thread(target=link_thread)
        t.start()
        t.join()
        await until(pilot, lambda: len(pane.console) == 10_000, what="10,000 lines")
        assert 0 < pane.wakes < 100  # coalesced: far fewer hops to the UI than lines
        await pilot.pause()
        view = pane.view
        assert view.follow and view.scroll_y == view.max_scroll_y
        rows = view.scrollable_content_region.height
        assert "@STEP 240,4999," in view.render_line(rows - 2).text
        assert "done: the move has finished" in view.render_line(rows - 1).text
        view.focus()
        await pilot.press("home")  # to the oldest line: all 10,000 are there
        assert view.scroll_y == 0 and "@STEP 240,0,0," in view.render_line(0).text
        assert "line 1, 12:00:00.000 → @STEP 240,0,0" in str(
            pane.query_one("#serial-info").render()
        )
        pane.hear(RX, b"1\r", NOON + 6000)  # a new line does not pull the view away
        await until(pilot, lambda: len(pane.console) == 10_001)
        assert view.scroll_y == 0 and not view.follow
        await pilot.press("end")
        await pilot.pause()
        assert view.follow and view.scroll_y == view.max_scroll_y


async def test_completion_history_views_find_and_help():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_serial(pilot, app)
        inp = pane.command_input
        inp.value = "@re"
        await pilot.press("tab")
        assert inp.value == "@READ"
        await pilot.press("tab")
        assert inp.value == "@RESET"  # Tab again: the next match
        inp.value = "qd"
        await pilot.press("tab")
        assert inp.value == "@QDUMP"
        await send_and_wait(pilot, pane, "@QDUMP")
        await send_and_wait(pilot, pane, "@READ", 2)
        await pilot.press("up")
        assert inp.value == "@READ"
        await pilot.press("up")
        assert inp.value == "@QDUMP"
        await pilot.press("ctrl+t")
        view = pane.view
        shown = [view.render_line(y).text for y in range(view.scrollable_content_region.height)]
        assert view.mode == RAW and any("@READ\\r" in row for row in shown)
        await pilot.press("ctrl+t")
        assert view.mode == HEX
        await pilot.press("ctrl+t", "ctrl+f")
        assert pane.find_input.has_focus
        pane.find_input.value = "qdump"  # found as it is typed
        await pilot.pause()
        assert pane.console[pane.console.index_of(view.cursor)].data == b"@QDUMP\r"
        await pilot.press("ctrl+f")
        assert inp.has_focus and not pane.find_input.display
        await pilot.press("ctrl+f", "escape")  # Esc stops the arm and closes the find bar
        assert inp.has_focus and not pane.find_input.display
        assert "STOPPED" in app.session.message.text
        inp.value = "@QWRI"
        await pilot.press("escape")  # ... or drops a half-typed line
        assert inp.value == ""
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        rows = {what for _, section in app.screen.rows() for _, what in section}
        for b in SerialPane.BINDINGS:
            assert b.tooltip in rows


async def test_choose_the_arm_on_a_chain():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_serial(pilot, app)
        app.controller.server.arm.symbol = "B"  # the second arm on the chain answers B
        await pilot.press("ctrl+n")
        assert isinstance(app.screen, PromptScreen)
        app.screen.query_one("#prompt-value").value = "5"
        await pilot.press("enter")  # refused: not a symbol
        assert "command symbol" in str(app.screen.query_one("#prompt-error").render())
        app.screen.query_one("#prompt-value").value = "B"
        await pilot.press("enter")
        await until(pilot, lambda: lines(pane, NOTE)[-1].note_text == "the arm B answers")
        assert lines(pane, TX)[-1].data == b"BREAD\r" and pane.symbol == "B"


async def test_after_arm_b_the_log_reads_every_line_for_arm_b():
    """The README's own example: @ARM B, then every line starts with B and is still decoded."""
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_serial(pilot, app)
        arm = app.controller.server.arm
        await send_and_wait(pilot, pane, "@ARM B")
        assert arm.symbol == "B" and pane.symbol == "B"
        reply = await send_and_wait(pilot, pane, "READ", 2)  # the symbol in use goes in front
        assert lines(pane, TX)[-1].data == b"BREAD\r"
        assert lines(pane, TX)[-1].meaning == "read the six step counters"
        assert reply[-1].meaning.startswith("trunk 0.0°, shoulder 0.0°")
        target = steps_from_joints(app.profile, (10, 0, 0, 0, 0), 0)
        step = await send_and_wait(pilot, pane, "BSTEP 240," + ",".join(map(str, target)), 3)
        assert arm.counters == target and step[-1].meaning == "done: the move has finished"
        sent = [e for e in lines(pane, TX) if e.data.startswith(b"BSTEP")]
        assert sent and sent[-1].meaning.startswith("move by trunk +10.0°")
        assert not [e for e in lines(pane, TX) if "not a command" in (e.meaning or "")]


# --- snapshots ---------------------------------------------------------------------------------


def fill(pane):
    """A fixed conversation (times fixed, so the snapshot never changes)."""
    feed = pane.console.feed
    feed(TX, b"@READ\r", NOON)
    feed(RX, b"1\r196,-589,-346,-128,-128,-346,0\r", NOON + 0.012)
    feed(TX, b"@STEP 240,100,0,0,0,0,0\r", NOON + 1.5)
    feed(RX, b"1\r", NOON + 1.71)
    feed(TX, b"@CLOSE\r", NOON + 3)
    feed(RX, b"0\r", NOON + 3.4)
    feed(TX, b"@QDUMP\r", NOON + 5)
    feed(RX, b"1\r1,16641,0,0,0,0,0,0\r", NOON + 5.05)
    pane.console.note(
        "refused @STEP 240,0,687,404,149,149,404: the move: the fingers would go 67 mm below "
        "the table. Nothing was sent.",
        "error",
        NOON + 7,
    )
    feed(TX, b"@READ\r", NOON + 9)
    feed(RX, b"\xd5\xe4\r", NOON + 9.02)
    pane._lines_added()


@pytest.mark.parametrize("size", [(80, 24), (120, 40)])
def test_snapshot(snap_compare, size):
    app = TmTuiApp(connect=False)

    async def setup(pilot):
        await pilot.press("f5")
        pane = app.query_one(SerialPane)
        pane.command_input.cursor_blink = False
        fill(pane)
        pane.command_input.value = "@ST"
        await pilot.pause()

    assert snap_compare(app, terminal_size=size, run_before=setup)


async def test_ascii_mode_draws_the_log_in_plain_ascii():
    app = TmTuiApp(connect=False, ascii=True)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f5")
        pane = app.query_one(SerialPane)
        fill(pane)
        await pilot.pause()
        view = pane.view
        view.scroll_to(y=0, animate=False, immediate=True)
        rows = [view.render_line(y).text for y in range(view.scrollable_content_region.height)]
        assert any("-> @READ" in r for r in rows) and any("10.0 deg" in r for r in rows)
        status = str(pane.query_one("#serial-status").render())
        info = str(pane.query_one("#serial-info").render())
        assert all(ord(ch) < 128 for ch in "".join(rows) + status + info)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may open any device")
async def test_a_port_one_may_not_open_says_what_to_do():
    app = TmTuiApp(speedup=SPEEDUP)
    with start_virtual_arm(speedup=SPEEDUP) as other:
        os.chmod(other.port, 0)
        async with app.run_test(size=(80, 24)) as pilot:
            pane = await open_serial(pilot, app)
            pane.connect_to(PortChoice(other.port, LineSettings()))
            await until(pilot, lambda: app.session.connection.state is ArmState.ERROR)
            assert "no permission to open" in lines(pane, NOTE)[-1].note_text
            assert "dialout" in lines(pane, NOTE)[-1].note_text


async def test_at_80_columns_the_empty_command_line_shows_how_to_send_whole():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f5")
        await pilot.pause()
        shown = [strip.text for strip in app.screen._compositor.render_strips()]
        hint = [line for line in shown if "type a command" in line]
        assert hint and "Enter sends" in hint[0] and "Up/Down history" in hint[0]


async def test_reset_away_from_home_asks_first_and_logs_the_answer(tmp_path):
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_serial(pilot, app)
        pane.start_log_file(str(tmp_path / "serial.log"))
        arm = app.controller.server.arm
        away = steps_from_joints(app.profile, (20, 30, -60, 0, 0), 10)
        arm.counters = away
        for answer in ("no", "yes"):
            pane.command_input.value = "@RESET"
            await pilot.press("enter")
            await until(pilot, lambda: isinstance(app.screen, ConfirmOverrideScreen), what="ask")
            assert arm.counters == away and b"@RESET\r" not in app.controller.server.history
            reason = str(app.screen.query_one("#override-reason").render())
            assert "the arm is not at home" in reason and "zeroes the counters here" in reason
            app.screen.query_one("#override-answer").value = answer
            await pilot.press("enter")
            await until(pilot, lambda: not isinstance(app.screen, ConfirmOverrideScreen))
            if answer == "no":
                assert "override of @RESET cancelled" in lines(pane, NOTE)[-1].note_text
                await pilot.pause(0.05)
                assert arm.counters == away  # a refusal sends nothing
        await until(pilot, lambda: arm.counters == (0,) * 6, what="the confirmed reset")
        await until(pilot, lambda: not pane.controller.lane.busy, what="the reset done")
        logged = (tmp_path / "serial.log").read_text(encoding="utf-8")
        assert "override of @RESET cancelled; nothing was sent" in logged
        assert "\tOVERRIDE\tOVERRIDE confirmed by the user: sending @RESET" in logged
        assert logged.count("\tTX\t@RESET\\r") == 1
