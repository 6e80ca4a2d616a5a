"""ProjectedView: projections, stable scale, redraw only on change, clicks in view-plane mm."""

import math

import numpy as np
import pytest
from textual.app import App, ComposeResult

from tm_tui.core.teachmover import TeachMover
from tm_tui.ui.widgets.arm_scene import build_arm_scene, view_bounds
from tm_tui.ui.widgets.canvas import BrailleCanvas
from tm_tui.ui.widgets.views import (
    Marker,
    Polyline,
    ProjectedView,
    Projection,
    Scene,
    ViewTransform,
    fit_bounds,
    nice_step,
    render_scene,
)

P = np.array([[100.0, 50.0, 200.0]])


@pytest.mark.parametrize(
    ("kind", "uv"),
    [("top", (100, 50)), ("front", (100, 200)), ("lateral", (math.hypot(100, 50), 200))],
)
def test_plane_projections(kind, uv):
    heading = math.atan2(50, 100)
    assert Projection(kind, heading=heading).project(P)[0] == pytest.approx(uv)


def test_iso_projection_turns_with_azimuth_and_elevation():
    # seen from +x (azimuth 0, elevation 0), +y is to the right and z up
    p = Projection("iso", azimuth=0.0, elevation=0.0)
    assert p.project(P)[0] == pytest.approx((50, 200))
    # seen from straight above, z no longer shows
    top = Projection("iso", azimuth=0.0, elevation=90.0)
    assert top.project(P)[0] == pytest.approx((50, -100))
    turned = p.turned(d_azimuth=190.0, d_elevation=100.0)
    assert turned.azimuth == pytest.approx(-170.0) and turned.elevation == 90.0


def test_transform_round_trip_and_square_dots():
    tf = ViewTransform(40, 12, (-500, 500, -100, 700))
    uv = np.array([[123.0, 456.0], [-400.0, 0.0]])
    back = [tf.to_plane(*xy) for xy in tf.to_dots(uv)]
    assert back == [pytest.approx(tuple(r)) for r in uv]
    # the whole bounds fit in the canvas
    corners = tf.to_dots(np.array([[-500.0, -100.0], [500.0, 700.0]]))
    assert (corners[:, 0] >= 0).all() and (corners[:, 0] <= 80).all()
    assert (corners[:, 1] >= 0).all() and (corners[:, 1] <= 48).all()


def test_fit_bounds_holds_the_scene_and_iso_keeps_its_scale_when_turned():
    scene = Scene.of([Polyline(np.array([[0, 0, 0], [1000, 0, 0], [1000, 500, 800]]))])
    umin, umax, vmin, vmax = fit_bounds(scene, Projection("front"))
    assert umin < 0 < 1000 < umax and vmin < 0 < 800 < vmax
    a = fit_bounds(scene, Projection("iso"))
    b = fit_bounds(scene, Projection("iso", azimuth=80.0, elevation=60.0))
    assert a[1] - a[0] == pytest.approx(b[1] - b[0])  # same size: the same mm per dot
    tf = ViewTransform(40, 12, a)
    xy = tf.to_dots(Projection("iso").project(scene.items[0].points))
    assert (xy >= 0).all() and (xy[:, 0] <= 80).all() and (xy[:, 1] <= 48).all()


def test_nice_step():
    assert [nice_step(v) for v in (0.7, 13, 21, 240, 260)] == [1, 20, 25, 250, 500]


def test_only_filter_and_ticks_in_mm():
    canvas = BrailleCanvas(40, 12)
    scene = Scene.of([Polyline(np.array([[0, 0, 0], [400, 0, 0]]), "red", only=frozenset({"top"}))])
    tf = ViewTransform(40, 12, (-500, 500, -100, 700))
    render_scene(canvas, scene, Projection("front"), tf)
    rows = canvas.row_strings()
    assert "red" not in canvas.styles_used()  # not drawn in the front view
    assert rows[-1].split() == ["-500", "-250", "0", "250", "500"]
    assert [r.split()[0] for r in rows if r[0].isdigit()] == ["500", "250", "0"]


def test_arm_scene_draws_in_every_view_and_marks_a_bad_target():
    arm = TeachMover()
    q = [0.3, 0.6, -1.2, -0.2, 0.0]
    for status, colour in (("ok", "green"), ("unreachable", "yellow"), ("collision", "red")):
        # a target beyond every view: its marker still shows, on the edge
        scene = build_arm_scene(arm, q, 20.0, target=(900, 700, 900), status=status)
        for kind in ("lateral", "front", "top", "iso"):
            c = BrailleCanvas(40, 14)
            tf = ViewTransform(40, 14, view_bounds(kind))
            render_scene(c, scene, Projection(kind, heading=q[0]), tf)
            assert c.dots.sum() > 100
            assert colour in c.styles_used()


class ViewApp(App):
    def __init__(self, view):
        super().__init__()
        self.view = view
        self.clicks = []

    def compose(self) -> ComposeResult:
        yield self.view

    def on_projected_view_clicked(self, message: ProjectedView.Clicked) -> None:
        self.clicks.append((message.kind, message.u, message.v, message.drag))


async def test_redraws_only_when_scene_changes_and_reports_clicks():
    view = ProjectedView(Projection("top"), bounds=(-400, 400, -200, 200))
    scene = Scene.of([Marker((0, 0, 0), "x", 3, "red")])
    app = ViewApp(view)
    async with app.run_test(size=(40, 10)) as pilot:
        view.set_scene(scene)
        await pilot.pause()
        n = view.render_count
        assert n >= 1
        view.set_scene(scene)  # the same scene: nothing to do
        view.refresh()
        await pilot.pause()
        assert view.render_count == n
        view.set_scene(Scene.of([Marker((100, 0, 0), "x", 3, "red")]))
        await pilot.pause()
        assert view.render_count == n + 1
        await pilot.click(ProjectedView, offset=(30, 2))
        await pilot.pause()
    kind, u, v, drag = app.clicks[0]
    tf = ViewTransform(40, 10, (-400, 400, -200, 200))
    assert kind == "top" and not drag
    assert (u, v) == pytest.approx(tf.to_plane(61, 10))
    assert u > 0 and v > 0  # right of and above the centre


@pytest.mark.parametrize("kind", ["lateral", "front", "top", "iso"])
def test_the_kept_still_layer_draws_what_a_fresh_picture_would(kind):
    """A view keeps its ticks, base and envelope rasterised; each pose drawn on them must be
    the picture drawn from nothing."""
    arm = TeachMover()
    view = ProjectedView(Projection(kind), bounds=view_bounds(kind))
    poses = [(0.0, 0.3, -0.6, 0.2, 0.0), (0.4, 0.3, -0.6, 0.2, 0.0), (-1.0, 0.5, -1.2, 0.0, 0.3)]
    for q in poses:
        scene = build_arm_scene(arm, q, 20.0, target=(250.0, 60.0, 180.0), ghost=(poses[0], 10.0))
        projection = Projection(kind, heading=q[0])
        view.projection = projection
        view.set_scene(scene)
        kept = view.paint(30, 12)
        fresh = BrailleCanvas(30, 12)
        render_scene(fresh, scene, projection, ViewTransform(30, 12, view_bounds(kind)))
        fresh.text(0, 0, projection.title, "bold")
        assert kept.row_strings() == fresh.row_strings()
        codes, color = kept.cell_codes()
        fresh_codes, fresh_color = fresh.cell_codes()
        kept_styles = [kept.styles[i] for i in color.ravel()]
        assert kept_styles == [fresh.styles[i] for i in fresh_color.ravel()]
