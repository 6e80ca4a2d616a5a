"""Serial ports on the network: ``socket://HOST:PORT`` (raw TCP) and ``rfc2217://HOST:PORT``
(the telnet-based standard served by ser2net, serial device servers, pyserial's own server and
``tm-tui guard``), opened with only the options each backend supports.

pyserial's RFC 2217 client has two traps for a program like ours:

- ``write_timeout`` raises ``NotImplementedError`` (its writes go out with ``sendall`` on a
  socket, which has no such bound), so it is never set for an ``rfc2217://`` URL.
- Every change of ``timeout`` re-sends the baud rate, framing and flow control to the server and
  waits for each to be acknowledged (at least 100 ms). The link sets the read timeout before
  every read to hold the caller's deadline, so ``Rfc2217Port`` negotiates the line settings only
  when they really change; a new read timeout stays local, as it is on every other port.

Its read also returns ``b""`` when the server closes the connection, which reads as a timeout;
``Rfc2217Port.read`` raises instead, so the link reports a lost connection at once.

And opening sets DTR and RTS, waiting up to 3 s for each to be acknowledged, then fails
("timeout while waiting for option 'control'"). ser2net in front of a pseudo-terminal, and some
device servers, never acknowledge them. The TeachMover uses only TX, RX and ground, so
``Rfc2217Port`` waits a moment for the acknowledgement and goes on without it.
"""

from __future__ import annotations

import queue

import serial
from serial import rfc2217
from serial.serialutil import PortNotOpenError, Timeout

from tm_tui.protocol.port_url import network_url_problem, url_scheme


class Rfc2217Port(rfc2217.Serial):
    """pyserial's RFC 2217 client that renegotiates the line only when the line changes, and
    reports a closed connection as an error rather than as silence."""

    _negotiated: tuple | None = None
    _lost = False

    def _line_settings(self) -> tuple:
        return (
            self._baudrate,
            self._bytesize,
            self._parity,
            self._stopbits,
            self._xonxoff,
            self._rtscts,
        )

    _closed_by_server = False

    def open(self) -> None:
        self._negotiated = None
        self._lost = False
        self._closed_by_server = False
        self._control_unanswered = False
        try:
            super().open()
        except (serial.SerialException, OSError) as exc:
            hung_up = isinstance(exc, BrokenPipeError | ConnectionResetError)
            if hung_up or self._closed_by_server:  # not another protocol: the server hung up
                raise serial.SerialException(
                    "the server closed the connection as it opened"
                ) from None
            raise

    def _telnet_read_loop(self) -> None:
        super()._telnet_read_loop()
        if self.is_open:  # the loop ends on its own only when the server hangs up
            self._closed_by_server = True

    CONTROL_WAIT_S = 0.5  # a server that answers at all answers well within this

    def rfc2217_set_control(self, value: bytes) -> None:
        """Set a control line (DTR, RTS) on the server's port without depending on an answer:
        once a server has left one unanswered, later ones are not waited for."""
        item = self._rfc2217_options["control"]
        item.set(value)
        if self._control_unanswered:
            return
        try:
            item.wait(self.CONTROL_WAIT_S)
        except serial.SerialException:  # no acknowledgement: the arm does not use the line
            self._control_unanswered = True

    _control_unanswered = False

    def _reconfigure_port(self) -> None:
        settings = self._line_settings()
        if settings == self._negotiated:
            return  # only the read timeout changed: the client's own business
        super()._reconfigure_port()
        self._negotiated = settings

    def read(self, size: int = 1) -> bytes:
        if not self.is_open:
            raise PortNotOpenError()
        if self._lost:
            raise serial.SerialException("the RFC 2217 server closed the connection")
        data = bytearray()
        timeout = Timeout(self._timeout)
        try:
            while len(data) < size:
                chunk = self._read_buffer.get(True, timeout.time_left())
                if chunk is None:  # the reader thread's mark: the connection is gone
                    self._lost = True
                    if data:
                        break
                    raise serial.SerialException("the RFC 2217 server closed the connection")
                data += chunk
                if timeout.expired():
                    break
        except queue.Empty:  # the timeout passed
            pass
        return bytes(data)


def port_for_url(url: str, **settings) -> serial.SerialBase:
    """An unopened pyserial port for ``url`` (a device, or any pyserial URL), with ``settings``
    (baudrate, bytesize, ...). Raises ``ValueError`` for a URL pyserial cannot use."""
    problem = network_url_problem(url)
    if problem:
        raise ValueError(problem)
    if url_scheme(url) == "rfc2217":
        port = Rfc2217Port(None, **settings)
        port.port = url  # read when it opens: a malformed URL fails there
        return port
    return serial.serial_for_url(url, do_not_open=True, **settings)
