"""The ``tm-tui`` command: starts the app, or runs a headless subcommand.

Each subcommand lives in ``tm_tui/commands/NAME.py`` with ``ORDER`` (its place in the help),
``add_parser(subparsers)`` and ``run(args) -> int``; they are found by listing that package.
Modules import only argparse at load time; heavy imports happen in ``run``.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from tm_tui import __version__

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_USAGE = 2
EXIT_UNREACHABLE = 3


def add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--profile", metavar="FILE", help="arm profile TOML (default: the built-in TeachMover)"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tm-tui",
        description="A terminal workbench for the Microbot TeachMover and D-H modelling. "
        "With no command, starts the app; `tm-tui FILE` starts it with that waypoint program "
        "open.",
    )
    parser.add_argument("--version", action="version", version=f"tm-tui {__version__}")
    add_common(parser)
    parser.add_argument(
        "--port",
        metavar="DEVICE",
        help="serial port or pyserial URL of a real arm (default: the virtual arm)",
    )
    parser.add_argument("--baud", type=int, metavar="N", help="baud rate (default: the profile's)")
    parser.add_argument(
        "--ascii",
        action="store_true",
        help="draw with ASCII instead of braille (terminals without Unicode)",
    )
    parser.add_argument(
        "--unicode",
        action="store_true",
        help="draw with braille even where the terminal looks plain (TERM=linux, LANG=C)",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in command_modules():
        p = module.add_parser(sub)
        add_common(p)
        p.set_defaults(_run=module.run)
    return parser


def command_modules() -> list:
    import tm_tui.commands as pkg

    modules = []
    for info in pkgutil.iter_modules(pkg.__path__):
        module = importlib.import_module(f"tm_tui.commands.{info.name}")
        if hasattr(module, "add_parser"):
            modules.append(module)
    return sorted(modules, key=lambda m: (getattr(m, "ORDER", 100), m.__name__))


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    argv, program = _program_argument(parser, list(sys.argv[1:] if argv is None else argv))
    args = parser.parse_args(argv)
    if args.command is None:
        args.program = program
        return _start_app(args, parser)
    if program is not None:
        parser.error(f"{program}: a program opens the app (tm-tui FILE); put the command first")
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `tm-tui compile x | head`
        return 0


def _program_argument(
    parser: argparse.ArgumentParser, argv: list[str]
) -> tuple[list[str], str | None]:
    """``tm-tui FILE``: a first positional word that is not a command is a program to open in
    the app. Returns the other arguments and that file (or None)."""
    commands = set(next(a for a in parser._actions if a.dest == "command").choices)
    i = 0
    while i < len(argv):
        word = argv[i]
        if word == "--" or word in commands:
            return argv, None
        if word.startswith("-"):
            action = parser._option_string_actions.get(word.split("=", 1)[0])
            takes_value = action is not None and action.nargs != 0 and "=" not in word
            i += 2 if takes_value else 1
            continue
        return argv[:i] + argv[i + 1 :], word
    return argv, None


def _start_app(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    try:
        app_module = importlib.import_module("tm_tui.ui.app")
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.startswith("tm_tui.ui"):
            parser.print_help()
            return EXIT_OK
        raise
    return int(app_module.run_app(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
