"""Serve a ``VirtualTeachMover`` on a new pseudo-terminal (or a TCP port on 127.0.0.1).

Any program that can open a serial port can then drive the virtual arm: tm-tui's own ``Link``
(the same code path as a real arm), picocom, pyserial's miniterm, a student's script. One
background thread blocks in ``select`` (no CPU while idle), collects CR-terminated lines, runs
each through the state machine and writes the whole reply in one write, as the arm does.

``line_rate=True`` makes the pty behave like a real 9600-baud line: a command is acted on only
once its last character would have arrived, and the reply leaves one character every 10/baud s.

Faults for tests (each applies to the next reply, or to one a few commands later with
``skip``): drop it, delay it, garble it, or unplug the port part-way through a move.
"""

from __future__ import annotations

import contextlib
import logging
import os
import select
import socket
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tm_tui.core.arm import ArmProfile
from tm_tui.emulator.arm import VirtualTeachMover

log = logging.getLogger(__name__)

MAX_LINE = 512  # a line longer than this without a CR is noise; the arm's buffer is small
BITS_PER_CHAR = 10
HISTORY_MAX = 20000


@dataclass
class _Fault:
    kind: str  # "drop", "delay", "garble", "stall"
    skip: int = 0
    seconds: float = 0.0
    keep_cr: bool = True
    after_lines: int = 0


def garble(data: bytes, keep_cr: bool = True) -> bytes:
    """Line noise: every byte with bits flipped (CRs kept, so the host sees a bad line quickly)."""
    return bytes(b if (keep_cr and b == 13) else (b ^ 0x55) | 0x80 for b in data)


class VirtualArmServer:
    """A running virtual arm. ``.port`` is what to open; ``.arm`` the state machine."""

    def __init__(
        self,
        arm: VirtualTeachMover,
        *,
        line_rate: bool = False,
        baud: int | None = None,
        link: str | os.PathLike | None = None,
        tcp_port: int | None = None,
        on_event: Callable[[str, bytes], None] | None = None,
    ):
        self.arm = arm
        self.baud = int(baud or arm.profile.serial.baud)
        self.line_rate = line_rate
        self.history: list[bytes] = []  # lines received (with their CR), the latest 10000+
        self.on_event = on_event  # ("rx" | "tx" | "note", bytes) from the server thread
        self._faults: deque[_Fault] = deque()
        self._closing = threading.Event()
        self._unplugged = False
        self._wake_r, self._wake_w = os.pipe()
        self._buf = bytearray()
        self._rx_clock = 0.0  # when the last received byte would have arrived (line_rate)
        self._tx_clock = 0.0
        self._master: int | None = None
        self._slave: int | None = None
        self._listener: socket.socket | None = None
        self._conn: socket.socket | None = None
        self._link_path: Path | None = None
        self._tcp_port = tcp_port
        self._thread: threading.Thread | None = None
        try:
            if tcp_port is None:
                self._open_pty()
                if link is not None:
                    self._make_link(Path(link))
            else:
                self._open_tcp(tcp_port)
        except BaseException:
            self._close_fds()
            raise
        self._thread = threading.Thread(target=self._serve, name="virtual-teachmover", daemon=True)
        self._thread.start()

    # --- set-up ----------------------------------------------------------------------------

    def _open_pty(self) -> None:
        if not hasattr(os, "openpty"):
            raise OSError(
                "this system has no pseudo-terminals; run the virtual arm on TCP instead "
                "(tm-tui emulate --tcp 7070, then connect to socket://127.0.0.1:7070)"
            )
        import tty

        master, slave = os.openpty()
        self._master, self._slave = master, slave
        # Raw: no echo, no CR/LF translation, whatever program opens the other end. The server
        # keeps the slave open too, so the pty survives clients coming and going.
        tty.setraw(slave)
        os.set_blocking(master, False)
        self.port = os.ttyname(slave)

    def _make_link(self, path: Path) -> None:
        if path.is_symlink():
            path.unlink()  # a stale link from an earlier run
        elif path.exists():
            raise FileExistsError(f"{path} exists and is not a symlink; choose another --link")
        path.symlink_to(self.port)
        self._link_path = path

    def _open_tcp(self, port: int) -> None:
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(("127.0.0.1", port))
        sock.listen(2)
        sock.setblocking(False)
        self._listener = sock
        self.tcp_port = sock.getsockname()[1]
        self.port = f"socket://127.0.0.1:{self.tcp_port}"

    # --- fault injection -------------------------------------------------------------------

    def drop_reply(self, *, skip: int = 0) -> None:
        """The reply to the next command (or the one after ``skip`` more) is lost; the command
        itself is carried out."""
        self._faults.append(_Fault("drop", skip))

    def delay_reply(self, seconds: float, *, skip: int = 0) -> None:
        """That reply leaves ``seconds`` late."""
        self._faults.append(_Fault("delay", skip, seconds=seconds))

    def stall_reply(self, seconds: float, *, after_lines: int = 1, skip: int = 0) -> None:
        """That reply stops for ``seconds`` after its first ``after_lines`` lines, then goes
        on (a busy adapter or a loaded machine: a long pause inside a @QDUMP)."""
        self._faults.append(_Fault("stall", skip, seconds=seconds, after_lines=after_lines))

    def garble_reply(self, *, skip: int = 0, keep_cr: bool = True) -> None:
        """That reply arrives as line noise."""
        self._faults.append(_Fault("garble", skip, keep_cr=keep_cr))

    def disconnect_mid_move(self, fraction: float = 0.5, *, skip_moves: int = 0) -> None:
        """The port goes away ``fraction`` of the way through the next move (after
        ``skip_moves`` more): like pulling the USB adapter. The server then ends."""
        self.arm.stop_next_move_at(fraction, after_moves=skip_moves, then=self._unplug_now)

    def unplug(self) -> None:
        """The port goes away now."""
        self._unplugged = True
        self._wake()

    def pendant_stop(self) -> None:
        """Press STOP on the pendant: a move in progress stops and answers ``0``."""
        self.arm.pendant_stop()

    # --- life cycle ------------------------------------------------------------------------

    @property
    def alive(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def close(self) -> None:
        """Stop serving and release the pty (or socket). Safe to call twice."""
        self._closing.set()
        self.arm.abort()
        self._wake()
        if self._thread is not None and threading.current_thread() is not self._thread:
            self._thread.join(timeout=5)
        self._close_fds()

    def __enter__(self) -> VirtualArmServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<VirtualArmServer {self.port} {'alive' if self.alive else 'stopped'}>"

    def _wake(self) -> None:
        with contextlib.suppress(OSError):
            os.write(self._wake_w, b"x")

    def _close_fds(self) -> None:
        for name in ("_master", "_slave"):
            fd = getattr(self, name)
            if fd is not None:
                setattr(self, name, None)
                with contextlib.suppress(OSError):
                    os.close(fd)
        for name in ("_conn", "_listener"):
            sock = getattr(self, name)
            if sock is not None:
                setattr(self, name, None)
                with contextlib.suppress(OSError):
                    sock.close()
        if self._link_path is not None:
            with contextlib.suppress(OSError):
                if self._link_path.is_symlink() and os.readlink(self._link_path) == self.port:
                    self._link_path.unlink()
            self._link_path = None
        if self._wake_r >= 0 and not self.alive and threading.current_thread() is not self._thread:
            for fd in (self._wake_r, self._wake_w):
                with contextlib.suppress(OSError):
                    os.close(fd)
            self._wake_r = self._wake_w = -1

    def _unplug_now(self) -> None:
        """Called in the server thread, mid-move, by a disconnect fault."""
        self._unplugged = True
        self._note(b"unplugged")
        for name in ("_master", "_slave", "_conn", "_listener"):
            res = getattr(self, name)
            if res is not None:
                setattr(self, name, None)
                with contextlib.suppress(OSError):
                    res.close() if isinstance(res, socket.socket) else os.close(res)

    # --- the serving thread ----------------------------------------------------------------

    def _note(self, what: bytes, kind: str = "note") -> None:
        if self.on_event is not None:
            try:
                self.on_event(kind, what)
            except Exception:
                log.exception("virtual arm event hook failed")

    def _serve(self) -> None:
        try:
            while not self._closing.is_set() and not self._unplugged:
                source = self._wait_readable()
                if source is None:
                    break
                data = self._receive(source)
                if data:
                    self._feed(data)
        except Exception:
            log.exception("the virtual TeachMover stopped on an error")
        finally:
            if self._unplugged:
                self._unplug_now()

    def _wait_readable(self):
        """Block until there is input (or a wake-up). Returns the fd/socket to read, or None."""
        while True:
            if self._closing.is_set() or self._unplugged:
                return None
            if self._master is not None:
                src = self._master
            elif self._conn is not None:
                src = self._conn
            elif self._listener is not None:
                src = self._listener
            else:
                return None
            watch = [src, self._wake_r]
            if self._conn is not None and self._listener is not None:
                watch.append(self._listener)
            ready, _, _ = select.select(watch, [], [])
            if self._wake_r in ready:
                with contextlib.suppress(OSError):
                    os.read(self._wake_r, 64)
                continue
            if self._listener is not None and self._listener in ready:
                self._accept()
                continue
            return src

    def _accept(self) -> None:
        try:
            conn, addr = self._listener.accept()
        except OSError:
            return
        if self._conn is not None and not self._conn_closed():
            # One client at a time, like a serial port: never two writers.
            self._note(f"refused a second client {addr[0]}:{addr[1]}".encode())
            conn.close()
            return
        conn.setblocking(False)
        conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._conn = conn
        self._buf.clear()
        self._note(f"client {addr[0]}:{addr[1]} connected".encode())

    def _conn_closed(self) -> bool:
        """Has the current client hung up? (Its FIN may be pending behind a new connect.)"""
        try:
            ready, _, _ = select.select([self._conn], [], [], 0)
            if ready:
                data = self._conn.recv(4096)
                if not data:
                    self._drop_conn()
                    return True
                self._feed(data)
        except OSError:
            self._drop_conn()
            return True
        return False

    def _drop_conn(self) -> None:
        if self._conn is not None:
            with contextlib.suppress(OSError):
                self._conn.close()
            self._conn = None
            self._note(b"client disconnected")

    def _receive(self, src) -> bytes:
        try:
            if isinstance(src, socket.socket):
                data = src.recv(4096)
                if not data:
                    self._drop_conn()
                return data
            return os.read(src, 4096)
        except BlockingIOError:
            return b""
        except OSError:
            if isinstance(src, socket.socket):
                self._drop_conn()
                return b""
            raise

    def _char_seconds(self) -> float:
        return BITS_PER_CHAR / self.baud if self.line_rate else 0.0

    def _feed(self, data: bytes) -> None:
        now = time.monotonic()
        char_s = self._char_seconds()
        base = max(now, self._rx_clock)
        self._rx_clock = base + len(data) * char_s
        start = len(self._buf)
        self._buf.extend(data)
        self._note(bytes(data), "rx")
        while True:
            cr = self._buf.find(b"\r")
            if cr < 0:
                if len(self._buf) > MAX_LINE:
                    self._buf.clear()  # noise without a CR: forget it, as a full buffer would
                return
            line = bytes(self._buf[: cr + 1])
            del self._buf[: cr + 1]
            # When the CR would have arrived on a real line (bytes of this chunk come one
            # character time apart; earlier bytes have arrived already).
            arrive = base + max(0, cr + 1 - start) * char_s
            start = max(0, start - (cr + 1))
            if char_s and not self._pause_until(arrive):
                return
            self._handle(line)
            if self._closing.is_set() or self._unplugged:
                return

    def _pause_until(self, t: float) -> bool:
        """Wait until monotonic time ``t``; False if the server is closing meanwhile."""
        delay = t - time.monotonic()
        if delay > 0:
            return not self._closing.wait(delay)
        return not self._closing.is_set()

    def _handle(self, line: bytes) -> None:
        self.history.append(line)
        if len(self.history) > HISTORY_MAX:  # a long in-app session: keep the recent half
            del self.history[: HISTORY_MAX // 2]
        reply = self.arm.command(line)
        if reply is None or self._closing.is_set() or self._unplugged:
            return
        fault = self._next_fault()
        if fault is not None:
            self._note(f"fault: {fault.kind} reply {reply!r}".encode())
            if fault.kind == "drop":
                return
            if fault.kind == "delay" and not self._pause_until(time.monotonic() + fault.seconds):
                return
            if fault.kind == "garble":
                reply = garble(reply, fault.keep_cr)
            if fault.kind == "stall":
                cut = 0
                for _ in range(fault.after_lines):
                    cut = reply.index(b"\r", cut) + 1 if b"\r" in reply[cut:] else len(reply)
                self._send(reply[:cut])
                if not self._pause_until(time.monotonic() + fault.seconds):
                    return
                reply = reply[cut:]
        self._send(reply)

    def _next_fault(self) -> _Fault | None:
        if not self._faults:
            return None
        fault = self._faults[0]
        if fault.skip > 0:
            fault.skip -= 1
            return None
        return self._faults.popleft()

    def _send(self, data: bytes) -> None:
        interval = self._char_seconds() + self.arm.char_delay / 1000.0
        if interval <= 0:
            self._write(data)  # the whole reply in one write, as the arm sends it
        else:
            t = max(time.monotonic(), self._tx_clock)
            for i in range(len(data)):
                t += interval
                if not self._pause_until(t):
                    return
                self._write(data[i : i + 1])
            self._tx_clock = t
        self._note(data, "tx")

    def _write(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            if self._closing.is_set() or self._unplugged:
                return
            if self._conn is not None:
                target = self._conn
            elif self._master is not None:
                target = self._master
            else:
                return
            try:
                if isinstance(target, socket.socket):
                    n = target.send(view)
                else:
                    n = os.write(target, view)
                view = view[n:]
            except BlockingIOError:
                # Nobody is reading the other end: wait until there is room (or we close).
                select.select([self._wake_r], [target], [])
            except OSError:
                if isinstance(target, socket.socket):
                    self._drop_conn()
                return


def start_virtual_arm(
    profile: ArmProfile | None = None,
    *,
    speedup: float = 1.0,
    line_rate: bool = False,
    baud: int | None = None,
    link: str | os.PathLike | None = None,
    tcp_port: int | None = None,
    object_width_mm: float | None = None,
    on_event: Callable[[str, bytes], None] | None = None,
) -> VirtualArmServer:
    """Start a virtual TeachMover on a new pty (or on 127.0.0.1:``tcp_port``; 0 picks a free
    port). Returns at once; open ``server.port`` with ``Link.open``. Use as a context manager,
    or call ``close()``."""
    arm = VirtualTeachMover(profile, speedup=speedup, object_width_mm=object_width_mm)
    if tcp_port is not None and link is not None:
        raise ValueError("--link makes a symlink to a pty; it cannot be used with --tcp")
    if tcp_port is None and sys.platform == "win32":
        raise OSError(
            "Windows has no pseudo-terminals: use tcp_port (tm-tui emulate --tcp 7070) and "
            "connect to socket://127.0.0.1:7070"
        )
    return VirtualArmServer(
        arm, line_rate=line_rate, baud=baud, link=link, tcp_port=tcp_port, on_event=on_event
    )
