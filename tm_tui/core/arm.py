"""The arm profile: everything about one physical arm, loaded from TOML.

Nothing in tm-tui hard-codes the TeachMover's numbers; they come from an ``ArmProfile``, by
default the built-in ``teachmover.toml`` that ships inside the package.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from tm_tui.core.baud import PROFILE_BAUD_RANGE
from tm_tui.core.errors import ProfileError
from tm_tui.core.tomlio import (
    check_format,
    key_error,
    parse_toml,
    read_toml,
    reject_unknown,
    require,
    show_value,
)

PROFILE_FORMAT = "tm-tui-arm-profile"
PROFILE_VERSION = 1
JOINT_NAMES = ("trunk", "shoulder", "elbow", "pitch", "roll")
MM_PER_INCH = 25.4


@dataclass(frozen=True)
class JointSpec:
    name: str
    min_deg: float
    max_deg: float
    steps_per_deg: float

    @property
    def limits_rad(self) -> tuple[float, float]:
        return math.radians(self.min_deg), math.radians(self.max_deg)


@dataclass(frozen=True)
class Geometry:
    base_height_mm: float = 195.0
    upper_arm_mm: float = 177.8
    forearm_mm: float = 177.8
    wrist_to_tip_mm: float = 96.5


@dataclass(frozen=True)
class Grip:
    min_mm: float = 0.0
    max_mm: float = 76.2
    steps_per_inch: float = 371.0

    @property
    def steps_per_mm(self) -> float:
        return self.steps_per_inch / MM_PER_INCH


@dataclass(frozen=True)
class SpeedModel:
    """Speed setting ``sp`` (larger is faster) to motor rate.

    The default model treats ``255 - sp`` as a delay count of ``tick_us`` per half-step.
    """

    min: int = 0
    max: int = 240
    default: int = 240
    fast: int = 240
    medium: int = 190
    slow: int = 140
    tick_us: float = 133.333

    def half_steps_per_second(self, speed: int) -> float:
        return 1e6 / (max(1, 255 - int(speed)) * self.tick_us)

    def move_seconds(self, half_steps: int, speed: int) -> float:
        """Time a move takes when its largest motor travel is ``half_steps``.

        All motors start and finish together, so the longest travel sets the time.
        """
        return abs(int(half_steps)) / self.half_steps_per_second(speed)

    def speed_for_rate(self, half_steps_per_second: float) -> int:
        """The fastest setting whose rate is no more than ``half_steps_per_second``, kept
        within min..max (a line move's pieces: its tip speed turned into a setting)."""
        if not half_steps_per_second > 0:
            return self.min
        delay = math.ceil(1e6 / (half_steps_per_second * self.tick_us) - 1e-9)
        return int(min(max(255 - delay, self.min), self.max))


@dataclass(frozen=True)
class SerialSettings:
    baud: int = 9600
    command_symbol: str = "@"


@dataclass(frozen=True)
class CollisionModel:
    """Dimensions of the geometric model the safety checks use (mm); see ``core/safety.py``.

    The arm is modelled as capsules (segments with a radius) around its centre lines: upper arm
    (shoulder to elbow), forearm (elbow to wrist), wrist (the wrist housing and gripper body, from
    the pitch axis to the finger roots) and two fingers (the last ``finger_length_mm`` of
    ``wrist_to_tip_mm``, spread apart by the grip opening). The base is a cylinder around the
    trunk axis standing on the table plane. No maker's drawing is available: the defaults are
    estimates (see the comments in ``teachmover.toml``) for a lab to tune.
    """

    table_z_mm: float = 0.0
    table_margin_mm: float = 5.0
    base_radius_mm: float = 76.2
    base_top_mm: float = 177.8
    upper_arm_radius_mm: float = 19.0
    forearm_radius_mm: float = 19.0
    wrist_radius_mm: float = 22.0
    finger_length_mm: float = 45.0
    finger_radius_mm: float = 6.0
    path_step_mm: float = 3.0


@dataclass(frozen=True)
class LineMoves:
    """How straight-line moves are cut into joint moves (``core/line_move.py``).

    ``tolerance_mm``: the furthest the executed tip path may stray from the straight line;
    ``tip_speed_mm_s``: the tip speed of a line move that names none.
    """

    tolerance_mm: float = 1.0
    tip_speed_mm_s: float = 25.0


@dataclass(frozen=True)
class ArmProfile:
    name: str
    geometry: Geometry
    joints: tuple[JointSpec, ...]
    grip: Grip
    speed: SpeedModel
    serial: SerialSettings
    program_steps: int
    collision: CollisionModel
    lines: LineMoves = field(default_factory=LineMoves)
    source: str = field(default="built-in", compare=False)

    def joint(self, name: str) -> JointSpec:
        for spec in self.joints:
            if spec.name == name:
                return spec
        raise KeyError(name)

    @property
    def limits_deg(self) -> tuple[tuple[float, float], ...]:
        return tuple((j.min_deg, j.max_deg) for j in self.joints)

    @property
    def home_deg(self) -> tuple[float, ...]:
        return (0.0,) * len(self.joints)


# --- loading -----------------------------------------------------------------------------------


def _section(cls, data: dict[str, Any], where: str, fail, *, integer=(), checks=None) -> Any:
    """Build a dataclass from a TOML table, every field optional with its default; ``checks``
    maps a field to a rule of its own (``require``'s ``check``)."""
    if not isinstance(data, dict):
        raise fail(where, "expected a table")
    reject_unknown(data, sorted(f.name for f in fields(cls)), where=where, fail=fail)
    values = {}
    for f in fields(cls):
        default = getattr(cls(), f.name)
        kind = int if f.name in integer else (str if isinstance(default, str) else float)
        check = (checks or {}).get(f.name)
        values[f.name] = require(
            data, f.name, kind, where=where, fail=fail, default=default, check=check
        )
    return cls(**values)


# Ranges that make physical sense for every number a profile holds. They keep out values that
# turn a check off (-inf table height), make it loop for ever (a path step of 1e-300 mm) or
# overflow the arithmetic (a 1e308 mm arm), while leaving room for any desktop arm.
MAX_LENGTH_MM = 10_000.0  # 10 m: no link, radius or height of a desk arm comes near
MIN_LENGTH_MM = 0.1  # shorter is not a link; squares of tinier lengths underflow
MAX_JOINT_DEG = 720.0  # two turns either way
STEPS_PER_UNIT = (0.01, 100_000.0)  # half-steps per degree or per inch of grip
TICK_US = (1.0, 10_000.0)  # the speed model's delay tick: 1 us .. 10 ms per count
PATH_STEP_MM = (0.1, 50.0)
LINE_TOLERANCE_MM = (0.05, 50.0)  # finer than a half-step at the tip cannot be met
TIP_SPEED_MM_S = (0.1, 1000.0)
PROGRAM_STEPS = (1, 255)  # the @QWRITE step number is one byte
# The longest move the joint ranges allow (every joint end to end) must be checkable in well
# under a second; a profile whose path step would need more samples than this is refused.
MAX_MOVE_SAMPLES = 250_000


def _command_symbol_problem(symbol: str) -> str | None:
    if is_command_symbol(symbol):
        return None
    return (
        "must be a single printable character other than a digit, a comma, a minus or a "
        f"space (like @ or A), got {symbol!r}"
    )


def is_command_symbol(symbol: object) -> bool:
    """One printable ASCII character that is not a digit, a comma, a minus or a space.

    The arm reads digits, commas and minus signs as numbers (TEACHMOVER.md, "Daisy chain");
    ``tm_tui.protocol.commands.check_symbol`` applies the same rule to every line sent.
    """
    return (
        isinstance(symbol, str)
        and len(symbol) == 1
        and 33 <= ord(symbol) <= 126
        and not symbol.isdigit()
        and symbol not in ",-"
    )


def _check_range(
    value: float,
    key: str,
    fail,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> None:
    """Refuse a value that is not finite or lies outside low..high (open ends excluded)."""
    u = f" {unit}" if unit else ""
    if isinstance(value, float) and not math.isfinite(value):
        raise fail(key, f"must be a finite number, got {value}")
    # a whole number may have hundreds of digits (TOML allows it): shown shortened, not as float
    shown = show_value(value) if isinstance(value, int) else f"{value:g}"
    if (value <= low) if low_open else (value < low):
        above = "more than" if low_open else "at least"
        raise fail(key, f"must be {above} {_bound(low)}{u}, got {shown}{u}")
    if (value >= high) if high_open else (value > high):
        below = "less than" if high_open else "at most"
        raise fail(key, f"must be {below} {_bound(high)}{u}, got {shown}{u}")


def _bound(x: float) -> str:
    """A range's end as written in the code: 4000000 stays 4000000 (not 4e+06), 0.1 is 0.1."""
    return str(x) if isinstance(x, int) else f"{x:g}"


def _length(value: float, key: str, fail, *, low: float = MIN_LENGTH_MM) -> None:
    _check_range(value, key, fail, low, MAX_LENGTH_MM, high_open=True, unit="mm")


_TOP_KEYS = (
    "format",
    "version",
    "name",
    "geometry",
    "joints",
    "grip",
    "speed",
    "serial",
    "memory",
    "collision",
    "lines",
)


def profile_from_dict(
    data: dict[str, Any], text: str = "", path: object = "<profile>"
) -> ArmProfile:
    """Validate a parsed profile; errors name the key, its line in ``text`` and why."""

    fail = key_error(ProfileError, path, text)
    check_format(data, PROFILE_FORMAT, PROFILE_VERSION, fail)
    name = require(data, "name", str, where="", fail=fail, default="arm")
    geometry = _section(Geometry, data.get("geometry", {}), "geometry", fail)
    for f in fields(Geometry):
        _length(getattr(geometry, f.name), f"geometry.{f.name}", fail)

    joints_data = data.get("joints")
    if not isinstance(joints_data, dict):
        raise fail("joints", "missing: the profile needs a [joints.NAME] table for each joint")
    joints = []
    for jname in JOINT_NAMES:
        jd = joints_data.get(jname)
        where = f"joints.{jname}"
        if not isinstance(jd, dict):
            raise fail(where, "missing")
        reject_unknown(jd, ("min_deg", "max_deg", "steps_per_deg"), where=where, fail=fail)
        lo = require(jd, "min_deg", float, where=where, fail=fail)
        hi = require(jd, "max_deg", float, where=where, fail=fail)
        spd = require(jd, "steps_per_deg", float, where=where, fail=fail)
        for key, value in (("min_deg", lo), ("max_deg", hi)):
            _check_range(value, f"{where}.{key}", fail, -MAX_JOINT_DEG, MAX_JOINT_DEG, unit="deg")
        if not lo < hi:
            raise fail(f"{where}.min_deg", f"min_deg {lo:g} must be below max_deg {hi:g}")
        _check_range(spd, f"{where}.steps_per_deg", fail, *STEPS_PER_UNIT)
        joints.append(JointSpec(jname, lo, hi, spd))
    extra = set(joints_data) - set(JOINT_NAMES)
    if extra:
        raise fail(
            f"joints.{sorted(extra)[0]}", f"unknown joint (expected {', '.join(JOINT_NAMES)})"
        )

    grip = _section(Grip, data.get("grip", {}), "grip", fail)
    _length(grip.min_mm, "grip.min_mm", fail, low=0.0)
    _length(grip.max_mm, "grip.max_mm", fail)
    if not grip.min_mm < grip.max_mm:
        raise fail("grip.min_mm", f"grip range {grip.min_mm:g}..{grip.max_mm:g} mm is not valid")
    _check_range(grip.steps_per_inch, "grip.steps_per_inch", fail, *STEPS_PER_UNIT)

    speed = _section(
        SpeedModel,
        data.get("speed", {}),
        "speed",
        fail,
        integer=("min", "max", "default", "fast", "medium", "slow"),
    )
    if not 0 <= speed.min <= speed.max <= 254:
        shown = f"{show_value(speed.min)}..{show_value(speed.max)}"
        raise fail("speed.max", f"speed range {shown} must lie within 0..254")
    for key in ("default", "fast", "medium", "slow"):
        if not speed.min <= getattr(speed, key) <= speed.max:
            raise fail(f"speed.{key}", f"must lie within {speed.min}..{speed.max}")
    _check_range(speed.tick_us, "speed.tick_us", fail, *TICK_US, unit="us")

    serial = _section(
        SerialSettings,
        data.get("serial", {}),
        "serial",
        fail,
        integer=("baud",),
        checks={"command_symbol": _command_symbol_problem},
    )
    # 110..9600 is the arm's switch (core/baud.py); a profile may name another rate for an
    # arm or adapter set up differently, so only a rate no port can run at is refused here
    _check_range(serial.baud, "serial.baud", fail, *PROFILE_BAUD_RANGE)

    memory = data.get("memory", {})
    if not isinstance(memory, dict):
        raise fail("memory", "expected a table")
    reject_unknown(memory, ("program_steps",), where="memory", fail=fail)
    steps = require(memory, "program_steps", int, where="memory", fail=fail, default=53)
    _check_range(steps, "memory.program_steps", fail, *PROGRAM_STEPS)

    collision = _section(CollisionModel, data.get("collision", {}), "collision", fail)
    _check_collision(collision, geometry, fail)

    lines = _section(LineMoves, data.get("lines", {}), "lines", fail)
    _check_range(lines.tolerance_mm, "lines.tolerance_mm", fail, *LINE_TOLERANCE_MM, unit="mm")
    _check_range(lines.tip_speed_mm_s, "lines.tip_speed_mm_s", fail, *TIP_SPEED_MM_S)

    reject_unknown(data, _TOP_KEYS, where="", fail=fail)
    profile = ArmProfile(
        name,
        geometry,
        tuple(joints),
        grip,
        speed,
        serial,
        steps,
        collision,
        lines,
        source=str(path),
    )
    _check_path_samples(profile, fail)
    return profile


def _check_collision(c: CollisionModel, geometry: Geometry, fail) -> None:
    """The collision model must describe a body the checks can reason about."""
    _check_range(c.table_z_mm, "collision.table_z_mm", fail, -MAX_LENGTH_MM, MAX_LENGTH_MM)
    _length(c.table_margin_mm, "collision.table_margin_mm", fail, low=0.0)
    _check_range(c.base_top_mm, "collision.base_top_mm", fail, -MAX_LENGTH_MM, MAX_LENGTH_MM)
    _check_range(c.path_step_mm, "collision.path_step_mm", fail, *PATH_STEP_MM, unit="mm")
    for key in (
        "base_radius_mm",
        "finger_length_mm",
        "upper_arm_radius_mm",
        "forearm_radius_mm",
        "wrist_radius_mm",
        "finger_radius_mm",
    ):
        value = getattr(c, key)
        if not value > 0:  # a radius of zero (or less) would let a link pass through the table
            raise fail(f"collision.{key}", f"must be more than zero, got {value:g}")
        _length(value, f"collision.{key}", fail, low=0.0)
    if not c.base_top_mm > c.table_z_mm:
        raise fail(
            "collision.base_top_mm",
            f"the base column's top ({c.base_top_mm:g} mm) must lie above the table "
            f"({c.table_z_mm:g} mm)",
        )
    if not c.finger_length_mm < geometry.wrist_to_tip_mm:
        raise fail(
            "collision.finger_length_mm",
            f"the fingers ({c.finger_length_mm:g} mm) must be shorter than "
            f"geometry.wrist_to_tip_mm ({geometry.wrist_to_tip_mm:g} mm)",
        )
    if not c.finger_length_mm > 2 * c.finger_radius_mm:
        raise fail(
            "collision.finger_length_mm",
            f"a finger {c.finger_length_mm:g} mm long cannot be "
            f"{2 * c.finger_radius_mm:g} mm thick (twice finger_radius_mm)",
        )


def most_move_samples(profile: ArmProfile) -> int:
    """Samples the path check takes for the longest move the ranges allow: every joint from one
    end of its range to the other, the grip from closed to open (the profile's worst case).

    The same count as ``core/safety.py``'s ``_sample_count`` (a test keeps the two equal), in
    plain math so that loading a profile needs no numpy.
    """
    g, c = profile.geometry, profile.collision
    span = [math.radians(j.max_deg - j.min_deg) for j in profile.joints]
    h_max = 0.5 * profile.grip.max_mm + c.finger_radius_mm
    hand = g.wrist_to_tip_mm + h_max
    levers = (g.upper_arm_mm + g.forearm_mm + hand, g.forearm_mm + hand, hand, h_max)
    travel = sum(s * lever for s, lever in zip(span[1:], levers, strict=True))
    travel += 0.5 * (profile.grip.max_mm - profile.grip.min_mm)
    return max(1, math.ceil(travel / c.path_step_mm)) + 1


def _check_path_samples(profile: ArmProfile, fail) -> None:
    """The longest move the ranges allow must be checkable in bounded time."""
    n = most_move_samples(profile)
    if n > MAX_MOVE_SAMPLES:
        step = profile.collision.path_step_mm
        raise fail(
            "collision.path_step_mm",
            f"a {step:g} mm path step needs {n} samples to check the longest move these "
            f"lengths and joint ranges allow (at most {MAX_MOVE_SAMPLES}): use a larger step",
        )


def load_profile(path: Path | str) -> ArmProfile:
    """Load an arm profile file; raises ProfileError naming the file, line and key."""
    data, text = read_toml(path, ProfileError)
    return profile_from_dict(data, text, path)


def builtin_profile_text() -> str:
    return resources.files("tm_tui.core.data").joinpath("teachmover.toml").read_text("utf-8")


@cache
def default_profile() -> ArmProfile:
    """The built-in TeachMover profile (works after any kind of install)."""
    text = builtin_profile_text()
    data = parse_toml(text, "built-in teachmover.toml", ProfileError)
    return profile_from_dict(data, text, "built-in")
