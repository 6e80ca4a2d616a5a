"""The Waypoints pane's files: new, open, save, save as (and CSV), the program's name and
default speed, the recovery offer at start (programs and D-H tables), and the program as
unsaved work (the questions themselves are in ``widgets.unsaved_work``, shared with D-H Assist).

Mixed into ``WaypointsPane``: what it needs from the pane is declared at the top of the class
(``tests/ui/waypoints/test_mixins.py`` checks nothing else is used, and that the pane's
``__init__`` sets each of them). The dialogs are in ``widgets.dialogs``; the program, its file
and its journal in the session.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tm_tui.core.errors import TmTuiError
from tm_tui.ui.waypoints.runs import explain

if TYPE_CHECKING:
    from textual.app import App

    from tm_tui.core.safety import ProgramReport
    from tm_tui.workbench.session import Session


class ProgramFiles:
    """What the pane does with files and journals."""

    # --- what it needs from the pane (WaypointsPane sets or defines each of these) -----------
    app: App[Any]
    session: Session
    report: ProgramReport | None  # the program's safety check, from the pane's last sync
    _select: int | None  # the row to select after the next sync
    _overwrite_ok: Path | None  # a file Save as was told twice it may overwrite

    if TYPE_CHECKING:

        def say(self, text: str, level: str = "info") -> None: ...
        def _busy(self, what: str) -> bool: ...
        def _sync(self, force: bool = False) -> None: ...

    def action_new(self) -> None:
        self._unless_unsaved("start a new program", self.session.new_program)

    def action_open(self) -> None:
        from tm_tui.ui.widgets.dialogs import PathScreen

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

    def save(self, then=None, *, replace: bool = False) -> None:
        """Save to the program's file (asking for one the first time); ``then()`` after. When
        the file changed on disk since this session read or wrote it, ask first."""
        from tm_tui.core.tomlio import StaleFileError

        if self.session.editor.path is None:
            self.action_save_as(then=then)
            return
        try:
            self.session.save_program(replace=replace)
        except StaleFileError as exc:
            self._ask_stale(exc, then)
            return
        except (TmTuiError, OSError) as exc:
            self.say(f"not saved: {explain(exc)}; the file is as it was", "error")
            return
        self._sync()
        if then is not None:
            then()

    def _ask_stale(self, exc, then) -> None:
        """The file changed on disk since: overwrite it, save elsewhere, or reload it (this
        session's version is kept as a recoverable journal). Esc: nothing is written."""
        from tm_tui.ui.widgets.unsaved_work import ask_stale

        def reload() -> None:
            try:
                self.session.reload_program()
            except (TmTuiError, OSError) as err:
                self.say(f"not reloaded: {explain(err)}; your version is still open", "error")
                return
            self._select = 0
            self._sync()

        ask_stale(
            self.app,
            str(exc),
            overwrite=lambda: self.save(then=then, replace=True),
            save_as=lambda: self.action_save_as(then=then),
            reload=reload,
            cancelled=lambda: self.say(
                "not saved: the file on disk is as the other session left it"
            ),
        )

    def action_save_as(self, then=None) -> None:
        from tm_tui.ui.widgets.dialogs import PathScreen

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
                hint="a .toml program (.toml is added if left out), or .csv for the grid",
                suffixes=(".toml", ".csv"),
            ),
            saved,
        )

    def _save_check(self, path: Path) -> str | None:
        """Save to ``path`` (None), or say why not; nothing is written then."""
        if path.is_dir():
            return f"{path} is a folder: type a file name"
        if not path.suffix:  # `pick` is pick.toml, as the D-H save does it
            path = path.with_name(path.name.rstrip(".") + ".toml")
        if path.suffix not in (".toml", ".csv"):
            return "end the name with .toml (a program) or .csv (the grid as a table)"
        if not path.parent.is_dir():
            return f"there is no folder {path.parent}"
        from tm_tui.core.tomlio import StaleFileError

        own = self.session.editor.path
        same = own is not None and path.resolve() == own.resolve()
        confirmed = self._overwrite_ok == path
        if path.exists() and not same and not confirmed:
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
            s.save_program(path, replace=confirmed)
        except StaleFileError as exc:  # changed (or created) by someone else meanwhile
            self._overwrite_ok = path
            return f"{exc}: press Enter again to replace it"
        except (TmTuiError, OSError) as exc:
            return f"not saved: {explain(exc)}"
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
        from tm_tui.ui.widgets.unsaved_work import ask_unsaved

        if self._busy(doing):
            return
        work = self.unsaved_work()
        if work is None:
            then()
            return
        ask_unsaved(self.app, doing, work, then)

    def unsaved_work(self):
        """The open program when it has unsaved changes (for the questions at quit and
        before opening another), else None."""
        from tm_tui.ui.widgets.unsaved_work import UnsavedWork

        s = self.app.session
        if not s.unsaved_changes():
            return None
        return UnsavedWork(
            what=f"the program {s.editor.path}" if s.editor.path else "the untitled program",
            tab="waypoints",
            save=lambda then: self.save(then=then),
            discard=lambda: s.end_program(keep_unsaved=False),
        )

    def action_rename(self) -> None:
        from tm_tui.ui.widgets.dialogs import AskScreen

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
        from tm_tui.ui.widgets.dialogs import AskScreen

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
        from tm_tui.ui.widgets.dialogs import RecoveryScreen

        try:
            found = find_all_recoverable()
        except OSError:
            return
        if found:
            self.app.push_screen(RecoveryScreen(found), self._restore)

    def _restore(self, rec) -> None:
        from tm_tui.core.journal import PROGRAM, Journal, recover_into

        if rec is None:
            return
        if rec.kind is not PROGRAM:  # a D-H table: D-H Assist takes it back
            pane = self.app.tab_widget("dh")
            if pane is not None and pane.restore_recovery(rec):
                self.app.action_show_tab("dh")
            return
        s = self.session
        s.end_program()
        journal = Journal(rec.program_path)
        try:
            editor = recover_into(rec, s.profile, journal)
        except (TmTuiError, OSError) as exc:
            self.say(
                f"cannot restore it: {explain(exc)}; it is kept (tm-tui recover lists it)", "error"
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
