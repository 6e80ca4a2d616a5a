"""D-H tables are work too: a table typed in by hand is never thrown away by ``q`` without a
question; its edits are journaled, offered back at the next start and listed by
``tm-tui recover``; a save never overwrites a table file someone else changed since."""

from tests.cli_helpers import tm
from tm_tui.core.dhfile import load_dh, save_dh
from tm_tui.core.journal import DH_TABLE, PROGRAM, find_all_recoverable
from tm_tui.core.presets import load_preset
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.dh.pane import DHAssistPane
from tm_tui.ui.widgets.dialogs import ConfirmScreen, RecoveryScreen

# part of the PUMA 560 (Corke's standard D-H), typed cell by cell into the TeachMover's table
PUMA_CELLS = [
    (0, "d", "0"),
    (0, "alpha", "90"),
    (1, "a", "431.8"),
    (1, "alpha", "0"),
    (2, "d", "150.05"),
    (2, "a", "20.3"),
    (2, "alpha", "-90"),
    (3, "d", "431.8"),
    (3, "alpha", "90"),
    (4, "alpha", "-90"),
    (4, "d", "0"),
    (0, "name", "waist"),
    (1, "name", "shoulder"),
    (2, "name", "elbow"),
]


async def dh_pane(app, pilot) -> DHAssistPane:
    await pilot.press("f3")
    await pilot.pause()
    return app.query_one(DHAssistPane)


def type_in(pane: DHAssistPane) -> None:
    for row, column, text in PUMA_CELLS:
        pane.edit_cell(row, column)
        assert pane.submit(text), pane.message


async def test_q_asks_about_a_table_typed_in_by_hand_and_the_next_start_gives_it_back(
    journal_folder, tmp_path
):
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await dh_pane(app, pilot)
        type_in(pane)
        typed = pane.table.chain
        await pilot.press("q")
        assert isinstance(app.screen, ConfirmScreen)
        assert "D-H table" in app.screen.title_text
        await pilot.press("k")  # keep it for next time
    assert app.return_code == 0
    (rec,) = find_all_recoverable(state_folder=journal_folder)
    assert rec.kind is DH_TABLE and rec.check(None) == typed

    # the CLI lists it and can write it out
    env = {"XDG_STATE_HOME": str(journal_folder.parents[1])}
    listing = tm("recover", env=env).stdout
    assert listing.startswith(f"1. {rec.edits} unsaved edits to an untitled D-H table")
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.pause()
        assert isinstance(app.screen, RecoveryScreen)
        await pilot.press("enter")  # restore
        await pilot.pause()
        pane = app.query_one(DHAssistPane)
        assert app.active_tab == "dh"
        assert pane.table.chain == typed and pane.table.dirty
        # safe in this session's journal now: still offered if this one dies too
        await pilot.press("q")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("k")
    (rec,) = find_all_recoverable(state_folder=journal_folder)
    out = tmp_path / "puma.toml"
    tm("recover", "--restore", "1", "--to", out, env=env)
    assert load_dh(out) == typed
    assert find_all_recoverable(state_folder=journal_folder) == []


async def test_quit_asks_about_every_kind_of_unsaved_work_in_turn(journal_folder, tmp_path):
    table = tmp_path / "arm.toml"
    save_dh(load_preset("planar2r"), table)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await dh_pane(app, pilot)
        assert pane.open_file(str(table)) and not pane.table.dirty
        pane.edit_cell(0, "a", "")
        assert pane.submit("333")
        app.session.record_waypoint()  # and a program with a new waypoint
        await pilot.press("q")
        assert "D-H table" in app.screen.title_text and str(table) in app.screen.title_text
        await pilot.press("s")  # save the table: it has a file, so no name is asked
        assert "program" in app.screen.title_text  # then the program
        await pilot.press("k")
    assert app.return_code == 0
    assert load_dh(table).links[0].a == 333
    (rec,) = find_all_recoverable(state_folder=journal_folder)
    assert rec.kind is PROGRAM


async def test_a_table_changed_on_disk_is_not_overwritten_and_reload_keeps_mine(
    journal_folder, tmp_path
):
    table = tmp_path / "arm.toml"
    save_dh(load_preset("planar2r"), table)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await dh_pane(app, pilot)
        assert pane.open_file(str(table))
        pane.edit_cell(0, "a", "")
        assert pane.submit("444")
        theirs = load_preset("planar3r")
        save_dh(theirs, table)  # another session saved the same file meanwhile
        await pilot.press("ctrl+s", "enter")  # the edit line holds the table's own file
        assert isinstance(app.screen, ConfirmScreen) and "changed" in str(app.screen.body)
        assert load_dh(table) == theirs  # nothing written
        await pilot.press("r")  # reload theirs; mine is kept as a journal
        assert pane.table.chain == theirs and not pane.table.dirty
        (rec,) = find_all_recoverable(state_folder=journal_folder)
        assert rec.kind is DH_TABLE and rec.base_changed
        assert rec.check(None).links[0].a == 444


async def test_a_crashed_sessions_table_comes_back_over_its_file_and_undo_returns_to_it(
    journal_folder, tmp_path
):
    from tm_tui.core.dhtable import DHTable
    from tm_tui.core.journal import Journal

    path = tmp_path / "arm.toml"
    save_dh(load_preset("planar2r"), path)
    crashed = DHTable.load(path)
    journal = Journal(path, kind=DH_TABLE)
    journal.attach(crashed)
    crashed.set_cell(1, "a", "555")
    journal.close()  # what a kill leaves
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.pause()
        assert isinstance(app.screen, RecoveryScreen)
        assert "the D-H table arm.toml" in app.screen.found[0].summary()
        await pilot.press("enter")
        await pilot.pause()
        pane = app.query_one(DHAssistPane)
        assert pane.table.chain == crashed.chain and pane.table.dirty
        assert pane.path == path and str(path) in pane.message
        await pilot.press("f3", "u")  # undo: the file as it is on disk
        assert pane.table.chain == load_dh(path) and not pane.table.dirty
        await pilot.press("U")
        await pilot.press("ctrl+s", "enter")
        assert load_dh(path) == crashed.chain
    assert find_all_recoverable(state_folder=journal_folder) == []


async def test_saving_a_table_over_another_existing_file_takes_a_second_enter(tmp_path):
    other = tmp_path / "other.toml"
    other.write_text("# someone's notes\n")
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await dh_pane(app, pilot)
        pane.action_save()
        assert not pane.submit(str(other)) and "press Enter again" in pane.message
        assert other.read_text() == "# someone's notes\n"
        assert pane.submit(str(other)) and load_dh(other) == pane.table.chain
