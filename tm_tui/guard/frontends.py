"""Where clients reach the guard: TCP (raw, or RFC 2217 through pyserial's ``PortManager``) and
a local pseudo-terminal. Each client gets a thread that blocks reading (no CPU while idle),
splits CR-terminated lines as the arm does, and writes back what the guard answers.

TCP listeners check each client's address against the allow-list as it connects and close the
connection at once if it is not on it (logged, nothing read). A line longer than ``MAX_LINE``
without a CR is noise: dropped, as the arm's small buffer would, and logged.
"""

from __future__ import annotations

import contextlib
import grp
import os
import pwd
import select
import socket
import threading
from collections.abc import Callable
from pathlib import Path

from tm_tui.guard.allow import AllowList
from tm_tui.guard.service import Guard

MAX_LINE = 512


class LineSplitter:
    """Bytes in, complete CR-terminated lines out (each with its CR)."""

    def __init__(self, on_noise: Callable[[bytes], None]):
        self._buf = bytearray()
        self._on_noise = on_noise

    def feed(self, data: bytes) -> list[bytes]:
        self._buf += data
        lines = []
        while True:
            cr = self._buf.find(b"\r")
            if cr < 0:
                break
            lines.append(bytes(self._buf[: cr + 1]))
            del self._buf[: cr + 1]
        if len(self._buf) > MAX_LINE:
            self._on_noise(bytes(self._buf))
            self._buf.clear()
        return lines


def _serve_lines(guard: Guard, client: str, lines: list[bytes], send: Callable[[bytes], None]):
    for line in lines:
        reply = guard.handle_line(client, line)
        if reply:
            send(reply)


def _noise(guard: Guard, client: str) -> Callable[[bytes], None]:
    def say(data: bytes) -> None:
        guard.log.line(
            client, data[:64], None, f"dropped: {len(data)} bytes without a CR (noise)", b""
        )

    return say


# --- TCP -------------------------------------------------------------------------------------


class _RawCodec:
    """Raw TCP: the bytes are the serial line's."""

    def __init__(self, sock: socket.socket):
        self.sock = sock

    def incoming(self, data: bytes) -> bytes:
        return data

    def outgoing(self, data: bytes) -> bytes:
        return data


class _FixedLine:
    """The serial port as an RFC 2217 client sees it: the guard's line settings, which a client
    cannot change (asking for another baud rate gets the real one back, and pyserial's client
    then says the server "does not accept parameter change"), and no modem lines."""

    def __init__(self, baud: int, bytesize: int, parity: str, stopbits: float):
        object.__setattr__(
            self,
            "_fixed",
            {
                "baudrate": baud,
                "bytesize": bytesize,
                "parity": parity,
                "stopbits": stopbits,
            },
        )
        self.name = "tm-tui guard"
        self.rts = self.dtr = self.break_condition = False
        self.xonxoff = self.rtscts = False
        self.cts = self.dsr = self.ri = self.cd = False

    def __getattr__(self, name: str):
        fixed = object.__getattribute__(self, "_fixed")
        if name in fixed:
            return fixed[name]
        raise AttributeError(name)

    def __setattr__(self, name: str, value) -> None:
        if name in self._fixed:
            return  # the real port's settings stay
        object.__setattr__(self, name, value)

    def reset_input_buffer(self) -> None:
        pass  # the client's purge must not drop bytes of the arm's other clients

    def reset_output_buffer(self) -> None:
        pass


class _Rfc2217Codec:
    """RFC 2217: telnet negotiation and escaping by pyserial's reference ``PortManager``."""

    def __init__(self, sock: socket.socket, line: _FixedLine):
        from serial import rfc2217

        self.sock = sock
        self._lock = threading.Lock()
        self.manager = rfc2217.PortManager(line, self)

    def write(self, data: bytes) -> None:  # PortManager's telnet answers
        with self._lock:
            self.sock.sendall(data)

    def incoming(self, data: bytes) -> bytes:
        return b"".join(self.manager.filter(data))

    def outgoing(self, data: bytes) -> bytes:
        return b"".join(self.manager.escape(data))


class TcpFrontend:
    """A listening TCP socket; ``rfc2217`` chooses the protocol spoken on it."""

    def __init__(
        self,
        guard: Guard,
        host: str,
        port: int,
        allow: AllowList,
        *,
        rfc2217: bool = False,
        line: _FixedLine | None = None,
    ):
        self.guard = guard
        self.allow = allow
        self.rfc2217 = rfc2217
        self.line = line
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        self.sock = socket.socket(family, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind((host, port))
        self.sock.listen(8)
        self.host, self.port = self.sock.getsockname()[:2]
        scheme = "rfc2217" if rfc2217 else "socket"
        self.url = f"{scheme}://{self.host}:{self.port}"
        self._conns: set[socket.socket] = set()
        self._lock = threading.Lock()
        self._closing = False
        self._thread = threading.Thread(target=self._accept, name=f"guard {self.url}", daemon=True)
        self._thread.start()

    def _accept(self) -> None:
        while not self._closing:
            try:
                conn, addr = self.sock.accept()
            except OSError:
                return
            client = f"{addr[0]}:{addr[1]}"
            if not self.allow.allows(addr[0]):
                self.guard.log.event(
                    client, f"refused at connect: not in the allow-list ({self.allow})"
                )
                with contextlib.suppress(OSError):
                    conn.close()
                continue
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            with self._lock:
                self._conns.add(conn)
            threading.Thread(
                target=self._serve, args=(conn, client), name=f"guard client {client}", daemon=True
            ).start()

    def _serve(self, conn: socket.socket, client: str) -> None:
        guard = self.guard
        guard.client_joined(client)
        try:
            codec = _Rfc2217Codec(conn, self.line) if self.rfc2217 else _RawCodec(conn)
            lines = LineSplitter(_noise(guard, client))
            while True:
                data = conn.recv(4096)
                if not data:
                    break
                data = codec.incoming(data)
                if data:
                    _serve_lines(
                        guard, client, lines.feed(data), lambda r: conn.sendall(codec.outgoing(r))
                    )
        except OSError:
            pass  # the client went away mid-reply: nothing left to tell it
        finally:
            with self._lock:
                self._conns.discard(conn)
            with contextlib.suppress(OSError):
                conn.close()
            guard.client_left(client)

    def close(self) -> None:
        self._closing = True
        with contextlib.suppress(OSError):
            self.sock.shutdown(socket.SHUT_RDWR)
        with contextlib.suppress(OSError):
            self.sock.close()
        with self._lock:
            conns = list(self._conns)
        for conn in conns:
            with contextlib.suppress(OSError):
                conn.shutdown(socket.SHUT_RDWR)
        self._thread.join(timeout=5)


# --- the local link ----------------------------------------------------------------------------


def users_holding(device: str) -> list[str]:
    """The users of the processes that have ``device`` open (Linux ``/proc``; only processes
    this user may inspect: all of them when the guard runs as root)."""
    me = os.getpid()
    uids: set[int] = set()
    with contextlib.suppress(OSError):
        for pid in os.listdir("/proc"):
            if not pid.isdigit() or int(pid) == me:
                continue
            fds = f"/proc/{pid}/fd"
            try:
                for fd in os.listdir(fds):
                    with contextlib.suppress(OSError):
                        if os.readlink(f"{fds}/{fd}") == device:
                            uids.add(os.stat(f"/proc/{pid}").st_uid)
                            break
            except OSError:
                continue
    names = []
    for uid in sorted(uids):
        try:
            names.append(pwd.getpwuid(uid).pw_name)
        except KeyError:
            names.append(str(uid))
    return names


class LocalLink:
    """A pseudo-terminal the guard serves the arm's protocol on, for users of this machine.

    ``PATH`` is a symlink to it; ``group`` (with mode 0660) lets that group's members open it.
    The guard keeps the terminal's other end open so clients can come and go. The client is
    named after the user who has it open, looked up at the first line after a quiet spell of
    ``idle_release_s`` (a look-up reads ``/proc`` and costs milliseconds)."""

    def __init__(self, guard: Guard, path: str | os.PathLike, *, group: str | None, quiet_s: float):
        import tty

        self.guard = guard
        self.quiet_s = quiet_s
        master, slave = os.openpty()
        self._master, self._slave = master, slave
        tty.setraw(slave)
        self.device = os.ttyname(slave)
        try:
            if group is not None:
                try:
                    os.chown(self.device, -1, grp.getgrnam(group).gr_gid)
                except PermissionError:
                    raise PermissionError(
                        f"cannot hand {self.device} to the group {group!r}: run the guard as a "
                        f"member of that group, or as root"
                    ) from None
            os.chmod(self.device, 0o660 if group is not None else 0o600)
            self.path = Path(path)
            if self.path.is_symlink():
                self.path.unlink()  # a stale link from an earlier run
            elif self.path.exists():
                raise FileExistsError(
                    f"{self.path} exists and is not a symlink; choose another --link"
                )
            self.path.symlink_to(self.device)
        except BaseException:
            os.close(master)
            os.close(slave)
            raise
        self._wake_r, self._wake_w = os.pipe()
        self._client: str | None = None
        self._last_line = 0.0
        self._closing = False
        self._thread = threading.Thread(target=self._serve, name="guard local link", daemon=True)
        self._thread.start()

    def _who(self) -> str:
        import time

        now = time.monotonic()
        if self._client is None or now - self._last_line > self.quiet_s:
            users = users_holding(self.device)
            name = "+".join(users) if users else "someone"
            client = f"{name} (local link)"
            if client != self._client:
                if self._client is not None:
                    self.guard.client_left(self._client)
                self._client = client
                self.guard.client_joined(client)
        self._last_line = now
        return self._client

    def _serve(self) -> None:
        guard = self.guard
        lines = LineSplitter(lambda data: _noise(guard, self._who())(data))
        try:
            while not self._closing:
                ready, _, _ = select.select([self._master, self._wake_r], [], [])
                if self._wake_r in ready:
                    return
                try:
                    data = os.read(self._master, 4096)
                except OSError:
                    return
                for line in lines.feed(data):
                    _serve_lines(guard, self._who(), [line], self._write)
        finally:
            if self._client is not None:
                guard.client_left(self._client)

    def _write(self, data: bytes) -> None:
        view = memoryview(data)
        while view and not self._closing:
            try:
                n = os.write(self._master, view)
                view = view[n:]
            except BlockingIOError:
                select.select([], [self._master], [], 1.0)
            except OSError:
                return

    def close(self) -> None:
        self._closing = True
        with contextlib.suppress(OSError):
            os.write(self._wake_w, b"x")
        self._thread.join(timeout=5)
        with contextlib.suppress(OSError):
            if self.path.is_symlink() and os.readlink(self.path) == self.device:
                self.path.unlink()
        for fd in (self._master, self._slave, self._wake_r, self._wake_w):
            with contextlib.suppress(OSError):
                os.close(fd)
