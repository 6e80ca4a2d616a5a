"""The animation clock of a program: where the arm is at each moment, playing or paused.

Plain Python (no Textual): the Waypoints pane ticks it on a timer that runs only while it
plays. Positions come from ``core.plan.Timeline``, so the animation shows the half-step
positions the motors will reach, and each move takes as long as it will on the arm (times
``rate``).
"""

from __future__ import annotations

from tm_tui.core.plan import Frame, Timeline

RATES = (1.0, 2.0, 4.0, 8.0, 0.5)  # what the speed key cycles through
EPS = 1e-9


class Playback:
    """A clock over a ``Timeline``, from the arrival at waypoint ``start`` (0-based) to the end.

    ``start = 0`` plays the whole run, the move to home included (zero-length from home).
    """

    def __init__(self, timeline: Timeline, start: int = 0, rate: float = 1.0):
        self.timeline = timeline
        n = len(timeline.waypoint_times)  # a line's pieces are one waypoint
        self.start = max(0, min(start, n - 1))
        # from the start of the run, or standing at the selected waypoint
        self.t0 = 0.0 if self.start == 0 else timeline.waypoint_times[self.start]
        self.t = self.t0
        self.rate = rate
        self.playing = True

    @property
    def duration(self) -> float:
        """Seconds of animation (at 1x) from where this playback starts to the end: the arm's
        time plus a short beat for each zero-length move, so it can be seen."""
        return self.timeline.duration - self.t0

    @property
    def arm_elapsed(self) -> float:
        """How long the arm would have been moving since this playback's start (what the
        progress line shows, on the same clock as the run-time estimate)."""
        tl = self.timeline
        return tl.arm_seconds_at(self.t) - tl.arm_seconds_at(self.t0)

    @property
    def arm_duration(self) -> float:
        """The arm's time from this playback's start to the end (``core.plan.program_seconds``)."""
        tl = self.timeline
        return tl.arm_seconds_at(tl.duration) - tl.arm_seconds_at(self.t0)

    @property
    def done(self) -> bool:
        return self.t >= self.timeline.duration - EPS

    @property
    def fraction(self) -> float:
        d = self.duration
        return 1.0 if d <= 0 else min(1.0, max(0.0, (self.t - self.t0) / d))

    def frame(self) -> Frame:
        return self.timeline.at(self.t)

    def advance(self, seconds: float) -> Frame:
        """Move the clock on by ``seconds`` of wall time (times the rate) while playing."""
        if self.playing:
            self.t = min(self.timeline.duration, self.t + seconds * self.rate)
        return self.frame()

    def step(self) -> Frame:
        """Jump to the arrival at the next waypoint and pause there."""
        self.playing = False
        for t in self.timeline.waypoint_times:
            if t > self.t + EPS:
                self.t = t
                break
        else:
            self.t = self.timeline.duration
        return self.frame()

    def toggle(self) -> bool:
        """Pause or resume (from the start again once it has ended); True when playing."""
        if self.done and not self.playing:
            self.t = self.t0
        self.playing = not self.playing
        return self.playing

    def cycle_rate(self) -> float:
        i = RATES.index(self.rate) if self.rate in RATES else -1
        self.rate = RATES[(i + 1) % len(RATES)]
        return self.rate

    def row(self) -> int:
        """0-based row of the waypoint being moved to (or stood at)."""
        return self.frame().index
