"""The one line a ``tm-tui guard`` adds to the arm's protocol: ``@GUARD``, a status query.

The TeachMover has no such command (it answers ``2`` and does nothing), so the arm's protocol
stays unchanged for every other client; a guard answers it itself, without touching the arm:
a ``1`` status line, then one line of JSON (no CR inside: JSON escapes control characters)::

    @GUARD\\r  ->  1\\r{"guard": 1, "you": "127.0.0.1:53211", "holder": "alice (local link)",
                   "since": "14:02:11", "idle_release_s": 120, "refused": "..."}\\r

``holder`` is who drives the arm now (None: nobody), ``since`` when they took it (local time,
as the guard's log writes it), ``refused`` why the asking client's last move was refused (None
when it was not). tm-tui asks after it connects and after a move comes back refused.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass

from tm_tui.protocol.commands import CR
from tm_tui.protocol.errors import ProtocolError, quote

GUARD_WORD = "GUARD"
FORMAT = 1
REPLY_BYTES = 2 + 400  # the status line and a generous JSON line, for a timeout


def encode_guard_query(symbol: str = "@") -> bytes:
    return f"{symbol}{GUARD_WORD}".encode("ascii") + CR


def is_guard_query(text: str, symbol: str = "@") -> bool:
    """Whether a client's line (without CR) is ``@GUARD`` (any case, spaces around)."""
    body = text.strip(" \t\r\n")
    return body.startswith(symbol) and body[len(symbol) :].strip().upper() == GUARD_WORD


@dataclass(frozen=True)
class GuardStatus:
    """What a guard says about the arm, for the client that asked."""

    you: str
    holder: str | None = None
    since: str | None = None
    idle_release_s: float | None = None
    refused: str | None = None
    guard: int = FORMAT

    @property
    def you_hold(self) -> bool:
        return self.holder is not None and self.holder == self.you

    def reply(self) -> bytes:
        """The guard's answer to ``@GUARD``: status ``1`` and the JSON line."""
        text = json.dumps(asdict(self), ensure_ascii=True, separators=(",", ":"))
        return b"1" + CR + text.encode("ascii") + CR

    @classmethod
    def parse(cls, line: str | bytes) -> GuardStatus:
        """The JSON line of a guard's reply; ``ProtocolError`` if it is not one."""
        raw = line.encode("latin-1") if isinstance(line, str) else bytes(line)
        try:
            data = json.loads(raw.decode("ascii"))
            if not isinstance(data, dict) or data.get("guard") != FORMAT:
                raise ValueError("not a guard status")
            return cls(
                you=str(data["you"]),
                holder=None if data.get("holder") is None else str(data["holder"]),
                since=None if data.get("since") is None else str(data["since"]),
                idle_release_s=data.get("idle_release_s"),
                refused=None if data.get("refused") is None else str(data["refused"]),
            )
        except (ValueError, KeyError, UnicodeDecodeError):
            raise ProtocolError(f"not a guard's status line: {quote(raw)}", raw) from None

    def summary(self) -> str:
        """In a few words, for a header: ``guarded, free``, ``guarded, held by you`` or ``held
        by alice (local link) since 14:02`` (who matters more than the second)."""
        if self.holder is None:
            return "guarded, free"
        if self.you_hold:
            return "guarded, held by you"
        since = f" since {self.since[:5]}" if self.since else ""
        return f"held by {self.holder}{since}"


def ask_guard(link, symbol: str = "@") -> GuardStatus | None:
    """Ask the port whether a guard stands before the arm: its status, or None (a plain arm
    answers ``2`` to ``@GUARD`` and does nothing; one that stays silent is no guard either).

    The read ends on a short silence after the status line, so a plain arm's single ``2``
    line costs no timeout."""
    from tm_tui.protocol.errors import LinkTimeoutError

    line = encode_guard_query(symbol)
    quiet = 0.05 + 4 * link.wire_seconds(1)
    try:
        lines = link.transact(
            line,
            expect_lines=1,
            timeout=0.5 + link.wire_seconds(len(line) + REPLY_BYTES),
            ok=None,
            then_quiet=quiet,
        )
    except LinkTimeoutError:
        return None
    if len(lines) < 2 or lines[0] != "1":
        return None
    try:
        return GuardStatus.parse(lines[1])
    except ProtocolError:
        return None


def explain_refusal(link, exc: BaseException, symbol: str = "@") -> GuardStatus | None:
    """When ``exc`` is a status ``2`` that a guard gave (it refused the line), ask the guard why
    and add that to ``exc`` as a note (``the guard refused it: ...``); its status, or None when
    no guard refused it (a plain arm's ``2``, or another error)."""
    from tm_tui.protocol.errors import ArmStatusError, TmTuiError

    if not isinstance(exc, ArmStatusError) or exc.status != 2:
        return None
    try:
        status = ask_guard(link, symbol)
    except TmTuiError:  # the link failed too: the first error is the one to show
        return None
    if status is None:
        return None
    exc.add_note(f"the guard refused it: {status.refused or 'it did not say why'}")
    return status
