"""The Serial pane (placeholder until the serial console issue replaces this module).

The app mounts ``SerialPane()`` (no arguments) in its "Serial" tab and couples to nothing else
here. A pane reaches the live session as ``self.app.session`` (a ``tm_tui.ui.session.Session``)
and the arm controller as ``self.app.controller``; widget ``BINDINGS`` with ids and descriptions
show in the footer, the F1 help and the command palette while the pane has focus.
"""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static


class SerialPane(Vertical, can_focus=True):
    """Placeholder: says what the pane will do."""

    def compose(self) -> ComposeResult:
        yield Static(
            "[b]Serial[/b]\n\nThis pane is not built yet. Meanwhile the Command pane (F2) "
            "drives the arm; waypoints you record there with [b]r[/b] are kept in the session.",
            classes="placeholder",
        )
