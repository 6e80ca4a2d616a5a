"""``tm-tui recover``: list, restore or discard unsaved program edits a crashed session left.

The app offers the same at start; this is the headless way (a dropped SSH session, a script).
"""

from __future__ import annotations

import argparse
import sys

from tm_tui.commands.common import UsageError, fail_usage, load_profile_arg
from tm_tui.exit_codes import EXIT_FAILED, EXIT_OK

ORDER = 38
GLOBAL_OPTIONS = {"profile": None}


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "recover",
        help="list, restore or discard unsaved program edits left by a crash",
        description="Every edit to an open program is journaled; after a crash, a kill or a "
        "dropped SSH session the journal stays. With no options, list what can be recovered "
        "(for FILE, or everything of yours); --restore N writes entry N back to its file (or "
        "--to another), --discard N throws it away. Journals of running sessions are not "
        "listed.",
    )
    p.add_argument("file", nargs="?", metavar="FILE", help="only this program's unsaved edits")
    p.add_argument("--restore", type=int, metavar="N", help="write entry N of the list")
    p.add_argument("--to", metavar="PATH", help="with --restore: write there instead")
    p.add_argument("--discard", type=int, metavar="N", help="throw entry N of the list away")
    return p


def run(args: argparse.Namespace) -> int:
    from tm_tui.core.errors import ProgramFileError
    from tm_tui.core.journal import find_all_recoverable, find_recoverable
    from tm_tui.core.program import save_program

    if args.restore is not None and args.discard is not None:
        return fail_usage("choose --restore or --discard, not both")
    if args.to and args.restore is None:
        return fail_usage("--to goes with --restore N")
    try:
        profile = load_profile_arg(args)
    except UsageError as exc:
        return fail_usage(str(exc))
    found = find_recoverable(args.file) if args.file else find_all_recoverable()
    chosen = args.restore if args.restore is not None else args.discard
    if chosen is None:
        if not found:
            print("nothing to recover")
        for i, rec in enumerate(found, start=1):
            where = rec.program_path or "(untitled)"
            print(f"{i}. {rec.summary()}\n   file: {where}\n   journal: {rec.journal_path}")
        return EXIT_OK
    if not 1 <= chosen <= len(found):
        return fail_usage(
            f"there is no entry {chosen}: {len(found)} to choose from (run without "
            "options to list them)"
        )
    rec = found[chosen - 1]
    if args.discard is not None:
        rec.discard()
        print(f"discarded: {rec.summary()}")
        return EXIT_OK
    target = args.to or rec.program_path
    if target is None:
        return fail_usage("an untitled program has no file: give --to PATH")
    if not args.to and rec.base_changed and rec.program_path.exists():
        print(
            f"tm-tui: {rec.program_path} has changed on disk since these edits were made; "
            "restore them --to another file and compare (nothing was written)",
            file=sys.stderr,
        )
        return EXIT_FAILED
    try:
        program = rec.load(profile)
    except ProgramFileError as exc:
        print(f"tm-tui: cannot restore: {exc}", file=sys.stderr)
        return EXIT_FAILED
    save_program(program, target, profile)
    rec.discard()
    print(f"restored {rec.edits} edit{'s' * (rec.edits != 1)} to {target}")
    return EXIT_OK
