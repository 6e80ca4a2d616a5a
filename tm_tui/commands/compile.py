"""``tm-tui compile FILE``: a waypoint program as the exact serial lines (the .tmc export)."""

from __future__ import annotations

import argparse
import sys

from tm_tui.commands.common import fail_usage
from tm_tui.commands.program_io import add_file_argument, load_checked, refuse_unsafe, warn
from tm_tui.exit_codes import EXIT_FAILED, EXIT_OK

ORDER = 33
GLOBAL_OPTIONS = {"profile": None}


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "compile",
        help="print a program's serial lines (.tmc) or its grid as CSV",
        description="Print the exact serial lines of a waypoint program, one per line, "
        "sendable by any serial terminal: @STEP lines for an online run (the arm standing at "
        "home, counters zeroed), or with --offline the @QWRITE lines that store it in the "
        "arm's memory. Refuses a program that fails its safety check (exit code 1).",
    )
    add_file_argument(p)
    p.add_argument(
        "--offline",
        action="store_true",
        help="@QWRITE lines for a download to the arm's memory (clear it first: MODE+CLEAR)",
    )
    p.add_argument("--run", action="store_true", help="with --offline: end with @RUN")
    p.add_argument("--csv", action="store_true", help="print the waypoint grid as CSV instead")
    p.add_argument(
        "--eol",
        choices=("lf", "cr", "crlf"),
        default="lf",
        help="line ending (default lf; the arm itself wants cr)",
    )
    return p


def run(args: argparse.Namespace) -> int:
    from tm_tui.core.errors import TmTuiError

    if args.run and not args.offline:
        return fail_usage("--run starts a program stored in the arm's memory: add --offline")
    if args.csv and (args.offline or args.run):
        return fail_usage("--csv prints the grid; it does not go with --offline or --run")
    checked = load_checked(args)
    profile, program, report = checked.profile, checked.program, checked.report
    if args.csv:
        from tm_tui.core.program import program_csv, waypoint_statuses
        from tm_tui.core.teachmover import TeachMover

        statuses = waypoint_statuses(report)
        sys.stdout.write(program_csv(program, TeachMover(profile), statuses))
        return EXIT_OK
    if not checked.ok:
        refuse_unsafe(checked, "compile it")
        return EXIT_FAILED
    from tm_tui.protocol.tmc import download_lines, join_lines, online_lines

    try:
        lines = (
            download_lines(profile, program, run=args.run)
            if args.offline
            else online_lines(profile, program)
        )
    except TmTuiError as exc:  # too long for memory, a count beyond 16 bits
        warn(f"cannot compile {args.file}: {exc}")
        return EXIT_FAILED
    sys.stdout.write(join_lines(lines, args.eol))
    if args.offline:
        _say_line_steps(profile, program)
    return EXIT_OK


def _say_line_steps(profile, program) -> None:
    """On stderr (stdout is the lines): which stored steps each line move takes."""
    from tm_tui.core.line_move import piece_counts

    step = 1
    for i, count in enumerate(piece_counts(profile, program)):
        if program.waypoints[i].is_line:
            steps = f"step {step}" if count == 1 else f"steps {step}..{step + count - 1}"
            warn(
                f"the line move to waypoint {i + 1} takes {count} stored {steps.split()[0]}"
                f" ({steps})"
            )
        step += count
