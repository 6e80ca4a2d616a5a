"""The virtual TeachMover's logic, without any port: exact reply bytes, tolerance, refusals."""

import threading

import pytest

from tm_tui.core.arm import default_profile
from tm_tui.emulator import VirtualTeachMover
from tm_tui.protocol.commands import QWriteRecord

P = default_profile()


@pytest.fixture
def arm():
    return VirtualTeachMover(P, realtime=False)


def test_reply_bytes_of_every_command(arm):
    assert arm.command(b"@STEP 240,100,-50,20,0,0,20\r") == b"1\r"
    assert arm.command(b"@READ\r") == b"1\r100,-50,20,0,0,20,0\r"
    assert arm.command(b"@CLOSE\r") == b"0\r"  # nothing between the fingers
    assert arm.command(b"@SET\r") == b"1\r"
    assert arm.command(b"@QWRITE 1,3841,0,0,0,0,0,0\r") == b"1\r"
    assert arm.command(b"@QWRITE 2,8449,30660,54644,65365,65024,65280,65280\r") == b"1\r"
    assert arm.command(b"@QDUMP\r") == (
        b"1\r1,3841,0,0,0,0,0,0\r2,8449,30660,54644,65365,65024,65280,65280\r"
    )
    assert arm.command(b"@RUN\r") == b"1\r"
    assert arm.counters == (196, -393, 116, -43, 85, -1)  # step 2, absolute
    assert arm.command(b"@RESET\r") == b"1\r"
    assert arm.counters == (0,) * 6 and not arm.motors_on
    assert arm.command(b"@DELAY 3\r") == b"1\r" and arm.char_delay == 3
    assert arm.command(b"@ARM B\r") == b"1\r" and arm.symbol == "B"
    assert arm.command(b"BREAD\r") == b"1\r0,0,0,0,0,0,0\r"


def test_read_reports_inputs_and_the_last_pendant_key(arm):
    arm.set_inputs(0x2A)
    arm.press_key(7)
    assert arm.command(b"@READ\r") == b"1\r0,0,0,0,0,0,1834\r"  # 256 * 7 + 42


@pytest.mark.parametrize(
    "line",
    [
        b"@STEP 240, 10, 0, 0, 0, 0, 0\r",  # comma-space (MATLAB and C clients)
        b"@STEP 240,10,0,0,0,0,0,\r",  # trailing comma
        b"@STEP 240,10,0,0,0,0,0\n\r",  # LF before the CR
        b"@STEP  240 , 10 ,0,0,0,0,0 \r",  # extra spaces
        b"  @STEP 240,10,0,0,0,0,0\r",  # leading spaces
        b"\n@STEP 240,10,0,0,0,0,0\r",  # the LF of a CRLF before
        b"@STEP 240,10,0,0,0,0,0,0\r",  # the 8th (output) field
        b"@STEP240,10,0,0,0,0,0\r",
    ],
)
def test_tolerant_of_what_client_programs_send(arm, line):
    assert arm.command(line) == b"1\r"
    assert arm.counters == (10, 0, 0, 0, 0, 0)


@pytest.mark.parametrize("line", [b"@READ \r", b"@RESET, 0\r", b"@CLOSE, 0\r", b"@QDUMP\n\r"])
def test_tolerant_no_argument_forms(arm, line):
    assert arm.command(line)[:2] in (b"1\r", b"0\r")


@pytest.mark.parametrize(
    "line",
    [
        b"@STEP 240,1.5,0,0,0,0,0\r",  # decimals: the real arm misbehaves, we refuse
        b"@STEP 240,10,0,0,0,0\r",  # six fields
        b"@STEP 240,10,0,0,0,0,0,0,0\r",  # nine
        b"@STEP 300,10,0,0,0,0,0\r",  # speed beyond a byte
        b"@STEP 240,40000,0,0,0,0,0\r",  # beyond 16 bits
        b"@STEP 240,10,,0,0,0,0\r",
        b"@STEP 240,10,0,0,0,0,0,99\r",  # output bits are 5
        b"@STEP x\r",
        b"@step 240,10,0,0,0,0,0\r",  # lower case is not a command
        b"@JUMP\r",
        b"@\r",
        b"@READ 1.0\r",
        b"@QWRITE 1,2,3\r",
        b"@QWRITE 1,3841,0,0,0,0,0,70000\r",
        b"@ARM\r",
        b"@ARM AB\r",
        b"@ARM 5\r",
        b"@DELAY\r",
        b"@DELAY 256\r",
    ],
)
def test_malformed_lines_get_status_2_and_nothing_moves(arm, line):
    arm.counters = (1, 2, 3, 4, 5, 6)
    assert arm.command(line) == b"2\r"
    assert arm.counters == (1, 2, 3, 4, 5, 6) and arm.moves == 0 and arm.memory == []
    assert arm.symbol == "@"


def test_a_move_that_would_wrap_a_counter_is_refused(arm):
    arm.counters = (32000, 0, 0, 0, 0, 0)
    assert arm.command(b"@STEP 240,1000,0,0,0,0,0\r") == b"2\r"
    assert arm.counters == (32000, 0, 0, 0, 0, 0)


def test_other_arms_commands_and_empty_lines_are_ignored(arm):
    assert arm.command(b"ASTEP 240,10,0,0,0,0,0\r") is None  # daisy chain: not ours
    assert arm.command(b"\r") is None and arm.command(b"\n\r") is None
    assert arm.counters == (0,) * 6
    arm.command(b"@ARM A\r")
    assert arm.command(b"@READ\r") is None and arm.command(b"AREAD\r") is not None


def test_program_memory_rules(arm):
    rec = QWriteRecord(1, 240, (1, 2, 3, 4, 5, 6))
    assert arm.command(QWriteRecord(2, 240, (0,) * 6).encode()) == b"2\r"  # no gap after none
    assert arm.command(rec.encode()) == b"1\r"
    assert arm.command(QWriteRecord(1, 140, (9, 9, 9, 9, 9, 9)).encode()) == b"1\r"  # overwrite
    assert arm.memory == [QWriteRecord(1, 140, (9, 9, 9, 9, 9, 9))]
    for i in range(2, P.program_steps + 1):
        assert arm.command(QWriteRecord(i, 240, (i,) * 6).encode()) == b"1\r"
    full = QWriteRecord(P.program_steps + 1, 240, (0,) * 6).encode()
    assert arm.command(full) == b"2\r" and len(arm.memory) == P.program_steps
    arm.clear_memory()
    assert arm.command(b"@QDUMP\r") == b"1\r" and arm.command(b"@RUN\r") == b"1\r"


def test_close_stops_on_an_object_of_the_configured_width(arm):
    # shoulder 20, elbow -40: the gripper motor moves with the elbow motor; opening 50 mm
    kg = P.grip.steps_per_mm
    arm.counters = (0, -393, 231, 0, 0, 231 + round(50 * kg))
    arm.object_width_mm = 20
    assert arm.command(b"@CLOSE\r") == b"1\r"
    assert arm.counters[5] - arm.counters[2] == round(20 * kg)
    arm.object_width_mm = 30  # wider than the opening now: it is not between the fingers
    assert arm.command(b"@CLOSE\r") == b"0\r"
    assert arm.counters[5] == arm.counters[2]  # fully closed


def test_run_plays_the_stored_program_and_skips_unknown_opcodes(arm):
    arm.load_memory(
        [
            QWriteRecord(1, 240, (100, 0, 0, 0, 0, 0)),
            QWriteRecord(2, 240, (999, 999, 0, 0, 0, 0), opcode=7),
            QWriteRecord(3, 190, (50, -20, 0, 0, 0, 0)),
        ]
    )
    assert arm.command(b"@RUN\r") == b"1\r"
    assert arm.counters == (50, -20, 0, 0, 0, 0) and arm.moves == 2


def test_a_pendant_stop_leaves_the_counters_where_the_move_stopped(arm):
    arm.stop_next_move_at(0.25)
    assert arm.command(b"@STEP 240,400,-200,100,0,0,3\r") == b"0\r"
    assert arm.counters == (100, -50, 25, 0, 0, 1)  # all motors a quarter of the way
    assert arm.command(b"@STEP 240,10,0,0,0,0,0\r") == b"1\r"  # the next move runs
    arm.load_memory([QWriteRecord(i, 240, (i * 100,) * 6) for i in (1, 2, 3)])
    arm.stop_next_move_at(0.5, after_moves=1)
    assert arm.command(b"@RUN\r") == b"0\r"
    assert arm.counters == (150,) * 6  # step 1 done, halfway to step 2, step 3 never


def test_moves_take_the_speed_model_time_and_stop_in_real_time():
    arm = VirtualTeachMover(P, speedup=1.0)
    reply = []
    t = threading.Thread(target=lambda: reply.append(arm.command(b"@STEP 240,2000,0,0,0,0,0\r")))
    t.start()  # a 4 s move
    while not arm.moving:
        threading.Event().wait(0.001)
    threading.Event().wait(0.05)
    assert reply == []  # no reply while it moves
    arm.pendant_stop()
    t.join(2)
    assert reply == [b"0\r"] and 0 < arm.counters[0] < 2000


def test_interpolated_counters_during_a_move():
    arm = VirtualTeachMover(P, speedup=1.0)
    t = threading.Thread(target=arm.command, args=(b"@STEP 240,2000,-1000,0,0,0,0\r",))
    t.start()
    while not arm.moving:
        threading.Event().wait(0.001)
    threading.Event().wait(0.05)
    now = arm.counters_now()
    arm.pendant_stop()
    t.join(2)
    assert 0 < now[0] < 2000 and -1000 < now[1] < 0 and now[0] == pytest.approx(-2 * now[1], abs=2)
