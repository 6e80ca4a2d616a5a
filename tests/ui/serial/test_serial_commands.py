"""Hand-typed commands against the virtual arm over a real pty: each of the ten carried out, moves
checked from the counters read first, a refused move never on the wire, and an override sent only
while the check still fails exactly as the user was shown."""

import pytest

from tests.ui.serial_helpers import SPEEDUP, Wire, checked_ops, into_the_table
from tm_tui.core.arm import default_profile
from tm_tui.core.steps import steps_from_joints
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.commands import QWriteRecord, parse_command
from tm_tui.protocol.errors import ArmStatusError, CommandError
from tm_tui.protocol.link import Link
from tm_tui.ui.serial.commands import (
    Blocked,
    Done,
    StaleCheckError,
    execute,
    execute_override,
)


@pytest.fixture
def profile():
    return default_profile()


@pytest.fixture
def server(profile):
    with start_virtual_arm(profile, speedup=SPEEDUP, object_width_mm=20) as srv:
        yield srv


@pytest.fixture
def wire():
    return Wire()


@pytest.fixture
def ops(server, wire, profile):
    with Link.open(server.port, listener=wire) as link:
        yield checked_ops(link, profile)


def typed(text):
    return parse_command(text, "@")


def test_a_safe_step_reads_the_counters_first_then_moves(ops, server, wire):
    server.arm.counters = (100, 0, 0, 0, 0, 0)
    out = execute(ops, typed("@STEP 240,200,0,0,0,0,0"))
    assert isinstance(out, Done) and out.position.steps == (300, 0, 0, 0, 0, 0)
    assert wire.sent() == [b"@READ\r", b"@STEP 240,200,0,0,0,0,0\r"]
    assert server.arm.counters == (300, 0, 0, 0, 0, 0)
    assert out.position.q_deg[0] == pytest.approx(300 / 19.64, abs=0.01)


def test_an_unsafe_step_is_blocked_and_never_sent_then_overridden(ops, server, wire, profile):
    rel = into_the_table(profile)
    line = typed("@STEP 240," + ",".join(map(str, rel)))
    out = execute(ops, line)
    assert isinstance(out, Blocked) and out.kind == "collision" and out.overridable
    assert "table" in out.reason and out.start == (0,) * 6 and out.target == rel
    assert wire.sent() == [b"@READ\r"] and server.arm.counters == (0,) * 6
    wire.clear()
    done = execute_override(ops, out)
    assert done.overridden and done.position.steps == rel
    assert wire.sent() == [b"@READ\r", line.encode()]  # the counters read again, then the line
    assert server.arm.counters == rel


def test_an_override_after_the_arm_moved_is_not_sent(ops, server, wire, profile):
    out = execute(ops, typed("@STEP 240," + ",".join(map(str, into_the_table(profile)))))
    server.arm.counters = (50, 0, 0, 0, 0, 0)  # the pendant moved it meanwhile
    wire.clear()
    with pytest.raises(StaleCheckError, match="the arm has moved since .* nothing was sent"):
        execute_override(ops, out)
    assert wire.sent() == [b"@READ\r"] and server.arm.counters == (50, 0, 0, 0, 0, 0)


def test_an_override_is_not_sent_once_another_arm_on_the_chain_is_chosen(
    ops, server, wire, profile
):
    out = execute(ops, typed("@STEP 240," + ",".join(map(str, into_the_table(profile)))))
    ops.symbol = "B"  # the user picked arm B (Ctrl+N) while the confirmation was open
    wire.clear()
    with pytest.raises(CommandError, match="for the arm answering '@'"):
        execute_override(ops, out)
    assert wire.sent() == [] and server.arm.counters == (0,) * 6


def test_a_counter_overflow_cannot_be_overridden(ops, server):
    server.arm.counters = (32000, 0, 0, 0, 0, 0)
    out = execute(ops, typed("@STEP 240,1000,0,0,0,0,0"))
    assert isinstance(out, Blocked) and not out.overridable
    with pytest.raises(CommandError, match="cannot be overridden"):
        execute_override(ops, out)
    assert server.arm.counters == (32000, 0, 0, 0, 0, 0)


def test_typed_speed_outside_the_profile_is_refused_not_clamped(ops, wire):
    with pytest.raises(CommandError, match="speed 250 is outside .* 0..240"):
        execute(ops, typed("@STEP 250,10,0,0,0,0,0"))
    assert wire.sent() == []


def test_a_line_for_another_arm_on_the_chain_is_refused(ops, wire):
    with pytest.raises(CommandError, match="for the arm answering '#'"):
        execute(ops, typed("#READ"))
    assert wire.sent() == []


def test_run_checks_every_stored_step_and_can_be_overridden(ops, server, wire, profile):
    safe = steps_from_joints(profile, (20, 30, -60, 0, 0), 10)
    table = steps_from_joints(profile, (0, -35, 0, 0, 0), 0)
    server.arm.load_memory([QWriteRecord(1, 240, safe), QWriteRecord(2, 240, table)])
    out = execute(ops, typed("@RUN"))
    assert isinstance(out, Blocked) and out.move == "stored step 2" and "table" in out.reason
    assert b"@RUN\r" not in wire.sent() and server.arm.counters == (0,) * 6
    done = execute_override(ops, out)
    assert done.overridden and server.arm.counters == table
    assert wire.sent()[-4:] == [b"@READ\r", b"@QDUMP\r", b"@QDUMP\r", b"@RUN\r"]


def test_run_of_a_safe_program_and_close(ops, server, profile):
    target = steps_from_joints(profile, (10, 40, -70, 0, 0), 40)
    server.arm.load_memory([QWriteRecord(1, 240, target)])
    out = execute(ops, typed("@RUN"))
    assert isinstance(out, Done) and out.position.steps == target
    closed = execute(ops, typed("@CLOSE"))
    assert isinstance(closed, Done)  # closes on the 20 mm object between the fingers
    assert closed.position.grip_mm == pytest.approx(20, abs=0.1)
    assert profile.grip.min_mm < closed.position.grip_mm


def test_the_commands_that_do_not_move(ops, server, wire):
    server.arm.counters = (5, 6, 7, 8, 9, 10)
    assert execute(ops, typed("read")).position.steps == (5, 6, 7, 8, 9, 10)
    execute(ops, typed("@QWRITE 1,3841,0,0,0,0,0,0"))
    dump = execute(ops, typed("@QDUMP"))
    assert [r.words() for r in dump.program] == [(1, 3841, 0, 0, 0, 0, 0, 0)]
    execute(ops, typed("@DELAY 2"))
    assert server.arm.char_delay == 2 and ops.char_delay_ms == 2
    execute(ops, typed("@SET"))
    assert server.arm.pendant_mode
    reset = execute_override(ops, execute(ops, typed("@RESET")))  # away from home: confirmed
    assert server.arm.counters == (0,) * 6 and reset.position.steps == (0,) * 6
    execute(ops, typed("@ARM #"))
    assert server.arm.symbol == "#" and ops.symbol == "#"
    assert execute(ops, typed("#READ")).position.steps == (0,) * 6
    assert wire.sent()[-2:] == [b"@ARM #\r", b"#READ\r"]


def test_a_refused_status_is_an_error_with_the_digit(ops, server):
    # a @QWRITE with a gap in the step numbers: the arm answers 2
    with pytest.raises(ArmStatusError) as info:
        execute(ops, typed("@QWRITE 5,3841,0,0,0,0,0,0"))
    assert info.value.status == 2 and server.arm.memory == []


def test_a_typed_qwrite_of_an_unsafe_step_is_blocked_then_overridden(ops, server, wire, profile):
    # MODE+RUN on the pendant plays what is stored without tm-tui: a hand-typed step into the
    # table is refused like the move it stores, and written only after the override
    table = steps_from_joints(profile, (0, -35, 0, 0, 0), 0)
    line = typed("@QWRITE " + ",".join(map(str, QWriteRecord(1, 240, table).words())))
    out = execute(ops, line)
    assert isinstance(out, Blocked) and out.move == "stored step 1" and "table" in out.reason
    assert not any(x.startswith(b"@QWRITE") for x in wire.sent()) and server.arm.memory == []
    done = execute_override(ops, out)
    assert done.overridden and [r.positions for r in server.arm.memory] == [table]
    assert wire.sent()[-1] == line.encode()


def test_a_typed_qwrite_faster_than_the_usable_range_is_refused(ops, server, wire, profile):
    fast = profile.speed.max + 10
    words = QWriteRecord(1, fast, (0,) * 6).words()
    with pytest.raises(CommandError, match=f"speed {fast} is outside"):
        execute(ops, typed("@QWRITE " + ",".join(map(str, words))))
    assert wire.sent() == [] and server.arm.memory == []


def test_reset_away_from_home_sends_nothing_until_confirmed(ops, server, wire, profile):
    # zeroing here would make every later check take this pose for home
    away = steps_from_joints(profile, (20, 30, -60, 0, 0), 10)
    server.arm.counters = away
    out = execute(ops, typed("@RESET"))
    assert isinstance(out, Blocked) and out.kind == "reset" and out.start == away
    assert "zeroes the counters here and cuts motor current" in out.reason
    assert "every later check will take this pose as home" in out.reason
    assert wire.sent() == [b"@READ\r"] and server.arm.counters == away
    wire.clear()
    done = execute_override(ops, out)  # the user typed yes
    assert done.overridden and done.position.steps == (0,) * 6
    assert wire.sent() == [b"@READ\r", b"@RESET\r"] and server.arm.counters == (0,) * 6


def test_reset_at_home_goes_straight_out(ops, server, wire):
    out = execute(ops, typed("@RESET"))
    assert isinstance(out, Done) and not out.overridden
    assert wire.sent() == [b"@READ\r", b"@RESET\r"]


def test_a_confirmed_reset_after_the_arm_moved_is_not_sent(ops, server, wire):
    server.arm.counters = (300, 0, 0, 0, 0, 0)
    out = execute(ops, typed("@RESET"))
    server.arm.counters = (500, 0, 0, 0, 0, 0)  # the pendant moved it while the dialog was open
    wire.clear()
    with pytest.raises(StaleCheckError, match="the arm has moved since @RESET"):
        execute_override(ops, out)
    assert wire.sent() == [b"@READ\r"] and server.arm.counters == (500, 0, 0, 0, 0, 0)


def test_a_typed_qwrite_with_an_undocumented_opcode_is_held_back(ops, server, wire):
    # opcode 2 is not MOVE: nothing tm-tui knows can check what the arm does with it
    line = typed("@QWRITE 1," + str((255 - 190) << 8 | 2) + ",0,0,0,0,0,0")
    out = execute(ops, line)
    assert isinstance(out, Blocked) and out.kind == "opcode" and out.overridable
    assert "opcode 2 is not MOVE (1)" in out.reason and out.move == "stored step 1"
    assert wire.sent() == [] and server.arm.memory == []
    done = execute_override(ops, out)  # only after the user typed yes
    assert done.overridden and [r.opcode for r in server.arm.memory] == [2]
    assert wire.sent()[-1] == line.encode()
