"""``tm-tui bench``: print benchmark figures (median of repeated runs) against their targets."""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import sys

from tm_tui.commands.common import fail_usage
from tm_tui.exit_codes import EXIT_OK

ORDER = 90
GLOBAL_OPTIONS: dict[str, str | None] = {}  # the figures are of the built-in TeachMover


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "bench",
        help="print performance figures (median of repeated runs)",
        description="Measure and print performance figures against their targets.",
    )
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.add_argument(
        "--only",
        metavar="SUITE",
        action="append",
        help="run only this suite (repeatable): " + ", ".join(suites()),
    )
    p.add_argument("--json", action="store_true", help="machine-readable output")
    return p


def suites() -> list[str]:
    import tm_tui.bench as pkg

    return sorted(m.name for m in pkgutil.iter_modules(pkg.__path__))


def run(args: argparse.Namespace) -> int:
    chosen = args.only or suites()
    unknown = set(chosen) - set(suites())
    if unknown:
        return fail_usage(f"unknown bench suite {sorted(unknown)[0]!r}; choose from {suites()}")
    rows = []
    for name in chosen:
        module = importlib.import_module(f"tm_tui.bench.{name}")
        for fig in module.run(quick=args.quick):
            rows.append((name, fig))
    if args.json:
        json.dump(
            [
                {
                    "suite": s,
                    "name": f.name,
                    "value": None if f.skipped else f.value,
                    "unit": f.unit,
                    "target": f.target_text or None,
                    "meets_target": f.meets_target,
                    "skipped": f.skipped or None,
                }
                for s, f in rows
            ],
            sys.stdout,
            indent=2,
        )
        print()
        return EXIT_OK
    from rich.console import Console
    from rich.table import Table

    from tm_tui.bench import number_text

    table = Table(title="tm-tui bench (median of repeated runs)")
    for col, just in (
        ("suite", "left"),
        ("figure", "left"),
        ("measured", "right"),
        ("target", "right"),
        ("", "left"),
    ):
        table.add_column(col, justify=just)
    for suite, f in rows:
        verdict = {True: "[green]ok[/]", False: "[red]miss[/]", None: ""}[f.meets_target]
        measured = f"skipped: {f.skipped}" if f.skipped else f"{number_text(f.value)} {f.unit}"
        table.add_row(suite, f.name, measured, f.target_text, verdict)
    console = Console(highlight=False)
    if not console.is_terminal:
        console.width = max(console.width, 110)  # a log or a closing note: keep rows on one line
    console.print(table)
    return EXIT_OK
