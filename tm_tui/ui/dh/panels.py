"""The D-H pane's panels beside and below the table: the matrices (A_i and T_0i of the active
frame, or one step of the step-through) and the text blocks the status, message and edit lines
are drawn in.
"""

from __future__ import annotations

from rich.text import Text
from textual.containers import VerticalScroll
from textual.widget import Widget

from tm_tui.core.dhexport import frame_label, num
from tm_tui.core.dhtable import DHTable


class SidePanel(VerticalScroll, can_focus=False):
    """The matrices beside the views: scrolls, but never takes the table's focus."""


class TextBlock(Widget):
    """Lines of text that redraw without a layout pass unless their number changes (a Static
    relayouts the screen on every update, which costs milliseconds per keypress)."""

    DEFAULT_CSS = """
    TextBlock {
        height: auto;
    }
    """

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self._text = Text()
        self._lines = 1

    @property
    def content(self) -> Text:
        return self._text

    def update(self, text: Text) -> None:
        if text == self._text:
            return
        self._text = text
        lines = self._wrapped_lines(self.content_size.width)
        self.refresh(layout=lines != self._lines)
        self._lines = lines

    def _wrapped_lines(self, width: int) -> int:
        """Rows the text takes at ``width``: a long message wraps rather than being cut."""
        if width <= 0 or not self.is_attached:
            return self._text.plain.count("\n") + 1
        return max(1, len(self._text.wrap(self.app.console, width)))

    def get_content_height(self, container, viewport, width: int) -> int:
        self._lines = self._wrapped_lines(width)
        return self._lines

    def render(self) -> Text:
        return self._text


def matrices_panel(t: DHTable, width: int) -> str:
    """The active frame's A_i (in its parent) and T_0i (in the base), and the tip."""
    i = t.active
    r = t.row
    a_rows, t_rows = _fit_matrix(t.A(i)), _fit_matrix(t.T(i))
    parent = "frame 0 (base)" if i == 0 else f"frame {i}"
    q = t.cell_text(i, "q") + ("°" if r.revolute else " mm")
    lines = [f"{frame_label(t.chain, i + 1)} {'R' if r.revolute else 'P'}, q = {q}"]
    w = len(a_rows[0])
    if width >= 2 * w + 3:  # side by side
        lines.append(f"A{i + 1} in {parent}".ljust(w + 3) + f"T0{i + 1} in the base")
        lines += [f"{a}   {b}" for a, b in zip(a_rows, t_rows, strict=True)]
    else:
        lines.append(f"A{i + 1}: frame {i + 1} in {parent}")
        lines += a_rows
        lines.append(f"T0{i + 1}: frame {i + 1} in the base frame")
        lines += t_rows
    x, y, z = (num(v, 1) for v in t.tip)
    lines.append(f"tip (frame {t.n}): {x}, {y}, {z} mm")
    return "\n".join(lines)


def step_panel(t: DHTable, step: int) -> str:
    """Step ``step`` (1..4) of the active frame: the elementary matrix and the frame so far."""
    i = t.active
    stages = t.step_through()
    stage = stages[step - 1]
    so_far = "·".join(s.step.op for s in stages[:step])
    lines = [
        f"step {step}/4 of frame {i + 1}: {stage.step.label}",
        stage.step.text,
        f"{stage.step.op}:",
        *_fit_matrix(stage.step.matrix),
        f"{so_far}: the frame so far, in frame {i}",
        *_fit_matrix(stage.step.frame),
        f"= A{i + 1} (s: leave the step-through)" if step == 4 else "s: next step, S: back",
    ]
    return "\n".join(lines)


def _fit_matrix(M) -> list[str]:
    """A 4x4 matrix as rows, 3 decimals, columns as narrow as the numbers allow."""
    cells = [[f"{(0.0 if abs(v) < 5e-4 else v):.3f}" for v in row] for row in M]
    width = max(len(c) for row in cells for c in row)
    return [" ".join(c.rjust(width) for c in row) for row in cells]
