"""A text box whose cursor does not blink.

Textual's ``Input`` blinks its cursor with a 0.5 s interval timer for as long as it has focus,
so a focused box (the Serial pane's command line is focused whenever that pane is shown) wakes
the app twice a second forever and costs about 1 % CPU doing nothing. The workbench must use no
CPU when idle, so every text box in the app is this one: the cursor is a steady block instead.

``PromptInput`` is the text box of every prompt (a dialog, a cell editor): its default is
selected, so what is typed replaces it.
"""

from __future__ import annotations

from textual import events
from textual.reactive import reactive
from textual.widgets import Input
from textual.widgets.input import Selection


class SteadyInput(Input):
    """``Input`` with a steady cursor (no blink timer ever runs). CSS for ``Input`` applies."""

    cursor_blink = reactive(False, init=False)

    def __init__(self, *args, **kwargs) -> None:
        # Textual selects a box's text whenever it takes the focus: coming back to the Serial
        # pane (F5) the next key would silently replace a half-typed command. A box keeps what
        # was typed; only a prompt's default is selected, once (``PromptInput``).
        kwargs.setdefault("select_on_focus", False)
        super().__init__(*args, **kwargs)


class PromptInput(SteadyInput):
    """The text box of every prompt: the value it opens with is a default and is selected, so
    the first key typed replaces it (Backspace clears it; an arrow, Home or End keeps it to edit
    it). ``select=False`` for a value that is what was typed already: typing goes on after it.

    One widget for every dialog, so no prompt can go back to appending what is typed to its
    default (``untitled.tomlpick``). The D-H table's edit line follows the same rule (its
    ``LineEditor`` selects its text by default)."""

    def __init__(self, value: str = "", *, select: bool = True, **kwargs) -> None:
        # selected once, when it opens; focus coming back later (after a refusal) leaves the
        # text and the cursor where the student put them
        super().__init__(value, select_on_focus=False, **kwargs)
        self.select_default = select

    def on_mount(self) -> None:
        if self.select_default and self.value:
            self.selection = Selection(0, len(self.value))
        else:
            self.cursor_position = len(self.value)

    def type_text(self, text: str) -> None:
        """Put ``text`` in as typed keys would: over the selection, or at the cursor."""
        start, end = self.selection
        if start != end:
            self.replace(text, *sorted((start, end)))
        else:
            self.insert_text_at_cursor(text)


class TypeAhead:
    """For a dialog whose text box is a ``PromptInput``: a key typed before the box has the
    focus (the dialog was opened by a key, and the next keys came in the same burst) goes into
    the box, in order, instead of being lost on the dialog."""

    def on_key(self, event: events.Key) -> None:
        if self.focused is not None or not event.is_printable:  # type: ignore[attr-defined]
            return
        boxes = self.query(PromptInput)  # type: ignore[attr-defined]
        if boxes:
            event.stop()
            event.prevent_default()
            box = boxes.first()
            box.focus()
            box.type_text(event.character or "")
