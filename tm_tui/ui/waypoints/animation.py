"""The Waypoints pane's animation: the model arm moves along the program in the views.

``core.plan.Timeline`` says where the arm is at each moment and ``workbench.playback.Playback``
keeps the clock (wall-clock time: a frame shown late shows where the arm is by then); this
mixin arms a frame timer only while an animation plays (paused or stopped: no timer, no CPU)
and shows each frame: the model's pose (``session.preview_pose``, so the Command pane's views
follow too), the progress line and the highlighted row. A frame is dropped, not made, while
the terminal is still taking the last one (the app holds its updates: ``output_pacing``), and
``FramePacer`` spaces the frames by what they cost the CPU and how often one was dropped.

Mixed into ``WaypointsPane``: what it needs from the pane is declared at the top of the class
(``tests/ui/waypoints/test_mixins.py`` checks nothing else is used, and that the pane's
``__init__`` sets each of them).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from tm_tui.core.errors import TmTuiError
from tm_tui.core.plan import format_seconds, program_seconds

if TYPE_CHECKING:
    from collections.abc import Callable
    from typing import Any

    from textual.app import App
    from textual.timer import Timer

    from tm_tui.ui.waypoints.grid import WaypointGrid
    from tm_tui.workbench.playback import Playback
    from tm_tui.workbench.session import Session

from tm_tui.ui.waypoints.frame_pacer import FramePacer


class ProgramAnimation:
    """Animate, pause, step, stop and change the speed of the program's animation."""

    # --- what it needs from the pane (WaypointsPane sets or defines each of these) -----------
    app: App[Any]
    session: Session
    grid: WaypointGrid | None
    playback: Playback | None  # set while animating
    _timer: Timer | None  # the next frame's timer, only while playing
    _last_tick: float  # time.monotonic() of the last frame shown
    _last_cpu: float  # time.process_time() then: what the frames since have cost
    _pacer: FramePacer  # how long until the next frame
    _rate: float  # the animation speed, kept from one animation to the next

    if TYPE_CHECKING:

        @property
        def row(self) -> int: ...
        def say(self, text: str, level: str = "info") -> None: ...
        def _busy(self, what: str) -> bool: ...
        def _sync(self, force: bool = False) -> None: ...
        def _progress(self, fraction: float | None, text: str) -> None: ...
        def _hide_progress(self) -> None: ...
        def set_timer(self, delay: float, callback: Callable[[], None]) -> Timer: ...

    def action_animate(self, from_here: int = 0) -> None:
        """Animate the whole program (or from the selected waypoint) in the views."""
        from tm_tui.core.plan import Timeline
        from tm_tui.workbench.playback import Playback

        if self._busy("animate"):
            return
        s = self.session
        program = s.program
        if len(program.waypoints) < 2:
            self.say("add waypoints first: the program is only home", "warning")
            return
        try:
            timeline = Timeline(s.profile, program, min_move_s=0.3)
        except TmTuiError as exc:
            self.say(f"cannot animate: {exc}", "warning")
            return
        start = self.row if from_here else 0
        if start >= len(program.waypoints) - 1:
            start = 0
        self.playback = Playback(timeline, start, self._rate)
        self._pacer = FramePacer()  # each animation finds its own pace
        if s.live_link:  # an animation moves the model only: the arm must not follow it
            s.set_live_link(False)
        self._start_timer()
        self.show_frame()
        where = "from waypoint " + str(start + 1) if start else "the whole program"
        secs = program_seconds(s.profile, program, start)
        self.say(
            f"animating {where} ({format_seconds(secs or 0.0)} on the arm): "
            "Space pause, n step, x stop"
        )

    def _start_timer(self) -> None:
        self._last_tick = time.monotonic()
        self._last_cpu = time.process_time()
        if self._timer is None:
            self._arm_timer(self._pacer.interval)

    def _arm_timer(self, delay: float) -> None:
        # one timer per frame, not an interval: each frame may come at its own pace
        self._timer = self.set_timer(delay, self._tick)

    def _stop_timer(self) -> None:
        if self._timer is not None:
            self._timer.stop()
            self._timer = None

    def _tick(self) -> None:
        self._timer = None  # this one has fired
        pb = self.playback
        if pb is None or not pb.playing:  # stopped or paused since it was armed: no next one
            return
        if _screen_updates_waiting(self.app):
            # the terminal has not taken the last frame yet: a new one would only be merged
            # into the next update anyway, so none is made; the clock catches up next time
            self._arm_timer(self._pacer.dropped())
            return
        now, cpu = time.monotonic(), time.process_time()
        pb.advance(now - self._last_tick)
        self._last_tick = now
        self.show_frame()
        if pb.done:
            self._end_animation(f"animation done: the model is at waypoint {pb.row() + 1}")
            return
        delay = self._pacer.shown(cpu - self._last_cpu)
        self._last_cpu = cpu
        self._arm_timer(delay)

    def show_frame(self) -> None:
        """Show the animation where its clock is: the model's pose, the progress line, the
        highlighted row."""
        pb = self.playback
        if pb is None:
            return
        frame = pb.frame()
        self.session.preview_pose(frame.q_deg, frame.grip_mm)
        n = len(self.session.program.waypoints)
        state = "" if pb.playing else "paused, "
        self._progress(
            pb.fraction,
            f"{state}to waypoint {frame.index + 1}/{n}, "
            f"{format_seconds(pb.arm_elapsed)} of {format_seconds(pb.arm_duration)}, "
            f"{pb.rate:g}x",
        )
        assert self.grid is not None
        if self.grid._highlight != frame.index:
            self._sync()

    def _end_animation(self, message: str) -> None:
        self._end_animation_quietly()
        if self.grid is not None:
            self._sync()
        self.say(message)

    def _end_animation_quietly(self) -> None:
        if self.playback is not None:
            self._stop_timer()
            self.playback = None
            self._hide_progress()

    def action_pause(self) -> None:
        pb = self.playback
        if pb is None:
            self.say("nothing is animating: m animates the program")
            return
        if pb.toggle():
            self._start_timer()
        else:
            self._stop_timer()  # paused: no timer, no CPU
        self.show_frame()

    def action_step(self) -> None:
        if self.playback is None:
            self.action_animate(0)
            if self.playback is None:
                return
        self._stop_timer()
        self.playback.step()
        self.show_frame()

    def action_stop_animation(self) -> None:
        if self.playback is None:
            self.say("nothing is animating")
            return
        row = self.playback.row()
        self._end_animation(f"animation stopped at the move to waypoint {row + 1}")

    def action_animation_rate(self) -> None:
        from tm_tui.workbench.playback import RATES

        self._rate = RATES[(RATES.index(self._rate) + 1) % len(RATES)]
        self.say(f"animations play at {self._rate:g}x the arm's speed")
        if self.playback is not None:
            self.playback.rate = self._rate
            self.show_frame()

    def _stopped(self) -> None:
        """The app's Esc: an animation ends where it is (a run ends in the controller)."""
        if self.playback is not None:
            row = self.playback.row()
            self._end_animation_quietly()
            self._sync()
            self.session.say(f"animation stopped at the move to waypoint {row + 1}", "warning")


def _screen_updates_waiting(app: App[Any]) -> bool:
    """Is the app holding its screen updates (the terminal still busy with the last one)?"""
    waiting = getattr(app, "screen_updates_waiting", None)
    return bool(waiting is not None and waiting())
