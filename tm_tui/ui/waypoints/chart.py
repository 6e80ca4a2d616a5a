"""A plotext chart of every joint angle (and the grip) across a program, the selected waypoint
marked; or (``P``) the tip's x, y and z over the run's time, along the path the motors really
make (a line move's pieces included). plotext is imported the first time a chart is drawn, not
when the app starts."""

from __future__ import annotations

from rich.text import Text
from textual.widget import Widget

from tm_tui.core.program import Program

# (name, what the legend says, xterm-256 colour): one colour per series, the legend matches
SERIES = (
    ("trunk", "trunk", 12),
    ("shoulder", "shoulder", 10),
    ("elbow", "elbow", 9),
    ("pitch", "pitch", 14),
    ("roll", "roll", 13),
    ("grip", "grip mm", 11),
)


TIP_SERIES = (("x", "tip x", 12), ("y", "tip y", 10), ("z", "tip z", 9))
TIP_SAMPLES = 240


def tip_series(profile, program: Program):
    """(times s, (N, 3) tip mm, arrival time of each waypoint) over a whole run from home, or
    None when the program cannot be planned (a refused line, a waypoint out of range)."""
    import numpy as np

    from tm_tui.core.line_move import tips_mm
    from tm_tui.core.plan import Timeline
    from tm_tui.core.program import ProgramEditError

    try:
        tl = Timeline(profile, program)
    except ProgramEditError:
        return None
    ts = np.linspace(0.0, max(tl.duration, 1e-6), TIP_SAMPLES)
    Q, _ = tl.sample(ts)
    return ts, tips_mm(profile, Q), tl.waypoint_times


# --ascii: the plot's frame and marks in plain characters
ASCII_FRAME = str.maketrans("─│┌┐└┘┬┴├┤┼━┃", "-|+++++++++-|")


def chart_text(
    program: Program,
    selected: int,
    width: int,
    height: int,
    *,
    ascii: bool = False,
    tip=None,
) -> Text:
    """The chart as rich Text: a legend line, then a ``width`` x ``height - 1`` plot (with
    ``ascii``, in plain characters: ``*`` marks, ``-|+`` frame). With ``tip`` (what
    ``tip_series`` gives) the tip's x, y, z over time instead of the joints by waypoint."""
    if tip is not None:
        import plotext as plt  # ~0.15 s and 7 MB to import: only when a chart is drawn

        return _tip_chart(plt, program, selected, width, height, ascii, tip)
    legend = Text(no_wrap=True, overflow="ellipsis")
    for _, label, colour in SERIES:
        legend.append(("-" if ascii else "━") + label, f"color({colour})")
        legend.append(" ")
    if width >= 70:
        legend.append(" (deg) by waypoint", "dim")
    if selected >= 0:
        legend.append(f" {'|' if ascii else '┃'}{selected + 1}", "bold")
    n = len(program.waypoints)
    out = Text(no_wrap=True, overflow="crop")
    out.append_text(legend)
    out.append("\n")
    if n < 2:
        out.append("\nadd waypoints to see how each joint moves", "dim")
        return out
    # ~0.15 s and 7 MB to import: only when a chart is first drawn (not for a program that
    # is only home, as every new one is)
    import plotext as plt

    xs = list(range(1, n + 1))
    columns = {
        "trunk": [w.q_deg[0] for w in program.waypoints],
        "shoulder": [w.q_deg[1] for w in program.waypoints],
        "elbow": [w.q_deg[2] for w in program.waypoints],
        "pitch": [w.q_deg[3] for w in program.waypoints],
        "roll": [w.q_deg[4] for w in program.waypoints],
        "grip": [w.grip_mm for w in program.waypoints],
    }
    fig = plt.figure
    fig.clear()
    plt.terminal.limit(False, False)  # the size is ours, not the terminal's
    fig.plot_size(max(width, 20), max(height - 1, 4))
    fig.theme("simple")  # no background colours: it sits on the app's theme
    for name, _, colour in SERIES:
        marker = plt.marker("*" if ascii else "braille", pixel=plt.pixel(foreground=colour))
        fig.draw(fig.signal(xs, columns[name], marker=marker).lines())
    if 0 <= selected < n:
        lo = min(min(v) for v in columns.values())
        hi = max(max(v) for v in columns.values())
        mark = plt.marker("|" if ascii else "braille", pixel=plt.pixel(foreground=15))
        fig.draw(fig.signal([selected + 1, selected + 1], [lo, hi], marker=mark).lines())
    if n <= max(width - 8, 8) // 3:
        fig.ruler("x").ticks(xs)
    plot = fig.build().string()
    if ascii:
        plot = plot.translate(ASCII_FRAME)
    out.append_text(Text.from_ansi(plot, no_wrap=True))
    return out


def _tip_chart(plt, program, selected, width, height, ascii, tip) -> Text:
    ts, xyz, arrivals = tip
    legend = Text(no_wrap=True, overflow="ellipsis")
    for _, label, colour in TIP_SERIES:
        legend.append(("-" if ascii else "━") + label, f"color({colour})")
        legend.append(" ")
    legend.append(" (mm) over the run (s)", "dim")
    if selected >= 0:
        legend.append(f" {'|' if ascii else '┃'}{selected + 1}", "bold")
    out = Text(no_wrap=True, overflow="crop")
    out.append_text(legend)
    out.append("\n")
    fig = plt.figure
    fig.clear()
    plt.terminal.limit(False, False)
    fig.plot_size(max(width, 20), max(height - 1, 4))
    fig.theme("simple")
    t = [float(v) for v in ts]
    for k, (_, _, colour) in enumerate(TIP_SERIES):
        marker = plt.marker("*" if ascii else "braille", pixel=plt.pixel(foreground=colour))
        fig.draw(fig.signal(t, [float(v) for v in xyz[:, k]], marker=marker).lines())
    if 0 <= selected < len(arrivals):
        lo, hi = float(xyz.min()), float(xyz.max())
        mark = plt.marker("|" if ascii else "braille", pixel=plt.pixel(foreground=15))
        at = float(arrivals[selected])
        fig.draw(fig.signal([at, at], [lo, hi], marker=mark).lines())
    plot = fig.build().string()
    if ascii:
        plot = plot.translate(ASCII_FRAME)
    out.append_text(Text.from_ansi(plot, no_wrap=True))
    return out


class JointChart(Widget):
    """The chart, redrawn only when the program, the selected row or the size changes."""

    DEFAULT_CSS = """
    JointChart {
        height: 1fr;
    }
    """

    def __init__(self, *, ascii: bool = False, id: str | None = None) -> None:
        super().__init__(id=id)
        self.ascii = ascii
        self.program: Program | None = None
        self.selected = -1
        self.tip = None  # tip_series(...) when the chart shows the tip over time
        self._key: tuple | None = None
        self._text = Text()
        self.builds = 0  # how many times plotext drew (tests and the benchmark read it)

    def show(self, program: Program, selected: int, *, profile=None) -> None:
        """The program, its selected row; with ``profile``, the tip's x, y, z over time."""
        tip_mode = profile is not None
        if (
            program is self.program
            and selected == self.selected
            and tip_mode == (self.tip is not None)
        ):
            return
        if tip_mode and (program is not self.program or self.tip is None):
            self.tip = tip_series(profile, program) or ()
        elif not tip_mode:
            self.tip = None
        self.program, self.selected = program, selected
        self.refresh()

    def render(self) -> Text:
        w, h = self.size
        if self.program is None or w < 20 or h < 4:
            return Text()
        key = (self.program, self.selected, w, h, self.tip is not None)
        if key != self._key:
            self._key = key
            if self.tip == ():
                self._text = Text("the tip's path needs a program that can run", "dim")
            else:
                self._text = chart_text(
                    self.program, self.selected, w, h, ascii=self.ascii, tip=self.tip
                )
            self.builds += 1
        return self._text
