"""@GUARD, the one line a tm-tui guard adds: its reply, how tm-tui asks, and what the serial
console says about it, against a plain (virtual) arm that does not know it."""

from __future__ import annotations

import pytest

from tests.wire import SPEEDUP
from tm_tui.core.arm import default_profile
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.decode import Decoder
from tm_tui.protocol.errors import ArmStatusError, ProtocolError
from tm_tui.protocol.guard_status import GuardStatus, ask_guard, explain_refusal, is_guard_query
from tm_tui.protocol.link import Link

PROFILE = default_profile()


def test_the_status_reply_is_a_status_line_and_one_json_line_without_a_cr_inside():
    status = GuardStatus("10.1.2.7:5000", "alice (local link)", "14:02:11", 120, "held\rby")
    reply = status.reply()
    assert reply.startswith(b"1\r") and reply.count(b"\r") == 2 and reply.endswith(b"\r")
    assert GuardStatus.parse(reply.split(b"\r")[1]) == status
    assert status.summary() == "held by alice (local link) since 14:02"
    mine = GuardStatus("me", "me")
    assert mine.you_hold and mine.summary() == "guarded, held by you"
    assert GuardStatus("me").summary() == "guarded, free"


@pytest.mark.parametrize("line", [b"0,0,0,0,0,0,0", b"{}", b'{"guard": 2, "you": "x"}', b"\xff"])
def test_anything_else_is_not_a_guards_status(line):
    with pytest.raises(ProtocolError):
        GuardStatus.parse(line)


def test_the_query_is_recognised_as_people_type_it():
    assert (
        is_guard_query("@GUARD") and is_guard_query("  @guard \r\n") and is_guard_query("@ GUARD")
    )
    assert not is_guard_query("@GUARDS") and not is_guard_query("GUARD") and not is_guard_query("")
    assert is_guard_query("AGUARD", "A") and not is_guard_query("@GUARD", "A")


def test_a_plain_arm_is_no_guard_and_the_question_costs_no_timeout():
    with start_virtual_arm(PROFILE, speedup=SPEEDUP) as arm, Link.open(arm.port) as link:
        assert ask_guard(link) is None
        assert arm.history == [b"@GUARD\r"] and arm.arm.counters == (0,) * 6
        # a plain arm's 2 is the arm's own: no guard to ask why
        assert explain_refusal(link, ArmStatusError(2, "@STEP 240,1,0,0,0,0,0")) is None
        assert link.transact(b"@READ\r", expect_lines=2, timeout=2)[0] == "1"  # nothing stale


def test_the_console_explains_the_question_and_both_answers():
    d = Decoder(PROFILE)
    assert "guard" in d.sent(b"@GUARD\r").text
    plain = d.received(b"2\r")
    assert plain.level == "info" and "no guard" in plain.text  # not an error: expected
    d.sent(b"@GUARD\r")
    d.received(b"1\r")
    held = GuardStatus("me", "bob", "09:00:00").reply().split(b"\r")[1]
    assert d.received(held).text == "the guard: held by bob since 09:00"
    assert d.sent(b"@READ\r").text == "read the six step counters"  # and on as before
