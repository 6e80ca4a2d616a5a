"""A text box whose cursor does not blink.

Textual's ``Input`` blinks its cursor with a 0.5 s interval timer for as long as it has focus,
so a focused box (the Serial pane's command line is focused whenever that pane is shown) wakes
the app twice a second forever and costs about 1 % CPU doing nothing. The workbench must use no
CPU when idle, so every text box in the app is this one: the cursor is a steady block instead.
"""

from __future__ import annotations

from textual.reactive import reactive
from textual.widgets import Input


class SteadyInput(Input):
    """``Input`` with a steady cursor (no blink timer ever runs). CSS for ``Input`` applies."""

    cursor_blink = reactive(False, init=False)
