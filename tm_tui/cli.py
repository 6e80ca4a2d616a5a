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
        "With no command, starts the app.",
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
    args = parser.parse_args(argv)
    if args.command is None:
        return _start_app(args, parser)
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `tm-tui compile x | head`
        return 0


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
