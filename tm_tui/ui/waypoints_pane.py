"""The Waypoints pane: the open program as an editable grid, its animation, its run on the arm.

One edit, arrow by arrow (each is one call):

    key -> pane action -> ``session.editor`` edit (core validation; a refusal says why)
        -> the journal records it (fsync) -> session WAYPOINTS -> ``_sync``: safety report,
        grid cells that changed, title, detail line, chart, view

The program lives in the session (``session.editor``, a core ``ProgramEditor``): the Command
pane's ``r`` appends to the same program, with undo. The animation moves the model arm
(``session.preview_pose``) along ``core.plan.Timeline`` on a timer that runs only while it
plays, so the Command pane's views and this pane's 3D view follow. Runs on the arm go through
the app's controller (one job at a time on its lane); their progress comes back on the UI
thread, and the app's Esc sets the controller's cancel event, which ends a run before its next
move.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.timer import Timer
from textual.widget import Widget
from textual.widgets import DataTable, Static

from tm_tui.core.errors import TmTuiError
from tm_tui.core.program import Waypoint, pose_of
from tm_tui.ui.session import ACTUAL, MESSAGE, POSE, STOP, WAYPOINTS, Session
from tm_tui.ui.waypoint_grid import (
    BY_KEY,
    STATUS_STYLES,
    CellEditScreen,
    RowStatus,
    WaypointGrid,
    row_cells,
    row_statuses,
    wide_width,
)

FRAME_S = 0.05  # animation timer period: 20 frames a second is smooth enough in a terminal
PATH_STYLE = "yellow"


def _b(key: str, action: str, description: str, tooltip: str, name: str, **kw) -> Binding:
    return Binding(key, action, description, tooltip=tooltip, id=f"waypoints.{name}", **kw)


class WaypointsPane(Widget):
    """The grid of the open program, its chart and view, and what to do with it."""

    BINDINGS = [
        _b("enter", "edit_cell", "edit", "edit the cell (or type a number on it)", "edit"),
        _b(
            "a",
            "add",
            "add",
            "add the current pose (Command pane) as the last waypoint",
            "add",
        ),
        _b(
            "i",
            "insert",
            "insert",
            "insert the current pose after the selected waypoint",
            "insert",
            show=False,
        ),
        _b("d,delete", "delete", "delete", "delete the selected waypoint", "delete"),
        _b(
            "c",
            "duplicate",
            "duplicate",
            "duplicate the selected waypoint",
            "duplicate",
            show=False,
        ),
        _b(
            "shift+up,K",
            "move(-1)",
            "move up",
            "move the selected waypoint up",
            "move-up",
            show=False,
        ),
        _b(
            "shift+down,J",
            "move(1)",
            "move down",
            "move the selected waypoint down",
            "move-down",
            show=False,
        ),
        _b(
            "s",
            "set_from_pose",
            "set",
            "Set Waypoint: the selected waypoint takes the current pose",
            "set",
            show=False,
        ),
        _b(
            "g",
            "go_to",
            "go to",
            "go to the selected waypoint (the model; the arm follows with the live link on)",
            "go-to",
            show=False,
        ),
        _b("u,ctrl+z", "undo", "undo", "undo the last edit", "undo"),
        _b("ctrl+y,ctrl+r", "redo", "redo", "redo what was undone", "redo", show=False),
        _b(
            "m",
            "animate(0)",
            "animate",
            "animate the whole program in the views",
            "animate",
        ),
        _b(
            "M",
            "animate(1)",
            "animate from here",
            "animate from the selected waypoint",
            "animate-here",
            show=False,
        ),
        _b("space", "pause", "pause", "pause or resume the animation", "pause", show=False),
        _b("n", "step", "step", "step the animation to the next waypoint", "step", show=False),
        _b(
            "x",
            "stop_animation",
            "stop",
            "stop the animation (Esc stops it too)",
            "stop",
            show=False,
        ),
        _b(
            "f",
            "animation_rate",
            "faster",
            "animation speed: 1x, 2x, 4x, 8x, 0.5x the arm's",
            "rate",
            show=False,
        ),
        _b(
            "I",
            "run_online",
            "run on arm",
            "implement the entire sequence on the arm: home "
            "first, every move checked, Esc stops between moves",
            "run",
        ),
        _b(
            "w",
            "save_to_arm",
            "save to arm",
            "Save to TeachMover: store the program in the "
            "arm's memory (@QWRITE) and read it back (@QDUMP)",
            "download",
        ),
        _b(
            "p",
            "run_stored",
            "run stored",
            "run the program stored in the arm (@RUN)",
            "run-stored",
            show=False,
        ),
        _b("ctrl+s", "save", "save", "save the program to its file", "save"),
        _b(
            "S",
            "save_as",
            "save as",
            "save the program to another file (.toml; .csv for the grid)",
            "save-as",
            show=False,
        ),
        _b("ctrl+o", "open", "open", "open a program file", "open", show=False),
        _b("ctrl+n", "new", "new", "a new program (only home)", "new", show=False),
        _b(
            "N",
            "rename",
            "name",
            "the program's name (and its one-line description)",
            "rename",
            show=False,
        ),
        _b(
            "D",
            "default_speed",
            "default speed",
            "the program's default speed: for every waypoint without its own",
            "default-speed",
            show=False,
        ),
        _b(
            "t",
            "toggle_columns",
            "joints/tip",
            "narrow screens: show the joints or the tip's x y z",
            "columns",
            show=False,
        ),
        _b(
            "v",
            "toggle_lower",
            "chart",
            "show or hide the chart and the 3D view",
            "chart",
            show=False,
        ),
    ]

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.session: Session | None = None
        self.grid: WaypointGrid | None = None
        self.playback = None  # a ui.playback.Playback while animating
        self._timer: Timer | None = None
        self._last_tick = 0.0
        self.job: str | None = None  # "run", "download" or "stored" while the arm works
        self.job_row: int | None = None
        self._program = None  # the program the grid shows
        self._cells: list = []  # its cells, by row and column key
        self.statuses: list[RowStatus] = []
        self.loop = None  # safety verdict on the move from the last waypoint back home
        self.report = None
        self._poses: dict = {}  # waypoint -> FK pose, reused across edits
        self._select: int | None = None  # the row to select after the next sync
        self._editor = None
        self._unsubscribe = None
        self._scene_key = None
        self._tips = None  # (program, tip points) for the path in the 3D view
        self.narrow_mode = "joints"
        self.lower_shown = True
        self.recovery_checked = False
        self._rate = 1.0  # the animation speed, kept from one animation to the next

    # --- layout -------------------------------------------------------------------------------

    def compose(self) -> ComposeResult:
        from tm_tui.ui import arm_scene
        from tm_tui.ui.views import ProjectedView, Projection

        ascii = bool(getattr(self.app, "ascii", False))
        yield Static(id="wp-title")
        self.grid = WaypointGrid(ascii=ascii, id="wp-grid")
        yield self.grid
        yield Static(id="wp-detail")
        with Horizontal(id="wp-progress"):
            yield ProgressLine(ascii=ascii, id="wp-bar")
        with Horizontal(id="wp-lower"):
            from tm_tui.ui.waypoint_chart import JointChart

            yield JointChart(ascii=ascii, id="wp-chart")
            yield ProjectedView(
                Projection("iso"),
                bounds=arm_scene.view_bounds("iso"),
                ascii=ascii,
                ticks=False,
                id="wp-view",
            )
        yield Static(id="wp-message")

    def on_mount(self) -> None:
        self.session = self.app.session
        self._unsubscribe = self.session.subscribe(self._on_session)
        self.query_one("#wp-progress").display = False
        self._columns_for(self.size.width or 80)
        self._sync()
        self._show_message()
        if getattr(self.app, "active_tab", None) == "waypoints":  # F4 came before the mount
            self.grid.focus()
        if not self.recovery_checked:
            self.recovery_checked = True
            self.call_after_refresh(self.offer_recovery)

    def on_unmount(self) -> None:
        self._stop_timer()
        if self._unsubscribe:
            self._unsubscribe()

    def on_resize(self, event) -> None:
        if self._columns_for(event.size.width):
            self._sync()

    def _columns_for(self, width: int) -> bool:
        assert self.grid is not None
        mode = "wide" if width >= wide_width() else self.narrow_mode
        return self.grid.set_mode(mode)

    # --- session -> screen --------------------------------------------------------------------

    def _on_session(self, topics: frozenset[str]) -> None:
        if STOP in topics:
            self._stopped()
        if WAYPOINTS in topics:
            self._sync()
        if topics & {POSE, ACTUAL}:
            self._update_view()
        if MESSAGE in topics:
            self._show_message()

    def _sync(self, force: bool = False) -> None:
        """Bring the grid, title, detail, chart and view up to date with the program."""
        s = self.session
        if s is None or self.grid is None:
            return
        editor = s.editor
        program = editor.program
        changed = program is not self._program or force
        opened = editor is not self._editor  # a program opened, recovered or new
        if opened:
            self._editor = editor
            self._poses = {}
            changed = True
            if self._select is None:
                self._select = 0
        if changed:
            if self.playback is not None and program is not self._program:
                self._end_animation_quietly()
                s.say("the program changed: the animation stopped")
            self._program = program
            self._check(program)  # the safety check of every waypoint and move: only here
            self._cells = [
                row_cells(program, i, self._pose(wp), self.statuses[i])
                for i, wp in enumerate(program.waypoints)
            ]
            old_rows = self.grid.row_count
            self.grid.show(self._cells, self._highlight())
            if self._select is not None:
                self.grid.move_cursor(row=self._select)
            elif len(self._cells) > old_rows and old_rows:  # appended elsewhere (r): show it
                self.grid.move_cursor(row=len(self._cells) - 1)
            self._select = None
        else:  # the same rows; the highlighted one (animation, run) may have moved
            self.grid.show(self._cells, self._highlight())
        self._update_title()
        self._update_detail()
        self._update_lower()

    def _pose(self, wp: Waypoint) -> tuple[float, ...]:
        pose = self._poses.get(wp)
        if pose is None:
            pose = self._poses[wp] = pose_of(wp, self.session.arm)
        return pose

    def _check(self, program) -> None:
        """The safety verdicts (the status column): every waypoint, every move, the loop."""
        from tm_tui.core.program import loop_check, safety_report

        profile = self.session.profile
        self.report = safety_report(profile, program)
        self.statuses = row_statuses(self.report)
        self.loop = loop_check(profile, program) if len(program.waypoints) > 1 else None

    def _highlight(self) -> int | None:
        if self.job is not None:
            return self.job_row
        if self.playback is not None:
            return self.playback.row()
        return None

    def _go_row(self, row: int | None) -> None:
        if row is not None and self.grid is not None and self.grid.row_count:
            self.grid.move_cursor(row=min(row, self.grid.row_count - 1))

    @property
    def row(self) -> int:
        """The selected row (0-based; 0 is home)."""
        return self.grid.cursor_row if self.grid is not None and self.grid.row_count else 0

    def _update_title(self) -> None:
        s = self.session
        editor, program = s.editor, s.program
        n = len(program.waypoints)
        cap = s.profile.program_steps
        text = Text(no_wrap=True, overflow="ellipsis")
        text.append(program.name or "untitled", "bold")
        text.append("  ")
        text.append(editor.path.name if editor.path else "(no file yet)", "dim")
        if s.unsaved_changes():
            text.append(" *unsaved", "bold yellow")
        text.append("  |  ", "dim")
        bad = self.report.failures() if self.report is not None else []
        loop_bad = self.loop is not None and not self.loop.ok
        if not bad and not loop_bad:
            text.append("all safe", "green")
        else:
            count = len(bad) + int(loop_bad)
            text.append(f"{count} problem{'s' * (count != 1)}", "bold red")
            if loop_bad:
                text.append(" (incl. the move back home)", "red")
        text.append("  |  ", "dim")
        secs = sum(self.report.seconds) if self.report is not None else 0.0
        text.append(f"{n} waypoint{'s' * (n != 1)}, {secs:.1f} s, ")
        text.append(f"memory {n}/{cap}", "bold red" if n > cap else "")
        self.query_one("#wp-title", Static).update(text)

    def _update_detail(self) -> None:
        s = self.session
        program = s.program
        i = min(self.row, len(program.waypoints) - 1)
        wp = program.waypoints[i]
        text = Text()
        text.append(f"waypoint {i + 1}", "bold")
        if wp.note:
            text.append(f" ({wp.note})", "italic")
        text.append(": ")
        status = self.statuses[i] if i < len(self.statuses) else None
        if status is not None:
            text.append(
                status.kind if status.kind != "ok" else "ok", STATUS_STYLES.get(status.kind, "")
            )
            if status.kind != "ok":
                text.append(f": {status.reason}", STATUS_STYLES.get(status.kind, ""))
        if self.report is not None and i < len(self.report.seconds):
            text.append(f"  (move here {self.report.seconds[i]:.1f} s)", "dim")
        if i == len(program.waypoints) - 1 and self.loop is not None and not self.loop.ok:
            text.append(f"\nthe move back home: {self.loop.message}", "bold red")
        col = BY_KEY.get(self.grid.column_key) if self.grid is not None else None
        tall = self.size.height >= 30  # at 24 rows every line goes to the grid
        if (
            tall
            and col is not None
            and col.editable
            and not (i == 0 and col.key not in ("speed", "note"))
        ):
            unit = f" ({col.unit})" if col.unit else ""
            text.append(f"\n{col.what}{unit}: Enter to edit", "dim")
        self.query_one("#wp-detail", Static).update(text)

    def _show_message(self) -> None:
        if self.session is None:
            return
        m = self.session.message
        style = {"info": "", "warning": "yellow", "error": "bold red"}.get(m.level, "")
        self.query_one("#wp-message", Static).update(Text(m.text, style=style))

    def say(self, text: str, level: str = "info") -> None:
        self.session.say(text, level)

    # --- chart and view -----------------------------------------------------------------------

    def _update_lower(self) -> None:
        lower = self.query_one("#wp-lower")
        lower.display = self.lower_shown
        if not self.lower_shown:
            return
        from tm_tui.ui.waypoint_chart import JointChart

        self.query_one("#wp-chart", JointChart).show(self.session.program, self.row)
        self._update_view()

    def _update_view(self) -> None:
        if not self.lower_shown or self.session is None:
            return
        from tm_tui.ui import arm_scene
        from tm_tui.ui.views import Marker, Polyline, ProjectedView, Scene

        s = self.session
        program = s.program
        row = min(self.row, len(program.waypoints) - 1)
        key = (s.q, s.grip_mm, program, row)
        if key == self._scene_key:
            return
        self._scene_key = key
        scene = arm_scene.build_arm_scene(s.arm, s.q, s.grip_mm, envelope=False)
        if self._tips is None or self._tips[0] is not program:  # once per program
            self._tips = (program, [s.arm.tip(wp.q_rad) for wp in program.waypoints])
        tips = self._tips[1]
        items = list(scene.items)
        if len(tips) > 1:
            items.append(Polyline(tips, style=PATH_STYLE, priority=2))
        for i, p in enumerate(tips):
            if i == row:
                kind = self.statuses[i].kind if i < len(self.statuses) else "ok"
                items.append(Marker(p, "o", 3.0, arm_scene.TARGET_STYLES.get(kind), 8))
            else:
                items.append(Marker(p, "dot", 1.0, PATH_STYLE, 3))
        self.query_one("#wp-view", ProjectedView).set_scene(Scene.of(items))

    # --- the grid's events --------------------------------------------------------------------

    def on_data_table_cell_highlighted(self, event: DataTable.CellHighlighted) -> None:
        self._update_detail()
        self._update_lower()

    def on_waypoint_grid_edit_requested(self, event: WaypointGrid.EditRequested) -> None:
        event.stop()
        self.edit_cell(event.row, event.column, event.initial)

    def action_edit_cell(self) -> None:
        if self.grid is not None:
            self.edit_cell(self.row, self.grid.column_key, None)

    def edit_cell(self, row: int, column: str, initial: str | None = None) -> None:
        """Open the inline editor on a cell (``initial``: what was typed to start it)."""
        typed = self.grid.take_pending() if self.grid is not None else ""
        if self._busy("edit the program"):
            return
        if typed:
            ahead, enter, _ = typed.partition("\n")
            initial = (initial or "") + ahead
            if enter:  # typed and entered before the editor could open: set it right away
                why = self.commit_cell(row, column, initial)
                if why is None:
                    return
        col = BY_KEY[column]
        program = self.session.program
        if not col.editable:
            status = self.statuses[row] if row < len(self.statuses) else None
            self.say(
                f"the status is computed by the safety check: "
                f"{status.reason if status else 'not checked yet'}"
            )
            return
        if row == 0 and column not in ("speed", "note"):
            self.say(
                "waypoint 1 is home (every joint 0, gripper closed), where every run "
                "starts; only its speed and note can change",
                "warning",
            )
            return
        value = _cell_value(program, row, column, self._pose(program.waypoints[row]))
        assert self.grid is not None
        j = [c.key for c in self.grid.columns_shown].index(column)
        at = self.grid.cell_screen_region(row, j)
        grid_box = self.grid.region
        below = at.y + 1 if at.y + 1 < grid_box.bottom else at.y - 1
        help_at = type(at)(grid_box.x, below, grid_box.width, 1)
        unit = f" ({col.unit})" if col.unit else ""
        self.app.push_screen(
            CellEditScreen(
                value=initial if initial is not None else value,
                prompt=f"waypoint {row + 1} {col.what}{unit}",
                at=at,
                help_at=help_at,
                commit=lambda text: self.commit_cell(row, column, text),
                select_all=initial is None,
            )
        )

    def commit_cell(self, row: int, column: str, text: str) -> str | None:
        """Set one cell from typed text: None when done, else why it was refused (nothing
        changes then)."""
        try:
            value = _parse(column, text)
            change = self.session.editor.set_cell(row, column, value, arm=self.session.arm)
        except (TmTuiError, ValueError) as exc:
            return str(exc)
        if change is not None:
            self._sync()
            self._go_row(row)
            self.say(change.label)
        return None

    # --- row actions --------------------------------------------------------------------------

    def _busy(self, what: str) -> bool:
        if self.job is not None:
            self.say(
                f"cannot {what} while the arm is busy ({_JOB_WORDS[self.job]}); Esc stops a run",
                "warning",
            )
            return True
        return False

    def _edit(self, fn, *args) -> None:
        """Run one editor edit: select the row it names, say what it did or why not."""
        if self._busy("edit the program"):
            return
        try:
            change = fn(*args)
        except (TmTuiError, ValueError) as exc:
            self.say(str(exc), "warning")
            return
        if change is None:
            self.say("nothing changed")
            return
        self._sync()
        self._go_row(change.row)
        self.say(change.label)

    def _current(self) -> Waypoint:
        s = self.session
        return Waypoint(tuple(s.q_deg), s.grip_mm)

    def action_add(self) -> None:
        self._edit(self.session.editor.add, self._current())

    def action_insert(self) -> None:
        self._edit(self.session.editor.insert, self.row + 1, self._current())

    def action_delete(self) -> None:
        self._edit(self.session.editor.delete, self.row)

    def action_duplicate(self) -> None:
        self._edit(self.session.editor.duplicate, self.row)

    def action_move(self, offset: int) -> None:
        self._edit(self.session.editor.move, self.row, offset)

    def action_set_from_pose(self) -> None:
        s = self.session
        if self.row == 0 and not self._current().is_home:
            self.say(
                "waypoint 1 is home and stays home; select another row to set it from "
                "the current pose",
                "warning",
            )
            return
        self._edit(s.editor.set_position, self.row, tuple(s.q_deg), s.grip_mm)

    def action_go_to(self) -> None:
        s = self.session
        wp = s.program.waypoints[self.row]
        if s.set_joints(wp.q_deg, wp.grip_mm):
            then = (
                "the arm follows (live link)"
                if s.live_link
                else "F2 shows it, i there moves the arm"
            )
            self.say(f"the model is at waypoint {self.row + 1}; {then}")

    def action_undo(self) -> None:
        if self._busy("undo"):
            return
        change = self.session.editor.undo()
        if change is None:
            self.say("nothing to undo")
            return
        self._sync()
        self._go_row(change.undo_row)
        self.say(f"undid: {change.label}")

    def action_redo(self) -> None:
        if self._busy("redo"):
            return
        change = self.session.editor.redo()
        if change is None:
            self.say("nothing to redo")
            return
        self._sync()
        self._go_row(change.row)
        self.say(f"redid: {change.label}")

    def action_toggle_columns(self) -> None:
        if self.grid is not None and self.grid.mode == "wide":
            self.say("every column fits: nothing to switch")
            return
        self.narrow_mode = "tip" if self.narrow_mode == "joints" else "joints"
        self._columns_for(self.size.width)
        self._sync()
        self.say(
            "the grid shows "
            + (
                "the tip's x y z, pitch to ground, roll"
                if self.narrow_mode == "tip"
                else "the joint angles"
            )
        )

    def action_toggle_lower(self) -> None:
        self.lower_shown = not self.lower_shown
        self._scene_key = None
        self._update_lower()

    # --- animation ----------------------------------------------------------------------------

    def action_animate(self, from_here: int = 0) -> None:
        """Animate the whole program (or from the selected waypoint) in the views."""
        from tm_tui.core.plan import Timeline
        from tm_tui.ui.playback import Playback

        if self._busy("animate"):
            return
        s = self.session
        program = s.program
        if len(program.waypoints) < 2:
            self.say("add waypoints first: the program is only home", "warning")
            return
        try:
            timeline = Timeline(s.profile, program, min_move_s=0.3)
        except TmTuiError as exc:
            self.say(f"cannot animate: {exc}", "warning")
            return
        start = self.row if from_here else 0
        if start >= len(program.waypoints) - 1:
            start = 0
        self.playback = Playback(timeline, start, self._rate)
        if s.live_link:  # an animation moves the model only: the arm must not follow it
            s.set_live_link(False)
        self._start_timer()
        self._show_frame()
        where = "from waypoint " + str(start + 1) if start else "the whole program"
        self.say(
            f"animating {where} ({self.playback.duration:.1f} s on the arm): "
            "Space pause, n step, x stop"
        )

    def _start_timer(self) -> None:
        self._last_tick = time.monotonic()
        if self._timer is None:
            self._timer = self.set_interval(FRAME_S, self._tick)
        else:
            self._timer.resume()

    def _stop_timer(self) -> None:
        if self._timer is not None:
            self._timer.stop()
            self._timer = None

    def _tick(self) -> None:
        pb = self.playback
        if pb is None:
            self._stop_timer()
            return
        now = time.monotonic()
        pb.advance(now - self._last_tick)
        self._last_tick = now
        self._show_frame()
        if pb.done:
            self._end_animation(f"animation done: the model is at waypoint {pb.row() + 1}")

    def _show_frame(self) -> None:
        pb = self.playback
        if pb is None:
            return
        frame = pb.frame()
        self.session.preview_pose(frame.q_deg, frame.grip_mm)
        n = len(self.session.program.waypoints)
        state = "" if pb.playing else "paused, "
        self._progress(
            pb.fraction,
            f"{state}to waypoint {frame.index + 1}/{n}, "
            f"{pb.t - pb.t0:.1f}/{pb.duration:.1f} s, {pb.rate:g}x",
        )
        assert self.grid is not None
        if self.grid._highlight != frame.index:
            self._sync()

    def _end_animation(self, message: str) -> None:
        self._stop_timer()
        self.playback = None
        self._hide_progress()
        if self.grid is not None:
            self._sync()
        self.say(message)

    def action_pause(self) -> None:
        pb = self.playback
        if pb is None:
            self.say("nothing is animating: m animates the program")
            return
        if pb.toggle():
            self._start_timer()
        else:
            self._stop_timer()  # paused: no timer, no CPU
        self._show_frame()

    def action_step(self) -> None:
        if self.playback is None:
            self.action_animate(0)
            if self.playback is None:
                return
        self._stop_timer()
        self.playback.step()
        self._show_frame()

    def action_stop_animation(self) -> None:
        if self.playback is None:
            self.say("nothing is animating")
            return
        row = self.playback.row()
        self._end_animation(f"animation stopped at the move to waypoint {row + 1}")

    def action_animation_rate(self) -> None:
        from tm_tui.ui.playback import RATES

        self._rate = RATES[(RATES.index(self._rate) + 1) % len(RATES)]
        self.say(f"animations play at {self._rate:g}x the arm's speed")
        if self.playback is not None:
            self.playback.rate = self._rate
            self._show_frame()

    def _stopped(self) -> None:
        """The app's Esc: an animation ends where it is (a run ends in the controller)."""
        if self.playback is not None:
            row = self.playback.row()
            self._stop_timer()
            self.playback = None
            self._hide_progress()
            self._sync()
            self.session.say(f"animation stopped at the move to waypoint {row + 1}", "warning")

    # --- progress -----------------------------------------------------------------------------

    def _progress(self, fraction: float | None, text: str) -> None:
        """Show the progress line (``None``: of unknown length)."""
        box = self.query_one("#wp-progress")
        if not box.display:
            box.display = True
        self.query_one("#wp-bar", ProgressLine).show(fraction, text)

    def _hide_progress(self) -> None:
        self.query_one("#wp-progress").display = False

    # --- files --------------------------------------------------------------------------------

    def action_new(self) -> None:
        self._unless_unsaved("start a new program", self.session.new_program)

    def action_open(self) -> None:
        from tm_tui.ui.file_dialogs import PathScreen

        def opened(path: Path | None) -> None:
            if path is not None:
                self._select = 0
                self._sync()

        def ask() -> None:
            here = self.session.editor.path
            default = "programs/waypoints/" if Path("programs/waypoints").is_dir() else "./"
            start = str(here.parent) + "/" if here else default
            self.app.push_screen(
                PathScreen(
                    "Open a waypoint program",
                    value=_rel(start),
                    check=self._open_check,
                    hint="a .toml program",
                ),
                opened,
            )

        self._unless_unsaved("open another program", ask)

    def _open_check(self, path: Path) -> str | None:
        """Open ``path`` if it is a good program (None), or say why not."""
        if path.is_dir():
            return f"{path} is a folder: type a file name (Tab completes)"
        if not path.exists():
            return f"there is no file {path}"
        try:
            self.session.open_program(path)
        except TmTuiError as exc:
            return str(exc)
        except OSError as exc:
            return f"cannot read {path}: {exc.strerror or exc}"
        return None

    def action_save(self) -> None:
        self.save(then=None)

    def save(self, then=None) -> None:
        """Save to the program's file (asking for one the first time); ``then()`` after."""
        if self.session.editor.path is None:
            self.action_save_as(then=then)
            return
        try:
            self.session.save_program()
        except (TmTuiError, OSError) as exc:
            self.say(f"not saved: {_why(exc)}; the file is as it was", "error")
            return
        self._sync()
        if then is not None:
            then()

    def action_save_as(self, then=None) -> None:
        from tm_tui.ui.file_dialogs import PathScreen

        editor = self.session.editor
        here = editor.path
        if here is not None:
            start = _rel(str(here))
        else:  # the project's folder of programs when tm-tui runs in a checkout
            folder = "programs/waypoints/" if Path("programs/waypoints").is_dir() else ""
            start = folder + _slug(self.session.program.name) + ".toml"

        def saved(path: Path | None) -> None:
            if path is not None:
                self._sync()
                if then is not None and path.suffix != ".csv":
                    then()

        self.app.push_screen(
            PathScreen(
                "Save the program as",
                value=start,
                check=self._save_check,
                hint="a .toml program, or .csv for the grid",
                suffixes=(".toml", ".csv"),
            ),
            saved,
        )

    def _save_check(self, path: Path) -> str | None:
        """Save to ``path`` (None), or say why not; nothing is written then."""
        if path.is_dir():
            return f"{path} is a folder: type a file name"
        if path.suffix not in (".toml", ".csv"):
            return "end the name with .toml (a program) or .csv (the grid as a table)"
        if not path.parent.is_dir():
            return f"there is no folder {path.parent}"
        own = self.session.editor.path
        same = own is not None and path.resolve() == own.resolve()
        if path.exists() and not same and getattr(self, "_overwrite_ok", None) != path:
            self._overwrite_ok = path
            return f"{path.name} exists: press Enter again to replace it"
        self._overwrite_ok = None
        try:
            if path.suffix == ".csv":
                self._export_csv(path)
                return None
            s = self.session
            if s.editor.path is None and s.program.name == "untitled":
                s.editor.rename(path.stem)  # an untitled program takes its file's name
            s.save_program(path)
        except (TmTuiError, OSError) as exc:
            return f"not saved: {_why(exc)}"
        return None

    def _export_csv(self, path: Path) -> None:
        from tm_tui.core.program import program_csv, waypoint_statuses
        from tm_tui.core.tomlio import atomic_write_text

        s = self.session
        statuses = waypoint_statuses(self.report) if self.report is not None else None
        atomic_write_text(path, program_csv(s.program, s.arm, statuses))
        self.say(f"exported the grid to {path} (the program itself is not saved by this)")

    def _unless_unsaved(self, doing: str, then) -> None:
        """Run ``then()`` now, or after asking what to do with unsaved changes."""
        if self._busy(doing):
            return
        if not self.session.unsaved_changes():
            then()
            return
        ask_unsaved(self.app, doing, lambda: self.save(then=then), then)

    def action_rename(self) -> None:
        from tm_tui.ui.file_dialogs import AskScreen

        program = self.session.program
        value = program.name + (f" | {program.description}" if program.description else "")

        def check(text: str) -> str | None:
            name, _, description = (part.strip() for part in text.partition("|"))
            if not name:
                return "a program needs a name"
            editor = self.session.editor
            try:  # one edit, one undo
                editor.apply(
                    replace(editor.program, name=name, description=description),
                    "rename the program",
                )
            except TmTuiError as exc:
                return str(exc)
            return None

        if not self._busy("rename the program"):
            self.app.push_screen(
                AskScreen(
                    "The program's name", value=value, check=check, hint="name | description"
                ),
                lambda text: self.say("renamed the program") if text is not None else None,
            )

    def action_default_speed(self) -> None:
        from tm_tui.ui.file_dialogs import AskScreen

        s = self.session
        sm = s.profile.speed

        def check(text: str) -> str | None:
            try:
                speed = int(text.strip())
            except ValueError:
                return f"a whole number {sm.min}..{sm.max} (larger is faster), not {text!r}"
            try:
                s.editor.set_default_speed(speed)
            except TmTuiError as exc:
                return str(exc)
            return None

        if not self._busy("change the speed"):
            self.app.push_screen(
                AskScreen(
                    "The program's default speed",
                    value=str(s.program.default_speed),
                    check=check,
                    hint=f"{sm.min}..{sm.max}, larger is faster (240 fast, 140 slow)",
                ),
                lambda text: self.say(f"default speed {text}") if text is not None else None,
            )

    # --- recovery -----------------------------------------------------------------------------

    def offer_recovery(self) -> None:
        """At start: offer back any unsaved work crashed sessions left (restore, discard,
        later)."""
        from tm_tui.core.journal import find_all_recoverable
        from tm_tui.ui.file_dialogs import RecoveryScreen

        try:
            found = find_all_recoverable()
        except OSError:
            return
        if found:
            self.app.push_screen(RecoveryScreen(found), self._restore)

    def _restore(self, rec) -> None:
        from tm_tui.core.journal import Journal, recover_into

        if rec is None:
            return
        s = self.session
        s.end_program()
        journal = Journal(rec.program_path)
        try:
            editor = recover_into(rec, s.profile, journal)
        except (TmTuiError, OSError) as exc:
            self.say(
                f"cannot restore it: {_why(exc)}; it is kept (tm-tui recover lists it)", "error"
            )
            s.new_program()
            return
        s.use_editor(editor, journal)
        self._select = 0
        self._sync()
        what = str(rec.program_path) if rec.program_path else "an untitled program"
        if rec.base_changed and rec.program_path is not None and rec.program_path.exists():
            self.say(
                f"restored the unsaved edits to {what}; the file has changed on disk "
                "since: S saves them elsewhere to compare",
                "warning",
            )
        else:
            self.say(
                f"restored {rec.edits} unsaved edit{'s' * (rec.edits != 1)} to {what}; "
                "ctrl+s saves them"
            )
        self.app.action_show_tab("waypoints")

    # --- the arm ------------------------------------------------------------------------------

    def _controller(self, what: str):
        ctl = getattr(self.app, "controller", None)
        if ctl is None or not self.session.connection.connected:
            why = self.session.connection.message or "offline"
            self.say(f"cannot {what}: no arm connected ({why})", "warning")
            return None
        return ctl

    def _refuse_unsafe(self, doing: str) -> bool:
        """True (and say why) when the program fails its safety check."""
        bad = self.report.failures() if self.report is not None else []
        if bad:
            what, i, result = bad[0]
            where = f"the move to waypoint {i + 1}" if what == "move" else f"waypoint {i + 1}"
            more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
            self.say(f"refusing to {doing}: {where}: {result.message}{more}", "error")
            self.grid.move_cursor(row=i)
            return True
        if self.loop is not None and not self.loop.ok:
            self.say(
                f"refusing to {doing}: the move from the last waypoint back home: "
                f"{self.loop.message}",
                "error",
            )
            return True
        return False

    def _rows(self):
        program = self.session.program
        return [replace(wp, speed=program.speed_of(i)) for i, wp in enumerate(program.waypoints)]

    def action_run_online(self) -> None:
        """Implement the entire sequence: home first, then each waypoint (Esc stops)."""
        from tm_tui.ui.file_dialogs import Choice, ConfirmScreen

        if self._busy("run the program") or self._refuse_unsafe("run the program"):
            return
        if len(self.session.program.waypoints) < 2:
            self.say("add waypoints first: the program is only home", "warning")
            return
        if self._controller("run the program") is None:
            return
        n = len(self.session.program.waypoints)
        secs = sum(self.report.seconds)
        body = Text.assemble(
            f"The arm goes home, then to waypoints 2..{n} in turn: {n} moves, about "
            f"{secs:.0f} s. Every move is checked again from where the arm stands before "
            "anything is sent.\n",
            ("Esc stops after the move under way", "bold"),
            " and sends nothing further; the arm stays where it is.",
        )
        self.app.push_screen(
            ConfirmScreen("Run the program on the arm", body, [Choice("enter", "run", "run")]),
            lambda answer: self._start_run() if answer == "run" else None,
        )

    def _start_run(self) -> None:
        ctl = self._controller("run the program")
        if ctl is None:
            return
        self._end_animation_quietly()
        rows = self._rows()
        self.job, self.job_row = "run", 0
        self._run_rows = rows
        self._run_total = len(rows)
        self._sync()
        self._progress(0.0, f"going home (move 1 of {len(rows)})")
        self.say("running the program on the arm: Esc stops between moves")
        ctl.run_sequence(
            rows[1:], speed=rows[0].speed, progress=self._run_progress, done=self._run_done
        )

    def _run_progress(self, done: int, total: int) -> None:
        if self.job != "run":
            return
        rows = self._run_rows
        reached = rows[min(done, len(rows)) - 1]
        self.session.set_actual(reached.q_deg, reached.grip_mm)  # the ghost follows the arm
        self.job_row = min(done, len(rows) - 1)
        nxt = f"moving to waypoint {done + 1}" if done < total else "done"
        self._progress(done / total, f"{done} of {total} moves, at waypoint {done}; {nxt}")
        self._sync()

    def _run_done(self, outcome) -> None:
        self.job, self.job_row = None, None
        self._hide_progress()
        self._sync()
        if isinstance(outcome, BaseException):
            self.say(f"the run stopped: {_why(outcome)}; nothing further was sent", "error")
            return
        if outcome.cancelled:
            at = max(outcome.moves_done, 1)
            self.say(
                f"STOPPED after {outcome.moves_done} of {outcome.moves_total} moves; "
                f"nothing further was sent. The arm stands at waypoint {at}.",
                "error",
            )
            return
        self.say(f"done: {outcome.moves_total} moves; the arm is at waypoint {outcome.moves_total}")

    def _end_animation_quietly(self) -> None:
        if self.playback is not None:
            self._stop_timer()
            self.playback = None
            self._hide_progress()

    def action_save_to_arm(self) -> None:
        """Save to TeachMover: check, refuse a program too long for the memory, download with
        @QWRITE, read back with @QDUMP, report."""
        from tm_tui.core.program import ProgramTooLongError, check_fits_memory
        from tm_tui.ui.file_dialogs import Choice, ConfirmScreen

        s = self.session
        if self._busy("download") or self._refuse_unsafe("download the program"):
            return
        try:
            check_fits_memory(s.profile, s.program)
        except ProgramTooLongError as exc:
            self.say(f"cannot download: {exc}; nothing was sent", "error")
            return
        ctl = self._controller("download the program")
        if ctl is None:
            return
        n, cap = len(s.program.waypoints), s.profile.program_steps
        body = Text.assemble(
            "First press ",
            ("MODE+CLEAR", "bold"),
            " on the pendant: the arm keeps steps "
            "from an earlier, longer program and would play them too (the read-back shows "
            "them).\n",
            f"Then {n} steps ({n} of {cap} in memory) are written with @QWRITE and read back "
            "with @QDUMP. The arm does not move. MODE+RUN on the pendant then loops the "
            "program; p here plays it once.",
        )
        choices = [Choice("enter", "download", "download")]
        if getattr(ctl, "server", None) is not None:
            choices.append(Choice("c", "MODE+CLEAR the virtual arm, then download", "clear"))
        self.app.push_screen(
            ConfirmScreen("Save to TeachMover", body, choices),
            lambda answer: self._start_download(answer == "clear") if answer else None,
        )

    def _start_download(self, clear: bool) -> None:
        ctl = self._controller("download the program")
        if ctl is None:
            return
        if clear and getattr(ctl, "server", None) is not None:
            ctl.server.arm.clear_memory()  # what MODE+CLEAR on its pendant does
        self._end_animation_quietly()
        rows = self._rows()
        self.job, self.job_row = "download", 0
        self._sync()
        self._progress(0.0, f"writing step 1 of {len(rows)}")

        def progress(done: int, total: int) -> None:
            if self.job == "download":
                self.job_row = min(done, total - 1)
                self._progress(
                    done / (total + 1),
                    f"wrote step {done} of {total}" + ("; reading back" if done == total else ""),
                )
                self._sync()

        ctl.download(rows, progress=progress, done=self._download_done)

    def _download_done(self, outcome) -> None:
        self.job, self.job_row = None, None
        self._hide_progress()
        self._sync()
        if isinstance(outcome, BaseException):
            self.say(f"not downloaded: {_why(outcome)}", "error")
            return
        if not outcome.ok:
            first = outcome.differences[0]
            more = len(outcome.differences) - 1
            self.say(
                f"the arm's memory does not hold what was written: {first}"
                + (f" (and {more} more differences)" if more else ""),
                "error",
            )
            return
        self.say(
            f"stored and verified: {len(outcome.written)} steps written and read back "
            f"in {outcome.seconds:.1f} s; p runs it, MODE+RUN on the pendant loops it"
        )

    def action_run_stored(self) -> None:
        """@RUN: play the program stored in the arm once (every move checked first)."""
        from tm_tui.ui.file_dialogs import Choice, ConfirmScreen

        if self._busy("run the stored program"):
            return
        if self._controller("run the stored program") is None:
            return
        body = Text.assemble(
            "The arm plays the program in its memory once (@RUN). tm-tui reads the memory "
            "first and checks every move it will make.\n",
            ("Esc cannot stop a stored program", "bold"),
            ": the pendant's STOP key does.",
        )
        self.app.push_screen(
            ConfirmScreen("Run the stored program", body, [Choice("enter", "run", "run")]),
            lambda answer: self._start_stored() if answer == "run" else None,
        )

    def _start_stored(self) -> None:
        ctl = self._controller("run the stored program")
        if ctl is None:
            return
        self._end_animation_quietly()
        self.job, self.job_row = "stored", None
        # the arm says nothing until the program ends: a bar that pulses, for as long as it runs
        self._progress(None, "the arm is playing its stored program (STOP on the pendant stops it)")
        self.say("running the stored program (@RUN)")
        ctl.run_stored(done=self._stored_done)

    def _stored_done(self, outcome) -> None:
        self.job = None
        self._hide_progress()
        self._sync()
        if isinstance(outcome, BaseException):
            self.say(f"the stored program did not run: {_why(outcome)}", "error")
            return
        self.session.set_actual(outcome.q_deg, outcome.grip_mm)
        self.say(
            "the stored program ran: the arm is at its last step, counters "
            + ",".join(map(str, outcome.steps))
        )


class ProgressLine(Widget):
    """A one-line bar, its percentage and a text. It redraws in place, 20 times a second
    during an animation, without a layout pass (a Static's update relayouts the screen), and
    runs no timer (Textual's ProgressBar ticks every second, forever)."""

    BAR = 32  # cells of the bar itself

    def __init__(self, *, ascii: bool = False, id: str | None = None) -> None:
        super().__init__(id=id)
        self.fraction: float | None = 0.0
        self.text = ""
        self.marks = ("#", "-", "~") if ascii else ("━", "━", "╍")  # done, to do, unknown

    def show(self, fraction: float | None, text: str) -> None:
        if (fraction, text) != (self.fraction, self.text):
            self.fraction, self.text = fraction, text
            self.refresh()

    def render(self) -> Text:
        width = min(self.BAR, max(self.size.width // 3, 8))
        done_mark, todo_mark, unknown_mark = self.marks
        out = Text(no_wrap=True, overflow="ellipsis")
        if self.fraction is None:  # length unknown: a dashed bar, no number
            out.append(unknown_mark * width, "cyan")
            out.append("      ")
        else:
            done = round(width * min(max(self.fraction, 0.0), 1.0))
            out.append(done_mark * done, "bold cyan")
            out.append(todo_mark * (width - done), "bright_black")
            out.append(f"{100 * self.fraction:4.0f}%  ")
        out.append(self.text)
        return out


_JOB_WORDS = {
    "run": "running the program",
    "download": "downloading",
    "stored": "playing its stored program",
}


def ask_unsaved(app, doing: str, save, discard, keep=None) -> None:
    """Ask what to do with unsaved changes before ``doing``: save (then go on), discard them,
    keep them for later (the journal stays: offered again at the next start), or cancel."""
    from tm_tui.ui.file_dialogs import Choice, ConfirmScreen

    s = app.session
    what = str(s.editor.path) if s.editor.path else "the untitled program"
    choices = [Choice("s", "save", "save"), Choice("d", "discard the changes", "discard")]
    if keep is not None:
        choices.append(Choice("k", "keep them for next time", "keep"))

    def answered(answer: str | None) -> None:
        if answer == "save":
            save()
        elif answer == "discard":
            s.end_program(keep_unsaved=False)
            discard()
        elif answer == "keep" and keep is not None:
            keep()

    app.push_screen(
        ConfirmScreen(
            f"Unsaved changes to {what}",
            f"Before you {doing}: save them, or throw them away?",
            choices,
        ),
        answered,
    )


def _cell_value(program, row: int, column: str, pose) -> str:
    """A cell's value as the editor starts with it: full precision, no trailing zeros."""
    wp = program.waypoints[row]
    names = ("trunk", "shoulder", "elbow", "pitch", "roll")
    cart = ("x", "y", "z", "ground_pitch", "tip_roll")
    if column in names:
        return _num(wp.q_deg[names.index(column)])
    if column in cart:
        return f"{pose[cart.index(column)]:.2f}".rstrip("0").rstrip(".")
    if column == "grip":
        return _num(wp.grip_mm)
    if column == "speed":
        return "" if wp.speed is None else str(wp.speed)
    return wp.note


def _num(v: float) -> str:
    text = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _parse(column: str, text: str):
    """Typed text as a cell value; ValueError says what is expected."""
    raw = text.strip()
    if column == "note":
        return text.strip()
    if column == "speed":
        if raw.lower() in ("", "-", "default"):
            return None
        try:
            return int(raw)
        except ValueError:
            raise ValueError(
                f"the speed is a whole number (larger is faster), or empty for the program's "
                f"default; not {raw!r}"
            ) from None
    for unit in ("deg", "°", "mm"):
        raw = raw.removesuffix(unit).strip()
    try:
        value = float(raw.replace(",", "."))
    except ValueError:
        raise ValueError(f"type a number, not {text.strip()!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"type a finite number, not {text.strip()!r}")
    return value


def _why(exc: BaseException) -> str:
    return " ".join([str(exc) or type(exc).__name__, *getattr(exc, "__notes__", [])])


def _rel(path: str) -> str:
    """A path relative to the current folder when it is inside it (shorter to read)."""
    try:
        p = Path(path)
        rel = p.resolve().relative_to(Path.cwd())
        text = str(rel)
        return text + ("/" if path.endswith("/") and text != "." else "")
    except (ValueError, OSError):
        return path


def _slug(name: str) -> str:
    import re

    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_") or "program"
