"""Over a slow link the app drops frames rather than queueing them, and the screen still ends
exactly right.

The real app runs in a pseudo-terminal whose reader takes the output slowly (about 17 kB/s,
a 140 kbit/s SSH link) while a student holds down the jog key (40 presses, 20 ms apart, as
key repeat sends them). Every press changes the screen; the app must not queue a frame for
each (they would reach the student seconds late, one by one), but hold back while the link is
busy and send what changed since, merged. The assertions count bytes and compare screens;
the pacing of the reader and the typist only makes the link slow.
"""

from __future__ import annotations

import os
import re
import select
import threading
import time

import pytest

from tests.ui.pty_app import PtyApp

PRESSES = 40
KEY_GAP_S = 0.02  # key repeat: 50 presses a second
SLOW_CHUNK, SLOW_PAUSE_S = 512, 0.03  # the slow reader: 512 bytes, then a pause
QUIET_S = 1.5  # the output has ended when nothing more comes for this long


def read_until_quiet(app: PtyApp, chunk: int = 65536, pause: float = 0.0) -> int:
    """Read the app's output (``chunk`` bytes at a time, pausing between reads: a slow
    link) until it goes quiet; the number of bytes read."""
    total = 0
    while True:
        ready, _, _ = select.select([app.fd], [], [], QUIET_S)
        if not ready:
            return total
        data = os.read(app.fd, chunk)
        total += len(data)
        app.screen.feed(data)
        if pause:
            time.sleep(pause)


def screen_text(app: PtyApp) -> str:
    # each app's virtual arm has its own pty: its name in the header differs
    return re.sub(r"/dev/pts/\d+", "/dev/pts/N", app.screen.text())


def hold_the_jog_key(app: PtyApp) -> threading.Thread:
    def typist() -> None:
        for _ in range(PRESSES):
            app.write(b"+")
            time.sleep(KEY_GAP_S)

    thread = threading.Thread(target=typist)
    thread.start()
    return thread


@pytest.fixture
def started(tmp_path):
    apps = []

    def start(name: str) -> PtyApp:
        (tmp_path / name).mkdir()
        app = PtyApp(tmp_path / name, "--ascii")
        apps.append(app)
        assert app.started()
        read_until_quiet(app)
        return app

    yield start
    for app in apps:
        app.close()


def test_a_slow_link_gets_the_newest_screen_not_every_frame(started):
    slow = started("slow")
    slow.write(b"+")  # one jog: what one frame of a jog costs on the link
    one_jog = read_until_quiet(slow)
    assert "0.5deg" in slow.screen.text()  # the trunk's target moved one step

    typing = hold_the_jog_key(slow)
    forty_jogs = read_until_quiet(slow, SLOW_CHUNK, SLOW_PAUSE_S)
    typing.join()

    # the same presses read at full speed: the screen the slow link must end on
    fast = started("fast")
    fast.write(b"+")
    read_until_quiet(fast)
    hold_the_jog_key(fast).join()
    read_until_quiet(fast)

    assert "20.5deg" in fast.screen.text()  # 41 steps of 0.5 degrees
    assert screen_text(slow) == screen_text(fast)  # no region lost on the slow link
    # a frame per press would be 40 frames; merged while the link is busy, a few
    assert forty_jogs < 8 * one_jog, (forty_jogs, one_jog)
