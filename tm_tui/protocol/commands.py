"""The exact bytes of the TeachMover's ten commands, the @QWRITE record, and the reply parser.

Host to arm: one upper-case ASCII line per command, ``SYMBOL + WORD [args]`` ending in CR, numbers
separated by a comma without spaces (``@STEP 240,10,0,0,0,0,0\\r``). Arguments are integers only:
the real arm misbehaves on decimals, so a float is refused here, never rounded.

Arm to host: CR-terminated lines of comma-separated integers, no LF, no echo. ``parse_line``
accepts exactly that and turns anything else into a ``ProtocolError`` that quotes the bytes.

Undocumented details are decided in TEACHMOVER.md and kept here: every command answers a status
line first (``1`` = done); @READ adds one line of 7 integers; @QDUMP one line of the 8 @QWRITE
words per stored step.
"""

from __future__ import annotations

import operator
import re
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from tm_tui.core.arm import is_command_symbol
from tm_tui.core.errors import StepRangeError
from tm_tui.protocol.errors import CommandError, ProtocolError, quote

CR = b"\r"
LF = b"\n"
MOTORS = 6
INT16_MIN, INT16_MAX = -32768, 32767
WORD_MAX = 0xFFFF
DEFAULT_SPEED_RANGE = (0, 240)  # the profile's speed.min..speed.max (TEACHMOVER.md)
OUTPUT_BITS_MAX = 0x1F  # @STEP's optional 8th field sets the 5 output bits
DELAY_MAX = 255
OPCODE_MOVE = 1  # the only documented @QWRITE opcode

# The command words, as the arm spells them.
STEP, READ, CLOSE, SET, RESET, QWRITE, QDUMP, RUN, ARM, DELAY = (
    "STEP",
    "READ",
    "CLOSE",
    "SET",
    "RESET",
    "QWRITE",
    "QDUMP",
    "RUN",
    "ARM",
    "DELAY",
)
COMMAND_WORDS = (STEP, READ, CLOSE, SET, RESET, QWRITE, QDUMP, RUN, ARM, DELAY)

# Lines in each command's reply: the status line, plus what follows a status of 1.
# @QDUMP's count depends on the memory (one more line per stored step).
REPLY_LINES = {STEP: 1, READ: 2, CLOSE: 1, SET: 1, RESET: 1, QWRITE: 1, QDUMP: 1, RUN: 1}
REPLY_LINES.update({ARM: 1, DELAY: 1})


class SpeedClampWarning(UserWarning):
    """A speed outside the arm's usable range was clamped to the nearest end of it."""


# --- encoding ----------------------------------------------------------------------------------


def as_integer(value: object, what: str) -> int:
    """An exact integer (int or numpy integer); a float or a bool is refused, never rounded."""
    if isinstance(value, bool):
        raise CommandError(f"{what} must be an integer, got {value!r}")
    try:
        return operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise CommandError(
            f"{what} must be an integer, got {value!r}: the arm misbehaves on decimals, "
            f"so tm-tui never sends one (round the value where it is computed)"
        ) from None


def check_symbol(symbol: str) -> str:
    """A command symbol is one printable, non-space ASCII character that is not a digit or comma."""
    if not is_command_symbol(symbol):  # one rule, shared with the profile check
        raise CommandError(
            f"a command symbol must be one printable character other than a digit, '-' or ',' "
            f"(like @ or A), got {symbol!r}"
        )
    return symbol


def clamp_speed(speed: object, speed_range: tuple[int, int] = DEFAULT_SPEED_RANGE) -> int:
    """The speed as an integer inside ``speed_range``; outside it, clamped with a warning."""
    sp = as_integer(speed, "the speed")
    lo, hi = speed_range
    if not lo <= sp <= hi:
        clamped = min(max(sp, lo), hi)
        warnings.warn(
            f"speed {sp} is outside the arm's usable range {lo}..{hi}; using {clamped}",
            SpeedClampWarning,
            stacklevel=3,
        )
        return clamped
    return sp


def _line(symbol: str, word: str, args: Iterable[int] | str | None = None) -> bytes:
    text = check_symbol(symbol) + word
    if isinstance(args, str):
        text += " " + args
    elif args is not None:
        text += " " + ",".join(str(a) for a in args)
    return text.encode("ascii") + CR


def _steps(values: Sequence[object], what: str) -> tuple[int, ...]:
    if len(values) != MOTORS:
        raise CommandError(f"{what} needs {MOTORS} motor counts, got {len(values)}")
    out = tuple(as_integer(v, f"{what} (motor {i + 1})") for i, v in enumerate(values))
    for i, v in enumerate(out):
        if not INT16_MIN <= v <= INT16_MAX:
            raise StepRangeError(
                f"{what}: motor {i + 1} would need {v} half-steps; the arm takes "
                f"{INT16_MIN}..{INT16_MAX}"
            )
    return out


def encode_step(
    speed: int,
    rel_steps: Sequence[int],
    out: int | None = None,
    symbol: str = "@",
    *,
    speed_range: tuple[int, int] = DEFAULT_SPEED_RANGE,
) -> bytes:
    """``@STEP sp,j1,j2,j3,j4,j5,j6[,out]\\r``: a relative move of all six motors, in half-steps."""
    args = [clamp_speed(speed, speed_range), *_steps(rel_steps, "@STEP")]
    if out is not None:
        bits = as_integer(out, "the output bits")
        if not 0 <= bits <= OUTPUT_BITS_MAX:
            raise CommandError(f"the output bits must be 0..{OUTPUT_BITS_MAX}, got {bits}")
        args.append(bits)
    return _line(symbol, STEP, args)


def encode_read(symbol: str = "@") -> bytes:
    """``@READ\\r``: the six step counters and the input byte."""
    return _line(symbol, READ)


def encode_close(symbol: str = "@") -> bytes:
    """``@CLOSE\\r``: close the gripper until the grip switch trips."""
    return _line(symbol, CLOSE)


def encode_set(symbol: str = "@") -> bytes:
    """``@SET\\r``: hand control to the teach pendant."""
    return _line(symbol, SET)


def encode_reset(symbol: str = "@") -> bytes:
    """``@RESET\\r``: zero the counters and cut motor current."""
    return _line(symbol, RESET)


def encode_qwrite(record: QWriteRecord | Sequence[int], symbol: str = "@") -> bytes:
    """``@QWRITE l1,...,l8\\r``: one program step (a record, or its eight words)."""
    words = record.words() if isinstance(record, QWriteRecord) else QWriteRecord.check_words(record)
    return _line(symbol, QWRITE, words)


def encode_qdump(symbol: str = "@") -> bytes:
    """``@QDUMP\\r``: dump the stored program."""
    return _line(symbol, QDUMP)


def encode_run(symbol: str = "@") -> bytes:
    """``@RUN\\r``: run the stored program once."""
    return _line(symbol, RUN)


def encode_arm(new_symbol: str, symbol: str = "@") -> bytes:
    """``@ARM c\\r``: from now on the arm answers only lines starting with ``c``."""
    return _line(symbol, ARM, check_symbol(new_symbol))


def encode_delay(n: int, symbol: str = "@") -> bytes:
    """``@DELAY n\\r``: a delay between the characters the arm transmits."""
    value = as_integer(n, "the delay")
    if not 0 <= value <= DELAY_MAX:
        raise CommandError(f"the delay must be 0..{DELAY_MAX}, got {value}")
    return _line(symbol, DELAY, [value])


# --- @QWRITE records ---------------------------------------------------------------------------


def _u16(v: int) -> int:
    return v & WORD_MAX  # two's complement of a value already checked to fit 16 bits


def _s16(u: int) -> int:
    return u - 0x10000 if u & 0x8000 else u


@dataclass(frozen=True)
class QWriteRecord:
    """One stored program step: step number (from 1), speed, six **absolute** positions, opcode.

    Packs into the eight unsigned 16-bit @QWRITE words (Table 4.5 of the report)::

        l1 = step                      l2 = (255 - speed) << 8 | opcode
        l3 = lo(j2) << 8 | lo(j1)      l6 = hi(j2) << 8 | hi(j1)
        l4 = lo(j4) << 8 | lo(j3)      l7 = hi(j4) << 8 | hi(j3)
        l5 = lo(j6) << 8 | lo(j5)      l8 = hi(j6) << 8 | hi(j5)

    where lo/hi are the bytes of each position's 16-bit two's complement. A position outside
    -32768..32767 cannot be stored: that is an error, never a silent wrap.
    """

    step: int
    speed: int
    positions: tuple[int, int, int, int, int, int]
    opcode: int = OPCODE_MOVE

    def __post_init__(self) -> None:
        step = as_integer(self.step, "the step number")
        if not 1 <= step <= WORD_MAX:
            raise CommandError(f"a program step number starts at 1, got {step}")
        speed = as_integer(self.speed, "the speed")
        if not 0 <= speed <= 255:
            raise CommandError(f"a stored speed must be 0..255, got {speed}")
        opcode = as_integer(self.opcode, "the opcode")
        if not 0 <= opcode <= 255:
            raise CommandError(f"an opcode is one byte (0..255), got {opcode}")
        positions = _steps(tuple(self.positions), f"program step {step}")
        object.__setattr__(self, "step", step)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "opcode", opcode)
        object.__setattr__(self, "positions", positions)

    def words(self) -> tuple[int, int, int, int, int, int, int, int]:
        u = [_u16(p) for p in self.positions]
        lo = [v & 0xFF for v in u]
        hi = [v >> 8 for v in u]
        return (
            self.step,
            (255 - self.speed) << 8 | self.opcode,
            lo[1] << 8 | lo[0],
            lo[3] << 8 | lo[2],
            lo[5] << 8 | lo[4],
            hi[1] << 8 | hi[0],
            hi[3] << 8 | hi[2],
            hi[5] << 8 | hi[4],
        )

    def encode(self, symbol: str = "@") -> bytes:
        return encode_qwrite(self, symbol)

    @staticmethod
    def check_words(words: Sequence[object]) -> tuple[int, ...]:
        if len(words) != 8:
            raise CommandError(f"a @QWRITE record has 8 words, got {len(words)}")
        out = tuple(as_integer(w, f"@QWRITE word {i + 1}") for i, w in enumerate(words))
        for i, w in enumerate(out):
            if not 0 <= w <= WORD_MAX:
                raise CommandError(f"@QWRITE word {i + 1} must be 0..{WORD_MAX}, got {w}")
        return out

    @classmethod
    def from_words(cls, words: Sequence[int]) -> QWriteRecord:
        """The inverse of ``words()`` (also how a @QDUMP line is read)."""
        l1, l2, l3, l4, l5, l6, l7, l8 = cls.check_words(words)
        lo = (l3 & 0xFF, l3 >> 8, l4 & 0xFF, l4 >> 8, l5 & 0xFF, l5 >> 8)
        hi = (l6 & 0xFF, l6 >> 8, l7 & 0xFF, l7 >> 8, l8 & 0xFF, l8 >> 8)
        positions = tuple(_s16(h << 8 | lo_) for h, lo_ in zip(hi, lo, strict=True))
        return cls(l1, 255 - (l2 >> 8), positions, l2 & 0xFF)  # type: ignore[arg-type]


# --- parsing command lines ---------------------------------------------------------------------

_WORD = re.compile(r"([A-Za-z]+)(.*)", re.S)


def _starts_with_command(text: str) -> bool:
    m = _WORD.match(text)
    return m is not None and m.group(1).upper() in COMMAND_WORDS


_INT_TOKEN = re.compile(r"[+-]?[0-9]+")
_NO_ARGS = (READ, CLOSE, SET, RESET, QDUMP, RUN)
_TAKES_ARGS = {STEP: "sp,j1,j2,j3,j4,j5,j6[,out]", QWRITE: "l1,...,l8", ARM: "c", DELAY: "n"}


@dataclass(frozen=True)
class CommandLine:
    """One host-to-arm line, parsed: the command symbol, the word and its integer arguments
    (``new_symbol`` for @ARM). ``encode()`` gives the canonical bytes the arm reads."""

    symbol: str
    word: str
    args: tuple[int, ...] = ()
    new_symbol: str = ""

    @property
    def speed(self) -> int:
        """@STEP's speed field."""
        return self.args[0]

    @property
    def rel_steps(self) -> tuple[int, ...]:
        """@STEP's six relative half-step counts."""
        return tuple(self.args[1:7])

    @property
    def out(self) -> int | None:
        """@STEP's optional output bits."""
        return self.args[7] if len(self.args) > 7 else None

    @property
    def moves(self) -> bool:
        """Whether the arm may move: @RUN, @CLOSE, or a @STEP with a non-zero count."""
        if self.word == STEP:
            return any(self.rel_steps)
        return self.word in (RUN, CLOSE)

    def encode(self) -> bytes:
        if self.word == STEP:
            return encode_step(
                self.speed, self.rel_steps, self.out, self.symbol, speed_range=(0, 255)
            )
        if self.word == QWRITE:
            return encode_qwrite(self.args, self.symbol)
        if self.word == ARM:
            return encode_arm(self.new_symbol, self.symbol)
        if self.word == DELAY:
            return encode_delay(self.args[0], self.symbol)
        return _line(self.symbol, self.word)

    @property
    def text(self) -> str:
        """The canonical line without its CR, as the log shows it."""
        return self.encode()[:-1].decode("ascii")


def _arg_ints(word: str, rest: str) -> list[int]:
    rest = rest.strip(" \t\r\n")
    if not rest:
        return []
    tokens = [t.strip(" \t") for t in rest.split(",")]
    if tokens[-1] == "":
        tokens.pop()  # a trailing comma
    if word in _NO_ARGS and tokens and tokens[0] == "":
        tokens.pop(0)  # "@RESET, 0", as some client programs send
    values = []
    for t in tokens:
        if not _INT_TOKEN.fullmatch(t):
            if re.fullmatch(r"[+-]?[0-9]*\.[0-9]*", t) and any(ch.isdigit() for ch in t):
                raise CommandError(
                    f"@{word} takes whole numbers only, got {t!r}: the arm misbehaves on "
                    f"decimals, so tm-tui never sends one"
                )
            raise CommandError(
                f"@{word}: {t!r} is not a number"
                if t
                else f"@{word}: an empty field between commas"
            )
        values.append(int(t))
    return values


def parse_command(line: bytes | str, symbol: str | None = None) -> CommandLine:
    """A command line as the arm reads it, tolerant of what people and older programs send:
    lower case, no symbol (``symbol`` is used: ``READ`` means ``@READ``), spaces after the word
    and around commas, a trailing comma, ``, 0`` after a command without arguments, CR or LF at
    the end. Raises ``CommandError`` saying what is wrong (and how the command is written)."""
    text = line.decode("latin-1") if isinstance(line, bytes | bytearray) else str(line)
    text = text.strip(" \t\r\n")
    if not text:
        raise CommandError("an empty line: type one of the ten commands, like @READ")
    if text[0].isalpha():
        if symbol is None:
            raise CommandError(f"{text!r} has no command symbol (like @ in @READ)")
        sym = check_symbol(symbol)
        body = text
        # a letter symbol typed with its command ("BSTEP ..." for arm B) is not part of the word
        rest = text[len(sym) :]
        if text.startswith(sym) and not _starts_with_command(text) and _starts_with_command(rest):
            body = rest
    else:
        sym, body = text[0], text[1:]
        try:
            check_symbol(sym)
        except CommandError:
            raise CommandError(
                f"{text!r} does not start with a command symbol (like @ in @READ)"
            ) from None
    m = _WORD.fullmatch(body)
    word = m.group(1).upper() if m else ""
    if word not in COMMAND_WORDS:
        shown = word or body.split(" ")[0]
        raise CommandError(
            f"unknown command {shown!r}: the TeachMover knows "
            + ", ".join(f"{sym}{w}" for w in COMMAND_WORDS)
        )
    rest = m.group(2)
    usage = f"{sym}{word} {_TAKES_ARGS[word]}" if word in _TAKES_ARGS else f"{sym}{word}"
    if word == ARM:
        new = rest.strip(" \t\r\n")
        try:
            check_symbol(new)
        except CommandError as exc:
            raise CommandError(f"{usage}: {exc}") from None
        return CommandLine(sym, word, (), new)
    args = _arg_ints(word, rest)
    if word in _NO_ARGS:
        if args and args != [0]:
            raise CommandError(f"{sym}{word} takes no arguments, got {rest.strip()!r}")
        return CommandLine(sym, word)
    if word == STEP:
        if len(args) not in (7, 8):
            raise CommandError(f"{usage} needs 7 or 8 numbers, got {len(args)}")
        if not 0 <= args[0] <= 255:
            raise CommandError(f"{usage}: the speed must be 0..255, got {args[0]}")
        try:
            _steps(args[1:7], "@STEP")
        except StepRangeError as exc:
            raise CommandError(str(exc)) from None
        if len(args) == 8 and not 0 <= args[7] <= OUTPUT_BITS_MAX:
            raise CommandError(
                f"{usage}: the output bits must be 0..{OUTPUT_BITS_MAX}, got {args[7]}"
            )
    elif word == QWRITE:
        if len(args) != 8:
            raise CommandError(f"{usage} needs 8 numbers, got {len(args)}")
        QWriteRecord.from_words(args)  # a word out of range or step 0: CommandError
    elif word == DELAY:
        if len(args) != 1:
            raise CommandError(f"{usage} needs one number, got {len(args)}")
        if not 0 <= args[0] <= DELAY_MAX:
            raise CommandError(f"{usage}: the delay must be 0..{DELAY_MAX}, got {args[0]}")
    return CommandLine(sym, word, tuple(args))


# --- replies -----------------------------------------------------------------------------------

_INTS = re.compile(rb"-?[0-9]+(?:,-?[0-9]+)*")


def split_lines(buffer: bytes) -> tuple[list[bytes], bytes]:
    """Complete CR-terminated lines (without the CR) and the unfinished rest."""
    *lines, rest = buffer.split(CR)
    return lines, rest


def hint(line: bytes) -> str:
    """Why a received line is not a reply, in words (empty when nothing obvious is wrong)."""
    if not line:
        return " (an empty line: the arm never sends one)"
    if LF in line:
        return (
            " (an LF: the arm ends lines with CR only; is a terminal program or adapter "
            "translating line ends?)"
        )
    if line[:1].isalpha() or line[:1] in b"@#$%&*!":
        return (
            " (it looks like a command, not a reply: is the port echoing what tm-tui sends, "
            "or is a loopback plug or another program on the line?)"
        )
    if b" " in line:
        return " (a space: the arm separates numbers with a comma only)"
    if any(b > 126 or (b < 32) for b in line):
        return " (bytes that are not text: is the baud rate right? the arm's default is 9600)"
    return ""


def parse_line(line: bytes | str, count: int | None = None, *, what: str = "reply") -> list[int]:
    """One reply line (without its CR) as integers; exactly ``count`` of them when given."""
    raw = line.encode("latin-1", "replace") if isinstance(line, str) else bytes(line)
    if CR in raw or not _INTS.fullmatch(raw):
        raise ProtocolError(
            f"the {what} {quote(raw + CR)} is not a line of comma-separated integers" + hint(raw),
            raw + CR,
        )
    values = [int(v) for v in raw.split(b",")]
    if count is not None and len(values) != count:
        raise ProtocolError(
            f"the {what} {quote(raw + CR)} has {len(values)} numbers; expected {count}",
            raw + CR,
        )
    return values


def parse_status(line: bytes | str) -> int:
    """A status line: one digit (``1`` means done)."""
    raw = line.encode("latin-1", "replace") if isinstance(line, str) else bytes(line)
    if len(raw) != 1 or not raw.isdigit():
        raise ProtocolError(
            f"expected a status digit from the arm, got {quote(raw + CR)}" + hint(raw), raw + CR
        )
    return int(raw)


@dataclass(frozen=True)
class ReadReply:
    """The @READ data line: six counters, the input byte and the last pendant key."""

    counters: tuple[int, int, int, int, int, int]
    inputs: int
    key: int

    @classmethod
    def parse(cls, line: bytes | str) -> ReadReply:
        values = parse_line(line, 7, what="@READ data line")
        i = values[6]
        return cls(tuple(values[:6]), i & 0xFF, (i >> 8) & 0xFF)  # type: ignore[arg-type]


def parse_qdump_line(line: bytes | str) -> QWriteRecord:
    """One @QDUMP line (the 8 @QWRITE words) as a record."""
    words = parse_line(line, 8, what="@QDUMP line")
    try:
        return QWriteRecord.from_words(words)
    except (CommandError, StepRangeError) as exc:
        raw = line.encode("latin-1") if isinstance(line, str) else bytes(line)
        raise ProtocolError(
            f"the @QDUMP line {quote(raw + CR)} is not a stored step: {exc}", raw
        ) from None


def parse_reply(data: bytes, expect_lines: int | None = None) -> list[str]:
    """A complete reply (every line CR-terminated) as its validated lines.

    The first line must be a status digit and every line comma-separated integers; with
    ``expect_lines`` the count must match. Anything else is a ``ProtocolError`` quoting the bytes.
    """
    lines, rest = split_lines(bytes(data))
    if rest:
        raise ProtocolError(f"the reply {quote(data)} does not end with CR" + hint(rest), data)
    if not lines:
        raise ProtocolError("an empty reply: the arm always answers at least a status line", data)
    parse_status(lines[0])
    for line in lines[1:]:
        parse_line(line)
    if expect_lines is not None and len(lines) != expect_lines:
        raise ProtocolError(
            f"the reply {quote(data)} has {len(lines)} lines; expected {expect_lines}", data
        )
    return [line.decode("ascii") for line in lines]
