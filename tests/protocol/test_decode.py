"""Command lines as people type them, and every line on the wire in words (the console's decoded
view): status digits for the command they answer, @READ counters as joints and grip, @QWRITE and
@QDUMP records as step, speed and absolute positions; bad bytes described, never raised."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.steps import steps_from_joints
from tm_tui.emulator import VirtualTeachMover
from tm_tui.protocol import commands as c
from tm_tui.protocol.commands import QWriteRecord, parse_command
from tm_tui.protocol.decode import ERROR, WARNING, Decoder, describe_command
from tm_tui.protocol.errors import CommandError
from tm_tui.protocol.link import LineSettings, Link

# --- parsing what people type ------------------------------------------------------------------


@pytest.mark.parametrize(
    ("typed", "wire"),
    [
        ("@STEP 240,500,0,0,0,0,0", b"@STEP 240,500,0,0,0,0,0\r"),
        ("@step 240, 1, 2, 3, 4, 5, 6,", b"@STEP 240,1,2,3,4,5,6\r"),  # old clients' style
        ("STEP 190,-196,393,0,-43,85,0,5", b"@STEP 190,-196,393,0,-43,85,0,5\r"),
        ("read", b"@READ\r"),
        ("@READ \r\n", b"@READ\r"),
        ("@RESET, 0", b"@RESET\r"),
        ("@close 0", b"@CLOSE\r"),
        ("@QWRITE 1,3841,0,0,0,0,0,0", b"@QWRITE 1,3841,0,0,0,0,0,0\r"),
        ("@arm #", b"@ARM #\r"),
        ("@DELAY 20", b"@DELAY 20\r"),
        ("#QDUMP", b"#QDUMP\r"),
        ("@run", b"@RUN\r"),
        ("@set", b"@SET\r"),
    ],
)
def test_typed_lines_become_the_canonical_bytes(typed, wire):
    assert parse_command(typed, "@").encode() == wire


def test_what_a_line_asks_for():
    step = parse_command("@STEP 240,-5,0,0,0,0,7,3")
    assert (step.speed, step.rel_steps, step.out, step.moves) == (240, (-5, 0, 0, 0, 0, 7), 3, True)
    assert not parse_command("@STEP 240,0,0,0,0,0,0,1").moves  # output bits only
    assert parse_command("@RUN").moves and parse_command("@CLOSE").moves
    assert not parse_command("@READ").moves and not parse_command("@RESET").moves


@pytest.mark.parametrize(
    ("typed", "why"),
    [
        ("@STEP 240,1.5,0,0,0,0,0", "whole numbers only, got '1.5'.*decimals"),
        ("@STEP 240,0,0,0,0,0", "needs 7 or 8 numbers, got 6"),
        ("@STEP 256,0,0,0,0,0,0", "speed must be 0..255, got 256"),
        ("@STEP 240,40000,0,0,0,0,0", "motor 1 would need 40000"),
        ("@STEP 240,0,0,0,0,0,0,32", "output bits must be 0..31"),
        ("@STEP 240,,0,0,0,0,0", "an empty field"),
        ("@STEP 240,x,0,0,0,0,0", "'x' is not a number"),
        ("@FOO", "unknown command 'FOO'.*@STEP, @READ"),
        ("@READ 5", "@READ takes no arguments"),
        ("@QWRITE 1,2,3", "needs 8 numbers, got 3"),
        ("@QWRITE 0,0,0,0,0,0,0,0", "step number starts at 1"),
        ("@QWRITE 1,70000,0,0,0,0,0,0", "word 2 must be 0..65535"),
        ("@ARM 5", "@ARM c: a command symbol"),
        ("@DELAY 300", "delay must be 0..255"),
        ("", "an empty line"),
        ("5READ", "does not start with a command symbol"),
    ],
)
def test_lines_the_arm_cannot_take_say_why(typed, why):
    with pytest.raises(CommandError, match=why):
        parse_command(typed, "@")


def test_a_line_without_a_symbol_needs_one_given():
    with pytest.raises(CommandError, match="no command symbol"):
        parse_command("READ")
    assert parse_command("READ", "B").encode() == b"BREAD\r"


@given(
    st.integers(0, 255),
    st.lists(st.integers(-32768, 32767), min_size=6, max_size=6),
    st.one_of(st.none(), st.integers(0, 31)),
)
def test_parse_is_the_inverse_of_encode_step(speed, rel, out):
    line = c.encode_step(speed, rel, out, speed_range=(0, 255))
    parsed = parse_command(line)
    assert (parsed.speed, list(parsed.rel_steps), parsed.out) == (speed, rel, out)
    assert parsed.encode() == line


def test_the_emulator_reads_every_parsed_line_as_typed():
    # What the parser accepts the virtual arm accepts too, with the same meaning.
    arm = VirtualTeachMover(realtime=False)
    typed = parse_command("@step 240, 100, -50, 0, 0, 0, 0,", "@")
    assert arm.command(typed.encode()) == b"1\r"
    assert arm.counters == (100, -50, 0, 0, 0, 0)


# --- describing lines --------------------------------------------------------------------------


def test_a_step_in_words_names_the_joints_that_move(profile):
    target = steps_from_joints(profile, (10, 0, 0, 0, 0), 0)
    meaning = describe_command(c.encode_step(240, target), profile)
    assert meaning.text.startswith("move by trunk +10.0° at speed 240 (about 0.4 s)")
    assert "shoulder" not in meaning.text and meaning.level == "info"
    quiet = describe_command(b"@STEP 240,0,0,0,0,0,0,5\r", profile)
    assert quiet.text == "no motion; output bits 00101"
    fast = describe_command(b"@STEP 250,10,0,0,0,0,0\r", profile)
    assert fast.level == WARNING and "outside the usable 0..240" in fast.text


def test_a_qwrite_record_in_words(profile):
    positions = steps_from_joints(profile, (0, 20, -40, 0, 0), 25.4)
    line = QWriteRecord(3, 190, positions).encode()
    text = describe_command(line, profile).text
    where = ",".join(map(str, positions))
    assert text.startswith(f"store step 3, speed 190, move to {where} (")
    assert "shoulder 20.0°, elbow -40.0°" in text and "grip 25.4 mm" in text


def test_read_reply_as_joint_angles_and_grip(profile):
    d = Decoder(profile)
    steps = steps_from_joints(profile, (30, 45, -90, 10, -20), 12.5)
    assert d.sent(b"@READ\r").text == "read the six step counters"
    assert d.received(b"1\r").text == "ok: the counters follow"
    data = ",".join(map(str, steps)) + f",{256 * 4 + 5}"
    text = d.received(data.encode()).text
    assert text.startswith("trunk 30.0°, shoulder 45.0°, elbow -90.0°, pitch 10.0°, roll -20.0°")
    assert "grip 12.5 mm" in text and "inputs 00000101" in text and "last pendant key 4" in text
    stray = d.received(b"1\r")
    assert stray.level == WARNING and "not part of the reply to @READ" in stray.text


def test_status_digits_in_words_for_each_command(profile):
    cases = [
        (b"@STEP 240,10,0,0,0,0,0", b"1", "done: the move has finished", "info"),
        (b"@STEP 240,10,0,0,0,0,0", b"0", "stopped from the teach pendant", WARNING),
        (b"@CLOSE", b"1", "gripped: the grip switch tripped", "info"),
        (b"@CLOSE", b"0", "closed fully: nothing gripped", "info"),
        (b"@RESET", b"1", "done", "info"),
        (b"@READ", b"2", "not carried out: the arm could not read the command", ERROR),
        (b"@ARM #", b"7", "not carried out (status 7)", ERROR),
    ]
    for sent, status, words, level in cases:
        d = Decoder(profile)
        d.sent(sent + b"\r")
        meaning = d.received(status + b"\r")
        assert meaning.text.startswith(words) and meaning.level == level, (sent, status)


def test_qdump_lines_as_stored_steps_however_many(profile):
    arm = VirtualTeachMover(profile, realtime=False)
    records = [QWriteRecord(i, 140 + i, (100 * i, 0, 0, 0, 0, 0)) for i in range(1, 4)]
    arm.load_memory(records)
    reply = arm.command(b"@QDUMP\r")
    d = Decoder(profile)
    d.sent(b"@QDUMP\r")
    lines = reply.split(b"\r")[:-1]
    texts = [d.received(x).text for x in lines]
    assert texts[0] == "ok: the stored steps follow"
    for i, text in enumerate(texts[1:], 1):
        assert text.startswith(f"stored step {i}, speed {140 + i}, move to {100 * i},0,0,0,0,0")


def test_bad_bytes_are_described_with_the_likely_cause(profile):
    d = Decoder(profile)
    d.sent(b"@READ\r")
    noise = d.received(b"\xd5\xe4\r")
    assert noise.level == ERROR and "is the baud rate right" in noise.text
    d.sent(b"@READ\r")
    echo = d.received(b"@READ\r")
    assert echo.level == ERROR and "echoing" in echo.text
    d.sent(b"@READ\r")
    d.received(b"1")
    assert "a space" in d.received(b"1, 2,3,4,5,6,7").text
    assert d.sent(b"@WHAT\r").level == WARNING  # another program's junk, described


def test_a_reply_after_a_timeout_is_marked_late(profile):
    d = Decoder(profile)
    d.sent(b"@STEP 240,100,0,0,0,0,0\r")
    d.expire()
    late = d.received(b"1\r")
    assert late.level == WARNING and late.text.startswith("done") and "late" in late.text
    d.sent(b"@READ\r")
    assert d.received(b"1\r").level == "info"  # the next command's reply is on time


def test_a_failed_status_has_no_data_line(profile):
    d = Decoder(profile)
    d.sent(b"@READ\r")
    d.received(b"2\r")
    assert d.received(b"0,0,0,0,0,0,0\r").text.startswith("not part of the reply to @READ")


# --- line settings -----------------------------------------------------------------------------


def test_line_settings_label_and_wire_time(server):
    assert LineSettings().label == "9600 8N1" and LineSettings().bits_per_char == 10
    seven_even = LineSettings(2400, 7, "E", 2)
    assert seven_even.label == "2400 7E2" and seven_even.bits_per_char == 11
    with Link.open(server.port, 2400, bytesize=7, parity="E", stopbits=2) as lk:
        assert lk.line == seven_even and "2400 7E2" in repr(lk)
        assert lk.wire_seconds(240) == pytest.approx(240 * 11 / 2400)
    for bad in ({"bytesize": 9}, {"parity": "X"}, {"stopbits": 3}):
        with pytest.raises(Exception, match="cannot open .* with these settings"):
            Link.open(server.port, **bad)


# --- daisy-chain symbols -----------------------------------------------------------------------


@pytest.mark.parametrize("symbol", ["B", "#", "@", "b", "~"])
def test_a_line_for_any_arm_on_a_chain_is_read_with_its_symbol(profile, symbol):
    d = Decoder(profile)
    meaning = d.sent(f"{symbol}STEP 240,196,0,0,0,0,0")
    assert meaning.level == "info" and meaning.text.startswith("move by trunk +10.0°")
    assert d.command.symbol == symbol and d.command.word == c.STEP
    assert d.received(b"1\r").text == "done: the move has finished"
    assert describe_command(f"{symbol}READ", profile).text == "read the six step counters"


def test_after_an_accepted_arm_command_the_new_symbol_is_preferred(profile):
    d = Decoder(profile)
    assert d.sent("@ARM B").level == "info" and d.symbol == "@"  # not until the arm says so
    d.received(b"1\r")
    assert d.symbol == "B"
    d.sent("BREAD")
    assert d.command.symbol == "B" and d.received(b"1\r").text == "ok: the counters follow"
    # the symbol in use may be a lower-case letter: its commands are read as typed
    d = Decoder(profile, symbol="r")
    assert d.sent("rread").text == "read the six step counters"


@pytest.mark.parametrize("text", ["hello", "Aread me", "Bread", "READ", "1READ", ",STEP 240"])
def test_text_that_is_not_a_command_is_not_taken_for_one(profile, text):
    meaning = Decoder(profile).sent(text)
    assert meaning.level == WARNING and meaning.text.startswith("not a command the arm can read")


def test_a_letter_symbol_typed_with_its_command_is_not_part_of_the_word():
    step = parse_command("BSTEP 240,1,0,0,0,0,0", "B")
    assert (step.symbol, step.word) == ("B", c.STEP) and step.encode() == b"BSTEP 240,1,0,0,0,0,0\r"
    assert parse_command("READ", "B").encode() == b"BREAD\r"  # no symbol typed: the one in use
    assert parse_command("RESET", "R").encode() == b"RRESET\r"  # a whole word stays a word


def test_input_bits_show_without_a_pendant_key(profile):
    d = Decoder(profile)
    d.sent(b"@READ\r")
    d.received(b"1\r")
    text = d.received(b"0,0,0,0,0,0,6").text
    assert "inputs 00000110" in text and "pendant key" not in text


def test_a_move_backwards_takes_as_long_as_forwards(profile):
    d = Decoder(profile)
    forwards = d.sent(b"@STEP 240,1000,0,0,0,0,0\r").text
    backwards = d.sent(b"@STEP 240,-1000,0,0,0,0,0\r").text
    seconds = profile.speed.move_seconds(1000, 240)
    assert f"(about {seconds:.1f} s)" in forwards and f"(about {seconds:.1f} s)" in backwards
