"""The Command pane: the report's Virtual Command in a terminal.

Four projected views of the arm (lateral r-z, front x-z, top x-y, 3D), the joint panel (FK),
the Cartesian panel (IK), the pitch and roll-and-grip gauges and the target's status. Every key
calls one ``Session`` method; the session tells the pane what changed and the pane redraws.
"""

from __future__ import annotations

import math

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.widget import Widget
from textual.widgets import Input
from textual.widgets.input import Selection

from tm_tui.core.typed_target import HINT
from tm_tui.ui.command.bindings import COMMAND_BINDINGS
from tm_tui.ui.command.panels import (
    JOINT_ROWS,
    CartesianPanel,
    JointPanel,
    RowSelected,
    TargetLine,
    TargetPrompt,
)
from tm_tui.ui.widgets import arm_scene, tip_path
from tm_tui.ui.widgets.session_signal import on_session_change
from tm_tui.ui.widgets.views import ProjectedView, Projection
from tm_tui.workbench.session import AXES, AXIS_UNITS, GRIP, Session

ROWS = JOINT_ROWS + len(AXES)
VIEW_LAYOUTS = ("all", "lateral", "front", "top", "iso")


class CommandPane(Widget, can_focus=True):
    """Views, joint and Cartesian panels, gauges; every key the user jogs with."""

    BINDINGS = COMMAND_BINDINGS

    def __init__(self, session: Session, *, ascii: bool = False, id: str | None = None):
        super().__init__(id=id)
        self.session = session
        self.ascii = ascii
        self.selected = 0
        self.iso = Projection("iso")
        self.layout_name = "all"
        self._scene_key: tuple | None = None
        self._gauge_key: tuple | None = None
        self.views = {
            kind: ProjectedView(
                Projection(kind),
                bounds=arm_scene.view_bounds(kind),
                ascii=ascii,
                ticks=kind != "iso",
                id=f"view-{kind}",
            )
            for kind in ("lateral", "front", "top", "iso")
        }
        self.pitch_gauge = ProjectedView(
            Projection("front"),
            bounds=arm_scene.GAUGE_BOUNDS,
            ascii=ascii,
            ticks=False,
            id="gauge-pitch",
        )
        self.roll_gauge = ProjectedView(
            Projection("front"),
            bounds=arm_scene.GAUGE_BOUNDS,
            ascii=ascii,
            ticks=False,
            id="gauge-roll",
        )
        self.joint_panel = JointPanel(session, ascii=ascii, id="joint-panel")
        self.cartesian_panel = CartesianPanel(session, ascii=ascii, id="cartesian-panel")
        self.target_line = TargetLine(session, ascii=ascii, id="target-line")
        self.target_prompt = TargetPrompt(id="target-prompt")

    def compose(self) -> ComposeResult:
        with Horizontal(id="command-body"):
            with Vertical(id="views"):
                with Horizontal(classes="view-row"):
                    yield self.views["lateral"]
                    yield self.views["front"]
                with Horizontal(classes="view-row"):
                    yield self.views["top"]
                    yield self.views["iso"]
            with Vertical(id="side"):
                yield self.joint_panel
                yield self.cartesian_panel
                with Horizontal(id="gauges"):
                    yield self.pitch_gauge
                    yield self.roll_gauge
                yield self.target_line
        yield self.target_prompt

    def on_mount(self) -> None:
        on_session_change(self, self._on_session)
        self.sync()

    # --- session -> screen ---------------------------------------------------------------------

    def _on_session(self, topics: frozenset[str]) -> None:
        self.sync()

    def sync(self) -> None:
        """Bring every view and panel up to date with the session (only what changed)."""
        s = self.session
        t = s.target
        ghost = None
        if s.ghost_differs and s.actual is not None:
            q_deg, grip = s.actual
            ghost = (tuple(math.radians(v) for v in q_deg), grip)
        path = tip_path.mode_of(s)
        key = (s.q, s.grip_mm, t.xyz, t.status, ghost, s.triads, self.iso, path)
        key += (s.program,) if path.shown else ()
        if key != self._scene_key:
            self._scene_key = key
            scene = arm_scene.build_arm_scene(
                s.arm,
                s.q,
                s.grip_mm,
                target=t.xyz,
                status=t.status.value,
                ghost=ghost,
                triads=s.triads,
                iso_azimuth_deg=self.iso.azimuth,
            )
            scene = tip_path.with_tip_path(scene, s.profile, s.program, path)
            self.views["lateral"].projection = Projection("lateral", heading=s.q[0])
            self.views["iso"].projection = self.iso
            for view in self.views.values():
                view.set_scene(scene)
        deg = "deg" if self.ascii else "°"
        gauges = (round(t.pitch, 1), round(t.roll, 1), round(s.grip_mm, 1))
        if gauges != self._gauge_key:
            self._gauge_key = gauges
            self.pitch_gauge.set_scene(arm_scene.pitch_gauge_scene(t.pitch))
            self.pitch_gauge.title = f"pitch {t.pitch:.0f}{deg}"
            self.roll_gauge.set_scene(
                arm_scene.roll_grip_scene(t.roll, s.grip_mm, s.profile.grip.max_mm)
            )
            self.roll_gauge.title = f"roll {t.roll:.0f}{deg} grip {s.grip_mm:.0f}"
        # each panel sends only its rows that changed (a new layout when its height changes)
        for panel in (self.joint_panel, self.cartesian_panel):
            panel.selected = self.selected
            panel.update_content()
        self.target_line.update_content()

    # --- mouse ---------------------------------------------------------------------------------

    def on_projected_view_clicked(self, message: ProjectedView.Clicked) -> None:
        s = self.session
        if message.view is self.pitch_gauge:
            t = s.target
            s.set_target(t.x, t.y, t.z, arm_scene.pitch_from_click(message.u, message.v), t.roll)
        elif message.view is self.roll_gauge:
            t = s.target
            roll, grip = arm_scene.roll_grip_from_click(
                message.u, message.v, t.roll, s.profile.grip.max_mm
            )
            with s.batch():
                s.set_grip(grip)
                s.set_target(t.x, t.y, t.z, t.pitch, roll)
        else:
            s.set_target_in_view(message.kind, message.u, message.v)
        self.focus()

    def on_row_selected(self, message: RowSelected) -> None:
        self.action_select_row(message.row)
        self.focus()

    # --- actions (one session call each) -------------------------------------------------------

    def action_select(self, delta: int) -> None:
        self.action_select_row((self.selected + delta) % ROWS)

    def action_select_row(self, row: int) -> None:
        self.selected = row
        for panel in (self.joint_panel, self.cartesian_panel):
            panel.selected = row
            panel.update_content()

    def action_jog(self, sign: int) -> None:
        row = self.selected
        step = self.session.step
        if row < JOINT_ROWS:
            self.session.jog_joint(row, sign * (step.mm if row == GRIP else step.deg))
        else:
            self.action_jog_axis(AXES[row - JOINT_ROWS], sign)

    def action_jog_axis(self, axis: str, sign: int) -> None:
        step = self.session.step
        self.session.jog_axis(axis, sign * (step.mm if AXIS_UNITS[axis] == "mm" else step.deg))

    def action_jog_grip(self, sign: int) -> None:
        self.session.jog_joint(GRIP, sign * self.session.step.mm)

    def action_type_target(self) -> None:
        prompt = self.target_prompt
        prompt.display = True
        prompt.show_hint(HINT)
        # at once, not on the next idle (``focus()``): keys typed right after t (a paste, a
        # slow link) are already waiting, and none of them may reach the pane as a jog
        self.screen.set_focus(prompt.box)
        box = prompt.box  # the last target is a default, as in every prompt: typing replaces it
        box.selection = Selection(0, len(box.value))

    @on(Input.Submitted, "#target-input")
    def _typed_target(self, event: Input.Submitted) -> None:
        event.stop()
        s = self.session
        if s.go_to_typed(event.value):
            self.close_target_prompt()
            return
        # stays open, so the line can be corrected; the target line shows the X as for a jog
        style = "bold red" if s.message.level == "error" else "yellow"
        self.target_prompt.show_hint(s.message.text, style)

    def close_target_prompt(self) -> None:
        self.target_prompt.display = False
        self.screen.set_focus(self)  # at once: the next key is the pane's again

    def cancel_edit(self) -> None:
        """Esc (the app's): close the typed-target line, what was typed is dropped."""
        if self.target_prompt.display:
            self.target_prompt.box.value = ""
            self.close_target_prompt()

    def action_cycle_step(self) -> None:
        self.session.cycle_step()

    def action_cycle_branch(self) -> None:
        self.session.cycle_branch()

    def action_home(self) -> None:
        self.session.home()

    def action_implement(self) -> None:
        self.session.implement()

    def action_live_link(self) -> None:
        self.session.toggle_live_link()

    def action_read_arm(self) -> None:
        self.session.read_from_arm()

    def action_record(self) -> None:
        self.session.record_waypoint()

    def action_triads(self) -> None:
        self.session.toggle_triads()

    def action_cycle_layout(self) -> None:
        i = VIEW_LAYOUTS.index(self.layout_name)
        self.set_layout(VIEW_LAYOUTS[(i + 1) % len(VIEW_LAYOUTS)])

    def set_layout(self, name: str) -> None:
        """Show all four views, or only one of them, as large as the pane allows."""
        self.layout_name = name
        for kind, view in self.views.items():
            view.display = name in ("all", kind)
        top, bottom = self.query(".view-row")
        top.display = name in ("all", "lateral", "front")
        bottom.display = name in ("all", "top", "iso")

    def action_turn(self, d_azimuth: float, d_elevation: float) -> None:
        self.iso = self.iso.turned(d_azimuth, d_elevation)
        self.sync()
