"""A program as the exact serial lines the arm receives (the ``.tmc`` export).

Online: one @STEP per waypoint, relative to the previous waypoint's rounded absolute target,
the first one going home from ``start_steps`` (zero: the arm stands at home, counters zeroed).
Offline (a download to the arm's memory): one @QWRITE per waypoint with its absolute target,
optionally followed by @RUN. The numbers come from ``tm_tui.core.plan``; this module only
encodes them, with the profile's command symbol.

Lines are returned without their terminator: the arm wants CR, a file wants LF, so the
caller picks (``tm-tui compile --eol``).
"""

from __future__ import annotations

from collections.abc import Sequence

from tm_tui.core.arm import ArmProfile
from tm_tui.core.plan import ZERO_STEPS, plan_download, plan_moves
from tm_tui.core.program import Program
from tm_tui.protocol.commands import QWriteRecord, encode_step

EOLS = {"lf": "\n", "cr": "\r", "crlf": "\r\n"}


def _text(line: bytes) -> str:
    return line.decode("ascii").rstrip("\r\n")


def online_lines(
    profile: ArmProfile, program: Program, start_steps: Sequence[int] = ZERO_STEPS
) -> list[str]:
    """The @STEP lines of an online run, one per waypoint."""
    symbol = profile.serial.command_symbol
    speeds = (profile.speed.min, profile.speed.max)
    return [
        _text(encode_step(m.speed, m.relative, symbol=symbol, speed_range=speeds))
        for m in plan_moves(profile, program, start_steps)
    ]


def download_lines(profile: ArmProfile, program: Program, *, run: bool = False) -> list[str]:
    """The @QWRITE lines storing the program in the arm's memory (and @RUN to start it).

    Raises ProgramTooLongError when the program has more waypoints than memory holds.
    """
    symbol = profile.serial.command_symbol
    lines = [
        _text(QWriteRecord(s.step, s.speed, s.positions).encode(symbol))
        for s in plan_download(profile, program)
    ]
    if run:
        lines.append(f"{symbol}RUN")
    return lines


def join_lines(lines: Sequence[str], eol: str = "lf") -> str:
    """The lines as file text, each ended by ``eol`` (lf, cr or crlf)."""
    end = EOLS[eol]
    return "".join(line + end for line in lines)
