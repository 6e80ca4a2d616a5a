"""Helpers shared by the subcommands: argument parsing, profile loading, errors to exit codes."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from tm_tui.cli import EXIT_USAGE


class UsageError(Exception):
    """Bad arguments found after argparse (a malformed vector, a bad file): exit code 2."""


def floats(text: str, count: int | None = None, what: str = "values") -> list[float]:
    """Parse '0,10,-20' into floats; argparse type helper with a message a person can act on."""
    try:
        values = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{what} must be numbers separated by commas, like 0,10,-20 (got {text!r})"
        ) from None
    if count is not None and len(values) != count:
        raise argparse.ArgumentTypeError(f"expected {count} {what}, got {len(values)} ({text!r})")
    return values


def load_profile_arg(args: argparse.Namespace):
    """The profile named by --profile, or the built-in one; a bad file is a UsageError."""
    from tm_tui.core.arm import default_profile, load_profile
    from tm_tui.core.errors import ProfileError

    path = getattr(args, "profile", None)
    if not path:
        return default_profile()
    try:
        return load_profile(path)
    except ProfileError as exc:
        raise UsageError(str(exc)) from None


def fail_usage(message: str) -> int:
    print(f"tm-tui: {message}", file=sys.stderr)
    return EXIT_USAGE


def print_json(obj: Any) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")


def console():
    from rich.console import Console

    return Console(highlight=False)


def matrix_text(T, digits: int = 3) -> str:
    """A 4x4 matrix as aligned text rows."""
    width = digits + 6  # sign, up to four integer digits (mm), point
    return "\n".join(" ".join(f"{v + 0.0: {width}.{digits}f}" for v in row) for row in T)
