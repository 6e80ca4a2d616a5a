"""Modal dialogs for programs: type a path (open, save as), confirm an action, recover work.

Every dialog is keyboard-first. The app's Esc (the emergency stop) closes any of them and so
cancels it; nothing here binds Esc. A dialog that checks what was typed keeps itself open and
says why when the check fails: nothing is written or opened on a bad path.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen, ScreenResultType
from textual.widgets import Input, OptionList, Static
from textual.widgets.option_list import Option

from tm_tui.core.journal import Recovery
from tm_tui.ui.widgets.prompt import PromptInput, TypeAhead


class Dialog(ModalScreen[ScreenResultType]):
    """A box in the middle of the screen: every dialog's look, written once. A dialog composes
    one ``Vertical`` and gives its lines the classes below; its own ``DEFAULT_CSS`` adds only
    what differs (a narrower box, a list's height), and wins over these rules where both speak.
    """

    DEFAULT_CSS = """
    Dialog {
        align: center middle;
    }
    Dialog > Vertical {
        width: 76;
        max-width: 100%;
        height: auto;
        max-height: 100%;
        border: round $accent;
        border-title-color: $accent;
        border-title-style: bold;
        background: $panel;
        padding: 0 1;
    }
    Dialog .dialog-title {
        text-style: bold;
    }
    Dialog .dialog-hint {
        color: $text-muted;
    }
    Dialog .dialog-text {
        margin-bottom: 1;
    }
    Dialog .dialog-error {
        color: $error;
        height: auto;
    }
    Dialog Input {
        margin: 0;
    }
    """


class Page(ModalScreen[None]):
    """A page to read over the app (help, the message history): one scrolling box that a
    subclass sizes; its keys close it (``close``)."""

    DEFAULT_CSS = """
    Page {
        align: center middle;
    }
    Page > VerticalScroll {
        height: 90%;
        border: round $accent;
        border-title-align: left;
        background: $surface;
        padding: 0 1;
    }
    """

    def action_close(self) -> None:
        self.dismiss(None)


MAX_LISTED = 8  # completions shown under the path


def expand(text: str, base: Path | None = None) -> Path:
    """A typed path as a Path: ``~`` expanded, relative to ``base`` (default: the cwd)."""
    p = Path(os.path.expanduser(text.strip()))
    return p if p.is_absolute() or base is None else base / p


def completions(text: str, suffixes: Sequence[str] = (".toml",)) -> list[str]:
    """What the typed path could become: folders (ending in /) and files with one of the
    ``suffixes`` in its folder whose names start with what was typed, sorted, hidden ones
    only when asked for by a leading dot."""
    raw = os.path.expanduser(text)
    folder, sep, stem = raw.rpartition(os.sep)
    where = Path(folder) if folder else Path(os.sep if sep else ".")
    try:
        entries = sorted(where.iterdir(), key=lambda p: (not p.is_dir(), p.name))
    except OSError:
        return []
    prefix = text[: len(text) - len(stem)]
    out = []
    for p in entries:
        if not p.name.startswith(stem) or (p.name.startswith(".") and not stem.startswith(".")):
            continue
        if p.is_dir():
            out.append(prefix + p.name + os.sep)
        elif p.suffix in suffixes:
            out.append(prefix + p.name)
    return out


def common_prefix(items: Sequence[str]) -> str:
    return os.path.commonprefix(list(items)) if items else ""


class PathScreen(TypeAhead, Dialog["Path | None"]):
    """Type a path (Tab completes what is typed, the matches show below); Enter asks
    ``check(path)``: None accepts it (the dialog closes with the path), a text is why not
    (shown; it stays open). The default path is selected: typing replaces it."""

    BINDINGS = [
        Binding("tab", "complete", "complete", show=False, id="path.complete"),
    ]

    def __init__(
        self,
        title: str,
        *,
        value: str = "",
        hint: str = "",
        check: Callable[[Path], str | None] | None = None,
        suffixes: Sequence[str] = (".toml",),
    ) -> None:
        super().__init__()
        self.title_text = title
        self.value = value
        self.hint = hint
        self.check = check
        self.suffixes = tuple(suffixes)
        self.error: str | None = None

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Static(self.title_text, classes="dialog-title")
            yield PromptInput(self.value, id="path-input", placeholder="programs/waypoints/my.toml")
            yield Static("", id="path-error", classes="dialog-error")
            yield Static("", id="path-matches", classes="dialog-hint")
            hint = (self.hint + "  " if self.hint else "") + "Tab completes, Enter, Esc cancels"
            yield Static(hint, classes="dialog-hint")

    def on_mount(self) -> None:
        self.query_one(Input).focus()  # the default is selected: typing replaces it
        self._list()

    def on_input_changed(self, event: Input.Changed) -> None:
        self._show_error(None)
        self._list()

    def _list(self) -> None:
        matches = completions(self.query_one(Input).value, self.suffixes)
        text = "  ".join(
            os.path.basename(m.rstrip(os.sep)) + ("/" if m.endswith(os.sep) else "")
            for m in matches[:MAX_LISTED]
        )
        if len(matches) > MAX_LISTED:
            text += f"  ... {len(matches) - MAX_LISTED} more"
        self.query_one("#path-matches", Static).update(text)

    def _show_error(self, text: str | None) -> None:
        self.error = text
        self.query_one("#path-error", Static).update(text or "")

    def action_complete(self) -> None:
        box = self.query_one(Input)
        matches = completions(box.value, self.suffixes)
        grown = common_prefix(matches)
        if len(grown) > len(box.value):
            box.value = grown
            box.cursor_position = len(grown)
        elif not matches:
            self._show_error("nothing here starts with that")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        text = event.value.strip()
        if not text:
            self._show_error("type a file name")
            return
        path = expand(text)
        why = self.check(path) if self.check is not None else None
        if why:
            self._show_error(why)
            return
        self.dismiss(path)


class AskScreen(TypeAhead, Dialog["str | None"]):
    """One line of text (a name, a number); Enter asks ``check(text)``: None accepts it (the
    dialog closes with the text), a text is why not (shown; it stays open)."""

    def __init__(
        self,
        title: str,
        *,
        value: str = "",
        hint: str = "",
        check: Callable[[str], str | None] | None = None,
    ) -> None:
        super().__init__()
        self.title_text = title
        self.value = value
        self.hint = hint
        self.check = check

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Static(self.title_text, classes="dialog-title")
            yield PromptInput(self.value, id="ask-input")
            yield Static("", id="ask-error", classes="dialog-error")
            yield Static(
                (self.hint + "  " if self.hint else "") + "Enter, Esc cancels",
                classes="dialog-hint",
            )

    def on_mount(self) -> None:
        self.query_one(Input).focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        why = self.check(event.value) if self.check is not None else None
        if why:
            self.query_one("#ask-error", Static).update(why)
            return
        self.dismiss(event.value)


@dataclass(frozen=True)
class Choice:
    key: str  # e.g. "enter", "d"
    label: str  # what it does, in words
    result: str  # what the dialog returns


class ConfirmScreen(Dialog["str | None"]):
    """A question with a few keyed answers (Esc cancels, returning nothing)."""

    def __init__(self, title: str, body: Text | str, choices: Sequence[Choice]) -> None:
        super().__init__()
        self.title_text = title
        self.body = body
        self.choices = list(choices)

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Static(self.title_text, classes="dialog-title")
            yield Static(self.body, id="confirm-body")
            keys = Text()
            for c in self.choices:
                keys.append(_key_name(c.key), "bold")
                keys.append(f" {c.label}   ")
            keys.append("Esc", "bold")
            keys.append(" cancel", "dim")
            yield Static(keys, id="confirm-keys")

    def on_key(self, event) -> None:
        for c in self.choices:
            if event.key == c.key:
                event.stop()
                self.dismiss(c.result)
                return


def _key_name(key: str) -> str:
    return {"enter": "Enter", "space": "Space"}.get(key, key)


class RecoveryScreen(Dialog["Recovery | None"]):
    """Unsaved work crashed sessions left: restore one, discard one (press d twice), or later.

    Returns the ``Recovery`` to restore, or nothing (later: the journals stay, and are offered
    again at the next start and by ``tm-tui recover``)."""

    DEFAULT_CSS = """
    RecoveryScreen OptionList {
        height: auto;
        max-height: 12;
        border: none;
        padding: 0;
    }
    """
    BINDINGS = [
        Binding("r", "restore", "restore", id="recover.restore"),
        Binding("d", "discard", "discard", id="recover.discard"),
        Binding("l", "later", "later", id="recover.later"),
    ]

    def __init__(self, found: Sequence[Recovery]) -> None:
        super().__init__()
        self.found = list(found)
        self._armed: int | None = None  # the entry a first d asked to discard

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Static("Unsaved work from an earlier session", classes="dialog-title")
            yield Static(
                "tm-tui stopped before these edits were saved (a crash, a kill or a dropped "
                "connection). Restore one to keep working on it; nothing is written to a file "
                "until you save.",
                classes="dialog-hint",
            )
            yield OptionList(*self._options(), id="recover-list")
            yield Static("", id="recover-note", classes="dialog-error")
            yield Static(
                Text.assemble(
                    ("Enter", "bold"),
                    "/",
                    ("r", "bold"),
                    " restore   ",
                    ("d", "bold"),
                    " discard (twice)   ",
                    ("l", "bold"),
                    " later (keep them)   ",
                    ("Esc", "bold"),
                    " later",
                )
            )

    def _options(self) -> list[Option]:
        out = []
        for i, rec in enumerate(self.found):
            where = str(rec.program_path) if rec.program_path else "untitled"
            out.append(
                Option(Text.assemble((rec.summary(), "bold"), "\n  ", (where, "dim")), id=str(i))
            )
        return out

    def on_mount(self) -> None:
        self.query_one(OptionList).focus()

    def _current(self) -> int | None:
        i = self.query_one(OptionList).highlighted
        return i if i is not None and 0 <= i < len(self.found) else None

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        event.stop()
        self.action_restore()

    def action_restore(self) -> None:
        i = self._current()
        if i is not None:
            self.dismiss(self.found[i])

    def action_discard(self) -> None:
        i = self._current()
        if i is None:
            return
        note = self.query_one("#recover-note", Static)
        if self._armed != i:
            self._armed = i
            note.update("press d again to throw these edits away for good")
            return
        self._armed = None
        rec = self.found.pop(i)
        rec.discard()
        if not self.found:
            self.dismiss(None)
            return
        listing = self.query_one(OptionList)
        listing.clear_options()
        listing.add_options(self._options())
        listing.highlighted = min(i, len(self.found) - 1)
        note.update(f"discarded: {rec.summary()}")

    def action_later(self) -> None:
        self.dismiss(None)
