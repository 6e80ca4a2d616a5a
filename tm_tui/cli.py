"""The ``tm-tui`` command: starts the app, or runs a headless subcommand.

Each subcommand lives in ``tm_tui/commands/NAME.py`` with ``ORDER`` (its place in the help),
``GLOBAL_OPTIONS`` (which of the options listed by ``tm-tui --help`` it uses), ``add_parser(
subparsers)`` and ``run(args) -> int``; they are found by listing that package. Modules import
only argparse at load time; heavy imports happen in ``run``.

A global option works before the command and after it (``tm-tui --profile P check F`` and
``tm-tui check F --profile P`` are the same); given to a command that does not use it, it is
refused with the command's usage line, never ignored. A subcommand that finds bad arguments or a
bad file after parsing raises ``UsageError``: the same usage line, the message, exit code 2.
"""

from __future__ import annotations

import argparse
import copy
import importlib
import pkgutil
import re
import sys
from collections.abc import Mapping, Sequence

from tm_tui import __version__
from tm_tui.commands import arguments
from tm_tui.exit_codes import EXIT_OK, EXIT_STOPPED, UsageError

# argparse takes a word that starts with '-' for an option unless it is a plain negative number
# (-30, -0.5), so `--q -30,10,-20` ended in "expected one argument". No option of tm-tui starts
# with a digit, a point or inf/nan, so such a word is always a value: a number or a number list.
NUMBER_WORD = re.compile(r"-(\.?\d|inf|nan)", re.IGNORECASE)


class ArgumentParser(argparse.ArgumentParser):
    """argparse's parser, except that a negative number list (``-30,10,-20``, ``-1e3``) is a
    value. Subparsers are made with the same class, so this holds for every subcommand."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NUMBER_WORD


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog="tm-tui",
        description="A terminal workbench for the Microbot TeachMover and D-H modelling. "
        "With no command, starts the app; `tm-tui FILE` starts it with that waypoint program "
        "open. The options below also go after a command that uses them.",
    )
    parser.add_argument("--version", action="version", version=f"tm-tui {__version__}")
    parser.add_argument(
        "--profile",
        metavar="FILE",
        type=arguments.file_name,
        help="arm profile TOML (default: the built-in TeachMover)",
    )
    parser.add_argument(
        "--port",
        metavar="DEVICE",
        type=arguments.device,
        help="serial port or pyserial URL of a real arm (default: the virtual arm)",
    )
    parser.add_argument(
        "--baud",
        type=arguments.baud,
        metavar="N",
        help="baud rate, 110 to 9600 (default: the profile's)",
    )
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
        wanted = module.GLOBAL_OPTIONS
        share_global_options(parser, p, wanted)
        p.set_defaults(_run=module.run, _parser=p, _global_options=set(wanted))
    return parser


def share_global_options(
    parser: argparse.ArgumentParser, sub: argparse.ArgumentParser, wanted: Mapping[str, str | None]
) -> None:
    """Give ``sub`` the top-level options named in ``wanted`` (by dest; a text there replaces
    the help). Their default is SUPPRESS: not given after the command, the value given before it
    stands, where argparse's own default would overwrite it (the classic parent/subparser
    clash that made ``tm-tui --profile P check F`` check against the built-in profile)."""
    top = {a.dest: a for a in parser._actions if a.option_strings}
    for dest, help_text in wanted.items():
        shared = copy.copy(top[dest])
        shared.default = argparse.SUPPRESS
        if help_text:
            shared.help = help_text
        sub._add_action(shared)


def global_options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    """The options ``tm-tui --help`` lists that carry a value (not --help, not --version)."""
    return [
        a
        for a in parser._actions
        if a.option_strings and not isinstance(a, argparse._HelpAction | argparse._VersionAction)
    ]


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
    args, extra = parser.parse_known_args(argv)
    if extra:
        _refuse_unknown(parser, args, extra)
    if args.command is None:
        args.program = program
        try:
            return _start_app(args, parser)
        except UsageError as exc:
            parser.error(str(exc))
    if program is not None:
        parser.error(f"{program}: a program opens the app (tm-tui FILE); put the command first")
    _refuse_unused_options(parser, args)
    try:
        return int(args._run(args) or 0)
    except UsageError as exc:
        args._parser.error(str(exc))
    except KeyboardInterrupt:
        return EXIT_STOPPED
    except BrokenPipeError:  # `tm-tui compile x | head`
        return EXIT_OK


def _refuse_unknown(
    parser: argparse.ArgumentParser, args: argparse.Namespace, extra: list[str]
) -> None:
    """Words no parser took: refuse them with the usage line of the command they were given
    to, saying where a global option goes if one of them is that."""
    words = " ".join(extra)
    if args.command is None:
        parser.error(f"unrecognized arguments: {words}")
    for word in extra:
        action = parser._option_string_actions.get(word.split("=", 1)[0])
        if action is not None and action in global_options(parser):
            hint = _not_used(parser, args, action)
            args._parser.error(f"unrecognized arguments: {words} ({hint})")
    args._parser.error(f"unrecognized arguments: {words}")


def _refuse_unused_options(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """A global option written before a command that does not use it: refuse it (exit 2), as
    argparse refuses it after the command; a silently ignored --profile or --port could let the
    user believe a check or a send used it."""
    for action in global_options(parser):
        if action.dest in args._global_options:
            continue
        if getattr(args, action.dest, action.default) != action.default:
            args._parser.error(_not_used(parser, args, action))


def _not_used(parser: argparse.ArgumentParser, args: argparse.Namespace, action) -> str:
    """Like "check does not use --port; it goes with the app and send"."""
    subparsers = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    users = ["the app"] + [
        name
        for name, p in subparsers.choices.items()
        if action.dest in p.get_default("_global_options")
    ]
    option = max(action.option_strings, key=len)
    return f"{args.command} does not use {option}; it goes with {_either(users)}"


def _either(words: list[str]) -> str:
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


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
    from tm_tui.commands.common import line_baud, load_profile_arg

    profile = load_profile_arg(args)
    line_baud(args, profile)  # a rate the arm cannot be switched to is refused before the start
    try:
        app_module = importlib.import_module("tm_tui.ui.app")
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.startswith("tm_tui.ui"):
            parser.print_help()
            return EXIT_OK
        raise
    return int(app_module.run_app(args, profile) or 0)


if __name__ == "__main__":
    sys.exit(main())
