"""``tm-tui recover``: list, restore or discard unsaved program and D-H table edits a crashed
session left.

The app offers the same at start; this is the headless way (a dropped SSH session, a script).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tm_tui.commands.common import UsageError, fail_usage, load_profile_arg
from tm_tui.exit_codes import EXIT_FAILED, EXIT_OK, EXIT_USAGE

ORDER = 38
GLOBAL_OPTIONS = {"profile": None}


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "recover",
        help="list, restore or discard unsaved program and D-H table edits left by a crash",
        description="Every edit to an open program or D-H table is journaled; after a crash, a "
        "kill or a dropped SSH session the journal stays. With no options, list what can be "
        "recovered (for FILE, or everything of yours); --restore N writes entry N back to its "
        "file (or --to a new file), --discard N throws it away. Journals of running sessions "
        "are not listed. A file changed since is never overwritten, and a restore that cannot "
        "be written keeps the journal.",
    )
    p.add_argument(
        "file", nargs="?", metavar="FILE", help="only this program's or table's unsaved edits"
    )
    p.add_argument("--restore", type=int, metavar="N", help="write entry N of the list")
    p.add_argument("--to", metavar="PATH", help="with --restore: write a new file there instead")
    p.add_argument("--discard", type=int, metavar="N", help="throw entry N of the list away")
    return p


def run(args: argparse.Namespace) -> int:
    from tm_tui.core.errors import FileFormatError
    from tm_tui.core.journal import find_all_recoverable, find_recoverable

    if args.restore is not None and args.discard is not None:
        return fail_usage("choose --restore or --discard, not both")
    if args.to is not None and args.restore is None:
        return fail_usage("--to goes with --restore N")
    if args.to is not None and not args.to.strip():
        return fail_usage("--to needs a file name (leave --to out to restore to the file itself)")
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
    if args.to is None and rec.program_path is None:
        return fail_usage(f"an untitled {rec.kind.noun} has no file: give --to PATH")
    if args.to is None and rec.base_changed and rec.program_path.exists():
        print(
            f"tm-tui: {rec.program_path} has changed on disk since these edits were made; "
            "restore them --to another file and compare (nothing was written)",
            file=sys.stderr,
        )
        return EXIT_FAILED
    target = Path(args.to).expanduser() if args.to is not None else rec.program_path
    why = _unwritable(target, new=args.to is not None)
    if why:
        return fail_usage(f"cannot restore to {target}: {why} (nothing was written)")
    try:
        rec.check(profile)
    except FileFormatError as exc:
        print(f"tm-tui: cannot restore: {exc}", file=sys.stderr)
        return EXIT_FAILED
    return _write(rec, target, new=args.to is not None)


def _unwritable(target: Path, *, new: bool) -> str | None:
    """Why ``target`` cannot take the restored file (None: it can)."""
    if target.is_dir():
        return "it is a folder: give a file name"
    if not target.parent.is_dir():
        return f"there is no folder {target.parent}"
    if new and (target.exists() or target.is_symlink()):
        return "the file exists: choose a new name"
    return None


def _write(rec, target: Path, *, new: bool) -> int:
    from tm_tui.core.tomlio import StaleFileError, atomic_write_text

    # a new file must stay new, the document's own file what it was when listed: never a
    # silent overwrite of something changed meanwhile
    expect = None if new else rec.stamp_now()
    try:
        atomic_write_text(target, rec.text, expect=expect)
    except StaleFileError as exc:
        print(f"tm-tui: {exc}: nothing was written; the journal is kept", file=sys.stderr)
        return EXIT_FAILED
    except OSError as exc:
        print(
            f"tm-tui: cannot restore to {target}: {exc.strerror or exc}; nothing was lost, the "
            f"journal is kept ({rec.journal_path})",
            file=sys.stderr,
        )
        return EXIT_USAGE
    rec.discard()
    print(f"restored {rec.edits} edit{'s' * (rec.edits != 1)} to {target}")
    return EXIT_OK
