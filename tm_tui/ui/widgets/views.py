"""``ProjectedView``: a braille wireframe of a 3D scene seen along one axis (or in 3D).

A scene is a list of primitives in millimetres (polylines, markers, labels, frame triads). A
``Projection`` maps them to a view plane (u right, v up, in mm):

- ``top``: looking down, u = x, v = y (the report's Top viewport)
- ``front``: u = x, v = z (the report's Front viewport)
- ``lateral``: u = r, v = z, where r is the reach along ``heading`` (the trunk's direction), so the
  arm's own plane is seen face-on (the report's Lateral viewport)
- ``iso``: an orthographic 3D view from ``azimuth`` / ``elevation`` (degrees)

The view keeps a stable mm-per-dot scale (it fits ``bounds`` into its size and changes only on
resize), draws mm ticks on its edges, redraws only when its scene, projection or size changes, and
posts ``ProjectedView.Clicked`` with the view-plane point under the mouse (clicks and drags).

Over a slow link only what changed goes out: a redraw compares the new cells with those on
screen and refreshes only the rows that differ (a jog rewrites a few rows, a picture that looks
the same nothing), and the scene's still layer (ticks, base, table, envelope) is rasterised once
for as long as it projects to the same dots.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from functools import cache
from typing import Literal

import numpy as np
from textual.events import MouseDown, MouseMove, MouseUp, Resize
from textual.geometry import Region
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget

from tm_tui.ui.widgets.canvas import BrailleCanvas, circle_points

ViewKind = Literal["top", "front", "lateral", "iso"]
VIEW_KINDS: tuple[ViewKind, ...] = ("lateral", "front", "top", "iso")
PLANE_AXES: dict[str, tuple[str, str]] = {
    "top": ("x", "y"),
    "front": ("x", "z"),
    "lateral": ("r", "z"),
    "iso": ("", ""),
}

# --- scene -------------------------------------------------------------------------------------


def _pts(points) -> np.ndarray:
    return np.asarray(points, dtype=float).reshape(-1, 3)


@dataclass(frozen=True, eq=False)
class Polyline:
    """A line through 3D points (mm). ``only`` limits it to some view kinds (None: all)."""

    points: np.ndarray
    style: str | None = None
    priority: int = 0
    closed: bool = False
    only: frozenset[str] | None = None


@dataclass(frozen=True, eq=False)
class Marker:
    """A symbol at a 3D point: ``x``, ``+``, ``o`` (ring) or ``dot``; size in dots (constant on
    screen, whatever the zoom)."""

    point: Sequence[float]
    kind: Literal["x", "+", "o", "dot"] = "dot"
    size: float = 2.0
    style: str | None = None
    priority: int = 0
    only: frozenset[str] | None = None


@dataclass(frozen=True, eq=False)
class Label:
    """Text placed at a 3D point, shifted by (dx, dy) cells."""

    point: Sequence[float]
    text: str
    style: str | None = None
    dx: int = 1
    dy: int = 0
    only: frozenset[str] | None = None


@dataclass(frozen=True, eq=False)
class Triad:
    """A coordinate frame: its x, y and z axes (red, green, blue) from a 4x4 transform."""

    T: np.ndarray
    length: float = 40.0
    styles: tuple[str, str, str] = ("red", "green", "blue")
    priority: int = 5
    label: str | None = None
    only: frozenset[str] | None = None


Primitive = Polyline | Marker | Label | Triad


@dataclass(frozen=True, eq=False)
class Scene:
    """What a view draws. Build a new Scene when anything changes (views compare identity).

    ``still`` holds the primitives that stay put while the others move (a base, a table, a
    reach envelope): a view rasterises them once, with its ticks, and draws only ``items`` on
    a copy of that layer for each new scene. They are drawn first, under ``items``.
    """

    items: tuple[Primitive, ...] = ()
    still: tuple[Primitive, ...] = ()

    @classmethod
    def of(cls, items: Iterable[Primitive], still: Iterable[Primitive] = ()) -> Scene:
        return cls(tuple(items), tuple(still))


# --- projection --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Projection:
    kind: ViewKind = "iso"
    azimuth: float = -55.0  # degrees, about z, for iso
    elevation: float = 25.0  # degrees above the x-y plane, for iso
    heading: float = 0.0  # radians: the plane of the lateral view (the trunk's direction)

    def project(self, points) -> np.ndarray:
        """(N, 3) points (mm) to (N, 2) view-plane coordinates (u right, v up, mm)."""
        P = _pts(points)
        x, y, z = P[:, 0], P[:, 1], P[:, 2]
        if self.kind == "top":
            return np.column_stack((x, y))
        if self.kind == "front":
            return np.column_stack((x, z))
        if self.kind == "lateral":
            return np.column_stack((x * math.cos(self.heading) + y * math.sin(self.heading), z))
        az, el = math.radians(self.azimuth), math.radians(self.elevation)
        ca, sa, ce, se = math.cos(az), math.sin(az), math.cos(el), math.sin(el)
        u = -sa * x + ca * y
        v = -se * (ca * x + sa * y) + ce * z
        return np.column_stack((u, v))

    def depth(self, points) -> np.ndarray:
        """Distance towards the viewer (larger is nearer), for ordering; iso only."""
        P = _pts(points)
        az, el = math.radians(self.azimuth), math.radians(self.elevation)
        d = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        return P @ d

    @property
    def axes(self) -> tuple[str, str]:
        return PLANE_AXES[self.kind]

    @property
    def title(self) -> str:
        if self.kind == "iso":
            return f"3D az {self.azimuth:.0f}° el {self.elevation:.0f}°"
        u, v = self.axes
        return f"{self.kind.capitalize()} {u}-{v}"

    def turned(self, d_azimuth: float = 0.0, d_elevation: float = 0.0) -> Projection:
        az = (self.azimuth + d_azimuth + 180.0) % 360.0 - 180.0
        el = max(-90.0, min(90.0, self.elevation + d_elevation))
        return replace(self, azimuth=az, elevation=el)


def nice_step(minimum: float) -> float:
    """The smallest 1-2-2.5-5 x 10^k step of at least ``minimum``."""
    if minimum <= 0 or not math.isfinite(minimum):
        return 1.0
    k = 10 ** math.floor(math.log10(minimum))
    for m in (1, 2, 2.5, 5, 10):
        if m * k >= minimum - 1e-9:
            return m * k
    return 10 * k


def scene_points(scene: Scene, kind: str | None = None) -> np.ndarray:
    """Every 3D point of a scene (mm) that a view of ``kind`` would draw, as (N, 3)."""
    items = [
        it
        for it in (*scene.still, *scene.items)
        if kind is None or it.only is None or kind in it.only
    ]
    chunks = [_item_points(it) for it in items]
    return np.vstack(chunks) if chunks else np.zeros((0, 3))


def _item_points(it: Primitive) -> np.ndarray:
    """The 3D points of one primitive: a polyline's, a triad's origin and axis tips, or the
    point a marker or label sits on."""
    if isinstance(it, Polyline):
        return _pts(it.points)
    if isinstance(it, Triad):
        T = np.asarray(it.T, dtype=float)
        return np.vstack((T[:3, 3], T[:3, 3] + it.length * T[:3, :3].T))
    return _pts(it.point)


def fit_bounds(
    scene: Scene, projection: Projection, margin: float = 0.08, minimum: float = 10.0
) -> tuple[float, float, float, float]:
    """View-plane bounds (mm) that hold the whole scene with a margin.

    For ``iso`` the bounds hold the scene's bounding sphere, so turning the view keeps the
    scale. Call it when the scene's extent changes (a new chain), not on every frame, or the
    scale would jump as things move.
    """
    P = scene_points(scene, projection.kind)
    if len(P) == 0:
        return (-minimum, minimum, -minimum, minimum)
    if projection.kind == "iso":
        lo, hi = P.min(axis=0), P.max(axis=0)
        c = (lo + hi) / 2
        r = max(float(np.linalg.norm(hi - lo)) / 2, minimum / 2) * (1 + margin)
        cu, cv = projection.project(c[None, :])[0]
        return (cu - r, cu + r, cv - r, cv + r)
    uv = projection.project(P)
    (umin, vmin), (umax, vmax) = uv.min(axis=0), uv.max(axis=0)
    pad = max(umax - umin, vmax - vmin, minimum) * margin
    return (umin - pad, umax + pad, vmin - pad, vmax + pad)


@dataclass
class ViewTransform:
    """View-plane mm <-> canvas dots for one size; dots are treated as square."""

    width: int  # cells
    height: int
    bounds: tuple[float, float, float, float]  # umin, umax, vmin, vmax (mm)
    mm_per_dot: float = field(init=False)
    cu: float = field(init=False)
    cv: float = field(init=False)

    def __post_init__(self) -> None:
        umin, umax, vmin, vmax = self.bounds
        dw, dh = max(1, self.width * 2 - 2), max(1, self.height * 4 - 2)
        self.mm_per_dot = max((umax - umin) / dw, (vmax - vmin) / dh, 1e-6)
        self.cu, self.cv = (umin + umax) / 2, (vmin + vmax) / 2

    def to_dots(self, uv: np.ndarray) -> np.ndarray:
        s = self.mm_per_dot
        x = (uv[:, 0] - self.cu) / s + self.width  # centre of a 2*width dot canvas
        y = self.height * 2 - (uv[:, 1] - self.cv) / s
        return np.column_stack((x, y))

    def to_plane(self, x_dot: float, y_dot: float) -> tuple[float, float]:
        s = self.mm_per_dot
        return (x_dot - self.width) * s + self.cu, (self.height * 2 - y_dot) * s + self.cv


# --- the widget --------------------------------------------------------------------------------


class ProjectedView(Widget):
    """A braille (or ASCII) wireframe view of a ``Scene`` through a ``Projection``."""

    DEFAULT_CSS = """
    ProjectedView {
        width: 1fr;
        height: 1fr;
        min-width: 12;
        min-height: 4;
    }
    """

    class Clicked(Message):
        """The mouse pressed (or dragged) at view-plane point (u, v) mm of ``view``."""

        def __init__(self, view: ProjectedView, u: float, v: float, drag: bool) -> None:
            super().__init__()
            self.view = view
            self.u = u
            self.v = v
            self.drag = drag

        @property
        def control(self) -> ProjectedView:
            return self.view

        @property
        def kind(self) -> str:
            return self.view.projection.kind

    def __init__(
        self,
        projection: Projection,
        *,
        bounds: tuple[float, float, float, float] = (-500.0, 500.0, -500.0, 500.0),
        ascii: bool = False,
        ticks: bool = True,
        title: str | None = None,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
    ) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self._projection = projection
        self._bounds = bounds
        self.ascii = ascii
        self.ticks = ticks
        self._title = title
        self._scene = Scene()
        # what the terminal shows: one strip per row, and the cells they were made from
        self._strips: list[Strip] | None = None
        self._cells: tuple[np.ndarray, np.ndarray] | None = None  # code points, style ids
        self._style_ids: dict[str | None, int] = {}
        self._stale = False  # the picture no longer matches the scene
        self._redraw_queued = False
        self._still: tuple[tuple, BrailleCanvas] | None = None  # (key, still layer)
        self._transform: ViewTransform | None = None
        self._dragging = False
        self.render_count = 0  # how many times the picture was rasterised (tests, bench)

    # --- state ---------------------------------------------------------------------------------

    @property
    def projection(self) -> Projection:
        return self._projection

    @projection.setter
    def projection(self, value: Projection) -> None:
        if value != self._projection:
            self._projection = value
            self._invalidate()

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self._bounds

    @bounds.setter
    def bounds(self, value: tuple[float, float, float, float]) -> None:
        if value != self._bounds:
            self._bounds = value
            self._transform = None
            self._invalidate()

    @property
    def scene(self) -> Scene:
        return self._scene

    def set_scene(self, scene: Scene, *, fit: bool = False) -> None:
        """Show ``scene`` (a new object: views compare identity). ``fit=True`` also sets the
        bounds to hold it (do that when its extent changes, not every frame)."""
        if fit:
            self.bounds = fit_bounds(scene, self._projection)
        if scene is not self._scene:
            self._scene = scene
            self._invalidate()

    @property
    def title(self) -> str:
        return self._title if self._title is not None else self._projection.title

    @title.setter
    def title(self, value: str | None) -> None:
        if value != self._title:
            self._title = value
            self._invalidate()

    def _invalidate(self) -> None:
        """The picture changed: redraw once, after the caller's other changes (a new scene,
        projection and title in one handler make one picture), and send the rows it changed."""
        if self._strips is None:
            # nothing drawn yet, or forgotten with a refresh already asked for: drawn whole
            # when Textual asks. No refresh here: a hidden view that asks for one on every
            # change (the Waypoints pane's, behind the Command pane) makes Textual lay out the
            # whole screen again for each frame
            return
        self._stale = True
        if not self._redraw_queued:
            self._redraw_queued = True
            self.call_next(self._redraw)

    def _forget_picture(self) -> None:
        """Drop what is on screen: the next frame draws the view whole."""
        self._strips = None
        self._cells = None
        self._stale = False
        self.refresh()

    def notify_style_update(self) -> None:
        # a new theme or class may change the background the strips were drawn on; Textual
        # does not always refresh after telling us (the rules may be the same), and a view
        # with no picture asks for none, so ask here: it would never be drawn again otherwise
        super().notify_style_update()
        if self._strips is not None:
            self._forget_picture()

    def on_resize(self, event: Resize) -> None:
        self._transform = None
        self._forget_picture()

    @property
    def transform(self) -> ViewTransform:
        w, h = self.size.width, self.size.height
        t = self._transform
        if t is None or t.width != w or t.height != h:
            t = self._transform = ViewTransform(w, h, self._bounds)
        return t

    # --- drawing -------------------------------------------------------------------------------

    def render_line(self, y: int) -> Strip:
        # while a redraw is queued the old picture stays: it is what the other rows show
        if self._strips is None or len(self._strips) != self.size.height:
            canvas, codes, color = self._rasterise()
            self._strips = self._to_strips(canvas, codes, color)
            self._cells = (codes, self._style_id_cells(canvas, color))
        if 0 <= y < len(self._strips):
            return self._strips[y]
        return Strip.blank(self.size.width, self.rich_style)

    def _redraw(self) -> None:
        """Rasterise the scene and refresh only the rows whose cells changed (from the first
        to the last changed cell of each): a jog rewrites a few rows, an unchanged picture
        nothing."""
        self._redraw_queued = False
        if not self._stale:
            return
        self._stale = False
        w, h = self.size.width, self.size.height
        old = self._cells
        if self._strips is None or old is None or old[0].shape != (h, w):
            self._forget_picture()
            return
        if not self.is_on_screen:  # a hidden pane's view: drawn whole when it shows again
            self._forget_picture()
            return
        canvas, codes, color = self._rasterise()
        ids = self._style_id_cells(canvas, color)
        changed = (codes != old[0]) | (ids != old[1])
        rows = np.flatnonzero(changed.any(axis=1)).tolist()
        self._cells = (codes, ids)
        if not rows:
            return
        strips = self._to_strips(canvas, codes, color, rows)
        regions = []
        for y, strip in zip(rows, strips, strict=True):
            self._strips[y] = strip
            cols = np.flatnonzero(changed[y])
            first, last = int(cols[0]), int(cols[-1])
            regions.append(Region(first, y, last - first + 1, 1))
        self.refresh(*regions)

    def _rasterise(self) -> tuple[BrailleCanvas, np.ndarray, np.ndarray]:
        canvas = self.paint(self.size.width, self.size.height)
        codes, color = canvas.cell_codes()
        return canvas, codes, color

    def _to_strips(
        self,
        canvas: BrailleCanvas,
        codes: np.ndarray,
        color: np.ndarray,
        rows: list[int] | None = None,
    ) -> list[Strip]:
        w = self.size.width
        return [Strip(row, w) for row in canvas.segments(codes, color, self.rich_style, rows)]

    def _style_id_cells(self, canvas: BrailleCanvas, color: np.ndarray) -> np.ndarray:
        """Each cell's style as an id that means the same style in every picture of this view
        (a canvas numbers its styles in the order they were drawn)."""
        ids = self._style_ids
        lut = np.array([ids.setdefault(st, len(ids)) for st in canvas.styles], dtype=np.int32)
        return lut[color]

    def draw(self) -> list[Strip]:
        """Rasterise the scene now; returns one strip per row."""
        canvas, codes, color = self._rasterise()
        return self._to_strips(canvas, codes, color)

    def paint(self, width: int, height: int) -> BrailleCanvas:
        """The scene on a fresh canvas of ``width`` x ``height`` cells (no Textual needed)."""
        self.render_count += 1
        if width < 2 or height < 1:
            return BrailleCanvas(width, height, ascii=self.ascii)
        tf = self.transform if (width, height) == tuple(self.size) else None
        tf = tf or ViewTransform(width, height, self._bounds)
        canvas = self._still_layer(width, height, tf).copy()
        render_items(canvas, self._scene.items, self._projection, tf)
        title = self.title
        if self.ascii:  # a terminal without braille may lack the degree sign too
            title = title.replace("°", "").encode("ascii", "replace").decode()
        canvas.text(0, 0, title[:width], "bold")
        return canvas

    def _still_layer(self, width: int, height: int, tf: ViewTransform) -> BrailleCanvas:
        """The ticks and the scene's still primitives, rasterised once for as long as they
        project to the same dots (a trunk jog turns the lateral view's plane with the arm,
        so its base and envelope look the same)."""
        kind = self._projection.kind
        items = _visible(self._scene.still, kind)
        chunks = [_item_points(it) for it in items]
        dots = tf.to_dots(self._projection.project(np.vstack(chunks))) if chunks else None
        key = (
            (width, height, tf.mm_per_dot, tf.cu, tf.cv, kind, self.ticks, self.ascii),
            tuple(_describe(it) for it in items),
            None if dots is None else np.round(dots, 4).tobytes(),
        )
        if self._still is None or self._still[0] != key:
            canvas = BrailleCanvas(width, height, ascii=self.ascii)
            render_still(canvas, items, self._projection, tf, ticks=self.ticks)
            self._still = (key, canvas)
        return self._still[1]

    # --- mouse ---------------------------------------------------------------------------------

    def _post_click(self, event, drag: bool) -> None:
        gx, gy = self.gutter.left, self.gutter.top
        px, py = event.pointer_x - gx, event.pointer_y - gy
        # whole-cell mouse reports mean "somewhere in this cell": take its centre
        if px == int(px):
            px += 0.5
        if py == int(py):
            py += 0.5
        u, v = self.transform.to_plane(px * 2, py * 4)
        self.post_message(self.Clicked(self, u, v, drag))

    def on_mouse_down(self, event: MouseDown) -> None:
        if event.button != 1:
            return
        self._dragging = True
        self.capture_mouse()
        self._post_click(event, drag=False)
        event.stop()

    def on_mouse_move(self, event: MouseMove) -> None:
        if self._dragging and event.button == 1:
            self._post_click(event, drag=True)
            event.stop()

    def on_mouse_up(self, event: MouseUp) -> None:
        if self._dragging:
            self._dragging = False
            self.release_mouse()
            event.stop()


# --- rasterising a scene -----------------------------------------------------------------------

TICK_STYLE = "bright_black"
_DOT = ord(".")


class _DrawBatch:
    """Segments and dots grouped by (priority, style): one canvas call per group, drawn in
    priority order (the numpy cost is per call, so a scene of 60 primitives costs ~10 calls)."""

    def __init__(self) -> None:
        self.segs: dict[tuple[int, str | None], list[np.ndarray]] = {}
        self.dots: dict[tuple[int, str | None], list[np.ndarray]] = {}

    def seg(self, priority: int, style: str | None, a: np.ndarray, b: np.ndarray) -> None:
        self.segs.setdefault((priority, style), []).append(np.hstack((a, b)))

    def dot(self, priority: int, style: str | None, xy: np.ndarray) -> None:
        self.dots.setdefault((priority, style), []).append(xy)

    def polyline(self, priority: int, style: str | None, xy: np.ndarray, closed: bool) -> None:
        if closed and len(xy) > 2:
            xy = np.vstack((xy, xy[:1]))
        if len(xy) == 1:
            self.dot(priority, style, xy)
            return
        a, b = xy[:-1], xy[1:]
        ok = ~(np.isnan(a).any(axis=1) | np.isnan(b).any(axis=1))
        self.seg(priority, style, a[ok], b[ok])

    def draw(self, canvas: BrailleCanvas) -> None:
        # by priority, then in the scene's order (a set here would make equal priorities
        # race: hash order changes from run to run)
        keys = sorted(dict.fromkeys([*self.segs, *self.dots]), key=lambda k: k[0])
        for key in keys:
            priority, style = key
            if key in self.segs:
                seg = np.vstack(self.segs[key])
                canvas.lines(seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3], style, priority)
            if key in self.dots:
                xy = np.vstack(self.dots[key])
                canvas.points(xy[:, 0], xy[:, 1], style, priority)


@cache
def _disc(r: float) -> np.ndarray:
    g = np.arange(-math.ceil(r), math.ceil(r) + 1)
    gx, gy = np.meshgrid(g, g)
    inside = gx**2 + gy**2 <= r * r + 0.25
    return np.column_stack((gx[inside], gy[inside])).astype(float)


def _visible(items: Iterable[Primitive], kind: str) -> list[Primitive]:
    return [it for it in items if it.only is None or kind in it.only]


def _describe(it: Primitive) -> tuple:
    """Everything about a primitive but its points: with its projected dots, what decides
    how it is drawn."""
    return (type(it), *(v for k, v in vars(it).items() if k not in ("points", "point", "T")))


def render_scene(
    canvas: BrailleCanvas,
    scene: Scene,
    projection: Projection,
    tf: ViewTransform,
    *,
    ticks: bool = True,
) -> None:
    """Draw ``scene`` on ``canvas`` through ``projection`` and ``tf`` (plain numpy + rich):
    the ticks and the still primitives, then the others over them."""
    kind = projection.kind
    render_still(canvas, _visible(scene.still, kind), projection, tf, ticks=ticks)
    render_items(canvas, scene.items, projection, tf)


def render_still(
    canvas: BrailleCanvas,
    items: Sequence[Primitive],
    projection: Projection,
    tf: ViewTransform,
    *,
    ticks: bool = True,
) -> None:
    """The layer under the moving parts: mm ticks (not in 3D) and ``items``."""
    if ticks and projection.kind != "iso":
        _draw_ticks(canvas, tf)
    render_items(canvas, items, projection, tf)


def render_items(
    canvas: BrailleCanvas,
    items: Iterable[Primitive],
    projection: Projection,
    tf: ViewTransform,
) -> None:
    """Draw the primitives of ``items`` that a view of this projection shows."""
    items = _visible(items, projection.kind)
    # every 3D point of the scene projected in one numpy pass, then sliced per primitive
    chunks = [_item_points(it) for it in items]
    if not chunks:
        return
    sizes = [len(c) for c in chunks]
    xy_all = tf.to_dots(projection.project(np.vstack(chunks)))
    starts = np.cumsum([0, *sizes])
    batch = _DrawBatch()
    labels: list[tuple[Label, np.ndarray]] = []
    wmax, hmax = canvas.dot_width - 1, canvas.dot_height - 1
    for it, a, b in zip(items, starts[:-1], starts[1:], strict=True):
        xy = xy_all[a:b]
        if isinstance(it, Polyline):
            if len(xy):
                batch.polyline(it.priority, it.style, xy, it.closed)
        elif isinstance(it, Marker):
            r = it.size
            # a marker beyond the view sits on its edge, so a far target stays visible
            x = min(max(xy[0, 0], r), wmax - r)
            y = min(max(xy[0, 1], r), hmax - r)
            if it.kind == "x":
                batch.seg(
                    it.priority,
                    it.style,
                    np.array([[x - r, y - r], [x - r, y + r]]),
                    np.array([[x + r, y + r], [x + r, y - r]]),
                )
            elif it.kind == "+":
                batch.seg(
                    it.priority,
                    it.style,
                    np.array([[x - r, y], [x, y - r]]),
                    np.array([[x + r, y], [x, y + r]]),
                )
            elif it.kind == "o":
                batch.polyline(it.priority, it.style, circle_points(x, y, r), False)
            else:  # a filled blob: a tiny disc of dots
                batch.dot(it.priority, it.style, _disc(r) + (x, y))
        elif isinstance(it, Triad):
            for k in (2, 1, 0):  # x last, so it wins a shared cell
                batch.seg(it.priority + (2 - k), it.styles[k], xy[:1], xy[k + 1 : k + 2])
            if it.label:
                labels.append((Label(None, it.label, it.styles[0], 1, 0), xy[0]))
        elif isinstance(it, Label):
            labels.append((it, xy[0]))
    batch.draw(canvas)
    # labels last, so lines never cut through their text
    for lab, (x, y) in labels:
        canvas.text(int(x // 2) + lab.dx, int(y // 4) + lab.dy, lab.text, lab.style)


def _draw_ticks(canvas: BrailleCanvas, tf: ViewTransform) -> None:
    """mm labels along the bottom and left edges, with faint dotted zero axes."""
    s = tf.mm_per_dot
    w, h = canvas.width, canvas.height
    umin, umax = tf.to_plane(0, 0)[0], tf.to_plane(w * 2, 0)[0]
    vmax, vmin = tf.to_plane(0, 0)[1], tf.to_plane(0, h * 4)[1]
    # a label every 7+ cells across and 3+ rows down (a cell is 2 dots wide, 4 tall)
    du = nice_step(7 * 2 * s)
    dv = nice_step(3 * 4 * s)
    # faint zero axes, drawn as every other dot so they read as guides, not as parts
    if umin < 0 < umax:
        x0 = tf.to_dots(np.array([[0.0, 0.0]]))[0, 0]
        ys = np.arange(0, h * 4, 2)
        canvas.points(np.full(ys.shape, x0), ys, TICK_STYLE, -10, glyphs=_DOT)
    if vmin < 0 < vmax:
        y0 = tf.to_dots(np.array([[0.0, 0.0]]))[0, 1]
        xs = np.arange(0, w * 2, 2)
        canvas.points(xs, np.full(xs.shape, y0), TICK_STYLE, -10, glyphs=_DOT)
    bottom = h - 1
    first = math.ceil(umin / du) * du
    for u in np.arange(first, umax + 1e-9, du):
        col = int(tf.to_dots(np.array([[u, 0.0]]))[0, 0] // 2)
        text = f"{u:g}"
        start = col - len(text) // 2
        if start < 0 or start + len(text) > w:
            continue
        canvas.text(start, bottom, text, TICK_STYLE)
    if h >= 4:
        first = math.ceil(vmin / dv) * dv
        for v in np.arange(first, vmax + 1e-9, dv):
            row = int(tf.to_dots(np.array([[0.0, v]]))[0, 1] // 4)
            if 1 <= row < bottom:  # keep the title row and the u labels clear
                canvas.text(0, row, f"{v:g} ", TICK_STYLE)  # a gap before the picture
