"""The pendant's keys for scripts: a Unix socket that takes one command a line.

``tm-tui emulate --control PATH`` listens on PATH. Each line (``clear``, ``zero``, ``run``,
``stop``, ``jog J N``, ``status``) gets exactly one reply line, ``ok ...`` or ``error: ...``
(``pendant.execute``); a bad command changes nothing. Any number of clients, each on its own
thread, so a ``stop`` from one ends a ``run`` or a long jog another started. The socket file is
removed when the server closes; a stale one from a run that was killed is replaced, a live one
(another emulator) or any other file is refused.

    printf 'jog 2 300\\nstatus\\n' | nc -U /tmp/arm.ctl      (or socat - UNIX-CONNECT:/tmp/arm.ctl)
"""

from __future__ import annotations

import contextlib
import os
import select
import socket
import stat
import threading
from collections.abc import Callable
from pathlib import Path

from tm_tui.emulator.pendant import Pendant, execute

MAX_COMMAND = 256  # a line longer than this without a newline is not a command


class ControlPathError(OSError):
    """The control path cannot be used (a file is there, another emulator listens ...)."""


class PendantControl:
    """A running control socket for ``pendant``; ``close()`` (or ``with``) removes it."""

    def __init__(
        self,
        path: str | os.PathLike,
        pendant: Pendant,
        *,
        on_command: Callable[[str, str], None] | None = None,
    ) -> None:
        self.path = Path(path)
        self.pendant = pendant
        self.on_command = on_command  # (command, reply) from a client's thread: the log
        self._closing = threading.Event()
        self._clients: set[socket.socket] = set()
        self._lock = threading.Lock()
        self._sock = _listen(self.path)
        self._wake_r, self._wake_w = os.pipe()
        self._thread = threading.Thread(target=self._accept_loop, name="pendant-control")
        self._thread.daemon = True
        self._thread.start()

    def close(self) -> None:
        """Stop listening, end every client and remove the socket file. Safe to call twice."""
        if self._closing.is_set():
            return
        self._closing.set()
        with contextlib.suppress(OSError):
            os.write(self._wake_w, b"x")
        self._thread.join(timeout=5)
        with self._lock:
            clients = list(self._clients)
        for c in clients:
            with contextlib.suppress(OSError):
                c.shutdown(socket.SHUT_RDWR)
        with contextlib.suppress(OSError):
            self._sock.close()
        with contextlib.suppress(OSError):
            if stat.S_ISSOCK(os.lstat(self.path).st_mode):
                self.path.unlink()
        for fd in (self._wake_r, self._wake_w):
            with contextlib.suppress(OSError):
                os.close(fd)

    def __enter__(self) -> PendantControl:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _accept_loop(self) -> None:
        while not self._closing.is_set():
            ready, _, _ = select.select([self._sock, self._wake_r], [], [])
            if self._wake_r in ready:
                return
            try:
                conn, _ = self._sock.accept()
            except OSError:
                continue
            with self._lock:
                self._clients.add(conn)
            threading.Thread(
                target=self._serve, args=(conn,), name="pendant-client", daemon=True
            ).start()

    def _serve(self, conn: socket.socket) -> None:
        buf = b""
        try:
            while not self._closing.is_set():
                data = conn.recv(4096)
                if not data:
                    return
                buf += data
                while b"\n" in buf:
                    line, buf = buf.split(b"\n", 1)
                    conn.sendall(self._reply(line).encode() + b"\n")
                if len(buf) > MAX_COMMAND:
                    buf = b""
                    conn.sendall(b"error: that line is too long to be a command\n")
        except OSError:
            return
        finally:
            with self._lock:
                self._clients.discard(conn)
            with contextlib.suppress(OSError):
                conn.close()

    def _reply(self, raw: bytes) -> str:
        text = raw.decode("utf-8", "replace").strip("\r\n")
        reply = execute(self.pendant, text)
        if self.on_command is not None:
            self.on_command(text, reply)
        return reply


def _listen(path: Path) -> socket.socket:
    """A listening Unix socket at ``path``: a stale socket file is replaced; anything else
    there, or a socket another program answers on, is a ``ControlPathError``."""
    if not hasattr(socket, "AF_UNIX"):
        raise ControlPathError("this system has no Unix sockets: --control needs Linux or macOS")
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        mode = None
    if mode is not None:
        if not stat.S_ISSOCK(mode):
            raise ControlPathError(f"{path} exists and is not a socket; choose another --control")
        probe = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            probe.connect(str(path))
        except OSError:
            path.unlink()  # nobody answers: left by an emulator that was killed
        else:
            raise ControlPathError(f"another program listens on {path}; choose another --control")
        finally:
            probe.close()
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.bind(str(path))
        sock.listen(4)
    except OSError as exc:
        sock.close()
        why = exc.strerror or str(exc)
        raise ControlPathError(f"cannot listen on {path}: {why}") from None
    return sock
