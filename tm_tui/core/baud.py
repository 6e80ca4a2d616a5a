"""The baud rates an arm may be opened at: one list for the command line and the Serial pane.

The TeachMover's baud switch selects one of the standard rates from 110 to 9600 (9600 is its
default). A lab whose arm (or adapter) was set up at another rate says so in the profile's
``serial.baud``, and that rate is allowed too.
"""

from __future__ import annotations

TEACHMOVER_BAUD_RATES = (110, 300, 600, 1200, 2400, 4800, 9600)
# what a profile's serial.baud may name: any rate a serial port or adapter can be set to
PROFILE_BAUD_RANGE = (50, 4_000_000)


def baud_rates(profile_baud: int | None = None) -> tuple[int, ...]:
    """The rates to offer or accept: the TeachMover's, and the profile's own if it differs."""
    extra = {profile_baud} if isinstance(profile_baud, int) and profile_baud > 0 else set()
    return tuple(sorted({*TEACHMOVER_BAUD_RATES, *extra}))


def baud_problem(baud: int, profile_baud: int | None = None) -> str | None:
    """Why ``baud`` cannot be used (a sentence), or None when it can."""
    allowed = baud_rates(profile_baud)
    if baud in allowed:
        return None
    listed = ", ".join(map(str, allowed[:-1])) + f" or {allowed[-1]}"
    return (
        f"a TeachMover's baud switch selects {listed}, not {baud} "
        "(an arm set up at another rate: set serial.baud in its profile)"
    )
