"""A tm-tui-like process that edits a program with a journal, for the crash tests.

``python -m tests.core.journal_child PROGRAM STATE_DIR forever``: edits until killed.
``python -m tests.core.journal_child PROGRAM STATE_DIR hold N``: N edits, then waits on stdin.
Prints the number of each edit once ``record`` has returned (the edit is on disk).
"""

from __future__ import annotations

import sys
from pathlib import Path

from tm_tui.core.arm import default_profile
from tm_tui.core.journal import Journal
from tm_tui.core.program import ProgramEditor, Waypoint


def do_edit(editor: ProgramEditor, n: int) -> None:
    """Edit number n of a fixed sequence: mostly adds, with undos and cell edits between."""
    if n % 5 == 0:
        editor.undo()
    elif n % 7 == 0:
        editor.set_grip(len(editor) - 1, float(n % 70))
    else:
        editor.add(Waypoint((n % 90, n % 100, -(n % 149), 0, n), 1.0, None, f"edit {n}"))


def main() -> None:
    path, state, mode = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
    editor = ProgramEditor.open(path, default_profile())
    journal = Journal(path, state_folder=state)
    journal.attach(editor, on_problem=lambda msg: print("problem", msg, flush=True))
    limit = int(sys.argv[4]) if mode == "hold" else None
    n = 0
    while limit is None or n < limit:
        n += 1
        do_edit(editor, n)
        print(n, flush=True)
    print("held", flush=True)
    sys.stdin.read()


if __name__ == "__main__":
    main()
