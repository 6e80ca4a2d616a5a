"""Textual's Linux driver, with a writer thread that says when the terminal has taken it all.

Imported only when the app runs in a real terminal on Linux or macOS (``PacedOutput`` picks
it); ``output_pacing`` explains what the app does with it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import IO

from textual.drivers._writer_thread import WriterThread
from textual.drivers.linux_driver import LinuxDriver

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


class PacedLinuxDriver(LinuxDriver):
    """The Linux driver with a ``ReportingWriter``: the app holds its updates while
    ``output_busy()``, and hears ``OutputDrained`` when it may send the next one."""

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
        # back from a suspend (Ctrl+Z) the updates may still be held for the writer that was
        # stopped before it drained: this one has nothing to write, so the hold can end
        self._tell_app()

    def output_busy(self) -> bool:
        writer = self._writer_thread
        return isinstance(writer, ReportingWriter) and writer.busy

    def _tell_app(self) -> None:
        # from the writer thread: posting a message is thread-safe, and never blocks it
        self._app.post_message(OutputDrained())
