"""Helpers shared by the subcommands: profile loading, errors to exit codes, output."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, NoReturn

from tm_tui.exit_codes import UsageError

__all__ = [
    "UsageError",
    "console",
    "fail_usage",
    "fixed",
    "line_baud",
    "load_profile_arg",
    "matrix_text",
    "print_json",
]


def load_profile_arg(args: argparse.Namespace):
    """The profile named by --profile, or the built-in one; a bad file is a UsageError."""
    from tm_tui.core.arm import default_profile, load_profile
    from tm_tui.core.errors import ProfileError

    path = getattr(args, "profile", None)
    if path is None:
        return default_profile()
    try:
        return load_profile(path)
    except ProfileError as exc:
        raise UsageError(str(exc)) from None


def line_baud(args: argparse.Namespace, profile) -> int:
    """The baud rate to open the line at: --baud if given (one the arm can be switched to, or
    the profile's own), else the profile's. A rate the arm cannot take is a UsageError."""
    from tm_tui.core.baud import baud_problem

    chosen = getattr(args, "baud", None)
    if chosen is None:
        return profile.serial.baud
    problem = baud_problem(chosen, profile.serial.baud)
    if problem:
        raise UsageError(f"--baud {chosen}: {problem}")
    return chosen


def fail_usage(message: str) -> NoReturn:
    """Bad arguments or a bad file: the command line prints the command's usage line and this
    message and exits with code 2 (``return fail_usage(...)`` reads as what it does)."""
    raise UsageError(message)


def print_json(obj: Any) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")


def console():
    from rich.console import Console

    return Console(highlight=False)


def fixed(value: float, digits: int = 3) -> str:
    """A number with ``digits`` decimals, never ``-0.000`` (a -1e-17 of rounding noise)."""
    return f"{round(value, digits) + 0.0:.{digits}f}"


def matrix_text(T, digits: int = 3) -> str:
    """A 4x4 matrix as aligned text rows."""
    width = digits + 6  # sign, up to four integer digits (mm), point
    return "\n".join(" ".join(fixed(v, digits).rjust(width) for v in row) for row in T)
