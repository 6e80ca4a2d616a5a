"""Undo and redo for the documents a person edits (a waypoint program, a D-H table).

Both models keep whole snapshots of their content before and after each edit (they are small
and immutable), so undoing can never drift from what the user saw. This module owns the part
they share: the two stacks, the bound on how far back undo goes, the labels the UI and the
journal show ("undo delete waypoint 3"), and merging a run of small edits into one step.

It knows nothing of what a snapshot is: a model pushes ``Step`` records (or a subclass carrying
more, such as the rows to select) and applies ``before`` or ``after`` itself when it undoes or
redoes. Whether a document is unsaved is a comparison of its content with the saved content,
not a position in this history (a D-H table's joint variables are undoable but not saved).
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, replace
from typing import Generic, TypeVar

S = TypeVar("S")


@dataclass(frozen=True)
class Step(Generic[S]):
    """One undoable edit: what it is called and the document's content before and after it."""

    label: str
    before: S
    after: S


T = TypeVar("T", bound=Step)


class UndoStack(Generic[T]):
    """The edits that can be undone (newest last) and those undone since (redo, newest last).

    ``limit`` bounds the undo side: the oldest steps are forgotten first. A new step forgets
    everything on the redo side, as in every editor.
    """

    def __init__(self, limit: int | None = None) -> None:
        if limit is not None and limit < 1:
            raise ValueError(f"an undo limit is at least 1, not {limit}")
        self.limit = limit
        # each done step with the group it may still grow by (None: closed)
        self._done: list[tuple[T, Hashable | None]] = []
        self._undone: list[T] = []

    # --- reading ------------------------------------------------------------------------------

    @property
    def can_undo(self) -> bool:
        return bool(self._done)

    @property
    def can_redo(self) -> bool:
        return bool(self._undone)

    @property
    def next_undo(self) -> T | None:
        """The step ``undo`` would reverse (None: nothing to undo)."""
        return self._done[-1][0] if self._done else None

    @property
    def next_redo(self) -> T | None:
        """The step ``redo`` would make again (None: nothing to redo)."""
        return self._undone[-1] if self._undone else None

    @property
    def undo_label(self) -> str | None:
        step = self.next_undo
        return None if step is None else step.label

    @property
    def redo_label(self) -> str | None:
        step = self.next_redo
        return None if step is None else step.label

    @property
    def done(self) -> tuple[T, ...]:
        """The undoable steps, oldest first."""
        return tuple(step for step, _ in self._done)

    @property
    def undone(self) -> tuple[T, ...]:
        """The redoable steps, the next one to redo last."""
        return tuple(self._undone)

    # --- changing -----------------------------------------------------------------------------

    def push(self, step: T, *, group: Hashable | None = None) -> T:
        """Record a new edit; returns the step now newest on the undo side.

        With a ``group`` equal to the one the newest step was pushed with (a run of nudges of
        one cell), the two become one step: ``before`` of the older, the rest of the newer.
        """
        if group is not None and self._done and self._done[-1][1] == group:
            step = replace(step, before=self._done[-1][0].before)
            self._done[-1] = (step, group)
        else:
            self._done.append((step, group))
            if self.limit is not None:
                del self._done[: -self.limit]
        self._undone.clear()
        return step

    def undo(self) -> T | None:
        """Move the newest step to the redo side and return it (the caller applies ``before``);
        None when there is nothing to undo."""
        if not self._done:
            return None
        step, _ = self._done.pop()
        self._undone.append(step)
        return step

    def redo(self) -> T | None:
        """Move the next undone step back and return it (the caller applies ``after``); None
        when there is nothing to redo. A redone step is closed: a new edit starts its own."""
        if not self._undone:
            return None
        step = self._undone.pop()
        self._done.append((step, None))
        return step


class Undoable:
    """What a document whose edits go through an ``UndoStack`` (``_history``) tells the UI:
    whether undo and redo can run, and what they would do ("undo delete waypoint 3")."""

    _history: UndoStack

    @property
    def can_undo(self) -> bool:
        return self._history.can_undo

    @property
    def can_redo(self) -> bool:
        return self._history.can_redo

    @property
    def undo_label(self) -> str | None:
        return self._history.undo_label

    @property
    def redo_label(self) -> str | None:
        return self._history.redo_label
