"""The exact wire bytes of every command, the @QWRITE record layout, and the strict reply parser."""

import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.errors import StepRangeError
from tm_tui.protocol import commands as c
from tm_tui.protocol.commands import QWriteRecord, ReadReply, SpeedClampWarning
from tm_tui.protocol.errors import CommandError, ProtocolError


@pytest.mark.parametrize(
    ("line", "wire"),
    [
        (c.encode_step(240, (1, 2, 3, 4, 5, 6)), b"@STEP 240,1,2,3,4,5,6\r"),
        (
            c.encode_step(190, (-196, 393, 0, -43, 85, 0), out=5),
            b"@STEP 190,-196,393,0,-43,85,0,5\r",
        ),
        (c.encode_step(140, (0,) * 6, symbol="B"), b"BSTEP 140,0,0,0,0,0,0\r"),
        (c.encode_read(), b"@READ\r"),
        (c.encode_close(), b"@CLOSE\r"),
        (c.encode_set(), b"@SET\r"),
        (c.encode_reset(), b"@RESET\r"),
        (c.encode_qwrite((1, 3841, 0, 0, 0, 0, 0, 0)), b"@QWRITE 1,3841,0,0,0,0,0,0\r"),
        (c.encode_qdump(), b"@QDUMP\r"),
        (c.encode_run(), b"@RUN\r"),
        (c.encode_arm("A"), b"@ARM A\r"),
        (c.encode_arm("@", symbol="A"), b"AARM @\r"),
        (c.encode_delay(20), b"@DELAY 20\r"),
        (c.encode_read("#"), b"#READ\r"),
    ],
)
def test_wire_bytes_of_every_command(line, wire):
    assert line == wire


def test_numpy_integers_are_integers_but_decimals_are_refused():
    line = c.encode_step(np.int64(240), np.array([1, -2, 0, 0, 0, 0]))
    assert line == b"@STEP 240,1,-2,0,0,0,0\r"
    with pytest.raises(CommandError, match="must be an integer, got 1.5.*decimals"):
        c.encode_step(240, (1.5, 0, 0, 0, 0, 0))
    with pytest.raises(CommandError, match="integer"):
        c.encode_step(240.0, (0,) * 6)
    with pytest.raises(CommandError, match="integer"):
        c.encode_step(240, (True, 0, 0, 0, 0, 0))
    with pytest.raises(CommandError, match="needs 6 motor counts, got 5"):
        c.encode_step(240, (0,) * 5)


def test_speed_is_clamped_with_a_warning_never_silently():
    with pytest.warns(SpeedClampWarning, match="speed 250 is outside .* 0..240; using 240"):
        assert c.encode_step(250, (0,) * 6) == b"@STEP 240,0,0,0,0,0,0\r"
    with pytest.warns(SpeedClampWarning, match="using 0"):
        assert c.encode_step(-5, (0,) * 6).startswith(b"@STEP 0,")
    with pytest.warns(SpeedClampWarning, match="10..200; using 200"):
        c.encode_step(240, (0,) * 6, speed_range=(10, 200))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c.encode_step(240, (0,) * 6)  # in range: no warning


def test_arguments_the_arm_cannot_take_are_refused():
    with pytest.raises(StepRangeError, match="motor 3 would need 40000"):
        c.encode_step(240, (0, 0, 40000, 0, 0, 0))
    with pytest.raises(CommandError, match="output bits must be 0..31"):
        c.encode_step(240, (0,) * 6, out=32)
    with pytest.raises(CommandError, match="delay must be 0..255"):
        c.encode_delay(300)
    for bad in ("", "AB", " ", "5", ",", "\r"):
        with pytest.raises(CommandError, match="command symbol"):
            c.encode_arm(bad)
    with pytest.raises(CommandError, match="command symbol"):
        c.encode_read("7")


# --- @QWRITE records ---------------------------------------------------------------------------


def test_qwrite_hand_worked_example_with_negative_positions():
    # step 3 at speed 240, positions j1..j6 = 196, -393, 116, -43, 85, -1
    rec = QWriteRecord(3, 240, (196, -393, 116, -43, 85, -1))
    # two's complement: -393 = 0xFE77, -43 = 0xFFD5, -1 = 0xFFFF; 196 = 0x00C4, 116 = 0x0074,
    # 85 = 0x0055
    assert rec.words() == (
        3,
        (255 - 240) << 8 | 1,  # 0x0F01 = 3841
        0x77 << 8 | 0xC4,  # lo(j2) lo(j1) = 0x77C4 = 30660
        0xD5 << 8 | 0x74,  # lo(j4) lo(j3) = 0xD574 = 54644
        0xFF << 8 | 0x55,  # lo(j6) lo(j5) = 0xFF55 = 65365
        0xFE << 8 | 0x00,  # hi(j2) hi(j1) = 0xFE00 = 65024
        0xFF << 8 | 0x00,  # hi(j4) hi(j3) = 0xFF00 = 65280
        0xFF << 8 | 0x00,  # hi(j6) hi(j5) = 0xFF00 = 65280
    )
    assert rec.words() == (3, 3841, 30660, 54644, 65365, 65024, 65280, 65280)
    assert rec.encode() == b"@QWRITE 3,3841,30660,54644,65365,65024,65280,65280\r"
    assert QWriteRecord.from_words(rec.words()) == rec


def test_qwrite_extremes_and_the_home_step():
    home = QWriteRecord(1, 240, (0,) * 6)
    assert home.words() == (1, 3841, 0, 0, 0, 0, 0, 0)
    ext = QWriteRecord(53, 0, (-32768, 32767, 256, -256, 255, -255), opcode=1)
    w = ext.words()
    assert w[1] == 255 << 8 | 1
    assert (w[2], w[5]) == (0xFF00, 0x7F80)  # j1 = 0x8000, j2 = 0x7FFF
    assert QWriteRecord.from_words(w) == ext


def test_qwrite_refuses_what_cannot_be_stored():
    with pytest.raises(StepRangeError, match="program step 2: motor 1 would need 40000"):
        QWriteRecord(2, 240, (40000, 0, 0, 0, 0, 0))
    with pytest.raises(CommandError, match="step number starts at 1"):
        QWriteRecord(0, 240, (0,) * 6)
    with pytest.raises(CommandError, match="stored speed must be 0..255"):
        QWriteRecord(1, 300, (0,) * 6)
    with pytest.raises(CommandError, match="integer"):
        QWriteRecord(1, 240, (0.5, 0, 0, 0, 0, 0))
    with pytest.raises(CommandError, match="word 3 must be 0..65535"):
        QWriteRecord.from_words((1, 3841, 70000, 0, 0, 0, 0, 0))


int16 = st.integers(-32768, 32767)


@given(
    st.integers(1, 65535),
    st.integers(0, 255),
    st.tuples(int16, int16, int16, int16, int16, int16),
    st.integers(0, 255),
)
def test_qwrite_words_round_trip(step, speed, positions, opcode):
    rec = QWriteRecord(step, speed, positions, opcode)
    words = rec.words()
    assert all(0 <= w <= 0xFFFF for w in words)
    assert QWriteRecord.from_words(words) == rec
    line = c.parse_line(rec.encode()[len("@QWRITE ") : -1], 8)
    assert tuple(line) == words


# --- replies -----------------------------------------------------------------------------------


def test_replies_the_arm_sends_are_accepted():
    assert c.parse_reply(b"1\r") == ["1"]
    assert c.parse_reply(b"1\r12,-5,0,0,3,7,513\r", 2) == ["1", "12,-5,0,0,3,7,513"]
    r = ReadReply.parse("12,-5,0,0,3,7,513")
    assert r.counters == (12, -5, 0, 0, 3, 7) and r.inputs == 1 and r.key == 2
    assert c.parse_status(b"0") == 0
    assert c.parse_qdump_line(b"1,3841,0,0,0,0,0,0") == QWriteRecord(1, 240, (0,) * 6)
    assert c.split_lines(b"1\r2,3\r4") == ([b"1", b"2,3"], b"4")


@pytest.mark.parametrize(
    ("data", "hint"),
    [
        (b"1\r\n", "an LF"),
        (b"1\r1, 2,3,4,5,6,7\r", "a space"),
        (b"@READ\r", "looks like a command"),
        (b"1", "does not end with CR"),
        (b"\r", "empty line"),
        (b"1\r1,2,,3\r", "comma-separated integers"),
        (b"\xd4\r", "baud rate"),
        (b"12\r", "status digit"),
        (b"", "empty reply"),
    ],
)
def test_anything_else_is_a_protocol_error_quoting_the_bytes(data, hint):
    with pytest.raises(ProtocolError, match=hint) as info:
        c.parse_reply(data)
    if data:
        assert repr(data.split(b"\r")[0])[2:-1] in str(info.value)


def test_wrong_counts_are_protocol_errors():
    with pytest.raises(ProtocolError, match="has 6 numbers; expected 7"):
        ReadReply.parse(b"1,2,3,4,5,6")
    with pytest.raises(ProtocolError, match="has 1 lines; expected 2"):
        c.parse_reply(b"1\r", 2)
    with pytest.raises(ProtocolError, match="not a stored step"):
        c.parse_qdump_line(b"0,3841,0,0,0,0,0,0")  # step number 0
