"""What the bytes on the wire mean, in words: for the serial console and its log file.

``describe_command(line, profile)`` says what a host line asks the arm to do; a ``Decoder``
follows a conversation (each line sent, then each reply line as it arrives) and says what every
line means: status digits in words for the command they answer, @READ counters as joint angles
and grip, @QWRITE / @QDUMP records as step number, speed and absolute positions. Nothing here
raises on bad bytes: a line the arm would never send is described as such, with the likely cause.

Angles are degrees and the grip millimetres, as everywhere a person reads them.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from tm_tui.core.arm import ArmProfile
from tm_tui.core.plan import format_seconds
from tm_tui.core.steps import joints_from_steps
from tm_tui.protocol import commands as cmd
from tm_tui.protocol.commands import CommandLine, QWriteRecord, ReadReply, parse_command
from tm_tui.protocol.errors import CommandError, ProtocolError
from tm_tui.protocol.guard_status import GuardStatus, is_guard_query

INFO, WARNING, ERROR = "info", "warning", "error"
_LEADING_WORD = re.compile(r"[A-Za-z]+")
JOINT_WORDS = ("trunk", "shoulder", "elbow", "pitch", "roll")


@dataclass(frozen=True)
class Meaning:
    """A line in words, and how much it matters (info, warning or error)."""

    text: str
    level: str = INFO


def _num(value: float, digits: int = 1, signed: bool = False) -> str:
    text = f"{value:+.{digits}f}" if signed else f"{value:.{digits}f}"
    zero = f"{0:.{digits}f}"
    if text.lstrip("+-") == zero:
        return zero  # never "-0.0"
    return text


def describe_joints(
    profile: ArmProfile, steps: Sequence[int], *, relative: bool = False, skip_zero: bool = False
) -> str:
    """Six motor counts as the joint angles (deg) and grip (mm) they stand for.

    ``relative``: the counts are a move (signed changes); ``skip_zero`` leaves out joints that
    do not change."""
    q, grip = joints_from_steps(profile, steps)
    parts = []
    for name, value in zip(JOINT_WORDS, q, strict=True):
        if skip_zero and abs(value) < 0.05:
            continue
        parts.append(f"{name} {_num(value, 1, relative)}°")
    if not (skip_zero and abs(grip) < 0.05):
        parts.append(f"grip {_num(grip, 1, relative)} mm")
    return ", ".join(parts)


def describe_record(profile: ArmProfile, record: QWriteRecord) -> str:
    """A program step as step number, speed and absolute positions (with their joint angles)."""
    op = "move" if record.opcode == cmd.OPCODE_MOVE else f"opcode {record.opcode} (not MOVE)"
    where = ",".join(str(p) for p in record.positions)
    return (
        f"step {record.step}, speed {record.speed}, {op} to {where} "
        f"({describe_joints(profile, record.positions)})"
    )


def split_symbol(text: str, symbol: str) -> tuple[str, str] | None:
    """(symbol, the rest) of a host line on a daisy chain, or None when it starts with none.

    Any printable character but a digit, a comma or a space can be a symbol, letters included
    (``BSTEP 240,...`` is a move for arm B), so a line is only read as a command when a known
    command word follows its first character: ``symbol`` (the one in use) as typed, any other
    symbol only with the word in upper case, as the arm needs it (so ``hello`` or ``Aread me``
    are not taken for commands)."""
    for head, any_case in ((symbol, True), (text[:1], False)):
        if not head or not text.startswith(head):
            continue
        try:
            cmd.check_symbol(head)
        except CommandError:
            continue
        rest = text[len(head) :]
        word = _LEADING_WORD.match(rest)
        if word is not None:
            letters = word.group(0).upper() if any_case else word.group(0)
            if letters in cmd.COMMAND_WORDS:
                return head, rest
    return None


def parse_host_line(line: bytes | str, symbol: str = "@") -> CommandLine:
    """A line the host sent, with whatever symbol it starts with (``symbol`` preferred);
    raises ``CommandError`` saying what is wrong."""
    text = line.decode("latin-1") if isinstance(line, bytes | bytearray) else str(line)
    found = split_symbol(text.strip(" \t\r\n"), symbol)
    if found is None:
        return parse_command(text)  # not a command: its error says why
    sym, body = found
    return parse_command(body, sym)


def describe_command(
    line: bytes | str | CommandLine, profile: ArmProfile, symbol: str | None = None
) -> Meaning:
    """What a host line asks the arm to do (``symbol``: the one in use, the profile's if None)."""
    if isinstance(line, CommandLine):
        c = line
    else:
        try:
            c = parse_host_line(line, symbol or profile.serial.command_symbol)
        except CommandError as exc:
            return Meaning(f"not a command the arm can read: {exc}", WARNING)
    w = c.word
    if w == cmd.STEP:
        rel = c.rel_steps
        seconds = profile.speed.move_seconds(max(abs(v) for v in rel), c.speed)
        if any(rel):
            text = (
                f"move by {describe_joints(profile, rel, relative=True, skip_zero=True)} "
                f"at speed {c.speed} (about {format_seconds(seconds)})"
            )
        else:
            text = "no motion"
        if c.out is not None:
            text += f"; output bits {c.out:05b}"
        if not profile.speed.min <= c.speed <= profile.speed.max:
            lo, hi = profile.speed.min, profile.speed.max
            return Meaning(f"{text}; speed outside the usable {lo}..{hi}", WARNING)
        return Meaning(text)
    if w == cmd.QWRITE:
        record = QWriteRecord.from_words(c.args)
        return Meaning(f"store {describe_record(profile, record)}")
    if w == cmd.ARM:
        return Meaning(f"from now on the arm answers only lines starting with {c.new_symbol}")
    if w == cmd.DELAY:
        return Meaning(f"a delay of {c.args[0]} between the characters the arm sends")
    return Meaning(
        {
            cmd.READ: "read the six step counters",
            cmd.CLOSE: "close the gripper until the grip switch trips",
            cmd.SET: "hand control to the teach pendant",
            cmd.RESET: "zero the counters here and cut the motor current",
            cmd.QDUMP: "dump the stored program",
            cmd.RUN: "run the stored program once",
        }[w]
    )


def describe_status(word: str | None, status: int) -> Meaning:
    """A status digit in words, for the command it answers."""
    if word == cmd.STEP:
        if status == 1:
            return Meaning("done: the move has finished")
        if status == 0:
            return Meaning("stopped from the teach pendant before the end", WARNING)
    elif word == cmd.CLOSE:
        if status == 1:
            return Meaning("gripped: the grip switch tripped on an object")
        if status == 0:
            return Meaning("closed fully: nothing gripped")
    elif word == cmd.READ and status == 1:
        return Meaning("ok: the counters follow")
    elif word == cmd.QDUMP and status == 1:
        return Meaning("ok: the stored steps follow")
    elif word == cmd.RUN and status == 0:
        return Meaning("the program was stopped from the teach pendant", WARNING)
    if status == 1:
        return Meaning("done")
    if status == 2:
        return Meaning(
            "not carried out: the arm could not read the command, or it was stopped", ERROR
        )
    return Meaning(f"not carried out (status {status})", ERROR)


def _bad_line(raw: bytes, what: str) -> Meaning:
    why = cmd.hint(raw).strip(" ()")
    return Meaning(f"not {what} the arm would send" + (f": {why}" if why else ""), ERROR)


class Decoder:
    """Follows one conversation and describes each line sent and received.

    Feed it every line in wire order: ``sent(line)`` for a command, ``received(line)`` for each
    reply line (without or with its CR). It knows which command a reply line answers and which
    line of the reply it is. ``expire()`` marks the command in flight as timed out, so its
    reply, if it still comes, is described as late.
    """

    def __init__(self, profile: ArmProfile, symbol: str | None = None):
        self.profile = profile
        # the symbol the arm answers: preferred when reading a line; an @ARM it accepts changes it
        self.symbol = symbol or profile.serial.command_symbol
        self.command: CommandLine | None = None
        self._received = 0  # lines of the current reply so far
        self._expect: int | None = 1  # None: until the next command (@QDUMP)
        self._late = False
        self._guard_query = False  # the line in flight is @GUARD, tm-tui asking for a guard

    def sent(self, line: bytes | str) -> Meaning:
        text = line.decode("latin-1") if isinstance(line, bytes | bytearray) else str(line)
        self._guard_query = is_guard_query(text, self.symbol)
        if self._guard_query:
            self.command = None
            self._received, self._expect, self._late = 0, 2, False
            return Meaning("is a tm-tui guard in front of the arm? (the arm itself answers 2)")
        try:
            self.command = parse_host_line(line, self.symbol)
        except CommandError as exc:
            self.command = None
            self._received, self._expect, self._late = 0, 1, False
            return Meaning(f"not a command the arm can read: {exc}", WARNING)
        self._received, self._late = 0, False
        self._expect = cmd.REPLY_LINES[self.command.word]
        if self.command.word == cmd.QDUMP:
            self._expect = None
        return describe_command(self.command, self.profile)

    def expire(self) -> None:
        self._late = True

    def received(self, line: bytes | str) -> Meaning:
        raw = line.encode("latin-1") if isinstance(line, str) else bytes(line)
        raw = raw[:-1] if raw.endswith(cmd.CR) else raw
        meaning = self._received_line(raw)
        if self._late and meaning.level != ERROR:
            meaning = Meaning(meaning.text + " (late: after tm-tui had given up waiting)", WARNING)
        return meaning

    def _received_line(self, raw: bytes) -> Meaning:
        if self._guard_query:
            return self._guard_reply(raw)
        c = self.command
        word = c.word if c is not None else None
        index = self._received
        self._received += 1
        if c is None or (self._expect is not None and index >= self._expect):
            return self._stray(raw, word)
        if index == 0:
            try:
                status = cmd.parse_status(raw)
            except ProtocolError:
                self._expect = 0  # what follows a garbled status is not a reply either
                return _bad_line(raw, "a status")
            if status != 1:
                self._expect = 1  # a failure has no data lines
            elif word == cmd.ARM and c.new_symbol:
                self.symbol = c.new_symbol  # lines to this arm start with it from now on
            return describe_status(word, status)
        if word == cmd.READ:
            try:
                reply = ReadReply.parse(raw)
            except ProtocolError:
                return _bad_line(raw, "a @READ line")
            return Meaning(self._read_text(reply))
        if word == cmd.QDUMP:
            try:
                record = cmd.parse_qdump_line(raw)
            except ProtocolError:
                return _bad_line(raw, "a @QDUMP line")
            return Meaning(f"stored {describe_record(self.profile, record)}")
        return self._stray(raw, word)

    def _guard_reply(self, raw: bytes) -> Meaning:
        index = self._received
        self._received += 1
        if index == 0:
            if raw == b"1":
                return Meaning("a tm-tui guard answers: its status follows")
            self._guard_query = False
            return Meaning("no guard: the arm does not know @GUARD and did nothing")
        self._guard_query = False
        try:
            return Meaning(f"the guard: {GuardStatus.parse(raw).summary()}")
        except ProtocolError:
            return _bad_line(raw, "a guard's status line")

    def _read_text(self, reply: ReadReply) -> str:
        text = describe_joints(self.profile, reply.counters)
        if reply.inputs:
            text += f"; inputs {reply.inputs:08b}"
        if reply.key:
            text += f", last pendant key {reply.key}"
        return text

    def _stray(self, raw: bytes, word: str | None) -> Meaning:
        """A line outside any reply: describe what it looks like."""
        after = f"the reply to {self.command.symbol}{word}" if word else "any command"
        try:
            values = cmd.parse_line(raw)
        except ProtocolError:
            return _bad_line(raw, "a line")
        shape = ""
        if len(values) == 1 and 0 <= values[0] <= 9:
            shape = f": status {values[0]}"
        elif len(values) == 7:
            shape = f": counters? {describe_joints(self.profile, values[:6])}"
        return Meaning(f"not part of {after}{shape}", WARNING)
