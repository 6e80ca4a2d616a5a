"""An editable D-H table: the model behind D-H Assist's grid, in plain Python (no Textual).

The table holds values as a person typed them, lengths in mm and angles in degrees, so 177.8
stays 177.8; ``chain`` converts to a ``DHChain`` (radians) when the views or matrices need it.
Every edit is validated first and either applied whole or refused with a ``DHEditError`` whose
message a student can act on; a refused edit leaves the table exactly as it was.

Two modes, as in the original D-H Assist: **build** edits the structure (frame count, joint
types, d, theta, a, alpha, offset, limits, convention); **move** locks the structure and moves
only the joint variables q, within their limits. A joint's parameter is its table value plus the
offset plus q (theta for a revolute joint, d for a prismatic one), the ``DHChain`` rule.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from tm_tui.core.dh import CONVENTIONS, PRISMATIC, REVOLUTE, DHChain, DHLink
from tm_tui.core.dhexport import ElementaryStep, elementary_steps, num
from tm_tui.core.dhfile import MAX_LINKS, dumps_dh, load_dh
from tm_tui.core.errors import TmTuiError
from tm_tui.core.history import Step, Undoable, UndoStack
from tm_tui.core.tomlio import UNCHECKED, FileStamp, atomic_write_text, same_file, text_problem

BUILD = "build"
MOVE = "move"
MODES = (BUILD, MOVE)
MAX_FRAMES = MAX_LINKS  # every table a file can hold can be edited

# columns of the grid, left to right; ``q`` is the joint variable
COLUMNS = ("name", "joint", "d", "theta", "a", "alpha", "offset", "q", "q_min", "q_max")
STRUCTURE = frozenset(COLUMNS) - {"q"}
LABELS = {
    "name": "name",
    "joint": "joint type",
    "d": "d",
    "theta": "θ",
    "a": "a",
    "alpha": "α",
    "offset": "offset",
    "q": "q",
    "q_min": "lower limit",
    "q_max": "upper limit",
}
# nudge sizes per unit: fine and coarse
STEPS = {"deg": (1.0, 15.0), "mm": (1.0, 10.0)}
# bounds that catch typos (a 2 km link, a 7-turn twist) without getting in a student's way
MAX_LENGTH_MM = 10_000.0
MAX_ANGLE_DEG = 360.0
MAX_LIMIT_DEG = 720.0
DEFAULT_LIMITS = {REVOLUTE: (-180.0, 180.0), PRISMATIC: (0.0, 200.0)}
UNDO_DEPTH = 200
_EDIT = "an edit of the table"  # the journal's label of a change
_ROUND = 9  # decimals kept: removes binary noise (177.8 + 1 - 1) without touching typed values


class DHEditError(TmTuiError):
    """An edit of the D-H table was refused; the table is unchanged."""


@dataclass(frozen=True)
class DHRow:
    """One frame of the table. Lengths mm, angles degrees; offset and limits in the joint's unit."""

    name: str = ""
    joint: str = REVOLUTE
    d: float = 0.0
    theta: float = 0.0
    a: float = 0.0
    alpha: float = 0.0
    offset: float = 0.0
    q_min: float | None = DEFAULT_LIMITS[REVOLUTE][0]
    q_max: float | None = DEFAULT_LIMITS[REVOLUTE][1]

    @property
    def revolute(self) -> bool:
        return self.joint == REVOLUTE

    @property
    def unit(self) -> str:
        """The joint variable's unit."""
        return "deg" if self.revolute else "mm"

    @property
    def variable(self) -> str:
        """The column the joint variable adds to: theta (revolute) or d (prismatic)."""
        return "theta" if self.revolute else "d"

    @property
    def limits(self) -> tuple[float, float] | None:
        if self.q_min is None or self.q_max is None:
            return None
        return self.q_min, self.q_max

    def link(self) -> DHLink:
        rad = math.radians
        lim = self.limits
        if lim is not None and self.revolute:
            lim = (rad(lim[0]), rad(lim[1]))
        return DHLink(
            d=self.d,
            theta=rad(self.theta),
            a=self.a,
            alpha=rad(self.alpha),
            joint=self.joint,
            offset=rad(self.offset) if self.revolute else self.offset,
            qlim=lim,
            name=self.name,
        )

    @classmethod
    def from_link(cls, lk: DHLink) -> DHRow:
        deg = math.degrees
        if lk.qlim is None:
            low = high = None
        elif lk.is_revolute:
            low, high = _clean(deg(lk.qlim[0])), _clean(deg(lk.qlim[1]))
        else:
            low, high = _clean(lk.qlim[0]), _clean(lk.qlim[1])
        return cls(
            name=lk.name,
            joint=lk.joint,
            d=_clean(lk.d),
            theta=_clean(deg(lk.theta)),
            a=_clean(lk.a),
            alpha=_clean(deg(lk.alpha)),
            offset=_clean(deg(lk.offset) if lk.is_revolute else lk.offset),
            q_min=low,
            q_max=high,
        )


@dataclass(frozen=True)
class _State:
    """What undo restores: the table's content (not the selection or the mode)."""

    rows: tuple[DHRow, ...]
    q: tuple[float, ...]
    convention: str
    name: str


DHChange = Step[_State]
"""One undoable change of the table (its ``label`` names it): what a listener hears."""

DHListener = Callable[[str, "DHChange | None", "DHTable"], None]
"""Called with the kind of event ("edit", "undo", "redo", "saved"), the change (None for
"saved") and the table: the same shape as a program editor's listeners, so one journal
follows either."""


@dataclass(frozen=True)
class StepFrame:
    """One stage of the step-through, with the intermediate frame in base coordinates."""

    step: ElementaryStep
    world: np.ndarray  # T_0(i-1) @ step.frame


class DHTable(Undoable):
    """The editable table: rows, joint variables, convention, mode and active frame.

    ``revision`` grows with every change of content, so a view can tell when to redraw.
    The table is a document too: ``path`` is its file (None: not saved yet), ``dirty`` says
    whether it differs from what was opened or last saved (the joint variables are not in the
    file, so moving a joint is not unsaved work), listeners (the journal) hear every change.
    """

    def __init__(
        self,
        rows: Sequence[DHRow] = (DHRow(),),
        *,
        convention: str = "standard",
        name: str = "",
        q: Sequence[float] | None = None,
    ):
        rows = tuple(rows)
        if not 1 <= len(rows) <= MAX_FRAMES:
            raise DHEditError(f"a D-H table has 1 to {MAX_FRAMES} frames, not {len(rows)}")
        if convention not in CONVENTIONS:
            raise DHEditError(f"convention must be 'standard' or 'modified', not {convention!r}")
        self._rows = rows
        self._convention = convention
        self._name = name
        self._q = tuple(_home(r) for r in rows) if q is None else tuple(float(v) for v in q)
        if len(self._q) != len(rows):
            raise DHEditError(f"expected {len(rows)} joint values, got {len(self._q)}")
        self.mode = BUILD
        self.active = 0
        self.revision = 0
        self._removed: list[tuple[DHRow, float]] = []  # frames cut by a smaller count
        self._history: UndoStack[DHChange] = UndoStack(UNDO_DEPTH)
        self._cache: tuple[int, DHChain, np.ndarray] | None = None
        self.path: Path | None = None
        # the file as last read or written (UNCHECKED: not known, a save does not check)
        self.stamp: Any = UNCHECKED
        self._saved = self._content()
        self._listeners: list[DHListener] = []

    # --- construction -------------------------------------------------------------------------

    @classmethod
    def empty(cls, frames: int, convention: str = "standard") -> DHTable:
        """``frames`` revolute frames with every parameter 0 (all frames at the origin)."""
        if not 1 <= frames <= MAX_FRAMES:
            raise DHEditError(f"a D-H table has 1 to {MAX_FRAMES} frames, not {frames}")
        return cls([DHRow()] * frames, convention=convention)

    @classmethod
    def from_chain(cls, chain: DHChain) -> DHTable:
        """A table of the chain's links, every joint at home (0, or its nearest limit)."""
        return cls(
            [DHRow.from_link(lk) for lk in chain.links],
            convention=chain.convention,
            name=chain.name,
        )

    @classmethod
    def load(cls, path: Path | str) -> DHTable:
        """Open a D-H table file; a bad file raises ``DHFileError`` (path, line, key)."""
        stamp = FileStamp.of(path)  # before reading: a change in between makes a save ask
        table = cls.from_chain(load_dh(path))
        table.path, table.stamp = Path(path), stamp
        return table

    # --- the table as a document --------------------------------------------------------------

    def _content(self) -> tuple:
        return (self._rows, self._convention, self._name)

    @property
    def dirty(self) -> bool:
        """True when the table differs from its file (or from what it started as)."""
        return self._content() != self._saved

    def file_text(self) -> str:
        """The table as its file holds it."""
        return dumps_dh(self.chain)

    def subscribe(self, listener: DHListener) -> Callable[[], None]:
        """Call ``listener`` after every change; returns a function that unsubscribes."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener)

    def _emit(self, kind: str, change: DHChange | None) -> None:
        for listener in list(self._listeners):
            listener(kind, change, self)

    def mark_saved(self, path: Path | str | None = None, stamp: Any = UNCHECKED) -> None:
        """The table is what ``path`` (or its file) holds now (opened or saved)."""
        if path is not None:
            self.path = Path(path)
        self.stamp = stamp
        self._saved = self._content()
        self._emit("saved", None)

    def mark_unsaved(self, stamp: Any = UNCHECKED) -> None:
        """The table in memory is not what its file holds (work recovered from a journal
        without the file to go back to); ``stamp``: that file now (None: there is none)."""
        self.stamp = stamp
        self._saved = None

    def save(self, path: Path | str | None = None, *, replace: bool = False) -> Path:
        """Atomic save as a tm-tui D-H table file (joint variables are not saved).

        Its own file is overwritten only if it is still what this table read or last wrote,
        another file only if it does not exist yet, unless ``replace``; otherwise
        ``StaleFileError`` and nothing is written.
        """
        target = Path(path) if path is not None else self.path
        if target is None:
            raise DHEditError("this table has no file yet: give a path to save it to")
        own = self.path is not None and same_file(target, self.path)
        expect = UNCHECKED if replace else (self.stamp if own else None)
        stamp = atomic_write_text(target, self.file_text(), expect=expect)
        self.mark_saved(target, stamp)
        return target

    # --- reading ------------------------------------------------------------------------------

    @property
    def rows(self) -> tuple[DHRow, ...]:
        return self._rows

    @property
    def n(self) -> int:
        return len(self._rows)

    @property
    def q(self) -> tuple[float, ...]:
        """Joint variables as shown: degrees (revolute) or mm (prismatic)."""
        return self._q

    @property
    def convention(self) -> str:
        return self._convention

    @property
    def name(self) -> str:
        return self._name

    @property
    def row(self) -> DHRow:
        """The active frame's row."""
        return self._rows[self.active]

    @property
    def q_chain(self) -> list[float]:
        """Joint variables in the Python API's units (radians, mm) for ``chain``."""
        return [
            math.radians(v) if r.revolute else v for r, v in zip(self._rows, self._q, strict=True)
        ]

    @property
    def chain(self) -> DHChain:
        return self._computed()[0]

    def frames(self) -> np.ndarray:
        """(n + 1, 4, 4): T_00 (the base) then T_0i of every frame at the current q."""
        return self._computed()[1]

    def A(self, i: int) -> np.ndarray:
        """Frame i+1 relative to its parent (i is the 0-based row), at the current q."""
        return self.chain.A(i, self.q_chain[i])

    def T(self, i: int) -> np.ndarray:
        """Frame i+1 in the base frame (i is the 0-based row), at the current q."""
        return self.frames()[i + 1]

    @property
    def tip(self) -> tuple[float, float, float]:
        """Origin of the last frame, mm."""
        x, y, z = self.frames()[-1][:3, 3]
        return float(x), float(y), float(z)

    def step_through(self, i: int | None = None) -> list[StepFrame]:
        """The four elementary motions building frame i (default: the active one)."""
        i = self.active if i is None else i
        parent = self.frames()[i]
        return [
            StepFrame(s, parent @ s.frame) for s in elementary_steps(self.chain, i, self.q_chain[i])
        ]

    def _computed(self) -> tuple[DHChain, np.ndarray]:
        if self._cache is None or self._cache[0] != self.revision:
            chain = DHChain([r.link() for r in self._rows], self._convention, name=self._name)
            self._cache = (self.revision, chain, chain.fkine_all(self.q_chain))
        return self._cache[1], self._cache[2]

    def cell_text(self, i: int, column: str) -> str:
        """A cell as the grid shows it."""
        r = self._rows[i]
        if column == "name":
            return r.name
        if column == "joint":
            return "R" if r.revolute else "P"
        if column == "q":
            return num(self._q[i], 3)
        if column in ("q_min", "q_max"):
            value = getattr(r, column)
            return "none" if value is None else num(value, 3)
        return num(getattr(r, column), 3)

    def unit(self, i: int, column: str) -> str:
        """The unit of a cell ('' for text cells)."""
        r = self._rows[i]
        if column in ("d", "a"):
            return "mm"
        if column in ("theta", "alpha"):
            return "deg"
        if column in ("offset", "q", "q_min", "q_max"):
            return r.unit
        return ""

    def refusal(self, i: int, column: str) -> str | None:
        """Why this cell cannot be edited in the current mode (None when it can)."""
        if column not in COLUMNS:
            return f"no column {column!r}; columns are {', '.join(COLUMNS)}"
        if self.mode == MOVE and column in STRUCTURE:
            return (
                f"Move mode locks the structure: switch to Build mode to edit "
                f"{LABELS[column]} of frame {i + 1}"
            )
        if self.mode == BUILD and column == "q":
            return f"Build mode edits the structure: switch to Move mode to move joint {i + 1}"
        return None

    # --- undo ---------------------------------------------------------------------------------

    def undo(self) -> str:
        return self._travel("undo")

    def redo(self) -> str:
        return self._travel("redo")

    def _travel(self, kind: str) -> str:
        back = kind == "undo"
        step = self._history.next_undo if back else self._history.next_redo
        if step is None:
            raise DHEditError(f"nothing to {kind}")
        state = step.before if back else step.after
        self._check_unlocked(state, kind)  # refused: nothing moves
        if back:
            self._history.undo()
        else:
            self._history.redo()
        self._restore(state)
        self._removed = []  # the stash would duplicate frames the undo brought back
        self._emit(kind, step)
        return "undone" if back else "redone"

    def _check_unlocked(self, state: _State, what: str) -> None:
        """In Move mode, undo and redo may move joints but not change the locked structure."""
        same = (state.rows, state.convention, state.name) == (
            self._rows,
            self._convention,
            self._name,
        )
        if self.mode == MOVE and not same:
            raise DHEditError(
                f"the last change was to the structure: switch to Build mode to {what} it"
            )

    def _state(self) -> _State:
        return _State(self._rows, self._q, self._convention, self._name)

    def _restore(self, state: _State) -> None:
        self._rows, self._q = state.rows, state.q
        self._convention, self._name = state.convention, state.name
        self.active = min(self.active, self.n - 1)
        self.revision += 1

    def _commit(
        self,
        *,
        rows: Sequence[DHRow] | None = None,
        q: Sequence[float] | None = None,
        convention: str | None = None,
        name: str | None = None,
        coalesce: Hashable | None = None,
    ) -> None:
        """Apply a validated change as one undo step (repeated nudges of one cell are one)."""
        before = self._state()
        if rows is not None:
            self._rows = tuple(rows)
        if q is not None:
            self._q = tuple(float(v) for v in q)
        if convention is not None:
            self._convention = convention
        if name is not None:
            self._name = name
        self.active = min(self.active, self.n - 1)
        self.revision += 1
        step = self._history.push(Step(_EDIT, before, self._state()), group=coalesce)
        self._emit("edit", step)

    # --- selection and modes ------------------------------------------------------------------

    def set_active(self, i: int) -> str:
        if not 0 <= i < self.n:
            raise DHEditError(f"there is no frame {i + 1}: the table has frames 1 to {self.n}")
        self.active = i
        return f"frame {i + 1} active"

    def set_mode(self, mode: str) -> str:
        if mode not in MODES:
            raise DHEditError(f"mode must be 'build' or 'move', not {mode!r}")
        self.mode = mode
        if mode == MOVE:
            return "Move mode: the structure is locked; only the joint variables move"
        return "Build mode: edit the structure of any frame"

    def _require_build(self, what: str) -> None:
        if self.mode != BUILD:
            raise DHEditError(f"Move mode locks the structure: switch to Build mode to {what}")

    # --- structure edits ----------------------------------------------------------------------

    def set_frame_count(self, frames: int) -> str:
        """Grow or shrink the table at its end; frames cut off come back if it grows again."""
        self._require_build("change the number of frames")
        if not 1 <= frames <= MAX_FRAMES:
            raise DHEditError(f"a D-H table has 1 to {MAX_FRAMES} frames, not {frames}")
        rows, q = list(self._rows), list(self._q)
        if frames == len(rows):
            return f"{frames} frames"
        removed = list(self._removed)
        while len(rows) > frames:
            removed.append((rows.pop(), q.pop()))
        while len(rows) < frames:
            row, qi = removed.pop() if removed else (DHRow(), 0.0)
            rows.append(row)
            q.append(qi)
        self._commit(rows=rows, q=q)
        self._removed = removed
        return f"{frames} frames"

    def set_convention(self, convention: str) -> str:
        """Read the same numbers in the other convention (the arm they describe changes)."""
        self._require_build("change the convention")
        if convention not in CONVENTIONS:
            raise DHEditError(f"convention must be 'standard' or 'modified', not {convention!r}")
        if convention != self._convention:
            self._commit(convention=convention)
        return "modified (Craig) convention" if convention == "modified" else "standard convention"

    def set_name(self, name: str) -> str:
        name = _clean_name(name, "arm name")
        if name != self._name:
            self._commit(name=name)
        return f"arm name: {name or '(none)'}"

    def set_joint(self, i: int, joint: str) -> str:
        """Make frame i revolute or prismatic; its offset, limits and q start afresh in the new
        unit (degrees and millimetres do not convert)."""
        self._check_row(i)
        self._require_build(f"change the joint type of frame {i + 1}")
        joint = _joint_word(joint)
        r = self._rows[i]
        if joint == r.joint:
            return f"frame {i + 1} is already {joint}"
        low, high = DEFAULT_LIMITS[joint]
        new = replace(r, joint=joint, offset=0.0, q_min=low, q_max=high)
        self._commit(rows=_put(self._rows, i, new), q=_put(self._q, i, _home(new)))
        return (
            f"frame {i + 1} is now {joint}: its joint variable moves "
            f"{'theta' if new.revolute else 'd'}, limits {num(low)}..{num(high)} {new.unit}"
        )

    def toggle_joint(self, i: int | None = None) -> str:
        i = self.active if i is None else i
        self._check_row(i)
        return self.set_joint(i, PRISMATIC if self._rows[i].revolute else REVOLUTE)

    def set_cell(self, i: int, column: str, text: str) -> str:
        """Type a value into a cell (a number may carry a unit: 7 in, 1.2 rad, 90°)."""
        self._check_row(i)
        why = self.refusal(i, column)
        if why:
            raise DHEditError(why)
        if column == "name":
            name = _clean_name(text, f"name of frame {i + 1}")
            if name != self._rows[i].name:
                self._commit(rows=_put(self._rows, i, replace(self._rows[i], name=name)))
            return f"frame {i + 1} named {name or '(none)'}"
        if column == "joint":
            return self.set_joint(i, text)
        if column in ("q_min", "q_max") and text.strip().lower() in ("", "none", "-", "inf"):
            return self._clear_limits(i)
        value = parse_value(text, self.unit(i, column), f"{LABELS[column]} of frame {i + 1}")
        return self.set_value(i, column, value)

    def set_value(self, i: int, column: str, value: float) -> str:
        """Set a numeric cell (in the cell's unit), validated; q only in Move mode."""
        self._check_row(i)
        why = self.refusal(i, column)
        if why:
            raise DHEditError(why)
        if column in ("name", "joint"):
            raise DHEditError(f"{LABELS[column]} is not a number")
        return self._apply_value(i, column, value, None)

    def _apply_value(self, i: int, column: str, value: float, coalesce: Hashable | None) -> str:
        value = _clean(float(value))
        r = self._rows[i]
        what = f"{LABELS[column]} of frame {i + 1}"
        if not math.isfinite(value):
            raise DHEditError(f"{what} must be a finite number")
        if column == "q":
            return self.set_q(i, value)
        unit = self.unit(i, column)
        bound = {
            ("d", "mm"): MAX_LENGTH_MM,
            ("a", "mm"): MAX_LENGTH_MM,
            ("theta", "deg"): MAX_ANGLE_DEG,
            ("alpha", "deg"): MAX_ANGLE_DEG,
            ("offset", "deg"): MAX_ANGLE_DEG,
            ("offset", "mm"): MAX_LENGTH_MM,
            ("q_min", "deg"): MAX_LIMIT_DEG,
            ("q_max", "deg"): MAX_LIMIT_DEG,
            ("q_min", "mm"): MAX_LENGTH_MM,
            ("q_max", "mm"): MAX_LENGTH_MM,
        }[(column, unit)]
        if abs(value) > bound:
            raise DHEditError(f"{what} must be within ±{num(bound)} {unit}, got {num(value)}")
        q = self._q
        note = ""
        if column in ("q_min", "q_max"):
            low, high = r.limits or DEFAULT_LIMITS[r.joint]
            low, high = (value, high) if column == "q_min" else (low, value)
            if low > high:
                raise DHEditError(
                    f"frame {i + 1}: the lower limit {num(low)} {unit} must not be above the "
                    f"upper limit {num(high)} {unit}"
                )
            new = replace(r, q_min=low, q_max=high)
            inside = min(max(q[i], low), high)
            if inside != q[i]:
                note = f"; joint {i + 1} moved to {num(inside)} {unit} to stay inside"
                q = _put(q, i, inside)
        else:
            new = replace(r, **{column: value})
        if new != r or q != self._q:  # typing the value already there changes nothing
            self._commit(rows=_put(self._rows, i, new), q=q, coalesce=coalesce)
        return f"frame {i + 1}: {LABELS[column]} = {num(value)} {unit}{note}"

    def _clear_limits(self, i: int) -> str:
        r = self._rows[i]
        if not r.revolute:
            raise DHEditError(
                f"frame {i + 1} is prismatic: a prismatic joint must have finite limits (mm)"
            )
        self._commit(rows=_put(self._rows, i, replace(r, q_min=None, q_max=None)))
        return f"joint {i + 1} has no limits"

    # --- moving joints ------------------------------------------------------------------------

    def set_q(self, i: int, value: float) -> str:
        """Move joint i to value (degrees or mm), refused outside its limits."""
        self._check_row(i)
        r = self._rows[i]
        value = _clean(float(value))
        if not math.isfinite(value):
            raise DHEditError(f"joint {i + 1} must be a finite number")
        lim = r.limits
        if lim is not None and not lim[0] <= value <= lim[1]:
            label = r.name or f"joint {i + 1}"
            raise DHEditError(
                f"{label} would be {num(value)} {r.unit}, outside its range "
                f"{num(lim[0])}..{num(lim[1])} {r.unit}"
            )
        if value != self._q[i]:
            self._commit(q=_put(self._q, i, value), coalesce=("q", i))
        return f"joint {i + 1}: q = {num(value)} {r.unit}"

    def home(self) -> str:
        """Every joint to 0 (or its nearest limit when 0 is outside)."""
        q = [_home(r) for r in self._rows]
        if tuple(q) != self._q:
            self._commit(q=q)
        return "every joint at home"

    def nudge(self, column: str, direction: int, coarse: bool = False) -> str:
        """Step a parameter of the active frame up (+1) or down (-1) by a fine or coarse step.

        In Move mode the joint variable moves (``q``, or the column it adds to) and stops at
        its limit. In Build mode a structure cell changes; nudging the joint type toggles it.
        """
        i = self.active
        r = self._rows[i]
        if self.mode == MOVE and column == r.variable:
            column = "q"  # the original's Move-mode theta (or d) slider moves the joint
        why = self.refusal(i, column)
        if why:
            raise DHEditError(why)
        if column == "joint":
            return self.toggle_joint(i)
        if column == "name":
            raise DHEditError("a name is typed, not nudged")
        unit = self.unit(i, column)
        step = STEPS[unit][1 if coarse else 0] * (1 if direction > 0 else -1)
        if column == "q":
            target = self._q[i] + step
            lim = r.limits
            if lim is not None:
                low, high = lim
                edge = high if step > 0 else low
                if self._q[i] == edge:
                    side = "upper" if step > 0 else "lower"
                    raise DHEditError(f"joint {i + 1} is at its {side} limit, {num(edge)} {r.unit}")
                if not low <= target <= high:
                    self.set_q(i, edge)
                    return f"joint {i + 1}: q = {num(edge)} {r.unit} (stopped at its limit)"
            return self.set_q(i, target)
        current = getattr(r, column)
        if current is None:
            raise DHEditError(f"joint {i + 1} has no limits: type a value to set them")
        # a run of nudges on one cell is one undo step
        return self._apply_value(i, column, current + step, ("nudge", i, column))

    # --- files --------------------------------------------------------------------------------

    def replace_with(self, chain: DHChain) -> str:
        """Load another arm into this table (undoable); joints start at home."""
        if chain.n > MAX_FRAMES:
            raise DHEditError(f"{chain.n} frames; at most {MAX_FRAMES} are supported")
        rows = [DHRow.from_link(lk) for lk in chain.links]
        self._commit(
            rows=rows, q=[_home(r) for r in rows], convention=chain.convention, name=chain.name
        )
        self._removed = []
        self.active = 0
        return f"{chain.name or 'D-H table'}: {chain.n} frames, {chain.convention} convention"

    # --- helpers ------------------------------------------------------------------------------

    def _check_row(self, i: int) -> None:
        if not 0 <= i < self.n:
            raise DHEditError(f"there is no frame {i + 1}: the table has frames 1 to {self.n}")


_NUMBER = re.compile(
    r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(mm|cm|m|in|deg|°|rad)?\s*$"
)
_TO_UNIT = {
    "mm": {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4},
    "deg": {"deg": 1.0, "°": 1.0, "rad": 180.0 / math.pi},
}


def parse_value(text: str, unit: str, what: str) -> float:
    """A typed number in ``unit`` (mm or deg); accepts a unit suffix that converts to it."""
    m = _NUMBER.match(text)
    example = "177.8 or 7 in" if unit == "mm" else "90 or 1.57 rad"
    if not m:
        raise DHEditError(f"{what} must be a number in {unit}, like {example} (got {text!r})")
    value, suffix = float(m.group(1)), m.group(2)
    if suffix:
        factors = _TO_UNIT[unit]
        if suffix not in factors:
            other = "an angle" if suffix in _TO_UNIT["deg"] else "a length"
            raise DHEditError(f"{what} is in {unit}; {text.strip()!r} is {other}")
        value *= factors[suffix]
    if not math.isfinite(value):
        raise DHEditError(f"{what} must be a finite number (got {text!r})")
    return value


def _joint_word(text: str) -> str:
    word = text.strip().lower()
    if word in ("r", "rev", "revolute"):
        return REVOLUTE
    if word in ("p", "pri", "prism", "prismatic"):
        return PRISMATIC
    raise DHEditError(f"joint type must be revolute (R) or prismatic (P), not {text!r}")


def _clean_name(text: str, what: str) -> str:
    name = text.strip()
    why = text_problem(name, what)  # what its file may hold: a table saved must load again
    if why:
        raise DHEditError(why)
    if len(name) > 40:
        raise DHEditError(f"{what} is {len(name)} characters; keep it to 40")
    return name


def _home(r: DHRow) -> float:
    """0, or the nearest limit when 0 is outside the range (the Stanford arm's boom)."""
    lim = r.limits
    return 0.0 if lim is None else min(max(0.0, lim[0]), lim[1])


def _put(items: tuple, i: int, value) -> tuple:
    return (*items[:i], value, *items[i + 1 :])


def _clean(value: float) -> float:
    return float(round(value, _ROUND)) + 0.0
