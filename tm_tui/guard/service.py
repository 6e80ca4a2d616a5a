"""The guard itself: every line from every client goes through ``Guard.handle_line``.

A line is answered by the guard (``@GUARD``, a line the arm cannot read, a refused move: status
``2``, as the arm answers a line it will not carry out) or carried out on the arm (``GuardedArm``)
and answered with the arm's own reply. Moves need the driver's hold (``DriverHold``); @READ and
@QDUMP do not. Every line, with its verdict, goes to the lab log.
"""

from __future__ import annotations

import threading

from tm_tui.guard.arm import ArmLost, GuardedArm, Refused
from tm_tui.guard.hold import DriverHold
from tm_tui.guard.lablog import LabLog
from tm_tui.protocol import commands as cmd
from tm_tui.protocol.decode import parse_host_line
from tm_tui.protocol.errors import CommandError
from tm_tui.protocol.guard_status import GuardStatus, is_guard_query

REFUSED = b"2\r"  # the arm's own "not carried out"
READ_ONLY = (cmd.READ, cmd.QDUMP)


class Guard:
    """Checks and forwards client lines to one arm. Thread-safe: one thread per client."""

    def __init__(self, arm: GuardedArm, hold: DriverHold, log: LabLog):
        self.arm = arm
        self.hold = hold
        self.log = log
        self._arm_lock = threading.Lock()  # the hold check and the command, as one step
        self._refusals: dict[str, str] = {}
        self.lost: str | None = None  # why the arm's port went away
        self.on_lost = None  # called once (from a client thread) when it does

    # --- clients ---------------------------------------------------------------------------

    def client_joined(self, client: str) -> None:
        self.log.event(client, "connected")

    def client_left(self, client: str) -> None:
        held = self.hold.release(client)
        self._refusals.pop(client, None)
        self.log.event(client, "disconnected" + ("; the arm is free" if held else ""))

    def status_for(self, client: str) -> GuardStatus:
        h = self.hold.holder()
        return GuardStatus(
            you=client,
            holder=None if h is None else h.client,
            since=None if h is None else h.since_text,
            idle_release_s=self.hold.idle_release_s,
            refused=self._refusals.get(client),
        )

    # --- one line --------------------------------------------------------------------------

    def handle_line(self, client: str, raw: bytes) -> bytes:
        """The reply for ``client``'s line ``raw`` (with or without its CR); b"" for none."""
        text = bytes(raw).decode("latin-1")
        body = text.strip(" \t\r\n")
        self.hold.touch(client)
        if not body:
            self.log.line(client, raw, None, "ignored: an empty line (so does the arm)", b"")
            return b""
        if is_guard_query(body, self.arm.symbol):
            reply = self.status_for(client).reply()
            self.log.line(client, raw, None, "answered by the guard: its status", reply)
            return reply
        if self.lost is not None:
            return self._refuse(client, raw, f"the guard lost the arm's port: {self.lost}")
        try:
            c = parse_host_line(body, self.arm.symbol)
        except CommandError as exc:
            return self._refuse(client, raw, f"not a command the arm can read: {exc}")
        if c.symbol != self.arm.symbol:
            return self._refuse(
                client,
                raw,
                f"the guarded arm answers {self.arm.symbol!r}, not {c.symbol!r}: the guard "
                f"does not pass lines on to other arms of a daisy chain",
            )
        if c.word in READ_ONLY:
            with self._arm_lock:
                outcome = self._execute(client, raw, c)
        else:
            blocked = self._blocked(client)
            if blocked:
                return self._refuse(client, raw, blocked)
            with self._arm_lock:
                blocked = self._blocked(client)  # another took it while this one waited
                if blocked:
                    return self._refuse(client, raw, blocked)
                try:
                    outcome = self._execute(client, raw, c)
                except Refused as exc:
                    return self._refuse(client, raw, str(exc))
                if outcome is not None:
                    self.hold.take(client)
                    self._refusals.pop(client, None)
        self.hold.touch(client)  # a long move is not idleness
        if outcome is None:
            return b""
        self.log.line(client, raw, outcome.sent, outcome.verdict, outcome.reply)
        return outcome.reply

    def _execute(self, client: str, raw: bytes, c):
        try:
            return self.arm.execute(c)
        except ArmLost as exc:
            first = self.lost is None
            self.lost = str(exc)
            self.log.line(client, raw, c.text, f"the arm's port went away: {exc}", b"")
            if first and self.on_lost is not None:
                self.on_lost(str(exc))
            return None

    def _blocked(self, client: str) -> str | None:
        h = self.hold.blocker(client)
        if h is None:
            return None
        return (
            f"the arm is held by {h.client} since {h.since_text}: other clients can read "
            f"(@READ, @QDUMP) but not move it until that client disconnects or sends nothing "
            f"for {self.hold.idle_release_s:g} s"
        )

    def _refuse(self, client: str, raw: bytes, reason: str) -> bytes:
        self._refusals[client] = reason
        self.log.line(client, raw, None, f"refused: {reason}", REFUSED)
        return REFUSED
