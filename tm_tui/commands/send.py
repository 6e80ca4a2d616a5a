"""``tm-tui send FILE --port P``: run a waypoint program on the arm, or store it in its memory.

Online: the arm goes home, then to each waypoint in turn, one @STEP each (a line move one per
piece, reply-paced), every move checked (from where the arm actually stands) before the first
byte is sent. Offline (``--offline``): one @QWRITE per stored step (a line move's pieces are
steps too), then @QDUMP to verify; ``--run`` then plays it with @RUN. Progress goes to
stderr. Ctrl-C stops an online run after the move under way: nothing further is sent (a second
Ctrl-C stops waiting for the arm).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time

from tm_tui.commands.common import fail_usage, line_baud
from tm_tui.commands.program_io import add_file_argument, load_checked, refuse_unsafe, warn
from tm_tui.exit_codes import EXIT_FAILED, EXIT_OK, EXIT_STOPPED

ORDER = 36
GLOBAL_OPTIONS = {
    "profile": None,
    "port": "serial port or pyserial URL of the arm (e.g. /dev/ttyUSB0; the virtual arm's pty)",
    "baud": None,
}


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "send",
        help="run a waypoint program on the arm, or store it in the arm's memory",
        description="Run a waypoint program on the arm at --port: home first, then each "
        "waypoint (every move is checked before anything is sent). With --offline, store it "
        "in the arm's memory (press MODE+CLEAR on the pendant first) and read it back to "
        "verify; --run then plays it. Progress on stderr. Exit code 1 when the arm or the "
        "safety check refuses, 2 for a bad file or arguments, 130 when stopped with Ctrl-C.",
    )
    add_file_argument(p)
    p.add_argument("--offline", action="store_true", help="store the program in the arm's memory")
    p.add_argument("--run", action="store_true", help="with --offline: then play it (@RUN)")
    p.add_argument("--no-verify", action="store_true", help="with --offline: skip the read-back")
    return p


class ProgressBar:
    """Progress on stderr: a redrawn bar on a terminal, one line per step in a log."""

    def __init__(self, what: str, labels: list[str], seconds: list[float] | None = None):
        self.what = what
        self.labels = labels
        self.seconds = seconds
        self.tty = sys.stderr.isatty()
        self.t0 = time.monotonic()

    def __call__(self, done: int, total: int) -> None:
        label = self.labels[done - 1] if 0 < done <= len(self.labels) else ""
        eta = ""
        if self.seconds is not None and done < total:
            from tm_tui.core.plan import format_seconds

            eta = f", about {format_seconds(sum(self.seconds[done:]))} to go"
        if self.tty:
            width = 24
            fill = round(width * done / max(total, 1))
            bar = "#" * fill + "." * (width - fill)
            text = f"\r{self.what} [{bar}] {done}/{total} {label}{eta}"
            sys.stderr.write(text[:100].ljust(80) + ("\n" if done == total else ""))
        else:
            sys.stderr.write(f"{self.what}: {done}/{total} {label}{eta}\n")
        sys.stderr.flush()

    def end_line(self) -> None:
        if self.tty:
            sys.stderr.write("\n")


def _labels(program, rows) -> list[str]:
    """One label per executed step: "waypoint 3 (note)", a line's pieces "..., piece 2 of 5"."""
    out = []
    for row in rows:
        note = program.waypoints[row.index].note
        label = f"waypoint {row.number}" + (f" ({note})" if note else "")
        out.append(label + (f", line piece {row.piece} of {row.pieces}" if row.pieces > 1 else ""))
    return out


def _explain(exc: BaseException) -> str:
    return " ".join([str(exc), *getattr(exc, "__notes__", [])])


def run(args: argparse.Namespace) -> int:
    from tm_tui.core.errors import TmTuiError
    from tm_tui.core.line_move import executed_steps
    from tm_tui.core.plan import plan_moves
    from tm_tui.core.program import ProgramTooLongError, check_fits_memory
    from tm_tui.protocol.guard_status import explain_refusal
    from tm_tui.protocol.link import Link
    from tm_tui.protocol.operations import ArmOperations

    port = args.port
    if port is None:
        return fail_usage(
            "send needs --port DEVICE (the arm's serial port); to try it without an arm, "
            "start `tm-tui emulate` and give the device it prints"
        )
    if args.run and not args.offline:
        return fail_usage("--run plays a program stored in the arm's memory: add --offline")
    if args.no_verify and not args.offline:
        return fail_usage("--no-verify is for --offline downloads")
    checked = load_checked(args)
    profile, program = checked.profile, checked.program
    baud = line_baud(args, profile)  # before any check that could take a while
    if not checked.ok:
        refuse_unsafe(checked, "send it")
        return EXIT_FAILED
    if args.offline:
        try:
            check_fits_memory(profile, program)
        except ProgramTooLongError as exc:
            warn(f"cannot download {args.file}: {exc}; nothing was sent")
            return EXIT_FAILED
    # every speed resolved here, so the arm gets exactly what the program says; a line move is
    # its pieces, each a joint move at the speed setting its tip speed needs
    rows = executed_steps(profile, program)
    try:
        link = Link.open(port, baud)
    except TmTuiError as exc:
        warn(str(exc))
        return EXIT_FAILED
    with link:
        # the default check is core.safety.check_move for this profile, on every move
        ops = ArmOperations(link, profile, on_warning=warn)
        try:
            if args.offline:
                return _download(ops, program, rows, args)
            moves = plan_moves(profile, program)
            return _online(ops, program, rows, [m.seconds for m in moves])
        except TmTuiError as exc:
            explain_refusal(link, exc, ops.symbol)  # a guard's reason, when a guard refused it
            warn(_explain(exc))
            return EXIT_FAILED


def _online(ops, program, rows, seconds) -> int:
    cancel = threading.Event()
    labels = _labels(program, rows)
    bar = ProgressBar("send", labels, seconds)

    def stop(signum, frame) -> None:
        if cancel.is_set():  # a second Ctrl-C: stop waiting for the arm
            raise KeyboardInterrupt
        cancel.set()
        warn("stopping after the move under way (Ctrl-C again to stop waiting for the arm)")

    previous = signal.signal(signal.SIGINT, stop)
    try:
        # waypoint 1 is home, which run_sequence goes to first (at waypoint 1's speed)
        result = ops.run_sequence(rows[1:], speed=rows[0].speed, progress=bar, cancel=cancel)
    finally:
        signal.signal(signal.SIGINT, previous)
    if result.cancelled:
        bar.end_line()
        warn(
            f"stopped after {result.moves_done} of {result.moves_total} moves; nothing further "
            f"was sent. The arm stands at {labels[max(result.moves_done, 1) - 1]}."
        )
        return EXIT_STOPPED
    after = ops.read_position()
    if after.steps != result.position.steps:
        warn(
            f"the arm's counters read {list(after.steps)}, planned {list(result.position.steps)}: "
            "was a move stopped from the pendant?"
        )
        return EXIT_FAILED
    print(
        f"done: {result.moves_total} moves; the arm is at waypoint {len(program.waypoints)}, "
        f"counters {','.join(map(str, after.steps))}",
        file=sys.stderr,
    )
    return EXIT_OK


def _download(ops, program, rows, args) -> int:
    labels = _labels(program, rows)
    bar = ProgressBar("download", [f"step {i + 1} ({lb})" for i, lb in enumerate(labels)])
    report = ops.download(rows, progress=bar, verify=not args.no_verify)
    if not report.ok:
        warn("the arm's memory does not hold what was written:")
        for line in report.differences:
            print(f"  {line}", file=sys.stderr)
        return EXIT_FAILED
    how = "written" if args.no_verify else "written and read back"
    print(
        f"stored: {len(report.written)} steps {how} in {report.seconds:.1f} s "
        f"(the wire alone takes {report.wire_seconds:.1f} s at {report.baud} baud)",
        file=sys.stderr,
    )
    if not args.run:
        print("press MODE+RUN on the pendant to play it (it loops until STOP)", file=sys.stderr)
        return EXIT_OK
    print("running the stored program (@RUN) ...", file=sys.stderr)
    end = ops.run_stored()
    print(
        f"done: the arm is at step {len(rows)}, counters {','.join(map(str, end.steps))}",
        file=sys.stderr,
    )
    return EXIT_OK
