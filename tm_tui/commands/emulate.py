"""``tm-tui emulate``: run a virtual TeachMover on a new pseudo-terminal (or a TCP port).

The first line of stdout is the device path (or ``socket://`` URL) to open; any serial terminal
or program can drive it, tm-tui included (``tm-tui --port PATH``). Ctrl-C stops it cleanly.

Its teach pendant answers single keys typed in the terminal it runs in (listed when it starts;
``emulator/pendant_keys.py``) and, with ``--control PATH``, one command a line on a Unix socket
(``emulator/control.py``), for scripts.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import select
import signal
import sys
import threading
import time

from tm_tui.commands import arguments
from tm_tui.commands.common import fail_usage, line_baud, load_profile_arg
from tm_tui.exit_codes import EXIT_FAILED, EXIT_OK

ORDER = 40
GLOBAL_OPTIONS = {"profile": None, "baud": "baud rate for --line-rate (default: the profile's)"}


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "emulate",
        help="run a virtual TeachMover on a pseudo-terminal (prints its device path)",
        description="Run a virtual TeachMover that answers the arm's serial protocol on a new "
        "pseudo-terminal. The first line printed is the device to open (with picocom, "
        "pyserial's miniterm, tm-tui --port, or your own program). Ctrl-C stops it.",
    )
    p.add_argument(
        "--link",
        metavar="PATH",
        type=arguments.file_name,
        help="also make a symlink PATH to the device",
    )
    p.add_argument(
        "--tcp",
        metavar="PORT",
        type=arguments.tcp_port,
        help="listen on 127.0.0.1:PORT instead of a pty (open socket://127.0.0.1:PORT)",
    )
    p.add_argument(
        "--speedup",
        metavar="N",
        type=arguments.positive,
        default=1.0,
        help="move N times faster than the real arm (demos, tests)",
    )
    p.add_argument(
        "--line-rate",
        action="store_true",
        help="pace input and output at the baud rate, as a real serial line would",
    )
    p.add_argument(
        "--object-width",
        metavar="MM",
        type=arguments.positive,
        help="an object of this width between the fingers (@CLOSE grips it)",
    )
    p.add_argument(
        "--control",
        metavar="PATH",
        type=arguments.file_name,
        help="also take the pendant's keys as lines on a Unix socket PATH (clear, zero, run, "
        "stop, jog J N, status), one reply line each",
    )
    p.add_argument("--quiet", action="store_true", help="do not log commands to stderr")
    return p


def run(args: argparse.Namespace) -> int:
    from tm_tui.emulator import start_virtual_arm

    profile = load_profile_arg(args)
    baud = line_baud(args, profile)
    if args.tcp is not None and args.link is not None:
        return fail_usage("--link makes a symlink to a pty; it cannot be used with --tcp")

    def log_event(kind: str, data: bytes) -> None:
        stamp = time.strftime("%H:%M:%S") + f".{int(time.time() * 1000) % 1000:03d}"
        arrow = {"rx": "<-", "tx": "->"}.get(kind, "--")
        text = repr(data)[2:-1] if kind != "note" else data.decode("utf-8", "replace")
        print(f"{stamp} {arrow} {text}", file=sys.stderr, flush=True)

    try:
        server = start_virtual_arm(
            profile,
            speedup=args.speedup,
            line_rate=args.line_rate,
            baud=baud,
            link=args.link,
            tcp_port=args.tcp,
            object_width_mm=args.object_width,
            on_event=None if args.quiet else log_event,
        )
    except FileExistsError as exc:
        return fail_usage(str(exc))
    except OSError as exc:
        print(f"tm-tui: cannot start the virtual arm: {exc}", file=sys.stderr)
        return EXIT_FAILED
    # from here on Ctrl-C, SIGTERM and SIGHUP at any moment (even while the banner is
    # printed, before the key loop has started) stop the arm cleanly: the control socket
    # removed, exit 0. They set an event and wake the key loop rather than raise
    # KeyboardInterrupt wherever the main thread happens to be.
    stopper = _Stopper()
    control = None
    try:
        stopper.install()
        control = _open_control(args, server, log_event)
        _banner(args, server, profile, baud, control)
        _serve_keys(server.arm.pendant, stopper.event, stopper.wake, _key_list())
    except KeyboardInterrupt:  # a Ctrl-C before the handlers were in
        pass
    finally:
        stopper.restore()
        if control is not None:
            control.close()
        server.close()
        stopper.close()
    print("virtual arm stopped", file=sys.stderr)
    return EXIT_OK


class _Stopper:
    """The signals that stop ``tm-tui emulate``, turned into an event and a wake-up pipe."""

    SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")

    def __init__(self) -> None:
        self.event = threading.Event()
        self.wake, self._wake_w = os.pipe()
        self._previous: dict[int, object] = {}

    def _on_signal(self, *_: object) -> None:
        self.event.set()
        with contextlib.suppress(OSError):
            os.write(self._wake_w, b"x")

    def install(self) -> None:
        for name in self.SIGNALS:
            sig = getattr(signal, name, None)
            if sig is not None:
                self._previous[sig] = signal.signal(sig, self._on_signal)

    def restore(self) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()

    def close(self) -> None:
        for fd in (self.wake, self._wake_w):
            os.close(fd)


def _key_list() -> str:
    from tm_tui.emulator.pendant_keys import key_list

    return key_list()


def _open_control(args, server, log_event):
    """The ``--control`` socket (None without the option); a path it cannot use is a usage
    error."""
    from tm_tui.emulator.control import ControlPathError, PendantControl

    if args.control is None:
        return None
    try:
        return PendantControl(
            args.control,
            server.arm.pendant,
            on_command=None if args.quiet else lambda c, r: log_event("note", _said(c, r)),
        )
    except ControlPathError as exc:
        fail_usage(str(exc))


def _banner(args, server, profile, baud, control) -> None:
    print(server.port, flush=True)
    where = f" (also {args.link})" if args.link else ""
    print(
        f"virtual {profile.name} on {server.port}{where}: {baud} baud 8N1, command symbol "
        f"{server.arm.symbol!r}, memory {profile.program_steps} steps, speedup {args.speedup:g}"
        f"{', line rate' if args.line_rate else ''}. Ctrl-C stops it.",
        file=sys.stderr,
        flush=True,
    )
    if control is not None:
        print(f"pendant control socket: {control.path}", file=sys.stderr, flush=True)


def _serve_keys(pendant, stop: threading.Event, wake: int, keys: str) -> None:
    """Until ``stop`` (or Ctrl-C): the pendant's keys from this terminal, each outcome on
    stderr. Blocks without polling; with no terminal to read, it only waits."""
    from tm_tui.emulator.pendant_keys import PendantPad, terminal_keys, typed_keys

    try:
        fd = sys.stdin.fileno()
    except (AttributeError, ValueError, OSError):  # stdin closed or not a file
        fd = -1
    with terminal_keys(fd) as reading:
        if not reading:
            note = "no pendant keys here (stdin is not this process's terminal): use --control"
            print(note, file=sys.stderr, flush=True)
            while not stop.is_set():
                select.select([wake], [], [])
            return
        print(f"{keys}. Ctrl-C stops it.", file=sys.stderr, flush=True)
        pad = PendantPad(pendant)
        while not stop.is_set():
            ready, _, _ = select.select([fd, wake], [], [])
            if fd not in ready:
                continue
            data = os.read(fd, 64)
            if not data:
                return  # the terminal went away
            for char in typed_keys(data.decode("latin-1")):
                said = pad.press(char)
                if said is not None:
                    print(f"pendant: {said}", file=sys.stderr, flush=True)


def _said(command: str, reply: str) -> bytes:
    return f"control: {command} -> {reply}".encode()
