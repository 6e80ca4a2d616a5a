"""The TeachMover as a ``Scene`` for ``ProjectedView``: links, joints, fingers, base, table,
target marker, reach envelope, frame triads and the ghost of the arm's actual pose.

Plain numpy (no Textual), so the benchmark and tests can build scenes without an app.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from tm_tui.core.teachmover import TeachMover
from tm_tui.ui.widgets.views import Label, Marker, Polyline, Primitive, Scene, Triad

SIDE = frozenset({"front", "lateral"})
TOP = frozenset({"top"})
ISO = frozenset({"iso"})
LATERAL = frozenset({"lateral"})
FRONT = frozenset({"front"})

# a small palette: a terminal gets a colour code for every change of colour along a row, so
# parts that the theme shows in the same colour share one style (the hand was bright_cyan,
# which the default theme draws exactly as cyan, but every joint beside it cost a new code)
LINK_STYLE = None  # the theme's text colour: readable on dark and light backgrounds
JOINT_STYLE = "cyan"
HAND_STYLE = JOINT_STYLE
BASE_STYLE = "blue"
TABLE_STYLE = "bright_black"
ENVELOPE_STYLE = "bright_black"
GHOST_STYLE = "magenta"
TARGET_STYLES = {"ok": "green", "unreachable": "yellow", "limit": "yellow", "collision": "red"}

# how far the views show, mm (the arm reaches ~452 mm from the trunk axis, ~650 mm up)
REACH_BOX = 480.0


def view_bounds(kind: str) -> tuple[float, float, float, float]:
    """Stable view-plane bounds (mm) per view kind: the whole workspace, table included."""
    r = REACH_BOX
    if kind == "top":
        return (-260.0, r, -r, r)
    if kind == "front":
        return (-260.0, r, -40.0, 680.0)
    if kind == "lateral":
        return (-r, r, -40.0, 680.0)
    # iso: a sphere around the workspace, so the scale does not change as the view turns
    return (-520.0, 520.0, -330.0, 470.0)


def hand_geometry(arm: TeachMover, q: Sequence[float], grip_mm: float) -> list[np.ndarray]:
    """Polylines (mm) of the gripper: the palm bar and the two fingers, opened ``grip_mm``."""
    T = arm.fkine(q)
    approach = T[:3, 2]  # along the hand, wrist to tip
    opening = T[:3, 1]  # the fingers part along the tool's y axis (horizontal at roll 0)
    tip = T[:3, 3]
    finger = arm.profile.collision.finger_length_mm
    palm = tip - finger * approach
    half = grip_mm / 2 + arm.profile.collision.finger_radius_mm / 2
    a, b = palm + half * opening, palm - half * opening
    return [
        np.vstack((a, b)),
        np.vstack((a, a + finger * approach)),
        np.vstack((b, b + finger * approach)),
    ]


def _circle(radius: float, z: float, n: int = 32) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi, n + 1)
    return np.column_stack((radius * np.cos(t), radius * np.sin(t), np.full(t.shape, z)))


def arm_primitives(
    arm: TeachMover,
    q: Sequence[float],
    grip_mm: float,
    *,
    style: str | None = LINK_STYLE,
    joint_style: str | None = JOINT_STYLE,
    hand_style: str | None = HAND_STYLE,
    priority: int = 3,
) -> list[Primitive]:
    """The links, joints and gripper of the arm at joints q (rad)."""
    pts = arm.joint_points(q)  # base (on the table), shoulder, elbow, wrist, tip
    T = arm.fkine(q)
    palm = T[:3, 3] - arm.profile.collision.finger_length_mm * T[:3, 2]
    chain = np.vstack((pts[1:4], palm))
    items: list[Primitive] = [Polyline(chain, style, priority)]
    items += [Polyline(p, hand_style, priority + 1) for p in hand_geometry(arm, q, grip_mm)]
    items += [Marker(p, "dot", 1.2, joint_style, priority + 2) for p in pts[1:4]]
    return items


def base_primitives(
    arm: TeachMover, heading: float, iso_azimuth_deg: float = -55.0
) -> list[Primitive]:
    """The base column and trunk, and the table line; drawn per view for a clear outline."""
    c = arm.profile.collision
    R, top, H, table = c.base_radius_mm, c.base_top_mm, arm.H, arm.table_z
    h = np.array([math.cos(heading), math.sin(heading), 0.0])
    items: list[Primitive] = []
    # side views: the column is a rectangle, then the trunk up to the shoulder
    side = lambda d, only: Polyline(  # noqa: E731
        np.array(
            [
                -R * d + [0, 0, table],
                -R * d + [0, 0, top],
                R * d + [0, 0, top],
                R * d + [0, 0, table],
            ]
        ),
        BASE_STYLE,
        1,
        only=only,
    )
    items.append(side(h, LATERAL))
    items.append(side(np.array([1.0, 0.0, 0.0]), FRONT))
    items.append(Polyline(np.array([[0, 0, top], [0, 0, H]]), BASE_STYLE, 2, only=SIDE | ISO))
    items.append(Polyline(_circle(R, top), BASE_STYLE, 1, only=TOP | ISO))
    items.append(Polyline(_circle(R, table), BASE_STYLE, 1, only=ISO))
    # the iso view's column silhouette: two verticals on the sides the viewer sees
    side_dir = np.array(
        [-math.sin(math.radians(iso_azimuth_deg)), math.cos(math.radians(iso_azimuth_deg)), 0.0]
    )
    for s in (-1.0, 1.0):
        p = s * R * side_dir
        items.append(
            Polyline(np.vstack((p + [0, 0, table], p + [0, 0, top])), BASE_STYLE, 1, only=ISO)
        )
    # the world axes in 3D, so a turned view stays readable
    corner = np.array([-REACH_BOX / 2, -REACH_BOX, table])
    frame = np.eye(4)
    frame[:3, 3] = corner
    items.append(Triad(frame, 90.0, priority=0, only=ISO))
    for name, axis, st in (
        ("x", (1, 0, 0), "red"),
        ("y", (0, 1, 0), "green"),
        ("z", (0, 0, 1), "blue"),
    ):
        items.append(Label(corner + 110 * np.array(axis), name, st, 0, 0, only=ISO))
    # the table: a line in the side views, a square outline in 3D
    far = 2000.0
    items.append(
        Polyline(np.array([-far * h, far * h]) + [0, 0, table], TABLE_STYLE, 0, only=LATERAL)
    )
    items.append(
        Polyline(np.array([[-far, 0, table], [far, 0, table]]), TABLE_STYLE, 0, only=FRONT)
    )
    sq = REACH_BOX
    items.append(
        Polyline(
            np.array([[-sq / 2, -sq, 0], [sq, -sq, 0], [sq, sq, 0], [-sq / 2, sq, 0]])
            + [0, 0, table],
            TABLE_STYLE,
            0,
            closed=True,
            only=ISO,
        )
    )
    return items


def envelope_primitive(arm: TeachMover, heading: float) -> Polyline:
    """The reach envelope in the trunk's plane, for the lateral view."""
    env = arm.reach_envelope
    h = np.array([math.cos(heading), math.sin(heading)])
    pts = np.column_stack((env[:, 0] * h[0], env[:, 0] * h[1], env[:, 1]))
    # nothing reaches below the table: clip the outline there for a truthful picture
    pts[:, 2] = np.maximum(pts[:, 2], arm.table_z)
    return Polyline(pts, ENVELOPE_STYLE, -5, only=LATERAL)


def target_primitives(xyz: Sequence[float], status: str, *, ascii: bool = False) -> list[Primitive]:
    """The target: a small green ring when reachable, a yellow X when not, a large red X on
    collision (as in the report)."""
    style = TARGET_STYLES.get(status, "yellow")
    if status == "ok":
        return [Marker(xyz, "o", 2.5, style, 8)]
    size = 5.0 if status == "collision" else 3.5
    return [Marker(xyz, "x", size, style, 9)]


def build_arm_scene(
    arm: TeachMover,
    q: Sequence[float],
    grip_mm: float,
    *,
    target: Sequence[float] | None = None,
    status: str = "ok",
    ghost: tuple[Sequence[float], float] | None = None,
    triads: bool = False,
    envelope: bool = True,
    iso_azimuth_deg: float = -55.0,
) -> Scene:
    """Everything the Command pane's views draw, for model joints q (rad) and grip (mm).

    ``ghost`` is the arm's actual pose (q rad, grip mm), drawn faintly under the model.
    """
    heading = float(q[0])
    # the still layer: what a view rasterises once (the lateral view turns with the trunk, so
    # its base and envelope stay put there too)
    still: list[Primitive] = []
    if envelope:
        still.append(envelope_primitive(arm, heading))
    still += base_primitives(arm, heading, iso_azimuth_deg)
    items: list[Primitive] = []
    if ghost is not None:
        gq, gg = ghost
        items += arm_primitives(
            arm,
            gq,
            gg,
            style=GHOST_STYLE,
            joint_style=GHOST_STYLE,
            hand_style=GHOST_STYLE,
            priority=1,
        )
    items += arm_primitives(arm, q, grip_mm)
    if triads:
        frames = arm.chain.fkine_all(q)
        for i, F in enumerate(frames):
            items.append(Triad(F, 35.0, label=str(i), priority=6))
    if target is not None:
        items += target_primitives(target, status)
    return Scene.of(items, still)


# --- the gauges (the report's Pitch and Roll-and-Grip viewports) ------------------------------
# Drawn in a unit square through the "front" projection (u = x, v = z); the gauges' own clicks
# come back in the same units.

GAUGE_BOUNDS = (-1.3, 1.3, -1.15, 1.15)
GRIP_INNER = 0.12  # gauge radius of closed fingers
GRIP_SPAN = 0.8  # gauge radius added by a fully open gripper


def _g(points) -> np.ndarray:
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.column_stack((p[:, 0], np.zeros(len(p)), p[:, 1]))


def _ring(n: int = 40) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi, n + 1)
    return _g(np.column_stack((np.cos(t), np.sin(t))))


def pitch_gauge_scene(pitch_deg: float, style: str = "green") -> Scene:
    """The hand seen from the side: its angle to the ground (the table line)."""
    a = math.radians(pitch_deg)
    d = np.array([math.cos(a), math.sin(a)])
    n = np.array([-d[1], d[0]])
    wrist = -0.55 * d
    palm = 0.25 * d
    items: list[Primitive] = [
        Polyline(_ring(), TABLE_STYLE, 0),
        Polyline(_g([[-1.25, 0], [1.25, 0]]), TABLE_STYLE, 0),
        Polyline(_g([wrist, palm]), LINK_STYLE, 3),
        Polyline(_g([palm + 0.22 * n, palm - 0.22 * n]), HAND_STYLE, 4),
        Polyline(_g([palm + 0.22 * n, 0.95 * d + 0.22 * n]), HAND_STYLE, 4),
        Polyline(_g([palm - 0.22 * n, 0.95 * d - 0.22 * n]), HAND_STYLE, 4),
        Marker(_g([d])[0], "dot", 1.5, style, 6),
    ]
    return Scene.of(items)


def roll_grip_scene(roll_deg: float, grip_mm: float, max_grip_mm: float) -> Scene:
    """The hand seen along its axis: the fingers' roll and how far apart they are."""
    a = math.radians(roll_deg)
    s = np.array([math.cos(a), math.sin(a)])  # the direction the fingers part
    n = np.array([-s[1], s[0]])
    r = GRIP_INNER + GRIP_SPAN * (grip_mm / max_grip_mm if max_grip_mm > 0 else 0.0)
    items: list[Primitive] = [Polyline(_ring(), TABLE_STYLE, 0)]
    for side in (-1.0, 1.0):
        c = side * r * s
        items.append(Polyline(_g([c + 0.35 * n, c - 0.35 * n]), HAND_STYLE, 4))
    items.append(Marker(_g([r * s])[0], "dot", 1.5, "green", 6))
    items.append(Polyline(_g([[0, 0], 0.1 * n]), TABLE_STYLE, 1))  # "up" of the hand
    return Scene.of(items)


def roll_grip_from_click(
    u: float, v: float, roll_deg: float, max_grip_mm: float
) -> tuple[float, float]:
    """A click in the roll-and-grip gauge: (roll deg, grip mm). The fingers are symmetric, so
    the roll is the click's angle or its opposite, whichever is nearer the current roll."""
    angle = math.degrees(math.atan2(v, u))
    best = min((angle + k * 180.0 for k in range(-3, 4)), key=lambda r: abs(r - roll_deg))
    grip = (math.hypot(u, v) - GRIP_INNER) / GRIP_SPAN * max_grip_mm
    return best, max(0.0, min(max_grip_mm, grip))


def pitch_from_click(u: float, v: float) -> float:
    return math.degrees(math.atan2(v, u))
