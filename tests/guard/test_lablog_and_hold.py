"""The lab log's files (flushed per line, rotated, kept) and the driver's hold (idle release),
without an arm: a fake clock stands in for the lab's patience."""

from __future__ import annotations

from tm_tui.guard.allow import AllowList, parse_network
from tm_tui.guard.hold import DriverHold
from tm_tui.guard.lablog import LabLog


def test_each_line_is_in_the_file_as_soon_as_it_is_logged(tmp_path):
    log = LabLog(tmp_path / "lab.log")
    try:
        log.line("10.1.2.7:5000", b"@READ\r", "@READ", "sent", b"1\r0,0,0,0,0,0,0\r")
        text = (tmp_path / "lab.log").read_text(encoding="utf-8")  # the log still open
        fields = text.rstrip("\n").split("\t")
        assert fields[1:] == [
            "10.1.2.7:5000",
            repr(b"@READ\r"),
            "@READ",
            "sent",
            repr(b"1\r0,0,0,0,0,0,0\r"),
        ]
    finally:
        log.close()


def test_the_log_rotates_and_keeps_as_many_old_files_as_asked(tmp_path):
    log = LabLog(tmp_path / "lab.log", max_bytes=400, keep=2)
    try:
        for i in range(40):
            log.line("alice (local link)", f"@STEP 240,{i},0,0,0,0,0\r".encode(), None, "ok", b"")
    finally:
        log.close()
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == ["lab.log", "lab.log.1", "lab.log.2"]
    assert all(p.stat().st_size <= 400 for p in tmp_path.iterdir())
    assert "@STEP 240,39," in (tmp_path / "lab.log").read_text(encoding="utf-8")


def test_a_tab_or_line_end_in_a_field_cannot_break_a_record(tmp_path):
    log = LabLog(tmp_path / "lab.log")
    log.event("x\ty", "refused:\nwhy\r")
    log.close()
    (line,) = (tmp_path / "lab.log").read_text(encoding="utf-8").splitlines()
    assert line.split("\t")[1] == "x y" and line.split("\t")[4] == "refused:\\nwhy\\r"


class Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def test_the_driver_holds_the_arm_until_idle_for_the_labs_time():
    clock = Clock()
    hold = DriverHold(60, clock=clock)
    assert hold.blocker("a") is None
    hold.take("a")
    assert hold.blocker("b").client == "a" and hold.blocker("a") is None
    clock.now += 50
    hold.touch("a")  # still at work
    clock.now += 50
    assert hold.blocker("b").client == "a"
    clock.now += 11  # 61 s without a line
    assert hold.blocker("b") is None and hold.holder() is None
    hold.take("b")
    assert hold.blocker("a").client == "b"
    assert not hold.release("a") and hold.release("b") and hold.holder() is None


def test_the_allow_list_matches_networks_and_nothing_else():
    lab = AllowList([parse_network("10.1.2.0/24")])
    assert lab.allows("10.1.2.77") and lab.allows("::ffff:10.1.2.77")
    assert not lab.allows("10.1.3.1") and not lab.allows("127.0.0.1") and not lab.allows("x")
    local = AllowList()
    assert local.allows("127.0.0.1") and local.allows("::1") and not local.allows("10.1.2.77")
