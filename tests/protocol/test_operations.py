"""Every operation over the real Link and a real pty to the virtual arm."""

import threading

import numpy as np
import pytest

from tm_tui.core.errors import CollisionError, JointLimitError
from tm_tui.core.steps import steps_from_joints
from tm_tui.protocol.commands import QWriteRecord, SpeedClampWarning
from tm_tui.protocol.errors import (
    ArmStatusError,
    LinkDisconnectedError,
    LinkTimeoutError,
    ProgramMemoryError,
    ProtocolError,
)
from tm_tui.protocol.operations import ArmOperations, Timing

from .conftest import SPEEDUP, WP


def random_waypoints(profile, n, seed=3):
    rng = np.random.default_rng(seed)
    return [
        WP(
            tuple(float(rng.uniform(j.min_deg, j.max_deg) * 0.5) for j in profile.joints),
            float(rng.uniform(0, 70)),
            int(rng.choice([140, 190, 240])) if i % 3 else None,
        )
        for i in range(n)
    ]


def test_read_position_turns_counters_into_joints(server, ops, profile):
    target = steps_from_joints(profile, (10, 20, -30, 5, 15), 25.4)
    server.arm.counters = target
    server.arm.set_inputs(0b101)
    server.arm.press_key(3)
    pos = ops.read_position()
    assert pos.steps == target and pos.inputs == 5 and pos.key == 3
    assert pos.q_deg == pytest.approx((10, 20, -30, 5, 15), abs=0.15)
    assert pos.grip_mm == pytest.approx(25.4, abs=0.1)


def test_move_to_reads_first_then_sends_one_relative_step(server, ops, wire, check, profile):
    server.arm.counters = (100, -50, 20, 0, 0, 20)
    pos = ops.move_to((10, 20, -30, 5, 15), 25.4, speed=190)
    target = steps_from_joints(profile, (10, 20, -30, 5, 15), 25.4)
    rel = ",".join(str(t - c) for t, c in zip(target, (100, -50, 20, 0, 0, 20), strict=True))
    assert wire.sent() == [b"@READ\r", f"@STEP 190,{rel}\r".encode()]
    assert server.arm.counters == target == pos.steps
    assert check.moves == [((100, -50, 20, 0, 0, 20), target)]


def test_a_refused_move_sends_nothing(ops, wire, check, server):
    check.refuse = CollisionError("the forearm would hit the base")
    with pytest.raises(CollisionError, match="hit the base") as info:
        ops.move_to((0, -30, -100, 0, 0), 10)
    assert "nothing was sent" in " ".join(info.value.__notes__)
    assert wire.sent() == [b"@READ\r"]  # the position was read; no @STEP left the host
    assert server.arm.counters == (0,) * 6 and server.arm.moves == 0


def test_a_target_outside_the_joint_ranges_is_refused_before_anything(ops, wire):
    with pytest.raises(JointLimitError, match="shoulder would be 150.00 deg"):
        ops.move_to((0, 150, 0, 0, 0), 0)
    assert wire.sent() == []


def test_speed_outside_the_range_is_clamped_with_a_warning(ops, wire, link, profile):
    with pytest.warns(SpeedClampWarning, match="speed 250 .* using 240"):
        ops.move_to((5, 0, 0, 0, 0), 0, speed=250)
    assert wire.sent()[-1].startswith(b"@STEP 240,")
    said = []
    quiet = ArmOperations(link, profile, lambda a, b, **_: None, on_warning=said.append)
    quiet.move_to((0, 0, 0, 0, 0), 0, speed=-3)
    assert "using 0" in said[0] and wire.sent()[-1].startswith(b"@STEP 0,")


def test_20_waypoint_sequence_ends_exactly_on_the_last_target(server, ops, wire, check, profile):
    wps = random_waypoints(profile, 20)
    server.arm.counters = (30, -20, 10, 5, -5, 40)  # not at home: the sequence homes first
    done = []
    result = ops.run_sequence(wps, speed=190, progress=lambda d, t: done.append((d, t)))
    last = steps_from_joints(profile, wps[-1].q_deg, wps[-1].grip_mm)
    assert server.arm.counters == last == result.position.steps
    assert ops.read_position().steps == last
    assert result.moves_done == result.moves_total == 21 and not result.cancelled
    assert done == [(i, 21) for i in range(1, 22)]
    steps = wire.sent()[1:-1]  # after the first @READ, before the last
    assert len(steps) == 21 and all(s.startswith(b"@STEP ") for s in steps)
    assert steps[0].startswith(b"@STEP 190,-30,20,-10,-5,5,-40\r")  # home first
    assert steps[3].startswith(f"@STEP {wps[2].speed or 190},".encode())
    # Every move was checked, in order, before the first was sent.
    assert check.moves[0] == ((30, -20, 10, 5, -5, 40), (0,) * 6)
    assert check.moves[-1][1] == last and len(check.moves) == 21


def test_a_refused_waypoint_refuses_the_whole_sequence(ops, wire, check, profile):
    check.refuse, check.refuse_at = CollisionError("the gripper would hit the table"), 4
    with pytest.raises(CollisionError) as info:
        ops.run_sequence(random_waypoints(profile, 6))
    assert info.value.move == "the move to waypoint 4"
    assert wire.sent() == [b"@READ\r"]


def test_cancel_between_moves(server, ops, profile):
    cancel = threading.Event()
    wps = random_waypoints(profile, 8)

    def progress(done, total):
        if done == 3:
            cancel.set()

    result = ops.run_sequence(wps, progress=progress, cancel=cancel)
    assert result.cancelled and result.moves_done == 3
    expected = steps_from_joints(profile, wps[1].q_deg, wps[1].grip_mm)
    assert server.arm.counters == expected == result.position.steps


def test_download_then_qdump_verify(server, ops, wire, profile):
    wps = random_waypoints(profile, 20)
    seen = []
    report = ops.download(wps, speed=240, progress=lambda d, t: seen.append(d))
    assert report.ok, report.differences
    assert seen == list(range(1, 21))
    expected = [
        QWriteRecord(i, w.speed or 240, steps_from_joints(profile, w.q_deg, w.grip_mm))
        for i, w in enumerate(wps, 1)
    ]
    assert server.arm.memory == expected == report.readback == report.written
    sent = wire.sent()
    assert [s.split(b" ")[0].rstrip(b"\r") for s in sent] == [b"@QWRITE"] * 20 + [b"@QDUMP"]
    assert sent[0] == expected[0].encode()
    assert server.arm.counters == (0,) * 6  # a download does not move the arm
    assert report.bytes_sent == sum(map(len, sent)) and report.wire_seconds > 0


def test_download_reports_steps_left_from_an_earlier_program(server, ops, profile):
    server.arm.load_memory([QWriteRecord(i, 140, (i, 0, 0, 0, 0, 0)) for i in range(1, 6)])
    report = ops.download(random_waypoints(profile, 3))
    assert not report.ok and len(report.readback) == 5
    assert "2 more steps after yours" in report.differences[0]
    assert "MODE+CLEAR" in report.differences[0]


def test_download_reports_a_step_that_reads_back_differently(server, ops, profile):
    # A firmware that stores the speed byte but not the last position word: simulated by
    # corrupting the memory after each @QWRITE.
    original = server.arm._do_qwrite

    def lossy(rest):
        reply = original(rest)
        mem = server.arm.memory
        r = mem[-1]
        mem[-1] = QWriteRecord(r.step, r.speed, (*r.positions[:5], 0), r.opcode)
        server.arm.load_memory(mem)
        return reply

    server.arm._do_qwrite = lossy
    report = ops.download([WP((0, 0, 0, 0, 0), 25.4)])
    assert report.differences == [
        "step 1: positions written [0, 0, 0, 0, 0, 371], read back [0, 0, 0, 0, 0, 0]"
    ]


def test_a_program_over_capacity_is_refused_before_anything_is_sent(ops, wire, profile, server):
    wps = random_waypoints(profile, profile.program_steps + 1)
    with pytest.raises(ProgramMemoryError, match="54 steps but this arm's memory holds 53"):
        ops.download(wps)
    assert wire.sent() == [] and server.arm.memory == []


def test_download_checks_the_program_from_home_and_its_loop(ops, check, profile, wire):
    wps = random_waypoints(profile, 3)
    check.refuse, check.refuse_at = CollisionError("loop hits"), 3
    with pytest.raises(CollisionError):
        ops.download(wps)
    assert check.moves[0][0] == (0,) * 6
    assert check.moves[3] == (check.moves[2][1], check.moves[0][1])  # last back to first
    assert wire.sent() == []


def test_run_stored_checks_every_stored_move_then_runs(server, ops, check, profile, wire):
    wps = random_waypoints(profile, 4)
    ops.download(wps)
    wire.clear()
    check.moves.clear()
    pos = ops.run_stored()
    last = steps_from_joints(profile, wps[-1].q_deg, wps[-1].grip_mm)
    assert server.arm.counters == last == pos.steps
    # the memory is read until two reads agree (a pause inside one cannot hide a step)
    assert wire.sent() == [b"@READ\r", b"@QDUMP\r", b"@QDUMP\r", b"@RUN\r"]
    assert len(check.moves) == 4 and check.moves[0][0] == (0,) * 6


def test_run_stored_refuses_an_unsafe_stored_program(server, ops, check, wire):
    server.arm.load_memory([QWriteRecord(1, 240, (0, 900, 0, 0, 0, 0))])
    check.refuse = CollisionError("stored step 1 goes through the table")
    with pytest.raises(CollisionError):
        ops.run_stored()
    assert b"@RUN\r" not in wire.sent() and server.arm.counters == (0,) * 6


def test_run_stored_with_empty_memory(ops):
    with pytest.raises(ProgramMemoryError, match="empty"):
        ops.run_stored()


def test_close_gripper_on_an_object_and_on_nothing(server, ops, profile, check):
    server.arm.counters = steps_from_joints(profile, (0, 20, -40, 0, 0), 50)
    server.arm.object_width_mm = 20
    got = ops.close_gripper()
    assert got.gripped and got.position.grip_mm == pytest.approx(20, abs=0.1)
    assert check.moves[-1][1][5] == check.moves[-1][1][2]  # checked as a full close
    server.arm.object_width_mm = None
    got = ops.close_gripper()
    assert not got.gripped and got.position.grip_mm == pytest.approx(0, abs=1e-9)


def test_zero_here_symbol_delay_pendant_outputs(server, ops, wire):
    server.arm.counters = (5, 6, 7, 8, 9, 10)
    ops.zero_here()
    assert server.arm.counters == (0,) * 6
    ops.set_symbol("A")
    assert server.arm.symbol == "A"
    assert ops.read_position().steps == (0,) * 6
    ops.set_char_delay(2)
    ops.hand_to_pendant()
    ops.set_outputs(0b10011)
    ops.set_symbol("@")
    assert server.arm.outputs == 19 and server.arm.char_delay == 2 and server.arm.pendant_mode
    assert wire.sent() == [
        b"@RESET\r",
        b"@ARM A\r",
        b"AREAD\r",
        b"ADELAY 2\r",
        b"ASET\r",
        b"ASTEP 240,0,0,0,0,0,0,19\r",
        b"AARM @\r",
    ]


# --- faults: a typed error within the timeout, the sequence stops, nothing more is sent ---------


def fault_ops(link, profile):
    return ArmOperations(
        link, profile, lambda a, b, **_: None, timing=Timing(margin_s=0.2, time_scale=1 / SPEEDUP)
    )


@pytest.mark.parametrize(
    ("inject", "error"),
    [
        (lambda s: s.drop_reply(skip=3), LinkTimeoutError),
        (lambda s: s.delay_reply(1.0, skip=3), LinkTimeoutError),
        (lambda s: s.garble_reply(skip=3), ProtocolError),
        (lambda s: s.garble_reply(skip=3, keep_cr=False), LinkTimeoutError),
        (lambda s: s.disconnect_mid_move(0.5, skip_moves=2), LinkDisconnectedError),
    ],
    ids=["drop", "delay", "garble", "garble-cr", "unplug"],
)
def test_each_fault_stops_the_sequence_with_a_typed_error(
    server, link, wire, profile, inject, error
):
    ops = fault_ops(link, profile)
    inject(server)  # the 4th command (the @READ, home, wp1, then wp2) goes wrong
    with pytest.raises(error) as info:
        ops.run_sequence(random_waypoints(profile, 6))
    assert info.value.moves_done == 2
    assert "the sequence stopped at the move to waypoint 2" in info.value.__notes__[-1]
    assert len(wire.sent()) == 4  # @READ, home, waypoint 1, waypoint 2: nothing after
    if error is LinkTimeoutError:
        assert info.value.timeout < 0.5  # derived from the move (fast here) plus the margin


def test_pendant_stop_mid_move_leaves_counters_part_way(server, link, profile, wire):
    ops = fault_ops(link, profile)
    server.arm.stop_next_move_at(0.5)
    with pytest.raises(ArmStatusError, match="stopped from the teach pendant") as info:
        ops.move_steps((1000, -400, 0, 0, 0, 0))
    assert info.value.status == 0
    assert server.arm.counters == (500, -200, 0, 0, 0, 0)
    assert ops.read_position().steps == (500, -200, 0, 0, 0, 0)


def test_the_move_timeout_grows_with_the_move(ops, profile):
    line = b"@STEP 240,2000,0,0,0,0,0\r"
    short = ops.timeout(line, 2, ops.move_seconds((0,) * 6, (10, 0, 0, 0, 0, 0), 240))
    long = ops.timeout(line, 2, ops.move_seconds((0,) * 6, (2000, 0, 0, 0, 0, 0), 240))
    real = ArmOperations(ops.link, profile, ops.check)  # real-time timing, 1.0 s margin
    t = real.timeout(line, 2, real.move_seconds((0,) * 6, (2000, 0, 0, 0, 0, 0), 240))
    # 2000 half-steps at 500/s = 4 s, x1.5, + wire time (27 bytes at 9600) + 1 s margin
    assert t == pytest.approx(4 * 1.5 + 27 * 10 / 9600 + 1.0, rel=1e-3)
    assert short < long


def test_by_default_every_move_goes_through_the_real_safety_check(server, link, wire, profile):
    """No check given: the profile's collision model guards the wire."""
    ops = ArmOperations(link, profile, timing=Timing(margin_s=0.3, time_scale=1 / SPEEDUP))
    # shoulder down, elbow folded: the hand would go through the table
    with pytest.raises(CollisionError, match="table"):
        ops.move_to((0, -20, -120, -60, 0), 0)
    assert wire.sent() == [b"@READ\r"] and server.arm.counters == (0,) * 6
    safe = ops.move_to((20, 30, -40, -20, 0), 10)
    assert server.arm.counters == safe.steps


def test_only_the_first_move_of_a_sequence_starts_from_the_actual_pose(ops, check, profile):
    ops.run_sequence([WP((10, 20, -30, 0, 0), 0), WP((0, 40, -60, 0, 0), 5)])
    assert check.from_actual == [True, False, False]
    ops.download([WP((10, 20, -30, 0, 0), 0), WP((0, 40, -60, 0, 0), 5)])
    assert check.from_actual[3:] == [False, False, False]


def test_a_char_delay_does_not_hide_steps_left_from_an_earlier_program(server, link, profile):
    # After @DELAY the arm pauses between reply characters: a pause is not the end of @QDUMP,
    # or the read-back passes while MODE+RUN would play the earlier program's unchecked steps.
    timing = Timing(margin_s=0.3, time_scale=1 / SPEEDUP, dump_idle_s=0.01, dump_quiet_s=0.01)
    ops = ArmOperations(link, profile, timing=timing)
    server.arm.load_memory([QWriteRecord(i, 240, (0,) * 6) for i in (1, 2)])
    ops.set_char_delay(15)
    report = ops.download([WP((0.0,) * 5)])
    assert not report.ok and len(report.readback) == 2
    assert "1 more step after yours" in report.differences[0]
    assert [r.step for r in ops.read_program()] == [1, 2]  # the unknown-length read too


def test_run_stored_refuses_a_stored_speed_beyond_the_usable_range(server, ops, profile, wire):
    # a step stored by hand (or by another tool) faster than the motors can follow: they skip
    # steps, and every later check would start from counters that no longer say where it is
    fast = profile.speed.max + 10
    server.arm.load_memory([QWriteRecord(1, fast, steps_from_joints(profile, (10, 0, 0, 0, 0), 0))])
    with pytest.raises(ProgramMemoryError, match=f"stored step 1 .*speed {fast}"):
        ops.run_stored()
    assert b"@RUN\r" not in wire.sent() and server.arm.counters == (0,) * 6


def test_a_pause_inside_the_program_read_back_never_hides_a_stored_step(server, ops, check, wire):
    # A busy adapter (or a loaded machine) pauses inside the @QDUMP reply for longer than the
    # silence that ends it: the steps after the pause must still be read and checked before
    # @RUN, or the arm plays a step through the table that no check saw.
    safe = [QWriteRecord(i, 240, (0,) * 6) for i in (1, 2, 3)]
    through_the_table = QWriteRecord(4, 240, (0, 900, 0, 0, 0, 0))
    server.arm.load_memory([*safe, through_the_table])
    check.refuse, check.refuse_at = CollisionError("stored step 4 goes through the table"), 3
    server.stall_reply(ops.timing.dump_idle_s * 4 + 0.3, after_lines=3, skip=1)  # the @QDUMP
    with pytest.raises(CollisionError):
        ops.run_stored()
    assert check.moves[-1][1] == through_the_table.positions  # the step after the pause
    assert b"@RUN\r" not in wire.sent() and server.arm.counters == (0,) * 6


def test_a_pause_inside_the_read_back_still_lets_a_safe_program_run(server, ops, profile, wire):
    wps = random_waypoints(profile, 4)
    ops.download(wps)
    server.stall_reply(ops.timing.dump_idle_s * 4 + 0.3, after_lines=2, skip=1)
    pos = ops.run_stored()
    last = steps_from_joints(profile, wps[-1].q_deg, wps[-1].grip_mm)
    assert server.arm.counters == pos.steps == last
    assert wire.sent()[-1] == b"@RUN\r"
