"""The pendant on a keyboard: one key each, the same in ``tm-tui emulate``'s terminal and in the
app's pendant dialog (F7).

The real pendant has a pair of keys per joint; a keyboard has digits: ``1``-``6`` pick the joint
(trunk, shoulder, elbow, pitch, roll, grip), ``+`` / ``-`` jog it by the jog size, ``[`` / ``]``
change the size. ``c`` ``z`` ``r`` are MODE+CLEAR, MODE+ZERO, MODE+RUN; Space is STOP.

``terminal_keys(fd)`` puts a terminal in cbreak mode (keys arrive one at a time, no echo,
Ctrl-C still interrupts) and always gives it back as it was; it does nothing for a file, a
pipe or a terminal the process does not own (run in the background with ``&``).
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Iterator
from dataclasses import dataclass

from tm_tui.emulator.pendant import JOINTS, Pendant, PendantError

JOG_SIZES = (10, 50, 200, 1000)  # half-steps per jog key press
DEFAULT_SIZE = 1  # 50 half-steps: 2.5 deg of trunk, 12 deg of wrist


@dataclass(frozen=True)
class PadKey:
    char: str  # what the terminal sends
    key: str  # Textual's name for it (the app's bindings)
    action: str  # PendantPad method, with its argument
    words: str  # what it does, for the list of keys, F1 and the README


PAD_KEYS = (
    PadKey("c", "c", "clear", "MODE+CLEAR: empty the program memory"),
    PadKey("z", "z", "zero", "MODE+ZERO: zero the counters where the arm stands"),
    PadKey("r", "r", "run", "MODE+RUN: play the stored program in a loop until STOP"),
    PadKey(" ", "space", "stop", "STOP: stop the move under way (and MODE+RUN)"),
    *(
        PadKey(str(j), str(j), f"select({j})", f"jog keys act on the {JOINTS[j - 1]}")
        for j in range(1, 7)
    ),
    PadKey("+", "plus", "jog(1)", "jog the chosen joint + (up, left, the grip opening)"),
    PadKey("=", "equals_sign", "jog(1)", "jog + (the + key without Shift)"),
    PadKey("-", "minus", "jog(-1)", "jog the chosen joint -"),
    PadKey("[", "left_square_bracket", "resize(-1)", "smaller jogs (10, 50, 200, 1000 half-steps)"),
    PadKey("]", "right_square_bracket", "resize(1)", "larger jogs"),
)


class PendantPad:
    """The keyboard's state (which joint, how far a jog goes) and what each key does."""

    def __init__(self, pendant: Pendant) -> None:
        self.pendant = pendant
        self.joint = 1
        self.size_index = DEFAULT_SIZE

    @property
    def size(self) -> int:
        return JOG_SIZES[self.size_index]

    def press(self, char: str) -> str | None:
        """What the key ``char`` did, in words (``error: ...`` if the pendant refused it);
        None for a key that is not the pendant's."""
        key = next((k for k in PAD_KEYS if k.char == char), None)
        if key is None:
            return None
        return self.act(key.action)

    def act(self, action: str) -> str:
        """Do ``action`` (a ``PadKey.action``); the outcome in words."""
        name, _, arg = action.partition("(")
        try:
            if name == "select":
                self.joint = int(arg.rstrip(")"))
                return f"jog keys act on the {self.joint_name} ({self.size} half-steps)"
            if name == "resize":
                step = int(arg.rstrip(")"))
                self.size_index = min(max(self.size_index + step, 0), len(JOG_SIZES) - 1)
                return f"jog size {self.size} half-steps"
            if name == "jog":
                return self.pendant.jog(self.joint, int(arg.rstrip(")")) * self.size)
            return getattr(self.pendant, name)()
        except PendantError as exc:
            return f"error: {exc}"

    @property
    def joint_name(self) -> str:
        return JOINTS[self.joint - 1]


def key_list() -> str:
    """The keys, for ``tm-tui emulate``'s start-up lines."""
    shown = [
        "c clear",
        "z zero",
        "r run",
        "Space stop",
        "1-6 joint",
        "+ - jog",
        "[ ] jog size",
    ]
    return "pendant keys: " + ", ".join(shown)


@contextlib.contextmanager
def terminal_keys(fd: int) -> Iterator[bool]:
    """Keys one at a time from the terminal ``fd`` while inside; yields whether they will
    come (False: not a terminal, or not this process's to change). Its settings are restored
    on the way out, whatever ends the block."""
    try:
        import termios
        import tty
    except ImportError:  # Windows
        yield False
        return
    if not os.isatty(fd) or not _in_foreground(fd):
        yield False
        return
    saved = termios.tcgetattr(fd)
    try:
        tty.setcbreak(fd, termios.TCSANOW)
        yield True
    finally:
        with contextlib.suppress(termios.error, OSError):  # a terminal that hung up is gone
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)


# what a terminal sends for arrows, function keys ...: not the pendant's keys ("[" is one)
_ESCAPE = re.compile(r"\x1b(?:\[[0-9;?]*[ -/]*[@-~]|O.|.)?", re.S)


def typed_keys(text: str) -> str:
    """The keys in what a terminal sent, its escape sequences (an arrow key) left out."""
    return _ESCAPE.sub("", text)


def _in_foreground(fd: int) -> bool:
    """Does this process own the terminal? A background job that changed it would be stopped
    (SIGTTOU), and one that read it too (SIGTTIN)."""
    try:
        return os.tcgetpgrp(fd) == os.getpgrp()
    except OSError:
        return False
