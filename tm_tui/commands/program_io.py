"""Shared by ``check``, ``compile`` and ``send``: load a program file and check it."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

from tm_tui.commands import arguments
from tm_tui.commands.common import UsageError, load_profile_arg


@dataclass
class Checked:
    profile: object  # ArmProfile
    program: object  # Program
    report: object  # tm_tui.core.safety.ProgramReport: every waypoint and move from home
    loop: object  # tm_tui.core.safety.SafetyResult: the move from the last waypoint home

    @property
    def ok(self) -> bool:
        return bool(self.report.ok and self.loop.ok)

    def lines(self) -> list[str]:
        n = len(self.program.waypoints)
        verdict = (
            "ok" if self.loop.ok else ("OUT OF RANGE" if self.loop.kind == "limit" else "COLLISION")
        )
        loop = f"loop move {n} -> 1 (MODE+RUN repeats; the next run starts home): {verdict}: "
        return [*self.report.lines(), loop + self.loop.message.removeprefix("safe: ")]


def add_file_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "file", metavar="FILE", type=arguments.file_name, help="a waypoint program (TOML)"
    )


def load_checked(args: argparse.Namespace) -> Checked:
    """Load --profile and the program FILE, and run the safety check on it.

    A bad profile or program file raises UsageError (exit code 2) naming the file, line, key.
    """
    from tm_tui.core.errors import ProgramFileError
    from tm_tui.core.program import load_program, loop_check, safety_report

    profile = load_profile_arg(args)
    try:
        program = load_program(args.file, profile)
    except ProgramFileError as exc:
        raise UsageError(str(exc)) from None
    if program.profile != profile.name:
        warn(
            f"{args.file} was made for the arm profile {program.profile!r}; "
            f"checking it against {profile.name!r}"
        )
    return Checked(profile, program, safety_report(profile, program), loop_check(profile, program))


def warn(message: str) -> None:
    print(f"tm-tui: {message}", file=sys.stderr)


def refuse_unsafe(checked: Checked, doing: str) -> None:
    """Print why the program failed its safety check (only what failed), to stderr."""
    warn(f"refusing to {doing}: the program fails its safety check (see tm-tui check)")
    for what, i, result in checked.report.failures():
        where = f"the move to waypoint {i + 1}" if what == "move" else f"waypoint {i + 1}"
        print(f"  {where}: {result.message}", file=sys.stderr)
    if not checked.loop.ok:
        n = len(checked.program.waypoints)
        print(f"  the move from waypoint {n} back home: {checked.loop.message}", file=sys.stderr)
