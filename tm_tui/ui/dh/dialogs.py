"""D-H Assist's dialog: open a preset, a file, or a new empty table."""

from __future__ import annotations

from dataclasses import dataclass

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import Input, Label, OptionList
from textual.widgets.option_list import Option

from tm_tui.core.presets import PRESETS, load_preset
from tm_tui.ui.widgets.dialogs import Dialog
from tm_tui.ui.widgets.prompt import PromptInput


@dataclass(frozen=True)
class OpenChoice:
    """What the user picked: a preset key, a file path, or an empty table of ``frames``."""

    kind: str  # "preset", "file" or "empty"
    value: str = ""
    frames: int = 0


class DHOpenScreen(Dialog[OpenChoice | None]):
    """Pick a built-in arm, an empty table, or type a file path. Escape cancels."""

    DEFAULT_CSS = """
    DHOpenScreen > Vertical {
        width: 64;
    }
    DHOpenScreen OptionList, DHOpenScreen OptionList:focus {
        height: auto;
        max-height: 12;
        border: none;
        padding: 0;
        margin: 1 0;
    }
    DHOpenScreen Input, DHOpenScreen Input:focus {
        border: none;
        height: 1;
        padding: 0 1;
        background: $boost;
    }
    """

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, frames: int = 5) -> None:
        super().__init__()
        self.empty_frames = frames

    def compose(self) -> ComposeResult:
        options = []
        for p in PRESETS:
            n = load_preset(p.key).n
            options.append(Option(f"{p.title} ({n} frames)", id=f"preset:{p.key}"))
        n = self.empty_frames
        options.append(
            Option(f"Empty table, {n} frame{'s' * (n != 1)} (n changes the count)", id=f"empty:{n}")
        )
        with Vertical():
            yield Label("[b]Open a D-H table[/b]")
            yield OptionList(*options, id="dh-open-list")
            yield Label("or type a D-H table file and press Enter:", classes="dialog-hint")
            yield PromptInput(placeholder="programs/dh/teachmover.toml", id="dh-open-path")

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        kind, _, value = (event.option.id or "").partition(":")
        if kind == "empty":
            self.dismiss(OpenChoice("empty", frames=int(value)))
        else:
            self.dismiss(OpenChoice("preset", value))

    def on_input_submitted(self, event: Input.Submitted) -> None:
        path = event.value.strip()
        if path:
            self.dismiss(OpenChoice("file", path))

    def action_cancel(self) -> None:
        self.dismiss(None)
