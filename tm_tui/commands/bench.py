"""``tm-tui bench``: print benchmark figures (median of repeated runs) against their targets."""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import sys

from tm_tui.commands.arguments import count, file_name, positive
from tm_tui.commands.common import fail_usage
from tm_tui.exit_codes import EXIT_FAILED, EXIT_OK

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
    terminal = p.add_argument_group("the terminal suite (tm-tui in a pseudo-terminal)")
    terminal.add_argument(
        "--link-kbps",
        metavar="N",
        type=positive,
        help="the slow link row reads the terminal at N kbit/s, as SSH would (default 256)",
    )
    terminal.add_argument(
        "--sessions",
        metavar="N",
        type=count,
        help="start N app instances at once, 5 of them jogging (default 30; 3 with --quick)",
    )
    terminal.add_argument(
        "--python",
        metavar="PATH",
        type=file_name,
        help="the interpreter that runs -m tm_tui and the minimal app: another checkout's venv"
        " measures that checkout",
    )
    return p


# the options only some suites take (a suite lists its own in OPTIONS): given for a run without
# such a suite, they are refused, never ignored
SUITE_OPTIONS = ("link_kbps", "sessions", "python")


def suites() -> list[str]:
    import tm_tui.bench as pkg

    return sorted(m.name for m in pkgutil.iter_modules(pkg.__path__) if not m.name.startswith("_"))


def run(args: argparse.Namespace) -> int:
    chosen = args.only or suites()
    unknown = set(chosen) - set(suites())
    if unknown:
        return fail_usage(f"unknown bench suite {sorted(unknown)[0]!r}; choose from {suites()}")
    modules = {name: importlib.import_module(f"tm_tui.bench.{name}") for name in chosen}
    given = {o: getattr(args, o, None) for o in SUITE_OPTIONS if getattr(args, o, None)}
    for option in given:
        if not any(option in getattr(m, "OPTIONS", ()) for m in modules.values()):
            flag = "--" + option.replace("_", "-")
            takers = [n for n in suites() if option in _suite_options(n)]
            return fail_usage(f"{flag} is for the {takers[0]} suite: add --only {takers[0]}")
    if "python" in given:
        from tm_tui.bench.terminal import python_problem

        problem = python_problem(given["python"])
        if problem:
            return fail_usage(f"--python: {problem}")
    from tm_tui.bench._pty import AppFailed

    rows = []
    for name, module in modules.items():
        options = {o: v for o, v in given.items() if o in getattr(module, "OPTIONS", ())}
        try:
            figures = module.run(quick=args.quick, **options)
        except AppFailed as exc:  # the app under test failed: say how, not where in the bench
            print(f"tm-tui bench: {name}: {exc}", file=sys.stderr)
            return EXIT_FAILED
        rows += [(name, fig) for fig in figures]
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
                    "low": f.low,
                    "high": f.high,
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

    table = Table(title="tm-tui bench (median of repeated runs, their range in brackets)")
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
        if f.range_text:
            measured += f" {f.range_text}"
        table.add_row(suite, f.name, measured, f.target_text, verdict)
    console = Console(highlight=False)
    if not console.is_terminal:
        console.width = max(console.width, 110)  # a log or a closing note: keep rows on one line
    console.print(table)
    return EXIT_OK


def _suite_options(name: str) -> tuple[str, ...]:
    return getattr(importlib.import_module(f"tm_tui.bench.{name}"), "OPTIONS", ())
