"""The F1 help screen: every key of every pane, built from the bindings themselves (so it is
always true), with a few words on how the Command pane works."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.widgets import Static

from tm_tui.ui.widgets.dialogs import Page

INTRO = (
    "Jog the model arm with the keys below; the views show it from the side (lateral r-z, in "
    "the trunk's plane), the front (x-z), the top (x-y) and in 3D. A green ring is a target "
    "the arm reaches; a yellow X one it cannot (too far, too close, a joint limit) and a red X "
    "a pose that would collide; the model then stays at its last valid pose. With the live "
    "link on, the arm follows every accepted jog; otherwise press i to implement the pose. "
    "Esc is the emergency stop: in a pane it drops every waiting move, ends a sequence, turns "
    "the live link off and cancels a half-typed value; in a dialog it does the same whenever "
    "the arm is moving or a move waits, and otherwise only closes the dialog. F6 shows the "
    "last messages in full. Keys are handled in the order typed, each by the pane on screen. "
    "Clicking in a view sets the target in that view's plane."
)


def as_bindings(bindings: Iterable[BindingType]) -> list[Binding]:
    out = []
    for b in bindings:
        if isinstance(b, Binding):
            out.append(b)
        else:
            key, action, *rest = b
            out.append(Binding(key, action, rest[0] if rest else ""))
    return out


def key_text(app, binding: Binding) -> str:
    """Every key of a binding, as the footer would show it, e.g. '↑ k'."""
    keys = [k.strip() for k in binding.key.split(",") if k.strip()]
    return " ".join(app.get_key_display(Binding(k, binding.action)) for k in keys)


class HelpScreen(Page):
    """Every key, grouped by where it works. Esc, F1 or q closes it."""

    BINDINGS = [
        Binding("escape,f1,q", "close", "close help", id="help.close"),
    ]

    DEFAULT_CSS = """
    HelpScreen > VerticalScroll { width: 90%; max-width: 100; }
    """

    def __init__(self, sections: Sequence[tuple[str, Sequence[BindingType]]]) -> None:
        super().__init__()
        self.sections = sections

    def rows(self) -> list[tuple[str, list[tuple[str, str]]]]:
        """(section title, [(keys, what they do)]) exactly as the screen shows them."""
        out = []
        for title, bindings in self.sections:
            rows = [
                (key_text(self.app, b), b.tooltip or b.description)
                for b in as_bindings(bindings)
                if b.description
            ]
            if rows:
                out.append((title, rows))
        return out

    def compose(self) -> ComposeResult:
        with VerticalScroll():
            yield Static(Text("tm-tui keys", style="bold"), classes="help-title")
            yield Static(INTRO, classes="help-intro")
            for title, rows in self.rows():
                table = Table(title=title, title_justify="left", show_header=False, box=None)
                table.add_column("key", style="bold cyan", no_wrap=True)
                table.add_column("what it does")
                for keys, what in rows:
                    table.add_row(keys, what)
                yield Static(table, classes="help-section")
            yield Static(
                Text(
                    "F1, q or Esc closes this help (Esc also stops the arm if it is moving).",
                    style="dim",
                )
            )
