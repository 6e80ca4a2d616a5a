"""``tm-tui guard --port DEVICE``: hold the arm's port and serve it to clients, checking every move.

The first lines on stdout are where clients connect (the local link's device, then each TCP
listener's URL), one a line, as ``tm-tui emulate`` prints its device. The lab log goes to the
file named by ``--log`` (and to stderr unless ``--quiet``). Ctrl-C or SIGTERM stops it; a port
that goes away ends it with exit code 1.
"""

from __future__ import annotations

import argparse
import ipaddress
import signal
import sys
import threading

from tm_tui.commands import arguments
from tm_tui.commands.common import fail_usage, line_baud, load_profile_arg
from tm_tui.exit_codes import EXIT_FAILED, EXIT_OK

ORDER = 42
GLOBAL_OPTIONS = {
    "profile": None,
    "port": "the arm's serial port, held exclusively while the guard runs (e.g. /dev/ttyUSB0)",
    "baud": None,
}
DEFAULT_HOST = "127.0.0.1"


def _listen(text: str) -> tuple[str, int]:
    """``[ADDR:]PORT``: ``4000``, ``0.0.0.0:4000``, ``10.1.2.5:4000``, ``[::]:4000``."""
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host = DEFAULT_HOST
    host = host.strip("[]") or DEFAULT_HOST
    if not port_text.strip().lstrip("+-").isdigit():
        raise argparse.ArgumentTypeError(
            f"expected [ADDRESS:]PORT like 4000 or 10.1.2.5:4000, got {text!r}"
        )
    port = arguments.tcp_port(port_text)
    try:
        ipaddress.ip_address(host)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{host!r} is not an address of this machine: give a numeric one such as "
            f"0.0.0.0 (every interface) or 10.1.2.5"
        ) from None
    return host, port


def _network(text: str) -> str:
    from tm_tui.guard.allow import parse_network

    try:
        parse_network(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "guard",
        help="hold the arm's port and serve it to many clients, checking every move",
        description="Hold the arm's serial port (--port) exclusively and serve the TeachMover "
        "protocol, unchanged, to tm-tui, serial terminals and students' scripts: on a local "
        "pseudo-terminal (--link) and on TCP, RFC 2217 (--listen) or raw (--listen-raw). "
        "Every line is checked as tm-tui checks it: an unsafe move, stored step or program, "
        "or a @RESET away from home is not sent and the client gets status 2. The first "
        "client to move the arm holds it until it disconnects or is idle; others may only "
        "read. Every line is logged with its client and verdict. Prints where clients "
        "connect, one a line; Ctrl-C stops it.",
    )
    p.add_argument(
        "--link",
        metavar="PATH",
        type=arguments.file_name,
        help="serve on a new pseudo-terminal with a symlink PATH (for users of this machine)",
    )
    p.add_argument(
        "--group",
        metavar="NAME",
        help="with --link: the group whose members may open it (mode 0660; default: only you)",
    )
    p.add_argument(
        "--listen",
        metavar="[ADDR:]PORT",
        type=_listen,
        action="append",
        default=[],
        help="serve RFC 2217 (rfc2217://HOST:PORT) on PORT, on 127.0.0.1 unless ADDR is given "
        "(another address needs --allow); repeatable",
    )
    p.add_argument(
        "--listen-raw",
        metavar="[ADDR:]PORT",
        type=_listen,
        action="append",
        default=[],
        help="serve raw TCP (socket://HOST:PORT) the same way; repeatable",
    )
    p.add_argument(
        "--allow",
        metavar="NET",
        type=_network,
        action="append",
        default=[],
        help="client networks that may connect over TCP, like 10.1.2.0/24 (repeatable; "
        "default: this machine only); any other is refused at connect",
    )
    p.add_argument(
        "--idle-release",
        metavar="S",
        type=arguments.positive,
        default=120.0,
        help="a driver that sends nothing for S seconds lets go of the arm (default 120)",
    )
    p.add_argument(
        "--log",
        metavar="FILE",
        type=arguments.file_name,
        default="tm-tui-guard.log",
        help="the lab log: every line, its client and verdict (default tm-tui-guard.log)",
    )
    p.add_argument(
        "--log-bytes",
        metavar="N",
        type=arguments.count,
        default=1_000_000,
        help="start a new log file after N bytes (default 1000000)",
    )
    p.add_argument(
        "--log-keep",
        metavar="N",
        type=arguments.count,
        default=10,
        help="old log files to keep, FILE.1 to FILE.N (default 10)",
    )
    p.add_argument("--quiet", action="store_true", help="do not copy the log to stderr")
    return p


def _restore(previous: dict) -> None:
    for sig, handler in previous.items():
        signal.signal(sig, handler)


def _endpoints(args: argparse.Namespace):
    from tm_tui.guard import Endpoint

    out = [Endpoint(h, p, rfc2217=True) for h, p in args.listen]
    out += [Endpoint(h, p, rfc2217=False) for h, p in args.listen_raw]
    return out


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from tm_tui.core.errors import TmTuiError
    from tm_tui.guard import GuardConfig, start_guard

    if args.port is None:
        return fail_usage("guard needs --port DEVICE: the arm's serial port it is to hold")
    endpoints = _endpoints(args)
    if args.link is None and not endpoints:
        return fail_usage(
            "guard serves nothing: add --link PATH (this machine), --listen [ADDR:]PORT "
            "(RFC 2217) or --listen-raw [ADDR:]PORT (raw TCP)"
        )
    if args.group is not None and args.link is None:
        return fail_usage("--group sets who may open the --link: add --link PATH")
    exposed = [e for e in endpoints if not ipaddress.ip_address(e.host).is_loopback]
    if exposed and not args.allow:
        e = exposed[0]
        return fail_usage(
            f"--listen {e.host}:{e.port} serves the arm beyond this machine: add --allow NET "
            f"for the networks that may connect (like --allow 10.1.2.0/24)"
        )
    if args.group is not None:
        import grp

        try:
            grp.getgrnam(args.group)
        except KeyError:
            return fail_usage(f"--group {args.group}: no such group on this machine")
    profile = load_profile_arg(args)
    baud = line_baud(args, profile)
    config = GuardConfig(
        port=args.port,
        baud=baud,
        link=None if args.link is None else Path(args.link),
        group=args.group,
        endpoints=endpoints,
        allow=args.allow,
        idle_release_s=args.idle_release,
        log_path=Path(args.log),
        log_bytes=args.log_bytes,
        log_keep=args.log_keep,
        echo=not args.quiet,
    )
    stop = threading.Event()
    lost: list[str] = []

    def on_lost(why: str) -> None:
        lost.append(why)
        stop.set()

    # before anything is printed: whoever reads the first line may send SIGTERM at once
    previous = {}
    for name in ("SIGTERM", "SIGHUP"):
        sig = getattr(signal, name, None)
        if sig is not None:
            previous[sig] = signal.signal(sig, lambda *_: stop.set())
    try:
        running = start_guard(config, profile, on_lost=on_lost)
    except FileExistsError as exc:
        _restore(previous)
        return fail_usage(str(exc))
    except (TmTuiError, OSError) as exc:
        _restore(previous)
        print(f"tm-tui guard: {exc}", file=sys.stderr)
        return EXIT_FAILED
    if running.local is not None:
        print(running.local.device, flush=True)
    for url in running.urls:
        print(url, flush=True)
    try:
        stop.wait()  # blocks without polling; Ctrl-C interrupts it
    except KeyboardInterrupt:
        pass
    finally:
        running.close()
        _restore(previous)
    if lost:
        print(f"tm-tui guard: the arm's port went away: {lost[0]}", file=sys.stderr)
        return EXIT_FAILED
    print("guard stopped", file=sys.stderr)
    return EXIT_OK
