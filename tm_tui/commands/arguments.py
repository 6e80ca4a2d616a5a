"""argparse types for every option of ``tm-tui``: each refuses what makes no sense at parse time.

A bad value (a joint angle of ``inf``, a baud rate of 0, an empty file name) ends in argparse's
usage line and exit code 2, with a message that says what a good value looks like, before any
file is read or any byte is sent. Only argparse and the standard library are imported here.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

from tm_tui.core.baud import PROFILE_BAUD_RANGE

# A joint value, coordinate or length beyond this is a typo, not a pose (1 km, 2,800 turns); it
# keeps a stray 1e300 from reaching the maths, where it turns into nan or a ZeroDivisionError.
LARGEST_NUMBER = 1e6
# The fastest serial line any adapter speaks; the rates an arm really takes are checked against
# its profile once that is loaded (tm_tui.core.baud).


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    return _sensible(value, text)


def _sensible(value: float, text: str, what: str = "") -> float:
    """``value`` if finite and of sensible size; ``what`` (like "joint values: ") leads the
    message."""
    if not math.isfinite(value):  # also what float() makes of 1e400
        raise argparse.ArgumentTypeError(f"{what}{text!r} is not a finite number")
    if abs(value) > LARGEST_NUMBER:
        raise argparse.ArgumentTypeError(
            f"{what}{text} is far too large (at most {LARGEST_NUMBER:,.0f} either way)"
        )
    return value


def finite(text: str) -> float:
    """A finite number of sensible size (a pitch, a roll)."""
    return _number(text)


def positive(text: str) -> float:
    """A finite number above zero (a width, a speed-up factor)."""
    value = _number(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be more than 0, got {text}")
    return value


def floats(text: str, count: int | None = None, what: str = "values") -> list[float]:
    """Parse '0,10,-20' into finite floats, with a message a person can act on."""
    parts = text.replace(" ", "").split(",")
    if parts and parts[-1] == "":  # a trailing comma is forgiven
        parts.pop()
    malformed = f"{what} must be numbers separated by commas, like 0,10,-20 (got {text!r})"
    if not parts or "" in parts:
        raise argparse.ArgumentTypeError(malformed)
    values = []
    for part in parts:
        try:
            value = float(part)
        except ValueError:
            raise argparse.ArgumentTypeError(malformed) from None
        values.append(_sensible(value, part, f"{what}: "))
    if count is not None and len(values) != count:
        raise argparse.ArgumentTypeError(f"expected {count} {what}, got {len(values)} ({text!r})")
    return values


def number_list(count: int | None = None, what: str = "values") -> Callable[[str], list[float]]:
    """An argparse type for a comma-separated list of numbers (``--q -30,10,-20,5,0``)."""

    def parse(text: str) -> list[float]:
        return floats(text, count, what)

    parse.__name__ = what  # argparse names the type in some of its own messages
    return parse


def file_name(text: str) -> str:
    """A file or device name: not empty (an empty one would silently mean the default)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("the name is empty: give a file name")
    return text


def device(text: str) -> str:
    """A serial port or pyserial URL: not empty (an empty one would mean the virtual arm)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(
            "the port is empty: give a device such as /dev/ttyUSB0, COM3 or socket://HOST:PORT"
        )
    return text


def baud(text: str) -> int:
    """A baud rate: a whole number above zero (which ones the arm takes: core.baud)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"a baud rate is a whole number such as 9600, got {text!r}"
        ) from None
    if not PROFILE_BAUD_RANGE[0] <= value <= PROFILE_BAUD_RANGE[1]:
        raise argparse.ArgumentTypeError(
            "a baud rate is a whole number from 50 to 4000000 such as 9600 "
            f"(a TeachMover: 110 to 9600), got {text}"
        )
    return value


def count(text: str) -> int:
    """A whole number above zero (how many sessions, log files, bytes)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, got {text}")
    return value


def tcp_port(text: str) -> int:
    """A TCP port number, 0..65535 (0: any free port)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a TCP port number, got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"a TCP port is 0..65535, got {value}")
    return value
