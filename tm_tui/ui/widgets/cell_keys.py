"""What typing on a table cell means, for both tables (the Waypoints grid and the D-H table).

A key that can start a number (a digit, a sign or a decimal point) opens the cell's editor with
that key as its first character, as in a spreadsheet, so ``-90`` Enter stores -90. A key that acts
on a cell without typing (the D-H nudges) must therefore be none of these.
"""

from __future__ import annotations

NUMBER_START = frozenset("0123456789+-.")


def starts_number(character: str | None) -> bool:
    """True when typing ``character`` on a cell starts typing a value into it."""
    return character is not None and len(character) == 1 and character in NUMBER_START
