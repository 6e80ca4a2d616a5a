"""The real Link over a real pty to the virtual arm: exclusivity, listeners, errors, threads."""

import os
import threading

import pytest

from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.commands import encode_close, encode_read, encode_step
from tm_tui.protocol.errors import (
    ArmStatusError,
    LinkDisconnectedError,
    LinkError,
    LinkTimeoutError,
    PortBusyError,
    PortNotFoundError,
    ProtocolError,
)
from tm_tui.protocol.link import Link


def test_transact_returns_the_reply_lines_and_the_listener_sees_every_byte(link, wire):
    assert link.transact(encode_read(), expect_lines=2, timeout=1) == ["1", "0,0,0,0,0,0,0"]
    assert link.transact(encode_step(240, (5, 0, 0, 0, 0, -5)), expect_lines=1, timeout=1) == ["1"]
    assert wire.sent() == [b"@READ\r", b"@STEP 240,5,0,0,0,0,-5\r"]
    assert wire.received() == b"1\r0,0,0,0,0,0,0\r1\r"
    stamps = [ts for _, _, ts in wire.events]
    assert stamps == sorted(stamps) and [k for k, _, _ in wire.events][0] == "tx"
    assert link.bytes_sent == len(b"@READ\r@STEP 240,5,0,0,0,0,-5\r")


def test_listeners_can_be_added_and_removed_later(link, wire):
    late = []
    link.add_listener(lambda d, b, t: late.append(d))
    link.transact(encode_read(), expect_lines=2, timeout=1)
    link.remove_listener(wire)
    link.transact(encode_read(), expect_lines=2, timeout=1)
    assert late.count("tx") == 2 and len(wire.sent()) == 1


def test_a_failing_listener_does_not_break_the_link(link):
    def broken(*_):
        raise RuntimeError("console pane bug")

    link.add_listener(broken)
    assert link.transact(encode_read(), expect_lines=2, timeout=1)[0] == "1"


def test_second_exclusive_open_fails_with_port_busy(server, link):
    with pytest.raises(PortBusyError, match="port busy") as info:
        Link.open(server.port)
    assert server.port in str(info.value) and "another program" in str(info.value)
    link.close()
    with Link.open(server.port) as again:  # free once the first is closed
        assert again.transact(encode_read(), expect_lines=2, timeout=1)[0] == "1"


def test_exclusive_via_a_symlink_too(tmp_path):
    path = tmp_path / "teachmover"
    with start_virtual_arm(link=path) as srv, Link.open(str(path)):
        assert os.path.realpath(path) == srv.port
        with pytest.raises(PortBusyError):
            Link.open(srv.port)
    assert not os.path.lexists(path)


def test_missing_port_and_bad_url():
    with pytest.raises(PortNotFoundError, match="no serial port /dev/ttyNOPE"):
        Link.open("/dev/ttyNOPE")
    with pytest.raises(LinkError, match="cannot use 'bogus://x'"):
        Link.open("bogus://x")


def test_non_1_status_raises_at_once_with_the_status(link):
    # A malformed @READ gets status 2 and no data line: no waiting for the second line.
    with pytest.raises(ArmStatusError) as info:
        link.transact(b"@READ x\r", expect_lines=2, timeout=5)
    assert info.value.status == 2 and "@READ x" in str(info.value)
    assert link.transact(encode_read(), expect_lines=2, timeout=1)[0] == "1"


def test_timeout_then_the_late_reply_is_discarded(server, link, wire):
    server.delay_reply(0.3)
    with pytest.raises(LinkTimeoutError, match="within 0.10 s") as info:
        link.transact(encode_read(), expect_lines=2, timeout=0.1)
    assert info.value.timeout == 0.1 and info.value.received == b""
    server.arm.counters = (7, 0, 0, 0, 0, 0)
    # The late answer (0,0,...) arrives while we wait; the next command must not take it.
    threading.Event().wait(0.4)
    assert link.transact(encode_read(), expect_lines=2, timeout=1) == ["1", "7,0,0,0,0,0,0"]
    assert link.stale_bytes == len(b"1\r0,0,0,0,0,0,0\r")


def test_unplugged_port_raises_disconnected(server, link):
    server.unplug()
    with pytest.raises(LinkDisconnectedError, match="unplugged"):
        link.transact(encode_read(), expect_lines=2, timeout=2)


def test_close_from_another_thread_ends_a_blocked_transaction(server, link):
    server.drop_reply()
    errors = []

    def worker():
        try:
            link.transact(encode_read(), expect_lines=2, timeout=30)
        except Exception as exc:
            errors.append(exc)

    t = threading.Thread(target=worker)
    t.start()
    while not server.history:  # the command reached the arm
        threading.Event().wait(0.005)
    link.close()
    t.join(5)
    assert not t.is_alive()
    assert isinstance(errors[0], LinkDisconnectedError) and "closed" in str(errors[0])
    with pytest.raises(LinkDisconnectedError, match="closed"):
        link.transact(encode_read(), expect_lines=2, timeout=1)


def test_one_command_in_flight_from_many_threads(link, wire):
    def reads():
        for _ in range(15):
            assert link.transact(encode_read(), expect_lines=2, timeout=2)[0] == "1"

    threads = [threading.Thread(target=reads) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    kinds = [k for k, _, _ in wire.events]
    # Each command is followed by its whole reply before the next command goes out.
    assert kinds.count("tx") == 60
    tx_positions = [i for i, k in enumerate(kinds) if k == "tx"]
    assert all(kinds[i + 1] == "rx" for i in tx_positions)
    assert wire.received() == b"1\r0,0,0,0,0,0,0\r" * 60


def test_tcp_virtual_arm_through_a_socket_url():
    with start_virtual_arm(tcp_port=0) as srv:
        assert srv.port.startswith("socket://127.0.0.1:")
        with Link.open(srv.port) as lk:
            assert lk.transact(encode_read(), expect_lines=2, timeout=2)[0] == "1"
            # one client at a time: a second one is dropped, never a second writer
            with Link.open(srv.port) as second, pytest.raises(LinkDisconnectedError):
                second.transact(encode_read(), expect_lines=2, timeout=2)
            assert lk.transact(encode_read(), expect_lines=2, timeout=2)[0] == "1"
        with Link.open(srv.port) as third:  # the first left: the next is served
            assert third.transact(encode_read(), expect_lines=2, timeout=2)[0] == "1"


def test_nothing_listening_is_port_not_found():
    with start_virtual_arm(tcp_port=0) as srv:
        url = srv.port
    with pytest.raises(PortNotFoundError, match="nothing accepted a connection"):
        Link.open(url)


def test_an_echoing_port_is_a_protocol_error():
    with Link.open("loop://") as lk, pytest.raises(ProtocolError, match="looks like a command"):
        lk.transact(encode_read(), expect_lines=2, timeout=1)


def test_busy_both_ways_with_other_serial_programs(server):
    import serial

    # Another program holding the port with flock (picocom, pyserial's exclusive mode) ...
    other = serial.Serial(server.port, 9600, exclusive=True)
    with pytest.raises(PortBusyError, match=server.port):
        Link.open(server.port)
    other.close()
    # ... and while tm-tui holds it, even a program that does not lock cannot open it
    # (TIOCEXCL; root is exempt from it, so this part needs an ordinary user).
    with Link.open(server.port):
        if os.geteuid() != 0:
            with pytest.raises(serial.SerialException, match="busy"):
                serial.Serial(server.port, 9600)
    serial.Serial(server.port, 9600).close()  # released on close


def test_a_status_other_than_ok_raises_whatever_digit_it_is(link):
    # @CLOSE with nothing between the fingers answers 0: a failure unless the caller allows it
    with pytest.raises(ArmStatusError) as info:
        link.transact(encode_close(), expect_lines=1, timeout=5)
    assert info.value.status == 0
    assert link.transact(encode_close(), expect_lines=1, timeout=5, ok=(0, 1)) == ["0"]


def test_lines_beyond_the_reply_are_stale_for_the_next_command(server, link):
    assert link.transact(encode_read(), expect_lines=1, timeout=1) == ["1"]  # the data line left
    server.arm.counters = (7, 0, 0, 0, 0, 0)
    assert link.transact(encode_read(), expect_lines=2, timeout=1) == ["1", "7,0,0,0,0,0,0"]
    assert link.stale_bytes == len(b"0,0,0,0,0,0,0\r")  # counted (and logged), never taken


def test_a_line_without_its_cr_is_not_sent(link, wire):
    with pytest.raises(ValueError, match="ends with CR"):
        link.transact(b"@READ", expect_lines=2, timeout=1)
    assert wire.sent() == []


def test_a_data_line_that_is_not_numbers_is_a_protocol_error():
    # a peer on a raw pty that answers a good status and then line noise
    import tty

    master, slave = os.openpty()
    tty.setraw(slave)

    def peer():
        got = b""
        while not got.endswith(b"\r"):
            got += os.read(master, 64)
        os.write(master, b"1\r0,0,x,0\r")

    thread = threading.Thread(target=peer, daemon=True)
    try:
        with Link.open(os.ttyname(slave), exclusive=False) as lk:
            thread.start()
            with pytest.raises(ProtocolError, match="not a line of comma-separated integers"):
                lk.transact(encode_read(), expect_lines=2, timeout=2)
    finally:
        thread.join(2)
        os.close(master)
        os.close(slave)
