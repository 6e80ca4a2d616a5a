"""The Waypoints pane: the open program as an editable grid, its animation, its run on the arm.

One edit, arrow by arrow (each is one call):

    key -> pane action -> ``session.editor`` edit (core validation; a refusal says why)
        -> the journal records it (fsync) -> session WAYPOINTS -> ``_sync``: safety report,
        grid cells that changed, title, detail line, chart, view

The program lives in the session (``session.editor``, a core ``ProgramEditor``): the Command
pane's ``r`` appends to the same program, with undo. The animation (``animation.py``) moves
the model arm (``session.preview_pose``) along ``core.plan.Timeline`` on a timer that runs only
while it plays, so the Command pane's views and this pane's 3D view follow. Runs on the arm are
in ``runs.py`` (through the app's controller; Esc ends a run before its next move), files and
the recovery offer in ``files.py``, all three mixed into the pane; the grid and its cell editor
in ``grid.py``, the chart in ``chart.py``, the animation's clock in ``workbench.playback``.
"""

from __future__ import annotations

import math

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.timer import Timer
from textual.widget import Widget
from textual.widgets import DataTable, Static

from tm_tui.core.errors import TmTuiError
from tm_tui.core.plan import format_seconds, program_seconds
from tm_tui.core.program import Waypoint, pose_of, stored_step_count
from tm_tui.ui.waypoints.animation import ProgramAnimation
from tm_tui.ui.waypoints.bindings import WAYPOINTS_BINDINGS
from tm_tui.ui.waypoints.files import ProgramFiles
from tm_tui.ui.waypoints.frame_pacer import FramePacer
from tm_tui.ui.waypoints.grid import (
    BY_KEY,
    STATUS_STYLES,
    CellEditScreen,
    RowStatus,
    WaypointGrid,
    row_cells,
    row_statuses,
    wide_width,
)
from tm_tui.ui.waypoints.runs import JOB_WORDS, ArmRuns
from tm_tui.ui.widgets.session_signal import on_session_change
from tm_tui.workbench.session import ACTUAL, MESSAGE, POSE, SETTINGS, STOP, WAYPOINTS, Session

PATH_STYLE = "yellow"


class WaypointsPane(ProgramFiles, ArmRuns, ProgramAnimation, Widget):
    """The grid of the open program, its chart and view, and what to do with it."""

    BINDINGS = WAYPOINTS_BINDINGS

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.session: Session | None = None
        self.grid: WaypointGrid | None = None
        self.playback = None  # a workbench.playback.Playback while animating
        self._timer: Timer | None = None
        self._last_tick = 0.0
        self._last_cpu = 0.0
        self._pacer = FramePacer()
        self._hidden_topics: frozenset[str] = frozenset()  # what changed while hidden
        self.job: str | None = None  # "run", "download" or "stored" while the arm works
        self.job_row: int | None = None
        self._run_rows: list[Waypoint] = []  # an online run's rows (ArmRuns)
        self._overwrite_ok = None  # a path Save as may overwrite, once confirmed (ProgramFiles)
        self._program = None  # the program the grid shows
        self._cells: list = []  # its cells, by row and column key
        self.statuses: list[RowStatus] = []
        self.loop = None  # safety verdict on the move from the last waypoint back home
        self.report = None
        self._poses: dict = {}  # waypoint -> FK pose, reused across edits
        self._select: int | None = None  # the row to select after the next sync
        self._editor = None
        self._scene_key = None
        self._tips = None  # (program, tip points) for the path in the 3D view
        self.narrow_mode = "joints"
        self.lower_shown = True
        self.chart_tip = False  # the chart shows the joints by waypoint, or the tip over time
        self.recovery_checked = False
        self._rate = 1.0  # the animation speed, kept from one animation to the next

    # --- layout -------------------------------------------------------------------------------

    def compose(self) -> ComposeResult:
        from tm_tui.ui.widgets import arm_scene
        from tm_tui.ui.widgets.views import ProjectedView, Projection

        ascii = bool(getattr(self.app, "ascii", False))
        yield Static(id="wp-title")
        self.grid = WaypointGrid(ascii=ascii, id="wp-grid")
        yield self.grid
        yield Static(id="wp-detail")
        with Horizontal(id="wp-progress"):
            yield ProgressLine(ascii=ascii, id="wp-bar")
        with Horizontal(id="wp-lower"):
            from tm_tui.ui.waypoints.chart import JointChart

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
        on_session_change(self, self._on_session)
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
        if not self.is_on_screen:
            # another tab is showing (a jog in the Command pane): the view and the message
            # catch up when this pane shows again; drawing them now would make Textual lay
            # out the whole screen for each key, for widgets nobody sees
            self._hidden_topics |= topics & {POSE, ACTUAL, SETTINGS, MESSAGE}
            return
        if topics & {POSE, ACTUAL, SETTINGS}:  # settings: the tip path shown or not
            self._update_view()
        if MESSAGE in topics:
            self._show_message()

    def on_show(self) -> None:
        topics, self._hidden_topics = self._hidden_topics, frozenset()
        if topics & {POSE, ACTUAL, SETTINGS}:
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
        facts = Text(no_wrap=True)
        if s.unsaved_changes():
            facts.append(" *unsaved", "bold yellow")
        facts.append("  |  ", "dim")
        bad = self.report.failures() if self.report is not None else []
        loop_bad = self.loop is not None and not self.loop.ok
        if not bad and not loop_bad:
            facts.append("all safe", "green")
        else:
            count = len(bad) + int(loop_bad)
            facts.append(f"{count} problem{'s' * (count != 1)}", "bold red")
            if loop_bad:
                facts.append(" (incl. the move back home)", "red")
        facts.append("  |  ", "dim")
        secs = program_seconds(self.session.profile, self.session.program)
        run = f"{format_seconds(secs)}, " if secs is not None else ""
        facts.append(f"{n} waypoint{'s' * (n != 1)}, {run}")
        stored = stored_step_count(s.profile, program)  # a line move's pieces are steps too
        facts.append(f"memory {stored}/{cap}", "bold red" if stored > cap else "")
        # "*unsaved" and the figures stay whole; the program's name and file give way
        room = (self.size.width or 80) - 2 - facts.cell_len
        if text.cell_len > room:
            text.truncate(max(room, 8), overflow="ellipsis")
        text.append_text(facts)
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
            text.append(f"  (move here {format_seconds(self.report.seconds[i])})", "dim")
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
        from tm_tui.ui.waypoints.chart import JointChart

        tip = self.session.profile if self.chart_tip else None  # P: the tip over time
        self.query_one("#wp-chart", JointChart).show(self.session.program, self.row, profile=tip)
        self._update_view()

    def _update_view(self) -> None:
        if not self.lower_shown or self.session is None:
            return
        from tm_tui.ui.widgets import arm_scene, tip_path
        from tm_tui.ui.widgets.views import Marker, Polyline, ProjectedView, Scene

        s = self.session
        program = s.program
        row = min(self.row, len(program.waypoints) - 1)
        path = tip_path.mode_of(s)
        key = (s.q, s.grip_mm, program, row, path)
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
        items += tip_path.tip_path_items(s.profile, program, path)
        self.query_one("#wp-view", ProjectedView).set_scene(Scene.of(items, scene.still))

    # --- the grid's events --------------------------------------------------------------------

    def on_data_table_cell_highlighted(self, event: DataTable.CellHighlighted) -> None:
        self._update_detail()
        self.session.select_path_row(self.row)  # the views' tip path follows the selection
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
        j_column = column  # where the cell is; a line's speed cell edits its tip speed
        if column == "speed" and self.session.program.waypoints[row].is_line:
            column = "tip_speed"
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
                # one message line at 80 columns: what can change must not be cut off
                "waypoint 1 is home (every run starts there): only its speed and note change",
                "warning",
            )
            return
        value = _cell_value(program, row, column, self._pose(program.waypoints[row]))
        assert self.grid is not None
        j = [c.key for c in self.grid.columns_shown].index(j_column)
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
                f"cannot {what} while the arm is busy ({JOB_WORDS[self.job]}); Esc stops a run",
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

    def action_chart_tip(self) -> None:
        """The chart: every joint by waypoint, or the tip's x, y, z over the run's time."""
        self.chart_tip = not self.chart_tip
        self.say("chart: the tip's x, y, z over time" if self.chart_tip else "chart: the joints")
        self._update_lower()

    def action_toggle_move(self) -> None:
        """The selected waypoint's move: joint <-> line (straight from the previous one)."""
        wp = self.session.program.waypoints[self.row]
        self._edit(self.session.editor.set_move, self.row, "joint" if wp.is_line else "line")

    def action_approach(self, depart: bool = False) -> None:
        """APPROS / DEPARTS: ask how far, then insert the waypoint off the selected one."""
        from tm_tui.ui.widgets.dialogs import AskScreen

        s = self.session
        what = "depart" if depart else "approach"
        if self._busy(f"add an {what} point"):
            return
        if self.row == 0:
            self.say(f"select a waypoint after home to {what}", "warning")
            return
        row = self.row
        edit = s.editor.depart if depart else s.editor.approach

        def check(text: str) -> str | None:
            words = text.lower().split()
            up = "up" in words
            try:
                mm = float(next(w for w in words if w != "up").removesuffix("mm"))
            except (StopIteration, ValueError):
                return f"a distance in mm (30), or with up (30 up) to go straight up; not {text!r}"
            try:
                change = edit(row, s.arm, mm, straight_up=up)
            except TmTuiError as exc:
                return str(exc)
            if change is not None:
                self._sync()
                self._go_row(change.row)
                self.say(change.label)
            return None

        hint = "mm back along the tool axis; add up (30 up) to go straight up. The move " + (
            "out to it is a line" if depart else "from it to the waypoint is a line"
        )
        self.app.push_screen(
            AskScreen(f"{what.capitalize()} waypoint {row + 1}", value="30", check=check, hint=hint)
        )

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
        self._history("undo")

    def action_redo(self) -> None:
        self._history("redo")

    def _history(self, which: str) -> None:
        """Undo or redo one edit; the cursor goes to the row the edit touched."""
        if self._busy(which):
            return
        change = getattr(self.session.editor, which)()
        if change is None:
            self.say(f"nothing to {which}")
            return
        self._sync()
        self._go_row(change.undo_row if which == "undo" else change.row)
        self.say(f"{'undid' if which == 'undo' else 'redid'}: {change.label}")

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

    # --- progress -----------------------------------------------------------------------------

    def _progress(self, fraction: float | None, text: str) -> None:
        """Show the progress line (``None``: of unknown length)."""
        box = self.query_one("#wp-progress")
        if not box.display:
            box.display = True
        self.query_one("#wp-bar", ProgressLine).show(fraction, text)

    def _hide_progress(self) -> None:
        self.query_one("#wp-progress").display = False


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
    if column == "tip_speed":
        return "" if wp.tip_speed is None else _num(wp.tip_speed)
    if column == "move":
        return wp.move
    return wp.note


def _num(v: float) -> str:
    text = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _parse(column: str, text: str):
    """Typed text as a cell value; ValueError says what is expected."""
    raw = text.strip()
    if column == "note":
        return text.strip()
    if column == "move":
        word = {"j": "joint", "l": "line"}.get(raw.lower(), raw.lower())
        if word not in ("joint", "line"):
            raise ValueError(f"a move is joint (j) or line (l), not {raw!r}")
        return word
    if column == "tip_speed" and raw.lower() in ("", "-", "default"):
        return None
    if column == "tip_speed":
        raw = raw.removesuffix("/s").removesuffix("mm").strip()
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
