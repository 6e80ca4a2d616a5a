"""D-H Assist: build any serial arm frame by frame and see what each D-H parameter does.

The pane is thin: the table, its validation, modes and undo live in ``core.dhtable.DHTable``;
the drawing in ``scene.py``; the views are the shared ``ProjectedView``. One edit, arrow by
arrow: key -> ``DHGrid.on_key`` (in the order typed) -> pane action -> ``DHTable`` edit
(validated, or refused with a message) -> ``_changed`` -> new scene for the views, matrices
panel, table cells, status line.

Layout: a status line; the views (four at a large size, one at 80x24: ``v`` cycles) beside the
matrices panel (A_i and T_0i of the active frame, or the m x 4 parameters, or the step-through);
the table, one row per frame; a message line, and below it the edit line while a value is typed.
"""

from __future__ import annotations

import re
from pathlib import Path

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Container, Horizontal
from textual.events import Resize
from textual.widget import Widget
from textual.widgets import Label

from tm_tui.core.dh import PRISMATIC, REVOLUTE
from tm_tui.core.dhexport import (
    latex_table,
    markdown_table,
    matrices_text,
    params_text,
    table_title,
)
from tm_tui.core.dhfile import load_dh
from tm_tui.core.dhtable import BUILD, COLUMNS, MAX_FRAMES, MOVE, DHEditError, DHTable
from tm_tui.core.errors import DHFileError, TmTuiError
from tm_tui.core.presets import load_preset
from tm_tui.core.tomlio import atomic_write_text
from tm_tui.ui.dh.bindings import DH_BINDINGS
from tm_tui.ui.dh.grid import DHGrid
from tm_tui.ui.dh.panels import SidePanel, TextBlock, matrices_panel, step_panel
from tm_tui.ui.dh.scene import PROJECTIONS, TITLES, VIEWS, build_dh_scene, grow_box, view_bounds
from tm_tui.ui.widgets.cell_keys import starts_number
from tm_tui.ui.widgets.views import ProjectedView

HEADERS = {
    "name": "name",
    "joint": "J",
    "d": "d",
    "theta": "θ",
    "a": "a",
    "alpha": "α",
    "offset": "offset",
    "q": "q",
    "q_min": "min",
    "q_max": "max",
}
FORMULA = {
    "standard": "A = Rz(θ)·Tz(d)·Tx(a)·Rx(α)",
    "modified": "A = Rx(α)·Tx(a)·Rz(θ)·Tz(d)",
}
EXPORTS = {".md": "Markdown table", ".tex": "LaTeX table", ".txt": "matrices as plain text"}
# the view layouts `v` cycles through
LAYOUTS = ("all", *VIEWS)


_ASCII = {"θ": "th", "α": "al", "°": " deg", "·": "*", "│": "|", "±": "+-", "…": "..."}
_ASCII_RE = re.compile("|".join(map(re.escape, _ASCII)))


def _ascii(text: str) -> str:
    return _ASCII_RE.sub(lambda m: _ASCII[m.group(0)], text).encode("ascii", "replace").decode()


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "dh-table"


class DHAssistPane(Widget):
    """The D-H Assist tab: an editable D-H table, live views and matrices."""

    # every rule below names DHAssistPane itself; unscoped so the --ascii rule can see the screen
    SCOPED_CSS = False

    DEFAULT_CSS = """
    DHAssistPane {
        layout: vertical;
        height: 1fr;
    }
    DHAssistPane #dh-status {
        height: 1;
        background: $boost;
        padding: 0 1;
    }
    DHAssistPane #dh-main {
        height: 1fr;
        min-height: 6;
    }
    DHAssistPane #dh-views {
        layout: grid;
        grid-size: 2 2;
        width: 1fr;
    }
    DHAssistPane #dh-views.single {
        grid-size: 1 1;
    }
    DHAssistPane #dh-views ProjectedView {
        width: 1fr;
        height: 1fr;
    }
    DHAssistPane .dh-hidden {
        display: none;
    }
    DHAssistPane #dh-side {
        width: 41;
        border-left: vkey $foreground 20%;
        padding: 0 0 0 1;
    }
    Screen.-ascii DHAssistPane #dh-side {
        border-left: ascii $foreground 20%;
    }
    DHAssistPane #dh-message {
        height: auto;
        max-height: 4;
        padding: 0 1;
    }
    DHAssistPane #dh-message.error {
        color: $error;
    }
    DHAssistPane #dh-editbar {
        height: 1;
    }
    DHAssistPane #dh-prompt {
        padding: 0 1;
        color: $accent;
    }
    DHAssistPane #dh-edit-text {
        width: 1fr;
    }
    """

    BINDINGS = DH_BINDINGS

    def __init__(
        self,
        table: DHTable | None = None,
        *,
        ascii: bool | None = None,
        journal: bool = True,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
    ) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.table = table if table is not None else DHTable.from_chain(load_preset("teachmover"))
        self.ascii = ascii
        self.show_links = True
        self.show_frames = True
        self.step = 0  # 0: off; 1..4: the step-through of the active frame
        self.panel = "matrices"  # or "params"
        self.layout_choice: str | None = None  # None: by size; else one of LAYOUTS
        self._journaled = journal  # False: edits are not journaled (a benchmark's table)
        self._journal = None  # the table's edit journal (core.journal), once mounted
        self._unjournal = None  # stops the journal following the table
        self._after_save = None  # what to do once the edit line's save has succeeded
        self._replace_ok: Path | None = None  # another file the user said to replace
        self._box = None
        self._column = COLUMNS.index("a")  # the selected parameter
        self._editing: tuple | None = None  # what the edit bar is typing
        self._panel_text = ""

    # --- building the widgets ---------------------------------------------------------------------

    def compose(self) -> ComposeResult:
        yield TextBlock(id="dh-status")
        with Horizontal(id="dh-main"):
            with Container(id="dh-views"):
                for kind in VIEWS:
                    yield ProjectedView(
                        PROJECTIONS[kind],
                        ascii=bool(self.ascii),
                        title=TITLES[kind],
                        id=f"dh-view-{kind}",
                    )
            with SidePanel(id="dh-side"):
                yield TextBlock(id="dh-matrices")
        yield DHGrid(
            [HEADERS[k] for k in COLUMNS],
            right=[k not in ("name", "joint") for k in COLUMNS],
            id="dh-table",
        )
        yield TextBlock(id="dh-message")
        with Horizontal(id="dh-editbar"):
            yield Label(id="dh-prompt")
            yield TextBlock(id="dh-edit-text")

    def on_mount(self) -> None:
        self.query_one("#dh-editbar").display = False
        self.query_one("#dh-table", DHGrid).handler = self
        if self.ascii is None:  # follow the app's --ascii when it has one
            self.ascii = bool(getattr(self.app, "ascii", False))
            for view in self.query(ProjectedView):
                view.ascii = self.ascii
        grid = self.query_one("#dh-table", DHGrid)
        grid.ascii = self.ascii
        if self.ascii:
            grid.headers = [_ascii(h) for h in grid.headers]
        self._changed(new_table=True)
        self.say("D-H Assist: arrows pick a frame and a parameter, < > nudge it, Enter types it")
        self._journal_table()
        self.call_after_refresh(self._claim_focus)

    def on_unmount(self) -> None:
        self._end_journal(keep=True)  # unsaved edits stay journaled, offered at the next start

    def _claim_focus(self) -> None:
        # the app mounts hidden panes after its first frame: when the tab was chosen before
        # that (F3 at start-up), nothing has the focus yet, so the table takes it
        if self.app.focused is None and self.region.width > 0:
            self.screen.set_focus(self.query_one("#dh-table", DHGrid))

    # --- reading for tests and the status line ------------------------------------------------

    @property
    def column(self) -> str:
        """The selected parameter (a column key)."""
        return COLUMNS[self._column]

    @property
    def panel_text(self) -> str:
        """The matrices panel as plain text (what is shown beside the views)."""
        return self._panel_text

    @property
    def message(self) -> str:
        return self.query_one("#dh-message", TextBlock).content.plain

    def views(self) -> list[ProjectedView]:
        return list(self.query(ProjectedView))

    # --- the one refresh path -------------------------------------------------------------------

    def _changed(self, *, new_table: bool = False) -> None:
        """Bring views, panel, table and status in line with the table model."""
        t = self.table
        if new_table:
            self._box = None
        self._box = grow_box(self._box, t)
        scene = build_dh_scene(
            t, links=self.show_links, frames=self.show_frames, step=self.step, box=self._box
        )
        for view in self.views():
            view.bounds = view_bounds(self._box, view.projection)
            view.set_scene(scene)
        self._sync_table(rebuild=new_table)
        self._update_panel()
        self._update_status()

    def _sync_table(self, rebuild: bool = False) -> None:
        """The grid shows the table; it redraws only the rows whose text or style changed."""
        t = self.table
        grid = self.query_one("#dh-table", DHGrid)
        cells = [[self._cell(i, key) for key in COLUMNS] for i in range(t.n)]
        labels = [Text(str(i + 1), self._row_style(i)) for i in range(t.n)]
        grid.set_rows(cells, labels)
        if (grid.cursor_row, grid.cursor_column) != (t.active, self._column):
            grid.move_cursor(row=t.active, column=self._column)

    def _row_style(self, i: int) -> str:
        return "bold green" if i == self.table.active else ""

    def _cell(self, i: int, key: str) -> Text:
        t = self.table
        text = t.cell_text(i, key)
        if t.unit(i, key) == "deg" and text != "none" and not self.ascii:
            text += "°"
        style = self._row_style(i)
        if t.mode == MOVE and key != "q":
            style += " dim"  # locked in Move mode
        elif t.mode == BUILD and key == "q":
            style += " dim"
        return Text(text, style.strip())

    def _update_panel(self) -> None:
        t = self.table
        side = self.query_one("#dh-side")
        width = max(20, side.size.width - 1) if side.size.width else 40
        if self.step:
            text = step_panel(t, self.step)
        elif self.panel == "params":
            text = (
                f"D-H parameters at the current pose (y copies)\n{params_text(t.chain, t.q_chain)}"
            )
        else:
            text = matrices_panel(t, width)
        self._panel_text = text
        self.query_one("#dh-matrices", TextBlock).update(Text(self._plain(text)))

    def _update_status(self) -> None:
        t = self.table
        r = t.row
        wide = self.size.width >= 100
        name = f" {r.name}" if r.name else ""
        joint = r.joint if wide else ("R" if r.revolute else "P")
        convention = f"{t.convention} {FORMULA[t.convention]}" if wide else f"{t.convention} D-H"
        shown = [s for s, on in (("links", self.show_links), ("frames", self.show_frames)) if on]
        parts = [
            "MOVE" if t.mode == MOVE else "BUILD",
            f"frame {t.active + 1}/{t.n}{name} {joint}",
            convention,
            "show " + "+".join(shown) if shown else "links and frames hidden",
        ]
        if self.step:
            parts.append(f"step {self.step}/4")
        sep = "  │  " if wide else " │ "
        text = Text(self._plain(sep.join(parts)), no_wrap=True)
        self.query_one("#dh-status", TextBlock).update(text)

    # --- layout -------------------------------------------------------------------------------

    def on_resize(self, event: Resize) -> None:
        self._apply_layout()
        self._update_panel()
        self._update_status()

    def _apply_layout(self) -> None:
        choice = self.layout_choice
        if choice is None:  # four views when they can each be readable, else the 3D one
            choice = "all" if self.size.width >= 100 and self.size.height >= 30 else "iso"
        grid = self.query_one("#dh-views")
        grid.set_class(choice != "all", "single")
        for view in self.views():
            kind = view.id.removeprefix("dh-view-")
            view.set_class(choice != "all" and kind != choice, "dh-hidden")

    def action_cycle_view(self) -> None:
        current = self.layout_choice or (
            "all" if self.size.width >= 100 and self.size.height >= 30 else "iso"
        )
        self.layout_choice = LAYOUTS[(LAYOUTS.index(current) + 1) % len(LAYOUTS)]
        self._apply_layout()
        self.say("all four views" if self.layout_choice == "all" else TITLES[self.layout_choice])

    def action_turn(self, d_azimuth: float, d_elevation: float) -> None:
        view = self.query_one("#dh-view-iso", ProjectedView)
        view.projection = view.projection.turned(d_azimuth, d_elevation)
        view.title = f"3D {view.projection.title.removeprefix('3D ')}"
        self._changed()

    def action_fit(self) -> None:
        self._changed(new_table=True)
        self.say("views fitted to the arm")

    # --- messages -----------------------------------------------------------------------------

    def _plain(self, text: str) -> str:
        """ASCII for terminals without Unicode (--ascii); the text itself otherwise."""
        return _ascii(text) if self.ascii else text

    def say(self, text: str, error: bool = False) -> None:
        text = self._plain(text)
        msg = self.query_one("#dh-message", TextBlock)
        msg.update(Text(text))  # wrapped: the part that says what to do is never cut off
        msg.set_class(error, "error")
        session = getattr(self.app, "session", None)
        if session is not None:  # the message history (F6) keeps it whole
            session.messages.add(text, "error" if error else "info", "D-H")

    def _try(self, fn, *args) -> bool:
        """Run a table edit; show its message, or the refusal (the table is unchanged)."""
        try:
            message = fn(*args)
        except DHEditError as exc:
            self.say(str(exc), error=True)
            return False
        self.say(message)
        self._changed()
        return True

    # --- selection ----------------------------------------------------------------------------

    # --- the grid's keys, in the order typed (see grid.py: bindings would run out of order) ----

    def grid_highlight(self, row: int, column: int) -> None:
        self._column = column
        if row != self.table.active and 0 <= row < self.table.n:
            self.table.set_active(row)
            self.step = 0
            self._changed()  # the active frame is drawn green: new scene, panel, labels
        else:
            self._update_status()

    def grid_select(self, row: int, column: int) -> None:
        self.edit_cell(row, COLUMNS[column])

    async def grid_key(self, key: str, character: str | None) -> bool:
        if starts_number(character):
            # typing a number on the table starts editing the cell with it, as in a spreadsheet
            # (and in the Waypoints grid): "-90" Enter stores -90
            self.edit_cell(self.table.active, self.column, initial=character)
            return True
        action = _KEYMAP.get(key)
        if action is None:
            return False
        await self.run_action(action)
        return True

    async def grid_submit(self, text: str) -> None:
        self.submit(text)

    def grid_cancel(self) -> None:
        self.cancel_edit()

    def grid_edit_changed(self) -> None:
        self._show_edit_text()

    def select(self, row: int, column: str | None = None) -> None:
        """Make frame row+1 active and (optionally) select a parameter."""
        if column is not None:
            self._column = COLUMNS.index(column)
        self.table.set_active(row)
        self.step = 0
        self._changed()

    # --- editing ------------------------------------------------------------------------------

    def action_grid_move(self, rows: int, columns: int) -> None:
        self.query_one("#dh-table", DHGrid).action_move(rows, columns)

    def action_edit(self) -> None:
        self.edit_cell(self.table.active, self.column)

    def action_nudge(self, direction: int, coarse: bool) -> None:
        t = self.table
        column = "q" if t.mode == MOVE else self.column  # Move mode moves only the joint
        self._try(t.nudge, column, direction, coarse)

    def action_toggle_mode(self) -> None:
        t = self.table
        self._try(t.set_mode, MOVE if t.mode == BUILD else BUILD)
        if t.mode == MOVE:
            self._column = COLUMNS.index("q")
        elif self.column == "q":
            self._column = COLUMNS.index(t.row.variable)
        self._changed()

    def action_toggle_joint(self) -> None:
        t = self.table
        self._try(t.set_joint, t.active, PRISMATIC if t.row.revolute else REVOLUTE)

    def action_toggle_convention(self) -> None:
        t = self.table
        self._try(t.set_convention, "modified" if t.convention == "standard" else "standard")

    def action_toggle_links(self) -> None:
        self.show_links = not self.show_links
        self._changed()
        self.say(f"links {'shown' if self.show_links else 'hidden'}")

    def action_toggle_frames(self) -> None:
        self.show_frames = not self.show_frames
        self._changed()
        self.say(f"frames {'shown' if self.show_frames else 'hidden'} (the active one always)")

    def action_toggle_panel(self) -> None:
        self.panel = "params" if self.panel == "matrices" else "matrices"
        self.step = 0
        self._changed()
        self.say(
            "the m x 4 D-H parameters (y copies)"
            if self.panel == "params"
            else "A_i and T_0i of the active frame (y copies)"
        )

    def action_step(self, delta: int) -> None:
        self.step = (self.step + delta) % 5
        self._changed()
        if self.step:
            stage = self.table.step_through()[self.step - 1]
            self.say(f"step {self.step}/4: {stage.step.text}")
        else:
            self.say("step-through off")

    def action_home(self) -> None:
        self._try(self.table.home)

    def action_undo(self) -> None:
        self._try(self.table.undo)

    def action_redo(self) -> None:
        self._try(self.table.redo)

    def action_copy(self) -> None:
        t = self.table
        text = self._panel_text
        if self.panel == "params" and not self.step:
            text = f"{table_title(t.chain, t.q_chain)}\n{params_text(t.chain, t.q_chain)}\n"
        self.app.copy_to_clipboard(text)
        self.say("copied to the clipboard (in terminals that allow it); e exports to a file")

    # --- the edit bar -----------------------------------------------------------------------------

    def edit_cell(self, row: int, column: str, initial: str | None = None) -> None:
        t = self.table
        why = t.refusal(row, column)
        if why:
            self.say(why, error=True)
            return
        unit = t.unit(row, column)
        label = f"frame {row + 1} {HEADERS[column]}" + (f" ({unit})" if unit else "")
        if column == "joint":
            label += " R or P"
        value = t.cell_text(row, column) if initial is None else initial
        # Enter: the old value is selected, so typing replaces it; a typed number goes on
        self._open_editbar(("cell", row, column), f"{label}:", value, select=initial is None)

    def action_frame_count(self) -> None:
        if self.table.mode == MOVE:
            self.say("Move mode locks the structure: m for Build mode", error=True)
            return
        self._open_editbar(("frames",), f"total frames (1-{MAX_FRAMES}):", str(self.table.n))

    def action_save(self, then=None) -> None:
        """Ask for the file name on the edit line (the table's own file typed in); ``then()``
        once saved."""
        self._after_save = then
        default = self.path or Path(f"{_slug(self.table.name)}.toml")
        self._open_editbar(("save",), "save D-H table as:", str(default))

    def action_export(self) -> None:
        stem = (self.path.stem if self.path else None) or _slug(self.table.name)
        self._open_editbar(("export",), "export (.md, .tex, or .txt matrices):", f"{stem}.md")

    def _open_editbar(self, what: tuple, prompt: str, value: str, select: bool = True) -> None:
        """Type a value on the edit line; the grid keeps the focus and takes every key. The
        value shown is selected: the first key typed replaces it (``select=False``: it is what
        was typed already, and typing goes on after it)."""
        self._editing = what
        self.query_one("#dh-prompt", Label).update(self._plain(prompt))
        grid = self.query_one("#dh-table", DHGrid)
        grid.start_edit(value, select=select)
        self.query_one("#dh-editbar").display = True
        self._show_edit_text()
        self.say("Enter applies, Tab cancels")
        if not grid.has_focus:
            self.screen.set_focus(grid)

    def _show_edit_text(self) -> None:
        ed = self.query_one("#dh-table", DHGrid).editor
        if ed is not None:
            self.query_one("#dh-edit-text", TextBlock).update(ed.render())

    @property
    def edit_text(self) -> str | None:
        """What the edit line holds (None when nothing is being typed)."""
        ed = self.query_one("#dh-table", DHGrid).editor
        return None if ed is None or self._editing is None else ed.text

    def _close_editbar(self) -> None:
        self._editing = None
        self.query_one("#dh-table", DHGrid).stop_edit()
        self.query_one("#dh-editbar").display = False

    def cancel_edit(self) -> None:
        """Close the edit line without changing anything."""
        if self._editing is not None:
            self._close_editbar()
            self.say("edit cancelled; nothing changed")

    def submit(self, text: str) -> bool:
        """Apply what the edit line holds. On a refusal the line stays open with the text, so
        the student can fix it; the message line above it says why."""
        what = self._editing
        if what is None:
            return False
        kind = what[0]
        ok = False
        if kind == "cell":
            ok = self._try(self.table.set_cell, what[1], what[2], text)
        elif kind == "frames":
            try:
                frames = int(text.strip())
            except ValueError:
                self.say(f"total frames must be a whole number 1 to {MAX_FRAMES}", error=True)
            else:
                ok = self._try(self.table.set_frame_count, frames)
        elif kind == "save":
            ok = self.save_to(text.strip(), then=self._after_save)
        elif kind == "export":
            ok = self.export_to(text.strip())
        if ok:
            self._close_editbar()
        return ok

    # --- files ------------------------------------------------------------------------------------

    @property
    def path(self) -> Path | None:
        """The table's file (None: a preset or a new table, not saved yet)."""
        return self.table.path

    def save_to(self, path_text: str, then=None, *, replace: bool = False) -> bool:
        """Save the table to ``path_text``; True when the edit line is done (saved, or the
        question about a file changed on disk is asked). Another existing file is replaced
        only after a second Enter; nothing is half-written."""
        from tm_tui.core.tomlio import StaleFileError, same_file

        if not path_text:
            self.say("type a file name", error=True)
            return False
        path = Path(path_text).expanduser()
        if path.suffix != ".toml":
            path = (
                path.with_suffix(path.suffix + ".toml")
                if path.suffix
                else path.with_suffix(".toml")
            )
        if path.is_dir():
            self.say(f"{path} is a folder: type a file name", error=True)
            return False
        replace = replace or self._replace_ok == path
        self._replace_ok = None
        try:
            self.table.save(path, replace=replace)
        except StaleFileError as exc:
            if self.path is not None and same_file(path, self.path):
                self._ask_stale(exc, path, then)
                return True
            self._replace_ok = path
            self.say(f"{path.name} exists: press Enter again to replace it", error=True)
            return False
        except OSError as exc:
            self.say(f"{path}: not saved ({exc.strerror or exc}); nothing was overwritten", True)
            return False
        self.say(f"saved {path} ({self.table.n} frames)")
        if then is not None:
            then()
        return True

    def _ask_stale(self, exc, path: Path, then) -> None:
        from tm_tui.ui.widgets.unsaved_work import ask_stale

        self._close_editbar()
        ask_stale(
            self.app,
            str(exc),
            overwrite=lambda: self.save_to(str(path), then, replace=True),
            save_as=lambda: self.action_save(then),
            reload=self._reload,
            cancelled=lambda: self.say(
                "not saved: the file on disk is as the other session left it"
            ),
        )

    def _reload(self) -> None:
        """Open the table's file again as it is on disk; this session's version stays in its
        journal, released (recoverable: tm-tui recover, the offer at the next start)."""
        from tm_tui.core.tomlio import FileStamp

        path = self.path
        stamp = FileStamp.of(path)
        try:
            chain = load_dh(path)
        except DHFileError as exc:
            self.say(f"not reloaded: {exc}; your version is still open", error=True)
            return
        if self._journal is not None:
            try:
                self._journal.record_text(
                    self.table.file_text(), "kept when the file changed on disk", force=True
                )
            except TmTuiError as exc:
                self.say(f"not reloaded: {exc}", error=True)
                return
        self._end_journal(keep=True, force=True)
        self._open_document(chain, path, stamp)
        self.say(
            f"reloaded {path} as it is on disk; your version is kept for recovery "
            "(tm-tui recover, or the offer at the next start)"
        )

    # --- the table's journal and unsaved work -------------------------------------------------

    def _journal_table(self) -> None:
        """A journal follows the table from what it holds now (its file, or a preset)."""
        if not self._journaled:
            return
        from tm_tui.core.journal import DH_TABLE, Journal

        t = self.table
        self._journal = Journal(t.path, kind=DH_TABLE, base_text=None if t.path else t.file_text())
        self._unjournal = self._journal.attach(t, lambda text: self.say(text, error=True))

    def _end_journal(self, *, keep: bool, force: bool = False) -> None:
        """Stop journaling: the journal is kept when the table has unsaved edits and ``keep``
        (or ``force``), removed otherwise."""
        if self._unjournal is not None:
            self._unjournal()
            self._unjournal = None
        journal, self._journal = self._journal, None
        if journal is not None:
            if keep and (force or self.table.dirty):
                journal.close()
            else:
                journal.discard()

    def _open_document(self, chain, path: Path | None, stamp=None) -> None:
        """Make ``chain`` the table's content as a document: that file (or none), saved."""
        from tm_tui.core.tomlio import UNCHECKED

        self._end_journal(keep=True)
        self.load_chain(chain)
        self.table.path = path
        self.table.mark_saved(stamp=UNCHECKED if stamp is None else stamp)
        self._journal_table()
        self._update_status()

    def unsaved_work(self):
        """The table when it has unsaved changes (for the question at quit), else None."""
        from tm_tui.ui.widgets.unsaved_work import UnsavedWork

        if not self.table.dirty:
            return None
        return UnsavedWork(
            what=f"the D-H table {self.path}" if self.path else "the D-H table (not saved yet)",
            tab="dh",
            save=self.save_then,
            discard=lambda: self._end_journal(keep=False),
        )

    def save_then(self, then) -> None:
        """Save to the table's file (asking for a name the first time); ``then()`` after."""
        if self.path is None:
            self.action_save(then)
        else:
            self.save_to(str(self.path), then)

    def restore_recovery(self, rec) -> bool:
        """Put a crashed session's unsaved table back (an undoable change over its file as it
        is now); the old journal goes once the new one holds the work."""
        from tm_tui.core.tomlio import FileStamp

        try:
            chain = rec.check(None)
        except TmTuiError as exc:
            self.say(f"cannot restore it: {exc}; it is kept (tm-tui recover lists it)", True)
            return False
        path = rec.program_path
        base = None
        if path is not None and path.exists():
            stamp = FileStamp.of(path)
            try:
                base = load_dh(path)
            except DHFileError:
                base = None
        if base is not None:
            self._open_document(base, path, stamp)
        else:
            self._end_journal(keep=True)
            self.load_chain(chain)
            self.table.path = path
            self.table.mark_unsaved(FileStamp.of(path) if path is not None else None)
            self._journal_table()
        self.load_chain(chain)  # journaled by the new journal
        journal = self._journal
        if journal is not None and journal.path is None:  # the edit left the text as it was
            try:
                journal.record_text(self.table.file_text(), "recover unsaved work", force=True)
            except TmTuiError:
                pass  # journal.problem says why; the old journal stays
        if journal is not None and journal.path is not None and journal.problem is None:
            rec.discard()  # the work is safe in this session's journal now
        what = f"the unsaved edits to {path}" if path else "the unsaved D-H table"
        self.say(f"restored {what}; ctrl+s saves it")
        return True

    def export_to(self, path_text: str) -> bool:
        path = Path(path_text).expanduser()
        if path.suffix not in EXPORTS:
            choices = ", ".join(f"{k} {v}" for k, v in EXPORTS.items())
            self.say(f"export to which format? end the name with {choices}", error=True)
            return False
        t = self.table
        if path.suffix == ".md":
            text = markdown_table(t.chain)
        elif path.suffix == ".tex":
            text = latex_table(t.chain)
        else:
            text = (
                f"{table_title(t.chain, t.q_chain)}\n{params_text(t.chain, t.q_chain)}\n\n"
                + matrices_text(t.chain, t.q_chain, title=False)
            )
        try:
            atomic_write_text(path, text)
        except OSError as exc:
            self.say(f"{path}: not written ({exc.strerror or exc})", error=True)
            return False
        self.say(f"exported the {EXPORTS[path.suffix]} to {path}")
        return True

    def action_open(self) -> None:
        from tm_tui.ui.dh.dialogs import DHOpenScreen
        from tm_tui.ui.widgets.unsaved_work import ask_unsaved

        def ask() -> None:
            self.app.push_screen(DHOpenScreen(self.table.n), self._opened)

        work = self.unsaved_work()
        if work is None:
            ask()
        else:
            ask_unsaved(self.app, "open another table", work, ask)

    def _opened(self, choice) -> None:
        if choice is None:
            return
        if choice.kind == "preset":
            self._open_document(load_preset(choice.value), None)
        elif choice.kind == "empty":
            # undoable like a preset: u brings back the table that was there
            self._open_document(DHTable.empty(choice.frames, self.table.convention).chain, None)
            self.say(f"empty table, {choice.frames} frames: type a value, < > nudges it")
        else:
            self.open_file(choice.value)

    def open_file(self, path_text: str) -> bool:
        from tm_tui.core.tomlio import FileStamp

        path = Path(path_text).expanduser()
        stamp = FileStamp.of(path) if path.is_file() else None  # before reading it
        try:
            chain = load_dh(path)
        except DHFileError as exc:
            self.say(f"not opened: {exc}", error=True)  # the table is unchanged
            return False
        self._open_document(chain, path, stamp)
        return True

    def load_chain(self, chain) -> None:
        """Put another arm in the table (undoable), Build mode, frame 1 active."""
        if self.table.mode == MOVE:
            self.table.set_mode(BUILD)
        self._try(self.table.replace_with, chain)
        self.step = 0
        self._changed(new_table=True)


# key -> action of the pane's bindings, for the grid's in-order key handling
_KEYMAP = {key.strip(): b.action for b in DHAssistPane.BINDINGS for key in b.key.split(",")}
