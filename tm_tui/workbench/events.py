"""What the arm controller's worker hands back: one plain type per kind of result. No Textual.

The controller never touches the session from its worker. It hands each result to the one
``sink`` it was given: in the app, ``TmTuiApp.deliver`` turns it into the matching Textual
message (``ui/arm_messages.py``), handled on the UI thread; without an app (tests, scripts)
the default sink applies it at once. ``apply`` says, once, what each result means to the
session, so both ways agree.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from tm_tui.workbench.session import ArmState, Connection, Session


@dataclass(frozen=True)
class ArmMoved:
    """The arm's actual pose from its last reply (after a move or a read): the ghost.
    ``adopt``: the model takes that pose too (Read from arm)."""

    q_deg: tuple[float, ...]
    grip_mm: float
    adopt: bool = False

    def apply(self, session: Session) -> None:
        session.set_actual(self.q_deg, self.grip_mm)
        if self.adopt:
            session.adopt_actual()


@dataclass(frozen=True)
class ConnectionChanged:
    """The port was opened, closed or would not open."""

    connection: Connection

    def apply(self, session: Session) -> None:
        session.set_connection(self.connection)


@dataclass(frozen=True)
class ArmStateChanged:
    """The arm started or stopped moving, or failed (``message`` None: keep the old one)."""

    state: ArmState
    message: str | None = None
    guard: str | None = None  # a guard's new status in words (None: keep the old one)

    def apply(self, session: Session) -> None:
        session.set_arm_state(self.state, self.message, self.guard)


@dataclass(frozen=True)
class Said:
    """A status line for the user (a refused move, a warning from the protocol)."""

    text: str
    level: str = "info"

    def apply(self, session: Session) -> None:
        session.say(self.text, self.level)


@dataclass(frozen=True)
class JobFinished:
    """A job's outcome for whoever asked for it: its result, or the exception that ended it
    (a refusal, a link error, ``JobDroppedError`` when Esc dropped it before it ran)."""

    tell: Callable[[Any], None]
    outcome: Any

    @property
    def failed(self) -> bool:
        return isinstance(self.outcome, BaseException)

    def apply(self, session: Session) -> None:
        self.tell(self.outcome)


@dataclass(frozen=True)
class Progress:
    """How far a run or a download has got: ``done`` of ``total`` waypoints."""

    tell: Callable[[int, int], None]
    done: int
    total: int

    def apply(self, session: Session) -> None:
        self.tell(self.done, self.total)


ArmEvent = ArmMoved | ConnectionChanged | ArmStateChanged | Said | JobFinished | Progress
Sink = Callable[[ArmEvent], None]
