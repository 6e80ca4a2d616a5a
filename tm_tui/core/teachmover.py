"""The TeachMover's kinematics: its D-H chain, closed-form FK and the report's geometric IK.

Joint vector q = (trunk, shoulder, elbow, pitch, roll) in radians; elbow is relative to the upper
arm and pitch relative to the forearm (the D-H joint variables).

The arm moves in one vertical plane, the one the trunk faces. Positions in it are (r, z): r is the
signed reach along the trunk's heading (negative when the arm reaches back over its shoulder).
"Pitch to ground" P is the hand's angle in that plane, up positive, 0 pointing along the heading:
P = q2 + q3 + q4; roll R = q5. With this convention pose(q) is continuous in q, and IK returns
every configuration whose pose is the target: the trunk facing the target, or facing away from it
with the arm over its shoulder.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from tm_tui.core.arm import ArmProfile, default_profile
from tm_tui.core.dh import DHChain, DHLink
from tm_tui.core.errors import UnreachableError

HALF_PI = math.pi / 2
TWO_PI = 2 * math.pi
_EPS = 1e-9
# Joint values this close outside a limit count as on it: near a straight arm the IK angles carry
# ~1e-7 rad of rounding noise (the position does not). One half-step is ~9e-4 rad.
LIMIT_TOL = 1e-6


@dataclass(frozen=True)
class Pose:
    """Tip position (mm), pitch to ground and roll (radians)."""

    x: float
    y: float
    z: float
    pitch: float
    roll: float

    @property
    def xyz(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.z)

    def as_deg(self) -> tuple[float, float, float, float, float]:
        return (self.x, self.y, self.z, math.degrees(self.pitch), math.degrees(self.roll))


@dataclass(frozen=True)
class IKSolution:
    q: tuple[float, float, float, float, float]
    branch: str  # "elbow up", "elbow down", "over the shoulder, elbow up", ...

    @property
    def q_deg(self) -> tuple[float, ...]:
        return tuple(math.degrees(v) for v in self.q)


def teachmover_chain(profile: ArmProfile | None = None) -> DHChain:
    """The D-H chain of TEACHMOVER.md / Table 4.1 of the report, with the profile's limits."""
    p = profile or default_profile()
    g = p.geometry
    lim = [j.limits_rad for j in p.joints]
    names = [j.name for j in p.joints]
    links = [
        DHLink(d=g.base_height_mm, alpha=HALF_PI, qlim=lim[0], name=names[0]),
        DHLink(a=g.upper_arm_mm, qlim=lim[1], name=names[1]),
        DHLink(a=g.forearm_mm, qlim=lim[2], name=names[2]),
        DHLink(offset=HALF_PI, alpha=HALF_PI, qlim=lim[3], name=names[3]),
        DHLink(d=g.wrist_to_tip_mm, qlim=lim[4], name=names[4]),
    ]
    return DHChain(links, "standard", name=p.name)


def _wrap(angle: float) -> float:
    """Angle into (-pi, pi]."""
    a = math.fmod(angle + math.pi, TWO_PI)
    if a <= 0:
        a += TWO_PI
    return a - math.pi


class TeachMover:
    """Kinematics of one TeachMover-like arm, built from its profile."""

    def __init__(self, profile: ArmProfile | None = None):
        self.profile = profile or default_profile()
        g = self.profile.geometry
        self.H = g.base_height_mm
        self.La = g.upper_arm_mm
        self.Lb = g.forearm_mm
        self.L2 = g.wrist_to_tip_mm
        self.limits = tuple(j.limits_rad for j in self.profile.joints)
        self.table_z = self.profile.collision.table_z_mm
        el_lo, el_hi = self.limits[2]
        # the wrist-to-shoulder distance the elbow range allows (law of cosines on q3)
        fold = min(max(abs(el_lo), abs(el_hi)), math.pi)
        straight = 0.0 if el_lo <= 0.0 <= el_hi else min(abs(el_lo), abs(el_hi))
        self.reach_min = self._span(fold)
        self.reach_max = self._span(straight)

    def _span(self, q3: float) -> float:
        return math.sqrt(max(0.0, self.La**2 + self.Lb**2 + 2 * self.La * self.Lb * math.cos(q3)))

    @cached_property
    def chain(self) -> DHChain:
        return teachmover_chain(self.profile)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.profile.joints)

    # --- forward -------------------------------------------------------------------------------

    def fkine(self, q: Sequence[float]) -> np.ndarray:
        """Closed-form base-to-tip pose (Eq. 4.3 of the report, with n_x corrected).

        The report prints n_x = -c1 s234 c5; the product of its own matrices gives
        -c1 s234 c5 + s1 s5, which is what this returns.
        """
        q1, q2, q3, q4, q5 = q
        c1, s1 = math.cos(q1), math.sin(q1)
        c5, s5 = math.cos(q5), math.sin(q5)
        q23 = q2 + q3
        q234 = q23 + q4
        c234, s234 = math.cos(q234), math.sin(q234)
        reach = self.La * math.cos(q2) + self.Lb * math.cos(q23) + self.L2 * c234
        height = self.H + self.La * math.sin(q2) + self.Lb * math.sin(q23) + self.L2 * s234
        return np.array(
            [
                [-c1 * s234 * c5 + s1 * s5, c1 * s234 * s5 + s1 * c5, c1 * c234, c1 * reach],
                [-s1 * s234 * c5 - c1 * s5, s1 * s234 * s5 - c1 * c5, s1 * c234, s1 * reach],
                [c234 * c5, -c234 * s5, s234, height],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )

    def pose(self, q: Sequence[float]) -> Pose:
        """Tip position, pitch to ground and roll at joints q."""
        q1, q2, q3, q4, q5 = q
        q23 = q2 + q3
        q234 = q23 + q4
        reach = self.La * math.cos(q2) + self.Lb * math.cos(q23) + self.L2 * math.cos(q234)
        z = self.H + self.La * math.sin(q2) + self.Lb * math.sin(q23) + self.L2 * math.sin(q234)
        return Pose(reach * math.cos(q1), reach * math.sin(q1), z, q234, q5)

    def tip(self, q: Sequence[float]) -> tuple[float, float, float]:
        return self.pose(q).xyz

    def joint_points(self, q: Sequence[float]) -> np.ndarray:
        """(5, 3) points base, shoulder, elbow, wrist, tip: what the views draw."""
        q1, q2, q3, q4, _ = q
        c1, s1 = math.cos(q1), math.sin(q1)
        q23 = q2 + q3
        r_el = self.La * math.cos(q2)
        z_el = self.H + self.La * math.sin(q2)
        r_wr = r_el + self.Lb * math.cos(q23)
        z_wr = z_el + self.Lb * math.sin(q23)
        r_tp = r_wr + self.L2 * math.cos(q23 + q4)
        z_tp = z_wr + self.L2 * math.sin(q23 + q4)
        return np.array(
            [
                [0.0, 0.0, self.table_z],
                [0.0, 0.0, self.H],
                [r_el * c1, r_el * s1, z_el],
                [r_wr * c1, r_wr * s1, z_wr],
                [r_tp * c1, r_tp * s1, z_tp],
            ]
        )

    # --- inverse -------------------------------------------------------------------------------

    def _planar(self, r: float, z: float, P: float) -> list[tuple[float, float, float, str]]:
        """Shoulder, elbow and pitch joints placing the tip at (r, z) with pitch P to ground."""
        r0 = r - self.L2 * math.cos(P)
        z0 = z - self.L2 * math.sin(P) - self.H
        B = math.hypot(r0, z0)
        if B > self.reach_max * (1 + 1e-12) + _EPS:
            raise UnreachableError(
                "too_far",
                f"too far: the wrist would be {B:.1f} mm from the shoulder, "
                f"the arm reaches at most {self.reach_max:.1f} mm",
            )
        if B < self.reach_min - _EPS:
            raise UnreachableError(
                "too_close",
                f"too close: the wrist would be {B:.1f} mm from the shoulder, the elbow folds "
                f"far enough for no less than {self.reach_min:.1f} mm",
            )
        beta = math.atan2(z0, r0)
        La, Lb = self.La, self.Lb
        # The triangle shoulder-elbow-wrist, by atan2 and Heron's product rather than acos:
        # acos loses half its digits near a straight arm, atan2 keeps them.
        heron = math.sqrt(max(0.0, (La + Lb + B) * (Lb - La + B) * (La - Lb + B) * (La + Lb - B)))
        alpha = math.atan2(heron, La * La + B * B - Lb * Lb)  # at the shoulder
        bend = math.atan2(heron, B * B - La * La - Lb * Lb)  # |q3|, 0 when straight
        out = []
        for sign, label in ((1.0, "elbow up"), (-1.0, "elbow down")):
            q2 = beta + sign * alpha
            q3 = -sign * bend
            q4 = _wrap(P - q2 - q3)
            out.append((q2, q3, q4, label))
            if bend < LIMIT_TOL:
                break  # straight arm: both branches are the same configuration
        return out

    def ik_candidates(
        self, x: float, y: float, z: float, pitch: float, roll: float, trunk: float = 0.0
    ) -> list[IKSolution]:
        """Every geometric solution, ignoring joint limits (raises only if none exists).

        ``trunk`` is used when the tip lies on the trunk axis, where any heading will do.
        """
        r = math.hypot(x, y)
        q1 = math.atan2(y, x) if r > _EPS else trunk
        trunks = [(q1, False)]
        trunks.append((q1 - math.pi if q1 > 0 else q1 + math.pi, True))
        found: list[IKSolution] = []
        front_error: UnreachableError | None = None
        for t, back in trunks:
            try:
                # facing away from the target, the tip lies at negative reach along the heading
                planar = self._planar(-r if back else r, z, pitch)
            except UnreachableError as exc:
                front_error = front_error or (None if back else exc)
                continue
            for q2, q3, q4, label in planar:
                name = f"over the shoulder, {label}" if back else label
                found.append(IKSolution((t, q2, q3, q4, roll), name))
        if front_error is not None and not any(self.in_limits(s.q) for s in found):
            # the usual way cannot reach it; say why rather than blame the exotic branch
            raise front_error
        return found

    def ik(
        self,
        x: float,
        y: float,
        z: float,
        pitch: float,
        roll: float = 0.0,
        current: Sequence[float] | None = None,
    ) -> list[IKSolution]:
        """Every valid configuration placing the tip at (x, y, z) mm with the given pitch to
        ground and roll (radians), inside the joint limits, best first.

        Best is closest to ``current`` when given, else the report's elbow-up solution first.
        Raises UnreachableError (reason too_far, too_close, below_table or joint_limit).
        """
        if z < self.table_z - _EPS:
            raise UnreachableError(
                "below_table",
                f"below the table: z = {z:.1f} mm, the table is at {self.table_z:g} mm",
            )
        trunk = float(current[0]) if current is not None else 0.0
        candidates = self.ik_candidates(x, y, z, pitch, roll, trunk)
        valid = [sol for sol in candidates if self.in_limits(sol.q)]
        if not valid:
            # report the nearest miss: the candidate that leaves its range by the least
            sol, (i, value, lo, hi) = min(
                ((s, self._first_out_of_range(s.q)) for s in candidates),
                key=lambda item: self._violation(item[0].q),
            )
            name = self.joint_names[i]
            raise UnreachableError(
                "joint_limit",
                f"joint {i + 1} ({name}) would be {math.degrees(value):.1f} deg "
                f"({sol.branch}), its range is {math.degrees(lo):g}..{math.degrees(hi):g} deg",
            )
        if current is not None:
            cur = list(current)
            valid.sort(key=lambda s: sum(abs(a - b) for a, b in zip(s.q, cur, strict=False)))
        return valid

    def _first_out_of_range(self, q: Sequence[float]):
        for i, (value, (lo, hi)) in enumerate(zip(q, self.limits, strict=True)):
            if not lo - LIMIT_TOL <= value <= hi + LIMIT_TOL:
                return i, value, lo, hi
        return None

    def _violation(self, q: Sequence[float]) -> float:
        """How far (rad, summed) q lies outside the joint ranges."""
        return sum(max(0.0, lo - v, v - hi) for v, (lo, hi) in zip(q, self.limits, strict=True))

    def in_limits(self, q: Sequence[float]) -> bool:
        return self._first_out_of_range(q) is None

    # --- drawing help --------------------------------------------------------------------------

    @cached_property
    def reach_envelope(self) -> np.ndarray:
        """(M, 2) closed outline (r, z) of every tip position in the arm's vertical plane.

        r < 0 is behind the trunk axis (the arm reaching over its shoulder).
        """
        (s_lo, s_hi), (e_lo, e_hi), (p_lo, p_hi) = self.limits[1], self.limits[2], self.limits[3]
        q2, q3, q4 = np.meshgrid(
            np.linspace(s_lo, s_hi, 72),
            np.linspace(e_lo, e_hi, 60),
            np.linspace(p_lo, p_hi, 25),
            indexing="ij",
        )
        r = self.La * np.cos(q2) + self.Lb * np.cos(q2 + q3) + self.L2 * np.cos(q2 + q3 + q4)
        z = self.La * np.sin(q2) + self.Lb * np.sin(q2 + q3) + self.L2 * np.sin(q2 + q3 + q4)
        ang = np.arctan2(z, r).ravel()
        dist = np.hypot(r, z).ravel()
        bins = 180
        idx = ((ang + np.pi) / (2 * np.pi) * bins).astype(int) % bins
        outer = np.full(bins, np.nan)
        np.fmax.at(outer, idx, dist)
        centres = (np.arange(bins) + 0.5) / bins * 2 * np.pi - np.pi
        keep = ~np.isnan(outer)
        pts = np.column_stack(
            (outer[keep] * np.cos(centres[keep]), self.H + outer[keep] * np.sin(centres[keep]))
        )
        return np.vstack((pts, pts[:1]))
