"""The yardstick of the terminal benchmark: a minimal Textual app (Header + Static + Footer).

``x`` and ``X`` change the number it shows, as a jog key changes tm-tui's; ``q`` quits. Like
tm-tui, it writes the moment of its first frame to the file named by ``TM_TUI_FIRST_FRAME_FILE``
(the same definition of "first frame" for both). It is run as a script, by its path, and
imports only Textual: any interpreter with Textual runs it, that of another checkout included,
so the two apps are timed by the same interpreter and Textual.
"""

from __future__ import annotations

import os
import time

from textual.app import App, ComposeResult
from textual.widgets import Footer, Header, Static


class MinimalApp(App[None]):
    BINDINGS = [
        ("x", "jog(1)", "x +"),
        ("X", "jog(-1)", "x -"),
        ("q", "quit", "quit"),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.x_mm = 200.0

    def compose(self) -> ComposeResult:
        yield Header()
        yield Static(self._text(), id="value")
        yield Footer()

    def on_mount(self) -> None:
        self.call_after_refresh(self._first_frame)

    def _first_frame(self) -> None:
        marker = os.environ.get("TM_TUI_FIRST_FRAME_FILE")
        if marker:
            with open(marker, "w") as f:
                f.write(repr(time.monotonic()))

    def action_jog(self, sign: int) -> None:
        self.x_mm += 0.5 * sign
        self.query_one("#value", Static).update(self._text())

    def _text(self) -> str:
        return f"x {self.x_mm:.1f} mm"


if __name__ == "__main__":
    MinimalApp().run()
