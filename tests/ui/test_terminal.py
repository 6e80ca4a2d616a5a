"""Plain terminals get ASCII by themselves: the Linux console, vt100, dumb, a non-UTF-8 locale."""

import pytest

from tests.ui.pty_app import PtyApp
from tm_tui.ui.terminal import plain_terminal, use_ascii

UTF8 = {"LANG": "en_GB.UTF-8"}


@pytest.mark.parametrize(
    "env",
    [
        {"TERM": "linux", **UTF8},
        {"TERM": "vt100", **UTF8},
        {"TERM": "vt220", **UTF8},
        {"TERM": "dumb", **UTF8},
        {"TERM": "xterm-256color", "LANG": "C"},
        {"TERM": "xterm-256color", "LC_ALL": "POSIX", "LANG": "en_GB.UTF-8"},
        {"TERM": "xterm-256color", "LANG": "en_GB.ISO-8859-1"},
        {"TERM": "xterm-256color"},  # no locale at all: the C locale
    ],
)
def test_a_terminal_that_cannot_show_braille_is_plain(env):
    assert plain_terminal(env)
    assert use_ascii(False, False, env)
    assert not use_ascii(False, True, env)  # --unicode: braille all the same


@pytest.mark.parametrize(
    "env",
    [
        {"TERM": "xterm-256color", **UTF8},
        {"TERM": "tmux-256color", "LC_CTYPE": "C.UTF-8"},
        {"TERM": "screen", "LC_ALL": "en_US.utf8", "LANG": "C"},
        {"TERM": "alacritty", **UTF8},
    ],
)
def test_a_unicode_terminal_gets_braille_unless_ascii_is_asked_for(env):
    assert not plain_terminal(env)
    assert not use_ascii(False, False, env)
    assert use_ascii(True, False, env)


def _braille_or_boxes(text: str) -> bool:
    return any("\u2800" <= ch <= "\u28ff" or "\u2500" <= ch <= "\u259f" for ch in text)


@pytest.mark.parametrize(("args", "plain"), [((), True), (("--unicode",), False)])
def test_the_linux_console_gets_ascii_and_unicode_brings_braille_back(tmp_path, args, plain):
    app = PtyApp(tmp_path, *args, env={"TERM": "linux"})
    try:
        assert app.started()
        assert app.wait_for(lambda s: "Joints (FK)" in s and "tm-tui" in s)
        app.read(0.5)
        assert _braille_or_boxes(app.screen.text()) is not plain, app.screen.text()
    finally:
        app.close()
