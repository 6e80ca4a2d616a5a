"""Over a slow link the app drops frames rather than queueing them, and the screen still ends
exactly right.

The real app runs in a pseudo-terminal whose reader takes the output slowly (about 8.5 kB/s,
a 68 kbit/s SSH link) while a student holds down the jog key (40 presses, 20 ms apart, as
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
SLOW_CHUNK, SLOW_PAUSE_S = 256, 0.03  # the slow reader: 512 bytes, then a pause
QUIET_S = 1.5  # the output has ended when nothing more comes for this long


def read_until_quiet(app: PtyApp, chunk: int = 65536, pause: float = 0.0) -> int:
    """Read the app's output (``chunk`` bytes at a time, pausing between reads: a slow
    link) until it goes quiet, as the terminal does (answering its questions when it reads
    them); the number of bytes read."""
    total = 0
    while True:
        ready, _, _ = select.select([app.fd], [], [], QUIET_S)
        if not ready:
            return total
        data = os.read(app.fd, chunk)
        total += len(data)
        app.take(data)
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
    slow.write(b"+")
    read_until_quiet(slow)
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

    # what a frame per press would cost: single jogs from there, each drawn on its own
    singles = []
    for _ in range(4):
        fast.write(b"+")
        singles.append(read_until_quiet(fast))
    per_jog = sum(singles) / len(singles)
    # merged while the slow link is busy: a few frames, far fewer bytes than one per press.
    # (A jog's frame is small, about 0.3-1 kB, and the kernel's pty buffer alone holds 18 kB:
    # only the terminal's answer to the question after each frame shows the app that a frame
    # is still on its way.)
    assert per_jog < 3000
    assert forty_jogs < 0.6 * PRESSES * per_jog, (forty_jogs, singles)


def test_a_terminal_that_stops_answering_still_gets_every_key_drawn(started):
    """The app waits for the terminal's answer after each frame; a terminal that answered
    at start and then stops (a multiplexer that drops answers, a detached screen) must not
    leave the screen frozen: the app stops waiting and draws on."""
    app = started("mute")
    app.answers = False
    typing = hold_the_jog_key(app)
    typing.join()
    assert app.wait_for(lambda text: "20.0deg" in text), app.screen.text()


def test_a_terminal_that_never_answers_gets_a_frame_for_every_key(started, tmp_path):
    (tmp_path / "never").mkdir()
    app = PtyApp(tmp_path / "never", "--ascii", answers=False)
    try:
        assert app.started()
        read_until_quiet(app)
        app.write(b"+")
        assert app.wait_for(lambda text: "0.5deg" in text), app.screen.text()
        app.write(b"+")
        assert app.wait_for(lambda text: "1.0deg" in text), app.screen.text()
    finally:
        app.close()
