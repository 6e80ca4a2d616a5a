"""An RFC 2217 server in front of a serial port, for tests: pyserial's reference ``PortManager``
(the telnet negotiation, baud and control requests) and the two copy loops of pyserial's own
``examples/rfc2217_server.py``. One client at a time on 127.0.0.1; the port is opened when a
client connects and closed when it leaves, as a device server does.
"""

from __future__ import annotations

import contextlib
import socket
import threading

import serial
from serial import rfc2217


class _PtySerial(serial.Serial):
    """A pty has no modem lines: they read as low, and setting DTR or RTS does nothing (a real
    device server's port has them; the virtual arm's pty answers ENOTTY)."""

    def _update_dtr_state(self) -> None:
        with contextlib.suppress(OSError):
            super()._update_dtr_state()

    def _update_rts_state(self) -> None:
        with contextlib.suppress(OSError):
            super()._update_rts_state()

    def _update_break_state(self) -> None:
        with contextlib.suppress(OSError):
            super()._update_break_state()

    baud_requests = 0  # how often the baud rate was set (by the client's requests)

    @property
    def baudrate(self) -> int:
        return self._baudrate

    @baudrate.setter
    def baudrate(self, value: int) -> None:
        self.baud_requests += 1
        serial.Serial.baudrate.fset(self, value)

    def _line(self, name: str) -> bool:
        try:
            return getattr(serial.Serial, name).fget(self)
        except OSError:
            return False

    cts = property(lambda self: self._line("cts"))
    dsr = property(lambda self: self._line("dsr"))
    ri = property(lambda self: self._line("ri"))
    cd = property(lambda self: self._line("cd"))


class _Connection:
    """What ``PortManager`` writes its telnet answers to: the socket, one writer at a time."""

    def __init__(self, sock: socket.socket):
        self.sock = sock
        self.lock = threading.Lock()

    def write(self, data: bytes) -> None:
        with self.lock:
            self.sock.sendall(data)


class Rfc2217Server:
    """``Rfc2217Server(device)``; ``.url`` is ``rfc2217://127.0.0.1:PORT``. Close it when done."""

    def __init__(self, device: str, baud: int = 9600):
        self.device = device
        self.baud = baud
        self._listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._listener.bind(("127.0.0.1", 0))
        self._listener.listen(1)
        self.port = self._listener.getsockname()[1]
        self.url = f"rfc2217://127.0.0.1:{self.port}"
        self.raw_url = f"socket://127.0.0.1:{self.port}"
        self._closing = threading.Event()
        self._conn: socket.socket | None = None
        self._ser: serial.Serial | None = None
        self._thread = threading.Thread(target=self._serve, name="rfc2217-server", daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while not self._closing.is_set():
            try:
                conn, _ = self._listener.accept()
            except OSError:
                return
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            ser = _PtySerial(self.device, self.baud, timeout=None)
            self._conn, self._ser = conn, ser
            out = _Connection(conn)
            manager = rfc2217.PortManager(ser, out)
            reader = threading.Thread(
                target=self._to_network, args=(ser, out, manager), daemon=True
            )
            reader.start()
            try:
                while True:
                    data = conn.recv(1024)
                    if not data:
                        break
                    ser.write(b"".join(manager.filter(data)))
            except OSError:
                pass
            finally:
                with contextlib.suppress(Exception):
                    ser.cancel_read()
                reader.join(timeout=5)
                with contextlib.suppress(Exception):
                    ser.close()
                with contextlib.suppress(OSError):
                    conn.close()
                self._conn = self._ser = None

    def _to_network(
        self, ser: serial.Serial, out: _Connection, manager: rfc2217.PortManager
    ) -> None:
        try:
            while True:
                data = ser.read(1)
                if not data:
                    return  # cancelled
                data += ser.read(ser.in_waiting)
                out.write(b"".join(manager.escape(data)))
        except (OSError, serial.SerialException):
            return

    @property
    def baud_requests(self) -> int:
        """How often the connected client has had the port's baud rate set."""
        ser = self._ser
        return 0 if ser is None else ser.baud_requests

    def close(self) -> None:
        self._closing.set()
        with contextlib.suppress(OSError):
            self._listener.close()
        conn = self._conn
        if conn is not None:
            with contextlib.suppress(OSError):
                conn.shutdown(socket.SHUT_RDWR)
        self._thread.join(timeout=5)

    def __enter__(self) -> Rfc2217Server:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
