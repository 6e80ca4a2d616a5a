"""The arm controller's results as Textual messages: one message type per workbench event.

The controller (``workbench/controller.py``) runs on a worker thread and hands each result,
a plain event of ``workbench/events.py``, to the app's ``deliver``; ``message_for`` wraps it in
its message here, which the app posts to itself and handles with ``@on`` on the UI thread
(the only thread that changes the session).
"""

from __future__ import annotations

from textual.message import Message

from tm_tui.workbench import events


class ArmMessage(Message):
    """A worker's result on its way to the UI thread."""

    def __init__(self, event: events.ArmEvent) -> None:
        super().__init__()
        self.event = event


class ArmMoved(ArmMessage):
    """The arm's actual pose (the ghost), after a move or a read."""

    event: events.ArmMoved


class ConnectionChanged(ArmMessage):
    event: events.ConnectionChanged


class ArmStateChanged(ArmMessage):
    event: events.ArmStateChanged


class Said(ArmMessage):
    event: events.Said


class JobFinished(ArmMessage):
    """A job's result or error, for the callback that asked for it."""

    event: events.JobFinished


class Progress(ArmMessage):
    event: events.Progress


MESSAGES: dict[type, type[ArmMessage]] = {
    events.ArmMoved: ArmMoved,
    events.ConnectionChanged: ConnectionChanged,
    events.ArmStateChanged: ArmStateChanged,
    events.Said: Said,
    events.JobFinished: JobFinished,
    events.Progress: Progress,
}


def message_for(event: events.ArmEvent) -> ArmMessage:
    """The message that carries ``event``."""
    return MESSAGES[type(event)](event)
