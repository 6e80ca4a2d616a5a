"""The virtual arm's teach pendant: each key acts on the arm as the real one does, and it shares
the motors safely with the serial side (one move at a time, STOP always heard)."""

import threading

import pytest

from tests.ui.serial_helpers import wait_for
from tm_tui.core.arm import default_profile
from tm_tui.core.steps import joints_from_steps
from tm_tui.emulator import VirtualTeachMover
from tm_tui.emulator.pendant import PendantError, execute, jog_deltas
from tm_tui.emulator.pendant_keys import PendantPad, typed_keys
from tm_tui.protocol.commands import QWriteRecord

P = default_profile()


@pytest.fixture
def arm():
    return VirtualTeachMover(P, speedup=400)


def program(*positions, speed=240):
    return [QWriteRecord(i, speed, p) for i, p in enumerate(positions, 1)]


def start_host_move(arm, line: bytes) -> list[bytes]:
    """The host's command on its own thread (as the server runs it); its reply lands in the list."""
    reply: list[bytes] = []
    threading.Thread(target=lambda: reply.append(arm.command(line)), daemon=True).start()
    wait_for(lambda: arm.moving, what="the host's move to start")
    return reply


def test_clear_empties_the_memory_and_zero_zeroes_the_counters(arm):
    arm.load_memory(program((1,) * 6, (2,) * 6))
    arm.counters = (5, -6, 7, -8, 9, -10)
    assert execute(arm.pendant, "clear") == "ok program memory cleared (2 steps were stored)"
    assert arm.command(b"@QDUMP\r") == b"1\r"
    assert execute(arm.pendant, "zero").startswith("ok counters zeroed")
    assert arm.command(b"@READ\r") == b"1\r0,0,0,0,0,0,0\r"


@pytest.mark.parametrize("joint", [1, 2, 3, 4, 5, 6])
def test_a_jog_moves_one_joint_the_way_the_model_counts_positive(arm, joint):
    before_q, before_g = joints_from_steps(P, arm.counters)
    assert execute(arm.pendant, f"jog {joint} 200").startswith("ok jogged")
    q, g = joints_from_steps(P, arm.counters)
    if joint == 6:
        assert g > before_g and q == before_q  # the grip opens, nothing else moves
        return
    assert q[joint - 1] > before_q[joint - 1]
    # the cables: the links after it keep their angle to the ground, and the grip its opening
    absolute = [sum(q[1 : i + 1]) for i in range(1, 4)]
    assert all(a == pytest.approx(0, abs=1e-9) for a in absolute[joint - 1 :] if joint in (2, 3))
    assert g == pytest.approx(before_g)


def test_jog_refuses_what_would_overflow_a_counter_and_moves_nothing(arm):
    arm.counters = (32700, 0, 0, 0, 0, 0)
    assert execute(arm.pendant, "jog 1 100").startswith("error: jog trunk +100 half-steps")
    assert arm.counters == (32700, 0, 0, 0, 0, 0)


@pytest.mark.parametrize(
    "line",
    ["", "hello", "jog", "jog 1", "jog 9 10", "jog 1 ten", "jog 1 0", "clear now", "run 2"],
)
def test_a_bad_command_gets_one_error_line_and_changes_nothing(arm, line):
    arm.load_memory(program((3,) * 6))
    arm.counters = (1, 2, 3, 4, 5, 6)
    reply = execute(arm.pendant, line)
    assert reply.startswith("error: ") and "\n" not in reply
    assert arm.counters == (1, 2, 3, 4, 5, 6) and len(arm.memory) == 1 and not arm.moving


def test_run_loops_the_program_until_stop(arm):
    arm.load_memory(program((400, 0, 0, 0, 0, 0), (0, 400, 0, 0, 0, 0)))
    assert execute(arm.pendant, "run").startswith("ok running the stored program (2 steps)")
    wait_for(lambda: arm.pendant.passes >= 3, what="three passes of MODE+RUN")
    assert execute(arm.pendant, "stop").startswith("ok stopped")
    passes, moves = arm.pendant.passes, arm.moves
    assert not arm.pendant.busy and not arm.moving
    assert arm.command(b"@STEP 240,1,0,0,0,0,0\r") == b"1\r"  # the host has the arm again
    assert arm.pendant.passes == passes and arm.moves == moves + 1


def test_run_with_an_empty_memory_is_refused(arm):
    assert execute(arm.pendant, "run") == "error: the program memory is empty: nothing to run"
    assert not arm.pendant.busy


def test_stop_ends_the_hosts_move_which_answers_not_done():
    arm = VirtualTeachMover(P, speedup=1.0)
    reply = start_host_move(arm, b"@STEP 240,2000,0,0,0,0,0\r")  # 4 s
    assert execute(arm.pendant, "stop").startswith("ok stopped")
    wait_for(lambda: reply, what="the @STEP reply")
    assert reply == [b"0\r"] and arm.counters[0] < 2000  # it stopped where it was


def test_pendant_keys_wait_for_the_hosts_move_to_end():
    arm = VirtualTeachMover(P, speedup=1.0)
    arm.load_memory(program((1,) * 6))
    reply = start_host_move(arm, b"@STEP 240,2000,0,0,0,0,0\r")
    for line in ("jog 2 100", "zero", "clear", "run"):
        assert execute(arm.pendant, line).endswith("the arm is moving; press STOP first"), line
    arm.pendant_stop()
    wait_for(lambda: reply, what="the @STEP reply")
    stopped_at = arm.counters
    assert stopped_at[1:] == (0,) * 5 and len(arm.memory) == 1  # nothing of those happened


def test_the_host_cannot_move_the_arm_while_the_pendant_does():
    arm = VirtualTeachMover(P, speedup=1.0)
    arm.load_memory(program((2000, 0, 0, 0, 0, 0), (0, 0, 0, 0, 0, 0)))
    arm.pendant.run()
    wait_for(lambda: arm.moving, what="MODE+RUN to move")
    for line in (
        b"@STEP 240,0,100,0,0,0,0\r",
        b"@CLOSE\r",
        b"@RUN\r",
        b"@RESET\r",
        b"@QWRITE 2,3841,0,0,0,0,0,0\r",
    ):
        assert arm.command(line) == b"2\r", line
    # what the host may still do: read where the arm is, at this instant, and the memory
    first = arm.command(b"@READ\r")
    wait_for(lambda: arm.command(b"@READ\r") != first, what="the counters to change")
    assert arm.command(b"@QDUMP\r").count(b"\r") == 3
    arm.pendant.stop()
    assert arm.memory == program((2000, 0, 0, 0, 0, 0), (0, 0, 0, 0, 0, 0))
    assert arm.counters[1:] == (0,) * 5  # the @STEP of the shoulder never moved it


def test_jog_keys_pressed_in_a_row_all_happen_in_order(arm):
    pad = PendantPad(arm.pendant)
    said = [pad.press(ch) for ch in "3++-+"]
    assert not any(s.startswith("error") for s in said), said
    wait_for(lambda: not arm.pendant.busy, what="the jogs to end")
    assert arm.counters == tuple(2 * pad.size * d for d in jog_deltas(3, 1))


def test_the_pad_keys(arm):
    arm.load_memory(program((5,) * 6))
    pad = PendantPad(arm.pendant)
    assert pad.press("q") is None  # not a pendant key
    assert pad.press("]") == "jog size 200 half-steps"
    assert pad.press("5").startswith("jog keys act on the roll")
    pad.press("+")
    wait_for(lambda: not arm.pendant.busy, what="the jog")
    assert arm.counters == jog_deltas(5, 200)
    assert pad.press("z").startswith("counters zeroed") and arm.counters == (0,) * 6
    assert pad.press("c").startswith("program memory cleared") and arm.memory == []
    assert pad.press("r").startswith("error: the program memory is empty")


def test_jog_deltas_name_the_joint():
    with pytest.raises(PendantError, match="the joints are 1-6"):
        jog_deltas(0, 1)


def test_power_off_ends_the_run_loop(arm):
    arm.load_memory(program((300,) * 6, (0,) * 6))
    arm.pendant.run()
    wait_for(lambda: arm.pendant.passes >= 1, what="a pass")
    arm.abort()
    wait_for(lambda: not arm.pendant.busy, what="the loop to end")


def test_arrow_and_function_keys_are_not_pendant_keys():
    # an arrow sends ESC [ A: the "[" in it must not shrink the jogs
    assert typed_keys("3\x1b[A+\x1bOP\x1b[15~-") == "3+-"
