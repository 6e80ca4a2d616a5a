"""The console's log model: received chunks reassembled into lines, each decoded; raw, decoded and
hex views; search; a bounded ring; the log file flushed line by line; the thread hand-off."""

import threading
import time

import pytest

from tm_tui.core.arm import default_profile
from tm_tui.protocol.decode import Decoder
from tm_tui.ui.serial.log import (
    DECODED,
    ERROR,
    HEX,
    NOTE,
    OVERRIDE,
    RAW,
    RX,
    TX,
    ConsoleLog,
    Inbox,
    clock,
    hexdump,
    printable,
)

NOON = time.mktime((2025, 5, 1, 12, 0, 0, 0, 0, -1))  # local noon, whatever the time zone


@pytest.fixture
def log():
    return ConsoleLog(Decoder(default_profile()))


def exchange(log, t=NOON):
    log.feed(TX, b"@READ\r", t)
    log.feed(RX, b"1\r19", t + 0.0123)  # chunks split anywhere
    log.feed(RX, b"6,0,0,0,0,0,0\r", t + 0.0204)


def test_chunks_become_lines_stamped_when_their_cr_arrives(log):
    exchange(log)
    assert [(e.kind, e.data) for e in log] == [
        (TX, b"@READ\r"),
        (RX, b"1\r"),
        (RX, b"196,0,0,0,0,0,0\r"),
    ]
    assert [clock(e.ts) for e in log] == ["12:00:00.000", "12:00:00.012", "12:00:00.020"]
    assert log[2].meaning.startswith("trunk 10.0°, shoulder 0.0°")


def test_three_views_of_the_same_lines(log):
    exchange(log)
    decoded = [log.text(e, DECODED) for e in log]
    assert decoded[0].startswith("12:00:00.000 → @READ ")
    assert decoded[0].endswith("  read the six step counters")
    assert decoded[1].endswith("  ok: the counters follow")
    # the meanings line up in one column after short lines
    assert len({d.index(e.meaning) for d, e in zip(decoded, log, strict=True)}) == 1
    assert log.text(log[0], RAW) == "12:00:00.000 → @READ\\r"
    assert log.text(log[1], HEX) == "12:00:00.012 ← 31 0D"
    assert log.text(log[0], DECODED, ascii=True).startswith("12:00:00.000 -> @READ")
    assert "10.0 deg" in log.text(log[2], DECODED, ascii=True)
    assert log.widest(HEX) == len(log.text(log[2], HEX))


def test_bytes_that_are_not_text_are_shown_escaped():
    assert printable(b"@READ\r") == "@READ\\r" and printable(b"1\r", show_cr=False) == "1"
    assert printable(b"\xd5\x00\n\\") == "\\xd5\\x00\\n\\\\"
    assert hexdump(b"@\r") == "40 0D"


def test_a_reply_cut_off_without_cr_is_shown_when_the_next_line_goes_out(log):
    log.feed(TX, b"@READ\r", NOON)
    log.feed(RX, b"1\r0,0,0", NOON + 0.01)
    assert len(log) == 2  # the unfinished line waits for its CR ...
    log.note("no complete reply within 1.05 s", ERROR, NOON + 1.1)
    cut = log[2]
    assert cut.kind == RX and not cut.complete and cut.data == b"0,0,0"
    assert log.text(cut, RAW).endswith("0,0,0 (no CR)") and log[3].kind == NOTE


def test_late_replies_after_a_timeout_are_marked(log):
    log.feed(TX, b"@STEP 240,100,0,0,0,0,0\r", NOON)
    log.expire()
    log.feed(RX, b"1\r", NOON + 5)
    assert "late" in log[-1].meaning and log[-1].level == "warning"


def test_search_backwards_forwards_and_wrapping(log):
    for i in range(5):
        exchange(log, NOON + i)
    n = len(log)
    hit = log.search("counters follow")
    assert hit == n - 2  # the newest match first
    assert log.search("counters follow", start=hit) == n - 5
    assert log.search("COUNTERS FOLLOW", start=1, backwards=True) == n - 2  # wraps, any case
    assert log.search("@read", start=hit, backwards=False) == 0  # wraps forwards
    assert log.search("0D", mode=HEX) is not None and log.search("0D", mode=DECODED) is None
    assert log.search("nothing like this") is None and log.search("") is None


def test_the_ring_keeps_the_newest_lines_and_their_numbers():
    log = ConsoleLog(None, capacity=10_000)
    for i in range(10_500):
        log.feed(TX, f"@STEP 240,{i},0,0,0,0,0\r".encode(), NOON + i / 1000)
    assert len(log) == 10_000 and log.dropped == 500 and log.total == 10_500
    assert log[0].seq == 500 and log.first_seq == 500 and log[0].data.startswith(b"@STEP 240,500,")
    assert log.index_of(10_499) == 9_999 and log.index_of(10) is None


def test_log_file_has_both_directions_notes_and_overrides_each_flushed(log, tmp_path):
    path = tmp_path / "serial.log"
    log.start_file(path, "/dev/pts/4 9600 8N1")
    exchange(log)
    log.note("OVERRIDE: @STEP 240,0,687,404,149,149,404 sent despite: table", OVERRIDE, NOON + 1)
    lines = path.read_text(encoding="utf-8").splitlines()  # readable before the file is closed
    assert lines[0].startswith("# tm-tui serial log, opened ") and lines[0].endswith("9600 8N1")
    fields = [line.split("\t") for line in lines[1:]]
    assert fields[0] == ["2025-05-01 12:00:00.000", "TX", "@READ\\r", "read the six step counters"]
    assert fields[1][1:3] == ["RX", "1\\r"] and fields[2][1:3] == ["RX", "196,0,0,0,0,0,0\\r"]
    assert fields[2][3].startswith("trunk 10.0°")
    assert fields[3][1] == "OVERRIDE" and "sent despite: table" in fields[3][2]
    log.stop_file()
    exchange(log, NOON + 2)  # not logged any more
    lines = path.read_text(encoding="utf-8").splitlines()
    assert len(lines) == 6 and lines[-1].startswith("# closed ")
    log.start_file(path)  # appends: what was there stays
    assert path.read_text(encoding="utf-8").splitlines()[:6] == lines


def test_a_log_file_that_cannot_be_written_says_where_and_why(log, tmp_path):
    with pytest.raises(OSError):
        log.start_file(tmp_path / "no such folder" / "serial.log")
    assert log.file is None


def test_inbox_wakes_once_per_batch_from_many_threads():
    inbox = Inbox()
    wakes = []

    def pusher(k):
        for i in range(500):
            if inbox.push((k, i)):
                wakes.append(1)

    threads = [threading.Thread(target=pusher, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    taken = []
    while any(t.is_alive() for t in threads) or len(inbox):
        taken += inbox.take()
    for t in threads:
        t.join()
    taken += inbox.take()
    assert len(taken) == 2000 and len(wakes) <= len(taken)
    for k in range(4):  # each thread's items in the order pushed
        assert [i for kk, i in taken if kk == k] == list(range(500))
    assert inbox.push("x") and not inbox.push("y")  # one wake until the next take
    assert inbox.take() == ["x", "y"]
