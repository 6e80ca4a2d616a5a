"""D-H Assist: typing a number on a cell stores what was typed (a minus sign too), and the nudge
keys are keys that cannot start a number. Every key goes through the real key path (Pilot)."""

import pytest
from textual.events import Key

from tm_tui.core.dhtable import DHTable
from tm_tui.core.presets import load_preset
from tm_tui.ui.dh.pane import DHAssistPane
from tm_tui.ui.widgets.help import HelpScreen

from .test_dh_pane import Host


def puma() -> DHTable:
    return DHTable.from_chain(load_preset("puma560"))


@pytest.mark.parametrize(
    ("typed", "stored"),
    [("-90", -90.0), ("-1.5", -1.5), (".5", 0.5), ("+45", 45.0), ("-0.25", -0.25)],
)
async def test_a_number_typed_on_a_cell_is_stored_as_typed(typed, stored):
    app = Host(puma())
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(2, "alpha")
        before = pane.table.rows[2].alpha
        await pilot.press(*typed, "enter")
        assert pane.table.rows[2].alpha == stored, pane.message
        assert pane.table.rows[2].alpha != before or stored == before
        assert pane.edit_text is None  # the edit line closed: the value was taken


async def test_a_minus_on_a_length_cell_types_a_negative_length():
    app = Host(puma())
    async with app.run_test(size=(80, 24)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(3, "a")
        await pilot.press("-")
        assert pane.edit_text == "-"  # the editor opened on the sign, nothing was nudged
        await pilot.press(*"20.3", "enter")
        assert pane.table.rows[3].a == -20.3


async def test_the_puma_alphas_typed_in_one_burst_keep_their_signs():
    # keys faster than the app handles them (tmux, a paste, a slow SSH link) stay in order
    app = Host(DHTable.empty(3))
    async with app.run_test(size=(80, 24)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(0, "alpha")
        burst = ["minus", *"90", "enter", "down", "full_stop", "5", "enter"]
        burst += ["down", "plus", *"90", "enter"]
        chars = {"minus": "-", "full_stop": ".", "plus": "+", "enter": "\r"}
        for key in burst:
            app.post_message(Key(key, chars.get(key, key if len(key) == 1 else None)))
        await pilot.pause()
        assert [r.alpha for r in pane.table.rows] == [-90, 0.5, 90]


async def test_the_nudge_keys_nudge_fine_and_coarse():
    app = Host()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(1, "d")
        d = pane.table.rows[1].d
        await pilot.press("greater_than_sign")
        assert pane.table.rows[1].d == d + 1
        await pilot.press("less_than_sign", "less_than_sign")
        assert pane.table.rows[1].d == d - 1
        await pilot.press("right_parenthesis")
        assert pane.table.rows[1].d == d + 9
        await pilot.press("left_parenthesis")
        assert pane.table.rows[1].d == d - 1
        assert pane.edit_text is None  # no key of a nudge opened the editor


async def test_the_footer_and_help_show_the_nudge_keys():
    from tm_tui.ui.app import TmTuiApp

    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("f3")
        grid = app.query_one(DHAssistPane).query_one("#dh-table")
        for _ in range(100):  # the tab takes the focus on its next idle; the footer follows it
            if grid.has_focus:
                break
            await pilot.pause()
        await pilot.pause()
        footer = " ".join(str(w.render()) for w in app.screen.query("FooterKey") if w.display)
        assert "< >" in footer and "( )" in footer
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        rows = dict(r for title, section in app.screen.rows() for r in section)
        assert "fine step" in rows["<"] and "fine step" in rows[">"]
        assert "coarse step" in rows["("] and "coarse step" in rows[")"]
        assert not any("nudge" in what for key, what in rows.items() if key in "-+=")
