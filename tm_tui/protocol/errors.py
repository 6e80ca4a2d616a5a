"""Errors of the protocol layer: what went wrong between tm-tui and an arm, and what to do."""

from __future__ import annotations

from tm_tui.core.errors import TmTuiError


def quote(data: bytes | str) -> str:
    """Bytes as a person can read them in a message: b'1\\r2,3\\r' (CR and LF made visible)."""
    if isinstance(data, str):
        data = data.encode("latin-1", "replace")
    return repr(bytes(data))


class ProtocolError(TmTuiError):
    """Bytes that do not follow the TeachMover protocol (a reply the arm would never send)."""

    def __init__(self, message: str, data: bytes | str = b""):
        self.data = data if isinstance(data, bytes) else data.encode("latin-1", "replace")
        super().__init__(message)


class CommandError(TmTuiError, ValueError):
    """A command that cannot be encoded (a decimal where the arm needs an integer, a count
    beyond 16 bits, a bad symbol). Nothing was sent."""


class LinkError(TmTuiError):
    """The serial link failed: it could not be opened, or it stopped working."""

    def __init__(self, message: str, port: str = ""):
        self.port = port
        super().__init__(message)


class PortBusyError(LinkError):
    """Another program holds the port (tm-tui opens ports exclusively: never two writers)."""

    def __init__(self, port: str, detail: str = ""):
        msg = (
            f"port busy: {port} is held by another program (another tm-tui, picocom, miniterm, "
            f"a serial monitor ...); close it there and try again"
        )
        if detail:
            msg += f" ({detail})"
        super().__init__(msg, port)


class PortNotFoundError(LinkError):
    """No such port, device or listening socket."""


class LinkTimeoutError(LinkError):
    """The arm did not answer in time. Carries the timeout and the bytes received so far."""

    def __init__(self, message: str, port: str = "", *, timeout: float, received: bytes = b""):
        self.timeout = timeout
        self.received = received
        super().__init__(message, port)


class LinkDisconnectedError(LinkError):
    """The port went away (cable or USB adapter unplugged, arm switched off, link closed)."""


class ArmStatusError(TmTuiError):
    """The arm answered with a status other than the one meaning "done" (``1``).

    ``status`` is the digit the arm sent; ``command`` the line that got it.
    """

    def __init__(self, status: int, command: str, message: str | None = None):
        self.status = status
        self.command = command
        if message is None:
            message = f"{command!r} was not carried out: the arm answered status {status}"
            if status == 0:
                message += " (stopped from the teach pendant)"
            elif status == 2:
                message += (
                    " (it could not parse the command, it was stopped, or its teach pendant "
                    "is moving the arm)"
                )
        super().__init__(message)


class ProgramMemoryError(TmTuiError):
    """A program that does not fit the arm's memory, or an empty memory where one is needed."""
