"""The app's one-row header: the connection, the arm's state, the live link and the two keys
a student must always be able to find (Esc stops, F1 helps). When the session says the
connection, the settings or the latest message changed it rebuilds its row, and sends it only
if it looks different (a message that the header does not show costs nothing)."""

from __future__ import annotations

from rich.text import Text

from tm_tui.ui.widgets.session_signal import on_session_change
from tm_tui.ui.widgets.text_panel import TextPanel
from tm_tui.workbench.session import CONNECTION, MESSAGE, SETTINGS, ArmState, Session

STATE_STYLES = {
    ArmState.OFFLINE: "dim",
    ArmState.CONNECTING: "yellow",
    ArmState.IDLE: "green",
    ArmState.MOVING: "bold cyan",
    ArmState.ERROR: "bold red",
}


class SessionHeader(TextPanel):
    """One row: the app, the connection, the arm's state and the live link."""

    def __init__(self, session: Session, *, ascii: bool = False, id: str | None = None):
        super().__init__(id=id)
        self.session = session
        self.ascii = ascii

    def on_mount(self) -> None:
        on_session_change(self, self._changed)

    def _changed(self, topics: frozenset[str]) -> None:
        if topics & {CONNECTION, SETTINGS, MESSAGE}:
            self.update_content()

    def content(self) -> Text:
        s = self.session
        c = s.connection
        bar = " | " if self.ascii else " │ "
        tag = Text(no_wrap=True)
        tag.append(" tm-tui ", "bold reverse")
        tag.append(" ")
        port = Text(no_wrap=True)
        port.append(c.label, "bold")
        if c.kind == "virtual" and c.device:
            port.append(f" {c.device}", "dim")
        # the arm's state and the live link always show: on a narrow terminal the port
        # gives way first (ellipsis), then the error's words (the error's state still shows)
        state = Text(no_wrap=True)
        state.append(bar, "dim")
        state.append("arm ", "dim")
        state.append(c.state.value, STATE_STYLES[c.state])
        state.append(bar, "dim")
        state.append("live link ", "dim")
        state.append("ON" if s.live_link else "off", "bold reverse green" if s.live_link else "")
        error = Text(no_wrap=True)
        if c.state is ArmState.ERROR and c.message:
            error.append(bar, "dim")
            error.append(c.message, "red")
        right = Text(no_wrap=True)
        right.append("  Esc", "bold")
        right.append(" stop  ", "dim")
        right.append("F1", "bold")
        right.append(" help ", "dim")
        # a tm-tui guard before the arm: who drives it (it keeps its room before the port)
        guard = Text(f" ({c.guard})" if c.guard else "", "yellow", no_wrap=True)
        width = self.size.width
        room = max(0, width - right.cell_len - tag.cell_len - state.cell_len)
        if guard.cell_len > room:
            guard.truncate(room, overflow="ellipsis")
        room -= guard.cell_len
        if port.cell_len > room:
            port.truncate(room, overflow="ellipsis") if room >= 4 else port.truncate(0)
        room -= port.cell_len
        if error.cell_len > room:
            error.truncate(room, overflow="ellipsis") if room >= 6 else error.truncate(0)
        left = tag + port + guard + state + error
        # the keys on the right always show (a terminal narrower still cuts the left)
        left.truncate(max(0, width - right.cell_len), overflow="ellipsis", pad=True)
        return left + right
