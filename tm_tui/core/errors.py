"""Typed errors. Each carries a message a student can act on."""

from __future__ import annotations


class TmTuiError(Exception):
    """Base of every error tm-tui raises on purpose."""


class FileFormatError(TmTuiError):
    """A file people keep (profile, program, D-H table) could not be read.

    Names the file, the line when known and the offending key, and why.
    """

    def __init__(self, path: object, why: str, *, key: str | None = None, line: int | None = None):
        self.path = str(path)
        self.why = why
        self.key = key
        self.line = line
        where = self.path
        if line is not None:
            where += f", line {line}"
        if key:
            where += f", key '{key}'"
        super().__init__(f"{where}: {why}")


class ProfileError(FileFormatError):
    """A bad arm profile file."""


class ProgramFileError(FileFormatError):
    """A bad waypoint program file."""


class DHFileError(FileFormatError):
    """A bad D-H table file."""


class UnreachableError(TmTuiError):
    """Inverse kinematics found no valid configuration.

    ``reason`` is one of ``too_far``, ``too_close``, ``below_table``, ``joint_limit``.
    """

    def __init__(self, reason: str, message: str):
        self.reason = reason
        super().__init__(message)


class JointLimitError(TmTuiError):
    """A joint value lies outside its range."""

    def __init__(self, joint: str, value: float, low: float, high: float, unit: str = "deg"):
        self.joint = joint
        self.value = value
        self.low = low
        self.high = high
        self.unit = unit
        super().__init__(
            f"{joint} would be {value:.2f} {unit}, outside its range {low:g}..{high:g} {unit}"
        )


class StepRangeError(TmTuiError):
    """A motor position cannot be represented (beyond 16 bits) or commanded."""


class CollisionError(TmTuiError):
    """A pose or a move would make the arm hit something."""
