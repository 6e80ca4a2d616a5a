"""A target the student types on one line: ``x=300 y=0 z=100 pitch=-90`` or ``q2=30 grip=25``.

The line is either Cartesian (the tip: ``x y z`` in mm, ``pitch`` to the ground and ``roll`` in
degrees) or joints (``q1`` .. ``q5``, or ``trunk shoulder elbow`` by name, in degrees); ``grip``
(mm) goes with either. ``pitch`` and ``roll`` always mean the hand's angles, as the Cartesian
panel shows them: the wrist joints are ``q4`` and ``q5`` (the pitch joint is measured from the
forearm, not the ground, so the same word cannot mean both). A line that mixes the two kinds
is refused, since no single motion satisfies both.

Pairs are separated by spaces, commas or semicolons; the name and value by ``=``, ``:`` or a
space. Units are optional (``mm``, ``deg``, ``°``); the wrong one is refused. A decimal point
only: ``300,5`` is refused (with the hint) rather than guessed, as the comma separates pairs.
Nothing here checks reach or limits: that is the session's IK and safety check, the same a jog
goes through. Plain Python, no Textual.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from tm_tui.core.errors import TmTuiError

CARTESIAN_KEYS = ("x", "y", "z", "pitch", "roll")
GRIP_KEY = "grip"
JOINT_NAMES = ("trunk", "shoulder", "elbow")  # q4, q5 have no name here: pitch, roll are the hand
UNITS = {"mm": "mm", "deg": "deg", "degree": "deg", "degrees": "deg", "°": "deg"}
HINT = "hand: x y z pitch roll; joints: q1..q5 (trunk shoulder elbow); grip; rest stays"
EXAMPLE = "x=300 y=0 z=100 pitch=-90"

_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)")
_VALUE = re.compile(rf"({_NUMBER.pattern})\s*(mm|degrees|degree|deg|°)?", re.I)
_SEPARATORS = re.compile(r"[\s,;]+")


class TargetSyntaxError(TmTuiError):
    """A typed target that cannot be read: the message names the word at fault."""


@dataclass(frozen=True)
class TypedTarget:
    """What was typed: Cartesian values by axis, or joint values by index 0-4, and the grip."""

    kind: str  # "cartesian", "joints", or "grip" (only the grip was typed)
    cartesian: dict[str, float] = field(default_factory=dict)  # axis -> mm or deg
    joints: dict[int, float] = field(default_factory=dict)  # joint index -> deg
    grip_mm: float | None = None


def _key(word: str) -> tuple[str, str | int]:
    """("cartesian", axis), ("joint", index) or ("grip", "grip") for a name; raises if none."""
    w = word.lower()
    if w in CARTESIAN_KEYS:
        return "cartesian", w
    if w == GRIP_KEY:
        return "grip", w
    if w in JOINT_NAMES:
        return "joint", JOINT_NAMES.index(w)
    m = re.fullmatch(r"q([1-5])", w)
    if m:
        return "joint", int(m.group(1)) - 1
    if _NUMBER.fullmatch(word):
        raise TargetSyntaxError(f"{word} has no name in front: each value needs one, e.g. z={word}")
    raise TargetSyntaxError(
        f"'{word}' is not a coordinate: use x y z pitch roll, or q1..q5 (trunk shoulder elbow), "
        "and grip"
    )


def _tokens(text: str) -> list[str]:
    """Names, values and units: ``=`` and ``:`` are separators like spaces and commas."""
    text = text.replace("\u2212", "-")  # a typographic minus pasted from a document
    text = re.sub(r"[=:]", " ", text)
    # keep a sign with its number when typed apart ("x = - 30"); glue a unit onto its number
    text = re.sub(r"([+-])\s+(?=[\d.])", r"\1", text)
    return [t for t in _SEPARATORS.split(text.strip()) if t]


def parse_target(text: str) -> TypedTarget:
    """Read one typed target line; raises ``TargetSyntaxError`` saying which word is wrong."""
    comma = re.search(r"([\d.]*\d),(\d[\d.]*)", text)  # a decimal comma: refused, not guessed
    if comma:
        a, b = comma.groups()
        raise TargetSyntaxError(
            f"'{a},{b}': write decimals with a point ({a}.{b}); a comma separates the pairs"
        )
    words = _tokens(text)
    if not words:
        raise TargetSyntaxError(f"type a target, for example {EXAMPLE}")
    cartesian: dict[str, float] = {}
    joints: dict[int, float] = {}
    grip: float | None = None
    first_kind: tuple[str, str] | None = None  # (kind, the word that set it)
    i = 0
    while i < len(words):
        word = words[i]
        kind, key = _key(word)
        i += 1
        if i >= len(words):
            raise TargetSyntaxError(f"{word} needs a value, for example {word}=10")
        raw = words[i]
        i += 1
        # a unit typed apart from its number: "x 300 mm"
        if i < len(words) and words[i].lower() in UNITS:
            raw += words[i]
            i += 1
        m = _VALUE.fullmatch(raw)
        if m is None:
            raise TargetSyntaxError(
                f"{word} needs a number, not '{raw}' (digits, a '-' sign, a decimal point)"
            )
        value = float(m.group(1))
        unit = UNITS[m.group(2).lower()] if m.group(2) else None
        want = "mm" if key in ("x", "y", "z", GRIP_KEY) else "deg"
        if unit is not None and unit != want:
            raise TargetSyntaxError(f"{word} is in {want}, not {unit}")
        if kind != "grip":
            if first_kind is None:
                first_kind = (kind, word)
            elif first_kind[0] != kind:
                cart, joint = (first_kind[1], word) if kind == "joint" else (word, first_kind[1])
                raise TargetSyntaxError(
                    f"{cart} is a Cartesian key (the hand) and {joint} a joint key: type either "
                    "x y z pitch roll or q1..q5 (the wrist joints are q4 q5), with grip in both"
                )
        if kind == "cartesian":
            seen = key in cartesian
            cartesian[str(key)] = value
        elif kind == "joint":
            seen = key in joints
            joints[int(key)] = value
        else:
            seen = grip is not None
            grip = value
        if seen:
            raise TargetSyntaxError(f"{word} is given twice")
    what = first_kind[0] if first_kind else "grip"
    return TypedTarget("joints" if what == "joint" else what, cartesian, joints, grip)
