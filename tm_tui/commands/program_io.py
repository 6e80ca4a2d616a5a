"""Shared by ``check``, ``compile`` and ``send``: load a program file and check it."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

from tm_tui.commands.common import UsageError, load_profile_arg


@dataclass
class Checked:
    profile: object  # ArmProfile
    program: object  # Program
    report: object  # tm_tui.core.safety.ProgramReport


def add_file_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="a waypoint program (TOML)")


def load_checked(args: argparse.Namespace) -> Checked:
    """Load --profile and the program FILE, and run the safety check on it.

    A bad profile or program file raises UsageError (exit code 2) naming the file, line, key.
    """
    from tm_tui.core.errors import ProgramFileError
    from tm_tui.core.program import load_program, safety_report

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
    report = safety_report(profile, program)
    return Checked(profile, program, report)


def warn(message: str) -> None:
    print(f"tm-tui: {message}", file=sys.stderr)


def refuse_unsafe(checked: Checked, doing: str) -> None:
    """Print why the program failed its safety check, to stderr."""
    warn(f"refusing to {doing}: the program fails its safety check (see tm-tui check)")
    for line in checked.report.lines():
        if line.strip():
            print(f"  {line}", file=sys.stderr)
