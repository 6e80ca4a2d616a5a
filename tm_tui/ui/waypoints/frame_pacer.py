"""How often the animation makes a frame: as often as looks smooth, less often when the frames
cost more than their share of the CPU or the terminal cannot take them that fast.

Plain Python (no Textual), so its rules are tested on their own. Thirty students on one lab
machine share two cores: an animation that took a fifth of a core each (it did) would starve
the others. The animation asks ``interval`` before arming its next frame, tells ``shown``
the CPU time the process used since the frame before (the frame's whole cost: the model's
pose, the views, Textual's rendering, the writer), and ``dropped`` when the terminal was still
busy with the last frame (a slow SSH link). The animation moves by wall-clock time, so a
lower frame rate shows the same motion in fewer, larger steps, never slower.
"""

from __future__ import annotations

FASTEST_S = 0.05  # 20 frames a second: smooth enough in a terminal
SLOWEST_S = 0.5  # below 2 frames a second the motion is no longer followed
CPU_SHARE = 0.04  # of one core, for the frames: the goal is <= 6 % while animating, all told
SMOOTHING = 0.3  # weight of the newest frame's cost: one slow frame does not halve the rate
BACKOFF = 1.5  # a frame the link could not take yet: wait this much longer for the next


class FramePacer:
    """The interval between animation frames, adapted to the CPU and the link."""

    def __init__(
        self,
        fastest_s: float = FASTEST_S,
        slowest_s: float = SLOWEST_S,
        cpu_share: float = CPU_SHARE,
    ) -> None:
        self.fastest_s = fastest_s
        self.slowest_s = slowest_s
        self.cpu_share = cpu_share
        self.interval = fastest_s
        self.frames_shown = 0
        self.frames_dropped = 0

    def shown(self, cpu_s: float) -> float:
        """A frame was made, ``cpu_s`` of process CPU time after the one before it; the
        interval to wait for the next."""
        self.frames_shown += 1
        # the interval at which frames of this cost use just their share of a core
        affordable = max(0.0, cpu_s) / self.cpu_share
        self.interval = self._bounded((1 - SMOOTHING) * self.interval + SMOOTHING * affordable)
        return self.interval

    def dropped(self) -> float:
        """The terminal had not taken the last frame yet, so none was made; the interval to
        wait for the next."""
        self.frames_dropped += 1
        self.interval = self._bounded(self.interval * BACKOFF)
        return self.interval

    def _bounded(self, interval: float) -> float:
        return min(self.slowest_s, max(self.fastest_s, interval))
