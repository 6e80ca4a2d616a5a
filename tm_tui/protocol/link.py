"""The serial link to one arm: a pyserial port or URL, opened exclusively, one command at a time.

``Link.open("/dev/ttyUSB0")`` (or ``COM3``, a pty path, ``socket://127.0.0.1:PORT``, ``loop://``)
opens at 9600 8N1 with DTR and RTS low and no flow control, like the report's MATLAB code. On
POSIX the port is locked two ways: pyserial's ``flock`` (what other tm-tuis and picocom check)
and the tty's TIOCEXCL flag (refuses any other open, even ``echo > /dev/ttyUSB0``), so there are
never two writers. A second open gets ``PortBusyError`` naming the port.

``transact`` sends one line and reads its reply in the calling thread, under a lock: a second
caller waits until the first reply is in. The timeout is the caller's (operations derive it from
the speed model). A timeout, a disconnect or a status other than the accepted ones raises a typed
error. Every byte sent and received goes to the listeners (the serial console logs them).
"""

from __future__ import annotations

import contextlib
import errno
import logging
import sys
import threading
import time
from collections.abc import Callable, Collection
from dataclasses import dataclass

from tm_tui.protocol.commands import parse_line, parse_status, split_lines
from tm_tui.protocol.errors import (
    ArmStatusError,
    LinkDisconnectedError,
    LinkError,
    LinkTimeoutError,
    PortBusyError,
    PortNotFoundError,
    quote,
)
from tm_tui.protocol.port_url import host_port, is_network_url, url_scheme

log = logging.getLogger(__name__)

Listener = Callable[[str, bytes, float], None]
"""``listener(direction, data, timestamp)``: direction ``"tx"`` or ``"rx"``, the raw bytes, and
the wall-clock time (``time.time()``) they were written or read. Called from the thread doing the
transaction; keep it quick (append to a queue), and never call the link from inside it."""

BITS_PER_CHAR = 10  # 8N1: start bit, 8 data bits, stop bit
PARITIES = {"N": "none", "E": "even", "O": "odd", "M": "mark", "S": "space"}


@dataclass(frozen=True)
class LineSettings:
    """Baud rate and character framing. The TeachMover uses 9600 8N1 (its baud switch can
    select 110 to 9600: ``core.baud``); other framings are for arms set up differently."""

    baud: int = 9600
    bytesize: int = 8
    parity: str = "N"
    stopbits: float = 1

    def __post_init__(self) -> None:
        if not isinstance(self.baud, int) or self.baud <= 0:
            raise ValueError(f"the baud rate must be a positive whole number, got {self.baud!r}")
        if self.bytesize not in (5, 6, 7, 8):
            raise ValueError(f"data bits must be 5, 6, 7 or 8, got {self.bytesize!r}")
        if self.parity not in PARITIES:
            raise ValueError(f"parity must be one of {', '.join(PARITIES)}, got {self.parity!r}")
        if self.stopbits not in (1, 1.5, 2):
            raise ValueError(f"stop bits must be 1, 1.5 or 2, got {self.stopbits!r}")

    @property
    def framing(self) -> str:
        """Like ``8N1``."""
        return f"{self.bytesize}{self.parity}{self.stopbits:g}"

    @property
    def label(self) -> str:
        """Like ``9600 8N1``."""
        return f"{self.baud} {self.framing}"

    @property
    def bits_per_char(self) -> float:
        """Start bit, data bits, parity bit, stop bits."""
        return 1 + self.bytesize + (self.parity != "N") + self.stopbits


_MISSING_ERRNOS = {errno.ENOENT, errno.ENODEV, errno.ENXIO, errno.EIO}


def _open_error(url: str, exc: BaseException) -> LinkError:
    """A pyserial open failure as the typed error a student can act on."""
    text = str(exc)
    code = getattr(exc, "errno", None)
    cause = exc.__cause__ or exc.__context__
    if isinstance(cause, OSError) and code is None:
        code = cause.errno
    if "exclusively lock" in text or code in (errno.EBUSY, errno.EAGAIN, errno.EWOULDBLOCK):
        return PortBusyError(url)
    if "Access is denied" in text:  # Windows: COM ports are exclusive, a second open is denied
        return PortBusyError(url)
    if code == errno.EACCES or isinstance(cause, PermissionError):
        return LinkError(
            f"no permission to open {url}: on Linux add yourself to the 'dialout' group "
            f"(sudo usermod -aG dialout $USER, then log in again)",
            url,
        )
    if is_network_url(url):
        return _network_open_error(url, text, cause)
    if isinstance(cause, ConnectionRefusedError) or "refused" in text:
        return PortNotFoundError(
            f"nothing accepted a connection at {url}: is `tm-tui emulate --tcp PORT` running "
            f"there, and is no other program already connected to it?",
            url,
        )
    if code in _MISSING_ERRNOS or "FileNotFoundError" in text or "No such file" in text:
        return PortNotFoundError(
            f"no serial port {url}: check the cable or USB adapter is plugged in; ports on this "
            f"machine: {', '.join(list_ports()) or 'none found'}",
            url,
        )
    return LinkError(f"could not open {url}: {text}", url)


def _network_open_error(url: str, text: str, cause: BaseException | None) -> LinkError:
    """A ``socket://`` or ``rfc2217://`` URL that would not open, in words."""
    where = host_port(url)
    rfc2217 = url_scheme(url) == "rfc2217"
    if isinstance(cause, ConnectionRefusedError) or "refused" in text:
        server = (
            "an RFC 2217 server (ser2net, a device server, tm-tui guard)"
            if rfc2217
            else ("a raw TCP serial server (ser2net, tm-tui guard, tm-tui emulate --tcp)")
        )
        return PortNotFoundError(
            f"nothing accepted a connection at {where} ({url}): is {server} running there, "
            f"on that port? Another client may also be holding it.",
            url,
        )
    if "closed the connection as it opened" in text:
        return LinkError(
            f"the server at {where} closed the connection as soon as it opened: a tm-tui guard "
            f"does so to a machine not on its --allow list, a device server when another "
            f"client holds the port",
            url,
        )
    if "does not seem to support RFC2217" in text:
        return LinkError(
            f"the server at {where} does not speak RFC 2217 (it did not answer the telnet "
            f"negotiation): if it is a raw TCP port (ser2net's raw mode, tm-tui emulate --tcp, "
            f"tm-tui guard --listen), open socket://{where} instead",
            url,
        )
    if "does not accept parameter change" in text or "rejected value" in text:
        return LinkError(
            f"the RFC 2217 server at {where} would not set the line to the baud rate and "
            f"framing asked for: check --baud against the server's set-up",
            url,
        )
    if "Name or service not known" in text or "nodename nor servname" in text:
        return PortNotFoundError(
            f"no host {where.rsplit(':', 1)[0]!r} ({url}): check the name, or use its address",
            url,
        )
    if "timed out" in text:
        return PortNotFoundError(
            f"no answer from {where} ({url}): is the address right, and does a firewall let "
            f"this machine through?",
            url,
        )
    if "expected a string in the form" in text or "invalid" in text.lower():
        return LinkError(
            f"cannot use {url!r} as a network port: write it as {url_scheme(url)}://HOST:PORT",
            url,
        )
    return LinkError(f"could not open {url}: {text}", url)


def list_ports() -> list[str]:
    """Serial ports pyserial can see (device names), for error messages and pickers."""
    try:
        from serial.tools import list_ports as lp

        return sorted(p.device for p in lp.comports())
    except Exception:  # listing is a courtesy; never fail an error message over it
        return []


class Link:
    """One open serial port to one arm. Create with ``Link.open``."""

    def __init__(
        self,
        ser,
        url: str,
        baud: int,
        listeners: Collection[Listener] = (),
        line: LineSettings | None = None,
    ):
        self._ser = ser
        self.url = url
        self.baud = baud
        self.line = line or LineSettings(int(baud))
        self._lock = threading.Lock()  # one command in flight
        self._listeners_lock = threading.Lock()
        self._listeners: tuple[Listener, ...] = tuple(listeners)
        self._closing = False
        self._rest = b""  # bytes after the last complete reply line (stale for the next command)
        self._excl_fd: int | None = None
        self.bytes_sent = 0
        self.bytes_received = 0
        self.stale_bytes = 0

    # --- opening and closing ---------------------------------------------------------------

    @classmethod
    def open(
        cls,
        url: str,
        baud: int = 9600,
        *,
        exclusive: bool = True,
        listener: Listener | None = None,
        bytesize: int = 8,
        parity: str = "N",
        stopbits: float = 1,
    ) -> Link:
        """Open ``url`` at ``baud`` 8N1 (or the framing given), DTR and RTS low, exclusively
        unless told otherwise.

        Raises ``PortBusyError`` (another program holds it), ``PortNotFoundError``, or
        ``LinkError`` (permission, bad URL, bad settings) with what to do about it.
        """
        import serial

        from tm_tui.protocol.network_port import port_for_url
        from tm_tui.protocol.port_url import supports_write_timeout

        url = str(url)
        try:
            line = LineSettings(int(baud), bytesize, parity, stopbits)
        except ValueError as exc:
            raise LinkError(f"cannot open {url} with these settings: {exc}", url) from None
        try:
            ser = port_for_url(
                url,
                baudrate=line.baud,
                bytesize=line.bytesize,
                parity=line.parity,
                stopbits=line.stopbits,
                xonxoff=False,
                rtscts=False,
                dsrdtr=False,
                exclusive=exclusive if _is_posix_device(url) else None,
            )
        except ValueError as exc:  # unknown URL scheme, bad baud
            raise LinkError(f"cannot use {url!r} as a serial port: {exc}", url) from None
        # The report's MATLAB code opens with DTR and RTS off; set them before opening so the
        # lines never rise (pyserial applies them during open).
        ser.dtr = False
        ser.rts = False
        if supports_write_timeout(url):
            ser.write_timeout = 5.0
        try:
            ser.open()
        except (serial.SerialException, OSError, ValueError) as exc:
            # ValueError: an RFC 2217 server that rejects the baud rate or framing asked for
            raise _open_error(url, exc) from None
        link = cls(ser, url, line.baud, [listener] if listener else [], line)
        if exclusive:
            try:
                link._lock_tty()
            except LinkError:
                ser.close()
                raise
        with contextlib.suppress(Exception):
            ser.reset_input_buffer()  # bytes left from before we opened are not ours
        return link

    def _lock_tty(self) -> None:
        """TIOCEXCL: the kernel refuses any further open of this tty (except by root)."""
        fd = getattr(self._ser, "fd", None)
        if fd is None or sys.platform == "win32":
            return
        import fcntl
        import termios

        if not hasattr(termios, "TIOCEXCL"):
            return
        try:
            fcntl.ioctl(fd, termios.TIOCEXCL)
            self._excl_fd = fd
        except OSError as exc:
            if exc.errno not in (errno.ENOTTY, errno.EINVAL):
                raise LinkError(f"could not lock {self.url}: {exc}", self.url) from None

    def _unlock_tty(self) -> None:
        # A pty stays "open" while the virtual arm holds its side, so the flag would outlive us.
        if self._excl_fd is None:
            return
        import fcntl
        import termios

        with contextlib.suppress(OSError):
            fcntl.ioctl(self._excl_fd, termios.TIOCNXCL)
        self._excl_fd = None

    @property
    def is_open(self) -> bool:
        return bool(self._ser.is_open) and not self._closing

    def close(self) -> None:
        """Close the port; a transaction blocked in another thread ends with
        ``LinkDisconnectedError`` at once."""
        if self._closing:
            return
        self._closing = True
        self._abort_read()
        with self._lock:
            self._unlock_tty()
            with contextlib.suppress(Exception):
                self._ser.close()

    def _abort_read(self) -> None:
        ser = self._ser
        with contextlib.suppress(Exception):
            if hasattr(ser, "cancel_read"):
                ser.cancel_read()
            elif getattr(ser, "_socket", None) is not None:
                import socket

                ser._socket.shutdown(socket.SHUT_RDWR)

    def __enter__(self) -> Link:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "open" if self.is_open else "closed"
        return f"<Link {self.url} {self.line.label} {state}>"

    # --- listeners -------------------------------------------------------------------------

    def add_listener(self, listener: Listener) -> None:
        with self._listeners_lock:
            self._listeners = (*self._listeners, listener)

    def remove_listener(self, listener: Listener) -> None:
        with self._listeners_lock:
            self._listeners = tuple(x for x in self._listeners if x is not listener)

    def _emit(self, direction: str, data: bytes) -> None:
        ts = time.time()
        for listener in self._listeners:  # a snapshot: the tuple is replaced, never mutated
            try:
                listener(direction, data, ts)
            except Exception:  # a broken console pane must never break the link
                log.exception("serial listener failed")

    # --- timing ----------------------------------------------------------------------------

    def wire_seconds(self, nbytes: int) -> float:
        """How long ``nbytes`` take on the wire at this baud (8N1: 10 bits per character)."""
        return nbytes * self.line.bits_per_char / self.baud

    # --- one transaction -------------------------------------------------------------------

    def transact(
        self,
        line: bytes,
        *,
        expect_lines: int,
        timeout: float,
        ok: Collection[int] | None = (1,),
        then_quiet: float | None = None,
    ) -> list[str]:
        """Send ``line`` and return the reply's lines (without CR) once ``expect_lines`` are in.

        The first line is the status: unless it is in ``ok`` the call raises ``ArmStatusError``
        at once (without waiting for more lines). Every line must be comma-separated integers
        (else ``ProtocolError``). With ``then_quiet`` the call keeps collecting lines until the
        port has been silent that long (for @QDUMP, whose length the host may not know). With
        ``ok=None`` nothing is checked: a raw exchange for a console.

        Raises ``LinkTimeoutError`` if the lines are not all in within ``timeout`` seconds,
        ``LinkDisconnectedError`` if the port goes away.
        """
        if not line.endswith(b"\r"):
            raise ValueError(f"a command line ends with CR, got {quote(line)}")
        with self._lock:
            if self._closing or not self._ser.is_open:
                raise LinkDisconnectedError(f"the link to {self.url} is closed", self.url)
            self._discard_stale()
            self._write(line)
            deadline = time.monotonic() + timeout
            lines: list[bytes] = []
            buf = b""
            command = line.rstrip(b"\r").decode("ascii", "replace")
            while len(lines) < expect_lines:
                chunk = self._read_some(deadline)
                if not chunk:
                    raise self._timeout(line, timeout, buf, lines)
                buf += chunk
                new, buf = split_lines(buf)
                for i, raw in enumerate(new):
                    after = b"".join(x + b"\r" for x in new[i + 1 :]) + buf
                    if len(lines) >= expect_lines and then_quiet is None:
                        buf = raw + b"\r" + after  # beyond the reply: stale for the next command
                        break
                    self._check(raw, first=not lines, ok=ok, command=command, rest=after)
                    lines.append(raw)
            if then_quiet is not None:
                # Its own bound (another ``timeout``): lines still streaming in at the deadline
                # are part of the reply, not stale bytes for the next command.
                quiet_deadline = time.monotonic() + then_quiet
                deadline = time.monotonic() + timeout
                while True:
                    chunk = self._read_some(min(quiet_deadline, deadline))
                    if not chunk:
                        break
                    quiet_deadline = time.monotonic() + then_quiet
                    buf += chunk
                    new, buf = split_lines(buf)
                    for i, raw in enumerate(new):
                        after = b"".join(x + b"\r" for x in new[i + 1 :]) + buf
                        self._check(raw, first=not lines, ok=ok, command=command, rest=after)
                        lines.append(raw)
            self._rest = buf
            return [raw.decode("latin-1") for raw in lines]

    def _check(
        self, raw: bytes, *, first: bool, ok: Collection[int] | None, command: str, rest: bytes
    ) -> None:
        if ok is None:
            return
        try:
            if first:
                status = parse_status(raw)
                if status not in ok:
                    raise ArmStatusError(status, command)
            else:
                parse_line(raw)
        except Exception:
            self._rest = rest  # whatever followed is stale now
            raise

    def _timeout(self, line: bytes, timeout: float, buf: bytes, lines: list[bytes]):
        got = b"".join(x + b"\r" for x in lines) + buf
        what = f"only {quote(got)}" if got else "nothing"
        return LinkTimeoutError(
            f"no complete reply from the arm on {self.url} within {timeout:.2f} s to "
            f"{quote(line)}; received {what}. Is the arm switched on, its cable plugged in, "
            f"and its baud switch at {self.baud}?",
            self.url,
            timeout=timeout,
            received=got,
        )

    def _discard_stale(self) -> None:
        """Drop what arrived after the last reply (a late answer to a timed-out command)."""
        stale = self._rest
        self._rest = b""
        try:
            waiting = self._ser.in_waiting
            if waiting:
                data = self._ser.read(waiting)
                self.bytes_received += len(data)
                self._emit("rx", data)
                stale += data
        except Exception as exc:
            raise self._disconnected(exc) from None
        if stale:
            self.stale_bytes += len(stale)
            log.warning("discarded %d stale bytes from %s: %s", len(stale), self.url, quote(stale))

    def _write(self, data: bytes) -> None:
        import serial

        try:
            self._ser.write(data)
        except serial.SerialTimeoutException:
            raise LinkTimeoutError(
                f"could not send to {self.url}: the port would not take the bytes (flow control "
                f"stuck?)",
                self.url,
                timeout=self._ser.write_timeout or 0.0,
            ) from None
        except Exception as exc:
            raise self._disconnected(exc) from None
        self.bytes_sent += len(data)
        self._emit("tx", data)

    def _read_some(self, deadline: float) -> bytes:
        """What arrives before ``deadline`` (at least one byte), or b"" when it passes."""
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return b""
        ser = self._ser
        try:
            ser.timeout = remaining
            data = ser.read(1)  # blocks in select: no CPU while waiting
            if data:
                waiting = ser.in_waiting
                if waiting:
                    data += ser.read(waiting)
        except Exception as exc:
            raise self._disconnected(exc) from None
        if self._closing:
            raise LinkDisconnectedError(f"the link to {self.url} was closed", self.url)
        if data:
            self.bytes_received += len(data)
            self._emit("rx", data)
        return data

    def _disconnected(self, exc: BaseException) -> LinkError:
        if self._closing:
            return LinkDisconnectedError(f"the link to {self.url} was closed", self.url)
        if is_network_url(self.url):
            return LinkDisconnectedError(
                f"the server at {host_port(self.url)} closed the connection ({exc}): a tm-tui "
                f"guard does so at once to a machine not on its --allow list; otherwise the "
                f"server, or the arm behind it, stopped. Reconnect, then calibrate again if the "
                f"arm lost power.",
                self.url,
            )
        return LinkDisconnectedError(
            f"lost the connection to {self.url} ({exc}): was the cable or USB adapter unplugged "
            f"or the arm switched off? Reconnect, then calibrate again if the arm lost power.",
            self.url,
        )


def _is_posix_device(url: str) -> bool:
    """A plain device path on POSIX (where pyserial's flock applies), not a URL or a COM name."""
    return sys.platform != "win32" and "://" not in url
