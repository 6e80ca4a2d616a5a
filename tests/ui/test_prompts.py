"""Every prompt with a default selects it, so the first key typed replaces it (it used to be
appended: ``untitled.tomlpick``). Each prompt is driven by key presses, as a student types.

The dialogs' text boxes are all one widget (``PromptInput``); the D-H Assist edit line is the
grid's ``LineEditor``, which selects its default the same way.
"""

import shutil
from pathlib import Path

import pytest
from textual.app import App
from textual.widgets import Input

from tm_tui.core.program import load_program
from tm_tui.protocol.link import LineSettings
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.dh.grid import DHGrid
from tm_tui.ui.dh.pane import DHAssistPane
from tm_tui.ui.serial.dialogs import PortChoice, PortPickerScreen, PromptScreen
from tm_tui.ui.serial.pane import SerialPane
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.widgets.dialogs import AskScreen, PathScreen
from tm_tui.ui.widgets.prompt import PromptInput

EXAMPLE = Path("programs/waypoints/pick_and_place.toml").resolve()


def box(app) -> Input:
    """The text box of the dialog on top."""
    return app.screen.query_one(Input)


async def focused(pilot, widget) -> None:
    """Let the app settle until ``widget`` has the focus (a tab takes it on its next idle)."""
    for _ in range(100):
        if widget.has_focus:
            return
        await pilot.pause()
    raise AssertionError(f"{widget} never got the focus")


async def waypoints(pilot, app, program: Path | None = None) -> WaypointsPane:
    if program is not None:
        app.session.open_program(program)
    await pilot.press("f4")
    pane = app.query_one(WaypointsPane)
    await focused(pilot, pane.grid)
    return pane


async def dh(pilot, app) -> DHAssistPane:
    await pilot.press("f3")
    pane = app.query_one(DHAssistPane)
    await focused(pilot, pane.query_one(DHGrid))
    return pane


async def serial(pilot, app) -> None:
    await pilot.press("f5")
    await focused(pilot, app.query_one(SerialPane).command_input)


async def type_over(pilot, shown, text: str) -> None:
    """Type ``text`` into the open prompt, see it there instead of the default (not the default
    with ``text`` after it), and press Enter."""
    await pilot.press(*text)
    assert shown() == text
    await pilot.press("enter")


def copy_of_example(tmp_path) -> Path:
    """The example program in a folder of the test's own (its journal goes there too)."""
    path = tmp_path / "pick_and_place.toml"
    shutil.copy(EXAMPLE, path)
    return path


# --- the four prompts of the issue ---------------------------------------------------------------


async def test_first_save_of_an_untitled_program_replaces_the_default_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await waypoints(pilot, app)
        await pilot.press("a", "ctrl+s")
        assert isinstance(app.screen, PathScreen) and box(app).value == "untitled.toml"
        await pilot.press(*"pick")
        assert box(app).value == "pick"  # not untitled.tomlpick
        await pilot.press(*".toml", "enter")
        assert not isinstance(app.screen, PathScreen)
        assert load_program(tmp_path / "pick.toml", app.session.profile) == app.session.program


async def test_a_program_name_typed_without_suffix_is_saved_as_toml(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await waypoints(pilot, app)
        await pilot.press("a", "ctrl+s", *"pick", "enter")
        assert not isinstance(app.screen, PathScreen)
        assert load_program(tmp_path / "pick.toml", app.session.profile) == app.session.program
        assert not app.session.unsaved_changes() and not (tmp_path / "pick").exists()


async def test_dh_export_replaces_the_default_file_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await dh(pilot, app)
        await pilot.press("e")
        assert pane.edit_text == "microbot-teachmover.md"
        await type_over(pilot, lambda: pane.edit_text, "puma.tex")
        assert "\\begin{tabular}" in (tmp_path / "puma.tex").read_text()
        assert "exported the LaTeX table to puma.tex" in pane.message


async def test_dh_frame_count_replaces_the_default_count():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await dh(pilot, app)
        await pilot.press("n")
        assert pane.edit_text == "5"
        await pilot.press("6")
        assert pane.edit_text == "6"  # not 56 (refused)
        await pilot.press("enter")
        assert pane.table.n == 6 and pane.edit_text is None


async def test_open_tab_completes_what_was_typed_over_the_default(tmp_path, monkeypatch):
    shutil.copy(EXAMPLE, tmp_path / "pick_and_place.toml")
    (tmp_path / "other.toml").write_text("")
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await waypoints(pilot, app)
        await pilot.press("ctrl+o")
        assert isinstance(app.screen, PathScreen) and box(app).value == "."
        await pilot.press("p", "i", "tab")
        assert box(app).value == "pick_and_place.toml"  # not ".pi": nothing found
        await pilot.press("enter")
        assert app.session.program.name == "Pick and place"


# --- every other prompt with a default ------------------------------------------------------------


async def test_backspace_clears_the_default_and_tab_completes_what_is_typed(tmp_path, monkeypatch):
    (tmp_path / "programs").mkdir()
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await waypoints(pilot, app)
        await pilot.press("ctrl+o")
        await pilot.press("backspace", *"pro", "tab")
        assert box(app).value == "programs/"


async def test_save_as_replaces_the_programs_own_path(tmp_path, monkeypatch):
    program = copy_of_example(tmp_path)
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await waypoints(pilot, app, program)
        await pilot.press("S")
        assert isinstance(app.screen, PathScreen) and box(app).value == "pick_and_place.toml"
        await type_over(pilot, lambda: box(app).value, "copy.toml")
        assert (tmp_path / "copy.toml").exists() and app.session.editor.path.name == "copy.toml"


async def test_the_programs_name_is_replaced_by_what_is_typed(tmp_path):
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await waypoints(pilot, app, copy_of_example(tmp_path))
        await pilot.press("N")
        assert isinstance(app.screen, AskScreen)
        assert box(app).value.startswith("Pick and place")
        await type_over(pilot, lambda: box(app).value, "Stack")
        assert app.session.program.name == "Stack" and app.session.program.description == ""


async def test_the_default_speed_is_replaced_by_what_is_typed(tmp_path):
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await waypoints(pilot, app, copy_of_example(tmp_path))
        await pilot.press("D")
        assert isinstance(app.screen, AskScreen) and box(app).value == "240"
        await type_over(pilot, lambda: box(app).value, "200")
        assert app.session.program.default_speed == 200


async def test_a_waypoint_cell_opened_with_enter_is_replaced_by_what_is_typed(tmp_path):
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await waypoints(pilot, app, copy_of_example(tmp_path))
        pane.grid.move_cursor(row=1, column=[c.key for c in pane.grid.columns_shown].index("grip"))
        await pilot.press("enter")
        assert box(app).value == "40"
        await pilot.press(*"25", "enter")
        assert app.session.program.waypoints[1].grip_mm == 25


async def test_dh_save_replaces_the_default_file_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await dh(pilot, app)
        await pilot.press("ctrl+s")
        assert pane.edit_text == "microbot-teachmover.toml"
        await pilot.press(*"arm", "enter")
        assert (tmp_path / "arm.toml").exists() and pane.path == Path("arm.toml")


async def test_dh_cell_opened_with_enter_is_replaced_by_what_is_typed():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await dh(pilot, app)
        pane.select(0, "d")
        await pilot.press("enter")
        assert pane.edit_text == "195"
        await pilot.press(*"200", "enter")
        assert pane.table.rows[0].d == 200


async def test_the_log_file_name_is_replaced_by_what_is_typed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await serial(pilot, app)
        await pilot.press("ctrl+l")
        assert isinstance(app.screen, PromptScreen)
        assert box(app).value.endswith(".log")
        await type_over(pilot, lambda: box(app).value, "my.log")
        assert (tmp_path / "my.log").exists()


async def test_the_arm_symbol_is_replaced_by_what_is_typed():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await serial(pilot, app)
        await pilot.press("ctrl+n")
        assert isinstance(app.screen, PromptScreen) and box(app).value == "@"
        await pilot.press("B")
        assert box(app).value == "B"  # a one-character box: B used to be refused


async def test_a_typed_port_shown_again_is_replaced_by_what_is_typed():
    class Host(App):
        def on_mount(self) -> None:
            current = PortChoice("socket://127.0.0.1:7070", LineSettings())
            self.push_screen(PortPickerScreen(current, scan=lambda: []))

    app = Host()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        path = app.screen.query_one("#port-path", Input)
        assert path.value == "socket://127.0.0.1:7070"
        await pilot.press("tab")  # from the port list to the typed path
        assert path.has_focus
        await pilot.press(*"COM3")
        assert path.value == "COM3"


# --- one widget, so the prompts cannot drift apart ------------------------------------------------


@pytest.mark.parametrize(
    "make",
    [
        lambda: PathScreen("t", value="x.toml"),
        lambda: AskScreen("t", value="x"),
        lambda: PromptScreen("t", "text", "x"),
        lambda: PortPickerScreen(PortChoice("COM9", LineSettings()), scan=lambda: []),
        lambda: __import__("tm_tui.ui.dh.dialogs", fromlist=["x"]).DHOpenScreen(3),
    ],
    ids=["path", "ask", "serial-prompt", "port", "dh-open"],
)
async def test_every_dialog_types_into_the_one_prompt_widget(make):
    class Host(App):
        def on_mount(self) -> None:
            self.push_screen(make())

    app = Host()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        boxes = list(app.screen.query(Input))
        assert boxes and all(isinstance(b, PromptInput) for b in boxes)
        assert all(not b.cursor_blink for b in boxes)  # a steady cursor: no blink timer


async def test_keys_typed_before_the_box_has_the_focus_replace_the_default_in_order():
    # a dialog opened by a key, and the next keys of the same burst reach it before its box
    # has the focus: they go into the box, over the default, not lost on the dialog
    class Host(App):
        def on_mount(self) -> None:
            self.push_screen(PathScreen("Save", value="untitled.toml"))

    app = Host()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        app.screen.set_focus(None)
        await pilot.press(*"pick")
        assert box(app).value == "pick" and box(app).has_focus
