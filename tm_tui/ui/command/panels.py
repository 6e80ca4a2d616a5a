"""The Command pane's panels: the joints (FK), the Cartesian tip (IK), the target's status line
and the prompt a target is typed on.

Each panel draws from the ``Session`` it is given; the pane tells it when to redraw.
"""

from __future__ import annotations

from itertools import groupby

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.events import Click
from textual.message import Message
from textual.widget import Widget
from textual.widgets import Input, Static

from tm_tui.core.typed_target import EXAMPLE, HINT
from tm_tui.ui.widgets.prompt import SteadyInput
from tm_tui.ui.widgets.text_panel import TextPanel
from tm_tui.workbench.message_log import fit_message
from tm_tui.workbench.session import AXES, AXIS_UNITS, GRIP, Session, TargetStatus

JOINT_ROWS = 6  # five joints and the grip
AXIS_KEYS = {"x": "x", "y": "y", "z": "z", "pitch": "p", "roll": "o"}


class RowSelected(Message):
    def __init__(self, row: int) -> None:
        super().__init__()
        self.row = row


class _RowsPanel(TextPanel):
    """A few text rows, one of them selected; a click selects a row."""

    FIRST_ROW = 0

    def __init__(self, session: Session, *, ascii: bool = False, id: str | None = None):
        super().__init__(id=id)
        self.session = session
        self.ascii = ascii
        self.selected = 0

    def on_click(self, event: Click) -> None:
        # row 0 is the title
        row = event.y - 1
        if 0 <= row < self.row_count:
            self.post_message(RowSelected(self.FIRST_ROW + row))

    row_count = 0


def bar(value: float, lo: float, hi: float, width: int, ascii: bool) -> Text:
    """A limit bar: the track between the joint's limits, filled from zero to the value."""
    width = max(3, width)
    track, fill, knob, zero = ("-", "=", "o", "+") if ascii else ("─", "━", "●", "┼")
    span = hi - lo if hi > lo else 1.0

    def pos(v: float) -> int:
        return int(round((min(max(v, lo), hi) - lo) / span * (width - 1)))

    k, z = pos(value), pos(0.0 if lo <= 0.0 <= hi else lo)
    a, b = sorted((k, z))
    near = min(value - lo, hi - value) < 0.02 * span
    cells: list[tuple[str, str]] = []
    for i in range(width):
        if i == k:
            cells.append((knob, "bold yellow" if near else "bold"))
        elif a <= i <= b and a != b:
            cells.append((fill, "cyan"))
        elif i == z and lo < 0.0 < hi:
            cells.append((zero, "bright_black"))
        else:
            cells.append((track, "bright_black"))
    # one span per run of a style: the terminal gets one colour code per run, not per cell
    text = Text()
    for style, run in groupby(cells, key=lambda cell: cell[1]):
        text.append("".join(ch for ch, _ in run), style)
    return text


class JointPanel(_RowsPanel):
    """The joint angles and grip with their limits (the report's FK sliders)."""

    row_count = JOINT_ROWS
    FIRST_ROW = 0

    def content(self) -> Text:
        s = self.session
        width = self.size.width or 34
        out = Text(no_wrap=True, overflow="ellipsis")
        out.append("Joints (FK)", "bold")
        out.append("  1-6 select, ←→ jog" if not self.ascii else "  1-6, <- -> jog", "dim")
        q = s.q_deg
        deg = "deg" if self.ascii else "°"
        for i in range(JOINT_ROWS):
            name = "grip" if i == GRIP else s.joint_names[i]
            value = s.grip_mm if i == GRIP else q[i]
            unit = "mm" if i == GRIP else deg
            lo, hi = s.joint_limits_deg(i)
            sel = i == self.selected
            mark = ">" if self.ascii else "▸"
            prefix = f"{mark if sel else ' '}{i + 1} {name:<8}{value:7.1f}{unit:<3} "
            out.append("\n")
            out.append(prefix, "reverse bold" if sel else "")
            out.append_text(bar(value, lo, hi, width - len(prefix), self.ascii))
        return out


class CartesianPanel(_RowsPanel):
    """The tip's x, y, z, pitch and roll (the report's IK sliders) and the IK branch."""

    row_count = len(AXES)
    FIRST_ROW = JOINT_ROWS

    def content(self) -> Text:
        s = self.session
        t = s.target
        out = Text(no_wrap=True, overflow="ellipsis")
        out.append("Cartesian (IK)", "bold")
        out.append(f"  {s.branch}", "cyan")
        out.append(" [b]", "dim")
        deg = "deg" if self.ascii else "°"
        for j, axis in enumerate(AXES):
            sel = JOINT_ROWS + j == self.selected
            unit = "mm" if AXIS_UNITS[axis] == "mm" else deg
            mark = ">" if self.ascii else "▸"
            key = AXIS_KEYS[axis]
            line = f"{mark if sel else ' '} {axis:<6}{t.values[j]:8.1f} {unit:<3}"
            out.append("\n")
            out.append(line, "reverse bold" if sel else "")
            out.append(f"  {key}/{key.upper()}", "dim")
        return out


class TargetLine(TextPanel):
    """The target's status in words, the jog step and the live link."""

    def __init__(self, session: Session, *, ascii: bool = False, id: str | None = None):
        super().__init__(id=id)
        self.session = session
        self.ascii = ascii

    def content(self) -> Text:
        # most important first: on a 24-row terminal the last lines may not fit
        s = self.session
        t = s.target
        step = s.step
        out = Text()
        out.append("step ", "dim")
        out.append(f"{step.name} {step.mm:g}", "bold")
        out.append(" [s]  ", "dim")
        out.append("live ", "dim")
        out.append("ON" if s.live_link else "off", "bold reverse green" if s.live_link else "bold")
        out.append(" [l]", "dim")
        out.append("\n")
        if t.status is TargetStatus.OK:
            out.append("o " if self.ascii else "● ", "green")
            out.append("target reached", "green")
        else:
            word = {"unreachable": "unreachable", "limit": "joint limit", "collision": "collision"}
            out.append("X " if self.ascii else "✗ ", f"bold {t.status.style}")
            out.append(word[t.status.value], f"bold {t.status.style}")
            out.append(f": {t.reason}", t.status.style)
        m = s.message
        if m.text and m.text != t.reason:
            style = {"info": "", "warning": "yellow", "error": "bold red"}.get(m.level, "")
            out.append("\n")
            # the rows left on screen: a long message keeps its end (what to do); F6 has it all
            used = sum(max(1, -(-len(line) // self._width())) for line in out.plain.split("\n"))
            out.append(fit_message(m.text, self._width(), self._rows_on_screen() - used + 1), style)
        return out

    def _width(self) -> int:
        return max(1, self.size.width or 38)

    def _rows_on_screen(self) -> int:
        """The rows from this line's top to the bottom of what holds it (a big number before
        the first layout: nothing is cut then)."""
        parent = self.parent
        if not isinstance(parent, Widget) or not parent.region.height:
            return 1000
        return max(1, parent.region.bottom - self.region.y)


class TargetPrompt(Vertical):
    """The one line a target is typed on (``t``), with what may be typed, or why not, below it.

    Hidden until opened; Enter goes to the target (the prompt closes when the model follows
    and stays open, with the reason, when it cannot); Esc closes it.
    """

    DEFAULT_CSS = """
    TargetPrompt { dock: bottom; height: auto; display: none; }
    TargetPrompt #target-hint { color: $text-muted; }
    """

    def compose(self) -> ComposeResult:
        yield SteadyInput(
            placeholder=f"{EXAMPLE}  or  q2=30 q3=-60 grip=25  (Enter goes, Esc closes)",
            id="target-input",
            compact=True,
        )
        yield Static(HINT, id="target-hint")

    @property
    def box(self) -> Input:
        return self.query_one("#target-input", Input)

    def show_hint(self, text: str, style: str = "") -> None:
        self.query_one("#target-hint", Static).update(Text(text, style))
