"""The footer shows whole keys only; a narrow header keeps the arm's state and the live link."""

import re

import pytest

from tests.ui.test_messages import shown
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.header import SessionHeader
from tm_tui.ui.widgets.key_footer import KeyFooter
from tm_tui.workbench.session import ArmState

KEY = {"command": "f2", "dh": "f3", "waypoints": "f4", "serial": "f5"}


def footer_words_are_whole(app, text: str) -> bool:
    """Every shown key's description appears whole, and the palette hint stands apart."""
    footer = app.query_one(KeyFooter)
    keys = [k for k in footer.query("FooterKey") if k.display and k.description]
    return all(f"{k.description}" in text for k in keys) and re.search(r"(\s|▏)\^p palette$", text)


@pytest.mark.parametrize("ascii", [False, True])
@pytest.mark.parametrize("tab", list(KEY))
async def test_at_80_columns_the_footer_drops_whole_keys_never_half_a_word(tab, ascii):
    app = TmTuiApp(connect=False, ascii=ascii)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press(KEY[tab])
        await pilot.pause()
        await pilot.pause()
        footer = app.query_one(KeyFooter)
        text = shown(app, footer)
        assert footer_words_are_whole(app, text), text
        assert not text.endswith("vie ^p palette") and "recor^p" not in text
        # the keys left out are the last ones, and F1 lists them all
        shown_keys = [
            k.display for k in footer.query("FooterKey") if not k.has_class("-command-palette")
        ]
        assert shown_keys == sorted(shown_keys, reverse=True)


async def test_at_60x20_the_header_keeps_the_arm_state_and_the_live_link():
    app = TmTuiApp(port="/dev/tm-tui-no-such-port")  # a long port, and an error message
    async with app.run_test(size=(60, 20)) as pilot:
        for _ in range(50):
            await pilot.pause()
            if app.session.connection.message:
                break
        header = shown(app, app.query_one(SessionHeader))
        assert "arm error" in header and "live link off" in header, header
        assert header.endswith("Esc stop F1 help")
    app = TmTuiApp(speedup=200.0)  # the virtual arm: its pty's name is the long part here
    async with app.run_test(size=(60, 20)) as pilot:
        for _ in range(200):
            await pilot.pause()
            if app.session.connection.state is ArmState.IDLE:
                break
        assert app.session.set_live_link(True)
        await pilot.pause()
        header = shown(app, app.query_one(SessionHeader))
        assert "arm idle" in header and "live link ON" in header, header
