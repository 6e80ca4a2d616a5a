"""``tm-tui guard`` in front of the virtual arm: clients on loopback TCP (raw and RFC 2217) and on
the guard's local pseudo-terminal, sending what a stock serial terminal or a student's script
sends. Whatever a client sends, no unsafe move reaches the arm; one client drives at a time; the
lab log holds every line with its verdict."""

from __future__ import annotations

import pytest

from tests.guard.conftest import PROFILE, Guarded, PtyClient, RawClient, start
from tm_tui.core.steps import relative_steps, steps_from_joints
from tm_tui.guard import Endpoint
from tm_tui.protocol.commands import QWriteRecord
from tm_tui.protocol.guard_status import GuardStatus
from tm_tui.protocol.link import Link
from tm_tui.protocol.operations import ArmOperations, Timing

HOME = (0,) * 6
SAFE = steps_from_joints(PROFILE, (10, 20, -30, 10, 0), 10)
INTO_THE_TABLE = steps_from_joints(PROFILE, (0, -35, 0, 0, 0), 0)  # the hand below the table


def terminal_step(rel, speed=240) -> bytes:
    """A @STEP as old clients type it: comma-space, a trailing comma."""
    return f"@STEP {speed}, {', '.join(map(str, rel))},\r".encode()


def verdicts(g: Guarded, received: bytes) -> list[str]:
    return [f[4] for f in g.log_lines() if f[2] == repr(received)]


def test_the_guard_reads_the_counters_first_and_serves_reads(guarded, clients):
    guarded.arm.arm.counters = SAFE  # wherever the arm was left
    g = start_again = guarded
    c = clients(RawClient, g.raw_url)
    assert c.ask(b"@READ\r", 2) == b"1\r" + ",".join(map(str, g.guard.arm.counters)).encode() + (
        b",0\r"
    )
    assert start_again.arm.history[0] == b"@READ\r"  # the guard's own read, before any client


@pytest.mark.parametrize("via", ["raw", "local link"])
def test_an_unsafe_step_from_a_serial_terminal_never_reaches_the_arm(guarded, clients, via):
    g = guarded
    c = clients(RawClient, g.raw_url) if via == "raw" else clients(PtyClient, g.guard.local.path)
    line = terminal_step(relative_steps(INTO_THE_TABLE, HOME))
    assert c.ask(line) == b"2\r"  # the arm's own "not carried out"
    assert g.arm_lines(b"STEP") == [] and g.arm.arm.counters == HOME
    (verdict,) = verdicts(g, line)
    assert verdict.startswith("refused:") and "table" in verdict
    # the same client's safe move goes through, exactly as the arm spells it
    ok = terminal_step(relative_steps(SAFE, HOME))
    assert c.ask(ok) == b"1\r" and g.arm.arm.counters == SAFE
    assert g.arm_lines(b"STEP") == [b"@STEP 240," + ",".join(map(str, SAFE)).encode() + b"\r"]


def test_a_qwrite_of_an_unsafe_step_is_not_stored(guarded, clients):
    g = guarded
    c = clients(RawClient, g.raw_url)
    words = QWriteRecord(1, 240, INTO_THE_TABLE).words()
    line = ("@QWRITE " + ", ".join(map(str, words)) + ",\r").encode()
    assert c.ask(line) == b"2\r"
    assert g.arm_lines(b"QWRITE") == [] and g.arm.arm.memory == []
    assert "stored step 1" in verdicts(g, line)[0]
    safe = ("@QWRITE " + ",".join(map(str, QWriteRecord(1, 240, SAFE).words())) + "\r").encode()
    assert c.ask(safe) == b"1\r" and g.arm.arm.memory == [QWriteRecord(1, 240, SAFE)]


def test_a_run_of_a_stored_program_with_an_unsafe_step_is_not_sent(guarded, clients):
    g = guarded
    # taught with the pendant before the guard's time: step 2 goes into the table
    g.arm.arm.load_memory([QWriteRecord(1, 240, SAFE), QWriteRecord(2, 240, INTO_THE_TABLE)])
    c = clients(RawClient, g.raw_url)
    assert c.ask(b"@RUN\r") == b"2\r"
    assert g.arm_lines(b"RUN") == [] and g.arm.arm.counters == HOME
    assert g.arm_lines(b"QDUMP")  # the guard read the memory to check it
    verdict = verdicts(g, b"@RUN\r")[0]
    assert "stored step 2" in verdict and "table" in verdict


def test_a_reset_away_from_home_is_not_sent(guarded, clients):
    g = guarded
    c = clients(RawClient, g.raw_url)
    assert c.ask(terminal_step(relative_steps(SAFE, HOME))) == b"1\r"
    assert c.ask(b"@RESET, 0\r") == b"2\r"
    assert g.arm_lines(b"RESET") == [] and g.arm.arm.counters == SAFE
    assert "away from home" in verdicts(g, b"@RESET, 0\r")[0]
    assert c.ask(terminal_step(relative_steps(HOME, SAFE))) == b"1\r"
    assert c.ask(b"@RESET\r") == b"1\r"  # at home it is the calibration it is meant for


def test_a_second_client_can_read_but_not_move_while_the_first_holds_the_arm(guarded, clients):
    g = guarded
    first = clients(RawClient, g.raw_url)
    second = clients(RawClient, g.raw_url)
    assert first.ask(terminal_step(relative_steps(SAFE, HOME))) == b"1\r"
    move = terminal_step(relative_steps(HOME, SAFE))
    assert second.ask(move) == b"2\r"
    assert g.arm.arm.counters == SAFE and len(g.arm_lines(b"STEP")) == 1
    assert second.ask(b"@READ\r", 2).startswith(b"1\r" + str(SAFE[0]).encode())
    verdict = verdicts(g, move)[0]
    assert f"held by {first.name} since " in verdict
    # the guard says so to whoever asks (tm-tui does, to show it in its header)
    status = GuardStatus.parse(second.ask(b"@GUARD\r", 2).split(b"\r")[1])
    assert status.holder == first.name and status.you == second.name and status.since
    assert "held by" in status.refused
    assert status.summary().startswith(f"held by {first.name} since ")
    first.close()  # the driver leaves: the arm is free
    assert _until(
        lambda: [first.name, "disconnected; the arm is free"] in [f[1:5:3] for f in g.log_lines()]
    )
    assert second.ask(move) == b"1\r" and g.arm.arm.counters == HOME


def test_the_guards_own_command_is_never_sent_to_the_arm(guarded, clients):
    c = clients(RawClient, guarded.raw_url)
    status = GuardStatus.parse(c.ask(b"@GUARD\r", 2).split(b"\r")[1])
    assert status.holder is None and status.you == c.name and status.refused is None
    assert guarded.arm_lines(b"GUARD") == []


def test_garbage_is_answered_like_the_arm_answers_it_and_the_guard_goes_on(guarded, clients):
    g = guarded
    c = clients(RawClient, g.raw_url)
    for noise in (b"\x00\xff\xfe@@@\r", b"hello\r", b"@STEP 240,1.5,0,0,0,0,0\r", b"@FLY\r"):
        assert c.ask(noise) == b"2\r"
    c.sock.sendall(b"\x55" * 2000)  # no CR at all: dropped as noise
    assert c.ask(b"\r@READ\r", 2) == b"1\r0,0,0,0,0,0,0\r"
    assert g.arm.history == [b"@READ\r", b"@READ\r"]  # only reads ever reached the arm
    assert any("without a CR" in f[4] for f in g.log_lines())


def test_the_guard_survives_a_client_that_disconnects_mid_move(tmp_path, clients):
    arm, guard, log = start(tmp_path, speedup=40.0)  # a move long enough to hang up during
    g = Guarded(arm, guard, log)
    try:
        leaver = clients(RawClient, g.raw_url)
        far = steps_from_joints(PROFILE, (60, 40, -60, 0, 0), 30)
        leaver.sock.sendall(terminal_step(relative_steps(far, HOME)))
        assert _until(lambda: arm.arm.moving)
        leaver.close()
        other = clients(RawClient, g.raw_url)
        # its read waits for the move to end, then sees where the arm is
        assert other.ask(b"@READ\r", 2) == b"1\r" + ",".join(map(str, far)).encode() + b",0\r"
        assert other.ask(terminal_step(relative_steps(HOME, far))) == b"1\r"
        assert arm.arm.counters == HOME
    finally:
        guard.close()
        arm.close()


def test_a_client_outside_the_allow_list_is_refused_at_connect(tmp_path):
    arm, guard, log = start(
        tmp_path,
        endpoints=[Endpoint("127.0.0.1", 0, rfc2217=False)],
        allow=["10.1.2.0/24"],  # a lab network this machine's loopback is not on
    )
    g = Guarded(arm, guard, log)
    try:
        c = RawClient(g.raw_url)
        try:
            c.sock.sendall(b"@READ\r")
        except OSError:
            pass  # already closed
        try:
            got = c.read(1)
        except ConnectionResetError:  # closed with our line unread: the kernel resets it
            got = b""
        assert got == b""  # closed at once: not a byte answered
        c.close()
        assert arm.history == [b"@READ\r"]  # the guard's own, at start
        refusals = [f for f in g.log_lines() if "refused at connect" in f[4]]
        assert refusals and "10.1.2.0/24" in refusals[0][4]
        assert refusals[0][1].startswith("127.0.0.1:")
    finally:
        guard.close()
        arm.close()


def test_tm_tui_over_rfc2217_through_the_guard(guarded):
    g = guarded
    with Link.open(g.rfc2217_url) as link:
        ops = ArmOperations(link, PROFILE, timing=Timing(time_scale=0.01))
        assert ops.read_position().steps == HOME
        ops.move_steps(SAFE, 240)
        assert g.arm.arm.counters == SAFE
    # the arm got exactly tm-tui's lines, and nothing of the telnet negotiation
    assert all(ln.startswith((b"@READ", b"@STEP")) for ln in g.arm.history)


def test_an_rfc2217_client_cannot_change_the_arms_baud_rate(guarded):
    from tm_tui.protocol.errors import LinkError

    with pytest.raises(LinkError, match="would not set the line"):
        Link.open(guarded.rfc2217_url + "?timeout=1", 2400)


def test_the_log_holds_every_line_with_its_client_and_verdict(guarded, clients):
    g = guarded
    a = clients(RawClient, g.raw_url)
    b = clients(PtyClient, g.guard.local.path)
    sent = [
        (a, b"@READ\r", 2),
        (a, terminal_step(relative_steps(SAFE, HOME)), 1),
        (b, b"@STEP 240,1,0,0,0,0,0\r", 1),
        (b, b"garbage\r", 1),
    ]
    for client, line, n in sent:
        client.ask(line, n)
    rows = [f for f in g.log_lines() if f[2] != "-"]
    assert [r[2] for r in rows] == [repr(line) for _, line, _ in sent]
    assert [r[1] for r in rows[:2]] == [a.name, a.name]
    assert rows[2][1].endswith("(local link)") and rows[2][1] == rows[3][1]
    assert [r[4].split(":")[0] for r in rows] == ["sent", "sent", "refused", "refused"]
    assert rows[1][3] == "@STEP 240," + ",".join(map(str, SAFE))  # what went to the arm
    assert rows[2][3] == "-" and rows[3][5] == repr(b"2\r")
    for r in rows:  # the time to the millisecond
        assert len(r[0].split(".")[-1]) == 3


def _until(predicate, timeout: float = 10.0) -> bool:
    import time

    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.002)
    return True


def test_a_move_after_set_waits_for_fresh_counters_and_without_them_is_not_sent(guarded, clients):
    g = guarded
    c = clients(RawClient, g.raw_url)
    assert c.ask(b"@SET\r") == b"1\r"  # the pendant may move the arm from now on
    g.arm.arm.counters = SAFE  # ... and it did
    back = terminal_step(relative_steps(HOME, SAFE))
    assert c.ask(back) == b"1\r" and g.arm.arm.counters == HOME  # checked from where it was
    canonical = b"@STEP 240," + ",".join(map(str, relative_steps(HOME, SAFE))).encode() + b"\r"
    assert g.arm.history[-2:] == [b"@READ\r", canonical]
    g.arm.drop_reply()  # the guard's next read of the counters gets no answer
    assert c.ask(back) == b"2\r"  # so the move is not sent, and the client is told at once
    assert g.arm.history[-1] == b"@READ\r" and g.arm.arm.counters == HOME
    assert verdicts(g, back)[-1].startswith("not sent: no complete reply")


@pytest.mark.parametrize("scheme", ["rfc2217", "socket"])
def test_tm_tui_refused_at_connect_hears_that_the_allow_list_may_be_why(tmp_path, scheme):
    from tm_tui.protocol.errors import LinkError

    arm, guard, log = start(tmp_path, allow=["10.1.2.0/24"])
    links = []
    try:
        url = next(u for u in guard.urls if u.startswith(scheme))
        with pytest.raises(LinkError, match="not on its --allow list"):
            links.append(Link.open(url + ("?timeout=1" if scheme == "rfc2217" else "")))
            links[0].transact(b"@READ\r", expect_lines=2, timeout=5)  # raw: at the first line
        assert arm.history == [b"@READ\r"]  # the guard's own
    finally:
        for link in links:
            link.close()
        guard.close()
        arm.close()
