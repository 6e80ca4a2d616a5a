"""Textual's Linux driver, with a writer thread that says when the terminal has taken it all,
and a terminal that says when it has shown each frame.

Imported only when the app runs in a real terminal on Linux or macOS (``PacedOutput`` picks
it); ``output_pacing`` explains what the app does with it.

A write that blocks shows only the last hop: the kernel's pty buffer (about 18 kB) and, over
SSH, sshd's socket buffers and the TCP window hold far more than one frame, so a writer that is
never blocked can still be seconds ahead of the screen. The end-to-end signal is the terminal
itself: after each frame the driver asks for the cursor position (``CSI 6 n``, which every
xterm-like terminal, tmux and screen answer with ``CSI row ; col R``); the answer comes back
only once the terminal has read everything before it, so while it is awaited the frame is still
on its way and the next one waits (and merges). A terminal that never answers the first
question (asked at start) is not asked again: then only a blocked write holds the updates.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import IO

from textual import events
from textual.drivers._writer_thread import WriterThread
from textual.drivers.linux_driver import LinuxDriver
from textual.message import Message

from tm_tui.ui.output_pacing import OutputDrained


class ReportingWriter(WriterThread):
    """Textual's writer thread, which knows whether it still has bytes to write and calls
    ``drained`` (on its own thread) each time it has written everything it was given."""

    def __init__(self, file: IO[str], drained: Callable[[], None]) -> None:
        super().__init__(file)
        self._drained = drained

    @property
    def busy(self) -> bool:
        """Is something given to ``write`` not yet written to the terminal (and flushed)?"""
        # Queue counts each put until its task_done(), which run() calls after the write
        return self._queue.unfinished_tasks > 0

    def run(self) -> None:
        write, flush = self._file.write, self._file.flush
        queue = self._queue
        while True:
            text = queue.get()
            if text is None:
                queue.task_done()
                break
            write(text)  # blocks while the terminal (a slow SSH link) is not reading
            if queue.qsize() == 0:
                flush()
            queue.task_done()
            if queue.unfinished_tasks == 0:
                self._drained()
        flush()


CURSOR_QUERY = "\x1b[6n"  # "where is the cursor?": answered after everything written before it


class PacedLinuxDriver(LinuxDriver):
    """The Linux driver with a ``ReportingWriter``: the app holds its updates while
    ``output_busy()``, and hears ``OutputDrained`` when it may send the next one."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._acks_lock = threading.Lock()
        self._terminal_answers = False  # it answered the question asked at start
        self._awaiting = 0  # frames sent whose answer has not come back

    def frame_sent(self) -> None:
        """A frame has gone to the writer: ask the terminal to say when it has it."""
        with self._acks_lock:
            if not self._terminal_answers:
                return
            self._awaiting += 1
        self.write(CURSOR_QUERY)

    def frames_unacknowledged(self) -> int:
        return self._awaiting

    def forget_acknowledgements(self) -> None:
        """The answers stopped coming (a terminal that lost them, a detached screen): stop
        waiting for them, and stop asking."""
        with self._acks_lock:
            self._awaiting = 0
            self._terminal_answers = False

    def process_message(self, message: Message) -> None:
        # on the input thread: an answer to our question is not for the app's widgets
        if isinstance(message, events.CursorPosition):
            with self._acks_lock:
                if not self._terminal_answers:
                    self._terminal_answers = True  # the answer to the question at start
                    return
                self._awaiting = max(0, self._awaiting - 1)
                done = self._awaiting == 0
            if done and not self.output_busy():
                self._tell_app()
            return
        super().process_message(message)

    def start_application_mode(self) -> None:
        super().start_application_mode()
        # Textual's driver makes its plain writer thread inside this method: swap it for ours,
        # after the one it made has written what it was given (the order of bytes is kept)
        plain = self._writer_thread
        if plain is not None:
            plain.stop()
        writer = ReportingWriter(self._file, self._tell_app)
        writer.start()
        self._writer_thread = writer
        with self._acks_lock:  # answers to questions asked before a suspend may never come
            self._awaiting = 0
        self.write(CURSOR_QUERY)  # does this terminal answer? (its first answer says so)
        # back from a suspend (Ctrl+Z) the updates may still be held for the writer that was
        # stopped before it drained: this one has nothing to write, so the hold can end
        self._tell_app()

    def output_busy(self) -> bool:
        """Is a frame still on its way: not yet written, or written but not yet answered?"""
        if self._awaiting > 0:
            return True
        writer = self._writer_thread
        return isinstance(writer, ReportingWriter) and writer.busy

    def _tell_app(self) -> None:
        # from the writer thread: posting a message is thread-safe, and never blocks it
        self._app.post_message(OutputDrained())
