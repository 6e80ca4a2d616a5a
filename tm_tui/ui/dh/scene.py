"""A D-H table as a ``Scene`` for ``ProjectedView``: links, joints, frame triads, the active
frame in green and, during the step-through, the intermediate frame being built.

No Textual here beyond the scene primitives, so the benchmark builds scenes without an app.

Links follow the D-H construction rather than a straight line between origins: from frame i-1
the path runs d along z(i-1) and then a along x(i) (standard), or a along x(i-1) and then d along
z(i) (modified), so a student sees both lengths of every link. Where one of them is 0 that is
the straight segment between the two origins.
"""

from __future__ import annotations

import math

import numpy as np

from tm_tui.core.dhtable import DHTable
from tm_tui.ui.widgets.views import Label, Marker, Polyline, Primitive, Projection, Scene

# the four views: the views' own projections, the side view being "lateral" seen along -x
VIEWS = ("iso", "front", "side", "top")
PROJECTIONS = {
    "top": Projection("top"),
    "front": Projection("front"),
    "side": Projection("lateral", heading=math.pi / 2),
    "iso": Projection("iso"),
}
TITLES = {"top": "Top x-y", "front": "Front x-z", "side": "Side y-z", "iso": "3D"}

ACTIVE_STYLE = "bold green"
STEP_STYLE = "bold magenta"
LINK_STYLE = None  # the theme's text colour
JOINT_STYLE = "cyan"
PRISMATIC_STYLE = "yellow"
BASE_STYLE = "blue"
AXIS_STYLES = ("red", "green", "blue")  # x, y, z, as the views' triads

# Who wins a shared cell (higher draws over lower). Every style has its own priority, so the
# picture never depends on the order the rasteriser happens to group equal priorities in.
P_BASE, P_LINK, P_REVOLUTE, P_PRISMATIC, P_TIP = 1, 2, 3, 4, 5
P_AXES = (8, 7, 6)  # x over y over z, like the views' own triads
P_STEP_PATH, P_ACTIVE, P_STEP = 9, 10, 11


Box = tuple[np.ndarray, np.ndarray]  # (lo, hi) corners of a 3D box, mm
MIN_HALF_SPAN = 120.0  # mm: an empty table still shows a readable patch of space


def pose_box(table: DHTable) -> Box:
    """The box around every frame origin at the current pose, with room for the triads."""
    origins = table.frames()[:, :3, 3]
    lo, hi = origins.min(axis=0), origins.max(axis=0)
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    span = max(float(half.max()), MIN_HALF_SPAN)
    half = np.maximum(half, 0.35 * span) + 0.25 * span  # margin for triads and labels
    return centre - half, centre + half


def grow_box(box: Box | None, table: DHTable) -> Box:
    """``box`` if the pose still fits in it, else a box around both (with room to spare).

    Views keep their scale while the arm moves inside the box; they zoom out only when it
    leaves, and zoom in again only when asked (or on a new table).
    """
    new = pose_box(table)
    if box is None:
        return new
    lo, hi = box
    if (new[0] >= lo).all() and (new[1] <= hi).all():
        return box
    lo, hi = np.minimum(lo, new[0]), np.maximum(hi, new[1])
    pad = 0.1 * (hi - lo)
    return lo - pad, hi + pad


def view_bounds(box: Box, projection: Projection) -> tuple[float, float, float, float]:
    """The box's outline in one view's plane (mm)."""
    lo, hi = box
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    uv = projection.project(corners)
    (umin, vmin), (umax, vmax) = uv.min(axis=0), uv.max(axis=0)
    return float(umin), float(umax), float(vmin), float(vmax)


def triad_length(box: Box) -> float:
    """Axis length of the frame triads: a sixth of the box's largest half-span."""
    lo, hi = box
    return float(max((hi - lo).max() / 12.0, 10.0))


def build_dh_scene(
    table: DHTable,
    *,
    links: bool = True,
    frames: bool = True,
    step: int = 0,
    box: Box | None = None,
) -> Scene:
    """Everything the D-H views draw for the table at its current joint values.

    ``step`` 1..4 shows the step-through of the active frame: the frame after that many of the
    four elementary motions, drawn in magenta with the path it has travelled.
    """
    length = triad_length(box if box is not None else pose_box(table))
    T = table.frames()
    origins = T[:, :3, 3]
    standard = table.convention == "standard"
    active = table.active + 1  # frame number; frame 0 is the base
    items: list[Primitive] = [Marker(origins[0], "+", 2.5, BASE_STYLE, P_BASE)]
    if links:
        items.append(Polyline(link_path(table, T), LINK_STYLE, P_LINK))
        # each joint as a stretch of its axis: z(i) in standard D-H, z(i+1) in modified
        at = T[:-1] if standard else T[1:]
        for kind, style, prio in (
            ("revolute", JOINT_STYLE, P_REVOLUTE),
            ("prismatic", PRISMATIC_STYLE, P_PRISMATIC),
        ):
            axes = [F for F, r in zip(at, table.rows, strict=True) if r.joint == kind]
            if axes:
                items.append(_joint_axes(axes, 0.45 * length, style, prio))
        items.append(Marker(origins[-1], "o", 1.5, JOINT_STYLE, P_TIP))
    if frames:
        others = [F for i, F in enumerate(T) if i != active]
        items += _axes(others, length, AXIS_STYLES, P_AXES)
        items += [Label(F[:3, 3], str(i), AXIS_STYLES[0]) for i, F in enumerate(T) if i != active]
    # the active frame always shows, in green, with its axes named (colour no longer tells them)
    items += _named_triad(T[active], length, ACTIVE_STYLE, str(active), P_ACTIVE)
    if step:
        stages = table.step_through()
        stage = stages[step - 1]
        path = np.vstack([origins[active - 1], *(s.world[:3, 3] for s in stages[:step])])
        items.append(Polyline(path, STEP_STYLE, P_STEP_PATH))
        items += _named_triad(stage.world, length * 0.8, STEP_STYLE, stage.step.op, P_STEP)
    return Scene.of(items)


def link_path(table: DHTable, T: np.ndarray) -> np.ndarray:
    """The polyline of every link along its two D-H lengths (see the module docstring)."""
    points = [T[0, :3, 3]]
    standard = table.convention == "standard"
    for i, (r, lk) in enumerate(zip(table.rows, table.chain.links, strict=True)):
        parent, child = T[i], T[i + 1]
        if standard:
            d, _ = lk.params(table.q_chain[i])
            corner = parent[:3, 3] + d * parent[:3, 2]  # after d along z(i-1)
        else:
            corner = parent[:3, 3] + r.a * parent[:3, 0]  # after a along x(i-1)
        points += [corner, child[:3, 3]]
    return np.array(points)


def _axes(frames: list[np.ndarray], length: float, styles, priorities) -> list[Polyline]:
    """The x, y and z axes of many frames as three polylines (NaN rows break them): three
    rasteriser calls per view, however many frames."""
    if not frames:
        return []
    F = np.asarray(frames)
    o = F[:, :3, 3]
    gap = np.full_like(o, np.nan)
    out = []
    for k in range(3):
        tips = o + length * F[:, :3, k]
        pts = np.stack((o, tips, gap), axis=1).reshape(-1, 3)
        out.append(Polyline(pts, styles[k], priorities[k]))
    return out


def _joint_axes(frames: list[np.ndarray], half: float, style: str, priority: int) -> Polyline:
    """Short segments along each frame's z axis, centred on its origin, as one polyline."""
    F = np.asarray(frames)
    o, z = F[:, :3, 3], F[:, :3, 2]
    gap = np.full_like(o, np.nan)
    pts = np.stack((o - half * z, o + half * z, gap), axis=1).reshape(-1, 3)
    return Polyline(pts, style, priority)


def _named_triad(F: np.ndarray, length: float, style: str, label: str, priority: int) -> list:
    """One frame in a single colour, its origin labelled and its axes named x, y, z."""
    o = F[:3, 3]
    gap = np.full(3, np.nan)
    # one polyline for the three axes (o, tip, gap): one rasteriser call
    pts = np.vstack([row for k in range(3) for row in (o, o + length * F[:3, k], gap)])
    items: list[Primitive] = [Polyline(pts, style, priority)]
    items.append(Label(o, label, style))
    for k, axis in enumerate("xyz"):
        items.append(Label(o + length * 1.1 * F[:3, k], axis, style, 0, 0))
    return items
