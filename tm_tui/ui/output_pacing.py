"""Never fall behind the terminal: updates made while one is still being written merge.

Textual renders an update whenever something changed and hands it to its driver's writer
thread, which has a queue of whole updates. Over a slow SSH link the terminal takes the bytes
more slowly than the app makes frames: the queue fills with frames that are already out of date,
the newest state reaches the screen only after all of them, and once the queue is full the
app itself blocks on the next write.

``PacedOutput`` (mixed into the app) holds the screen's updates while the writer still has
bytes to write: it uses Textual's own batch (``App._begin_batch``), under which the screen
keeps its dirty widgets and regions instead of rendering them. When the writer has written
everything it says so (``OutputDrained``, posted from its thread by ``paced_driver``) and the
hold ends: every change made meanwhile is rendered as one update of the regions that changed,
so no region is lost and the screen shows the newest state as soon as the link has room.
On a fast terminal the writer is idle again before the next change, and nothing is held.

The writer being idle shows only that the kernel took the bytes; over SSH they can still be
far from the screen. So, where the terminal answers a cursor-position question, each frame is
followed by one, and the hold lasts until its answer comes back (``paced_driver``): at most one
frame is ever on its way, however large the buffers between, and the frame rate follows the
link's round trip. If an answer does not come within ``ACK_TIMEOUT_S`` the driver stops asking,
and only blocked writes hold updates from then on.

Headless runs (tests) have no writer thread: nothing is ever held there.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from textual import on
from textual.app import App, ScreenStackError
from textual.message import Message

if TYPE_CHECKING:
    from rich.console import RenderableType
    from textual.driver import Driver
    from textual.screen import Screen


class OutputDrained(Message):
    """The writer thread has written everything it was given (posted from that thread)."""


ACK_TIMEOUT_S = 2.0  # a frame's answer this late: the terminal has stopped answering


class PacedOutput(App):
    """An app whose screen updates wait, and merge, while the terminal is still busy."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._output_held = False  # our batch is open: updates wait for the writer
        # a frame Textual rendered during the hold (a layout refresh it had deferred): its
        # regions have left the compositor, so the whole screen is repainted after the hold
        self._repaint_after_hold = False

    def get_driver_class(self) -> type[Driver]:
        driver = super().get_driver_class()
        if driver.__module__ == "textual.drivers.linux_driver":  # Linux and macOS terminals
            from tm_tui.ui.paced_driver import PacedLinuxDriver

            return PacedLinuxDriver
        return driver

    def screen_updates_waiting(self) -> bool:
        """Are screen updates held just now (the terminal still taking the last one, or a
        batch of changes still open)? Whatever changes now is seen only after that."""
        return self._batch_count > 0

    def _output_busy(self) -> bool:
        busy = getattr(self._driver, "output_busy", None)
        return bool(busy is not None and busy())

    def _display(self, screen: Screen, renderable: RenderableType | None) -> None:
        if renderable is not None and self._output_held:
            self._repaint_after_hold = True
            return
        super()._display(screen, renderable)
        if renderable is None:
            return
        frame_sent = getattr(self._driver, "frame_sent", None)
        if frame_sent is not None:
            frame_sent()
        if not self._output_held and self._output_busy():
            self._output_held = True
            self._begin_batch()
            # a timer only while held: an idle app keeps none
            self.set_timer(ACK_TIMEOUT_S, self._answer_overdue)

    def _answer_overdue(self) -> None:
        unanswered = getattr(self._driver, "frames_unacknowledged", None)
        if not self._output_held or unanswered is None or not unanswered():
            return  # released already, or held by a blocked write (its drain releases it)
        self._driver.forget_acknowledgements()
        self.post_message(OutputDrained())

    @on(OutputDrained)
    def _output_drained(self, message: OutputDrained) -> None:
        message.stop()
        # the writer may have been given more since it posted this (a write outside a frame)
        if not self._output_held or self._output_busy():
            return
        self._output_held = False
        self._end_batch()
        try:
            screen = self.screen
        except ScreenStackError:  # the app is closing: nothing more to show
            return
        if self._repaint_after_hold:  # marked before any early return: never lost
            self._repaint_after_hold = False
            screen.refresh()
        if self._batch_count:  # another batch (Textual's own) is still open: it refreshes
            return
        screen.check_idle()  # the screen renders what changed during the hold, as one update
