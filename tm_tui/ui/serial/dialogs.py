"""The serial console's dialogs: the port picker, the override confirmation, and a one-line
prompt (log file path, arm symbol). Each returns its answer through ``dismiss``; Esc (the app's
emergency stop) closes any of them without an answer."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

from rich.text import Text
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ScreenResultType
from textual.widget import Widget
from textual.widgets import Button, Input, Label, OptionList, Select, Static
from textual.widgets.option_list import Option

from tm_tui.core.baud import baud_rates
from tm_tui.protocol.link import PARITIES, LineSettings
from tm_tui.protocol.port_url import network_url_problem
from tm_tui.ui.serial.commands import Blocked
from tm_tui.ui.widgets.dialogs import Dialog
from tm_tui.ui.widgets.prompt import PromptInput, TypeAhead

VIRTUAL = "virtual"  # the option id of the built-in virtual arm


class SerialDialog(Dialog[ScreenResultType]):
    """The Serial pane's dialogs: a little inside the screen's edge, on the surface colour,
    with a row of buttons; the rest of their look is every dialog's (``Dialog``)."""

    DEFAULT_CSS = """
    SerialDialog > Vertical {
        max-width: 96%;
        max-height: 96%;
        background: $surface;
    }
    SerialDialog .dialog-buttons {
        height: 1;
        margin-top: 1;
        align-horizontal: right;
    }
    SerialDialog .dialog-buttons Button {
        margin-left: 2;
    }
    SerialDialog Input {
        background: $boost;
    }
    """


@dataclass(frozen=True)
class PortChoice:
    """Where to connect: a device path or pyserial URL (None: the virtual arm), and how."""

    port: str | None
    line: LineSettings

    @property
    def label(self) -> str:
        return f"{self.port or 'virtual arm'} {self.line.label}"


def scan_ports() -> list[tuple[str, str]]:
    """(device, description) of every serial port pyserial finds, sorted by device."""
    try:
        from serial.tools import list_ports

        found = [
            (p.device, "" if p.description in (None, "n/a") else p.description)
            for p in list_ports.comports()
        ]
    except Exception:  # listing is a courtesy: a typed path always works
        return []
    return sorted(found)


def _setting(label: str, options: list[tuple[str, object]], value, id: str) -> Iterator[Widget]:
    """One of the line settings beside its label: a compact drop-down that always has a value."""
    yield Label(label)
    yield Select(options, value=value, allow_blank=False, compact=True, id=id)


class PortPickerScreen(SerialDialog[PortChoice | None]):
    """Pick the virtual arm, a port pyserial finds, or type a path; baud and framing."""

    DEFAULT_CSS = """
    PortPickerScreen OptionList { height: auto; max-height: 8; margin-bottom: 1; }
    PortPickerScreen #port-path { margin-bottom: 1; }
    PortPickerScreen .settings { height: 1; }
    PortPickerScreen .settings Label { margin: 0 1 0 0; }
    PortPickerScreen .settings Select { margin-right: 3; }
    PortPickerScreen #port-baud { width: 10; }
    PortPickerScreen #port-bytesize { width: 5; }
    PortPickerScreen #port-parity { width: 9; }
    PortPickerScreen #port-stopbits { width: 7; }
    """

    BINDINGS = [
        Binding("ctrl+r", "rescan", "rescan ports", id="port.rescan"),
        Binding("ctrl+o", "choose", "connect", id="port.connect"),
    ]

    def __init__(
        self,
        current: PortChoice | None = None,
        *,
        scan: Callable[[], Sequence[tuple[str, str]]] = scan_ports,
    ) -> None:
        super().__init__()
        self.current = current or PortChoice(None, LineSettings())
        self._scan = scan
        self.ports: list[tuple[str, str]] = []

    def compose(self) -> ComposeResult:
        line = self.current.line
        with Vertical() as box:
            box.border_title = "Connect to an arm"
            yield Static(
                "Pick a port (Enter connects, Ctrl+R scans again), or type a device path or "
                "pyserial URL (an arm on the lab network: rfc2217://HOST:PORT or "
                "socket://HOST:PORT). The TeachMover talks 9600 8N1 unless its baud switch "
                "says otherwise.",
                classes="dialog-text",
            )
            yield OptionList(*self._options(), id="port-list")
            yield PromptInput(
                self.current.port
                if self.current.port and self.current.port not in self._listed()
                else "",
                placeholder="or type: /dev/ttyUSB0, COM3, rfc2217://lab-pc:4000",
                id="port-path",
                compact=True,
            )
            with Horizontal(classes="settings"):
                # baud: the arm's rates, and this line's
                yield from _setting(
                    "baud", [(str(b), b) for b in baud_rates(line.baud)], line.baud, "port-baud"
                )
                yield from _setting(
                    "data", [(str(b), b) for b in (8, 7, 6, 5)], line.bytesize, "port-bytesize"
                )
                yield from _setting(
                    "parity",
                    [(name, key) for key, name in PARITIES.items()],
                    line.parity,
                    "port-parity",
                )
                yield from _setting(
                    "stop", [("1", 1), ("1.5", 1.5), ("2", 2)], line.stopbits, "port-stopbits"
                )
            yield Static("", classes="dialog-error", id="port-error")
            with Horizontal(classes="dialog-buttons"):
                yield Button("Connect", variant="primary", id="port-connect", compact=True)
                yield Button("Rescan", id="port-rescan", compact=True)
                yield Button("Cancel", id="port-cancel", compact=True)

    def on_mount(self) -> None:
        self.query_one(OptionList).focus()
        self._highlight(self.current.port)
        self.action_rescan()

    # --- the port list -----------------------------------------------------------------------

    def _listed(self) -> set[str]:
        return {device for device, _ in self.ports}

    def _options(self) -> list[Option]:
        opts = [Option(Text.assemble(("virtual arm", "bold"), "  built in, no cable"), VIRTUAL)]
        for device, description in self.ports:
            label = Text.assemble((device, "bold"), f"  {description}" if description else "")
            opts.append(Option(label, device))
        return opts

    def _highlight(self, port: str | None) -> None:
        ol = self.query_one(OptionList)
        try:
            ol.highlighted = ol.get_option_index(port or VIRTUAL)
        except Exception:
            ol.highlighted = 0

    def action_rescan(self) -> None:
        self.query_one("#port-error", Static).update(Text("scanning for serial ports ...", "dim"))
        self._rescan()

    @work(thread=True, exclusive=True, group="port-scan")
    def _rescan(self) -> None:
        ports = list(self._scan())
        self.app.call_from_thread(self._show_ports, ports)

    def _show_ports(self, ports: list[tuple[str, str]]) -> None:
        ol = self.query_one(OptionList)
        keep = ol.highlighted_option.id if ol.highlighted_option else None
        self.ports = ports
        ol.set_options(self._options())
        self._highlight(keep if keep != VIRTUAL or not self.current.port else self.current.port)
        found = f"{len(ports)} serial port{'s' if len(ports) != 1 else ''} found"
        self.query_one("#port-error", Static).update(Text(found, "dim"))

    # --- the answer --------------------------------------------------------------------------

    def _line(self) -> LineSettings:
        def value(id: str):
            return self.query_one(f"#{id}", Select).value

        return LineSettings(
            int(value("port-baud")),
            int(value("port-bytesize")),
            str(value("port-parity")),
            value("port-stopbits"),
        )

    def choice(self) -> PortChoice | None:
        """What the dialog would connect to now (None: nothing chosen)."""
        typed = self.query_one("#port-path", Input).value.strip()
        if typed:
            return PortChoice(None if typed.lower() == VIRTUAL else typed, self._line())
        option = self.query_one(OptionList).highlighted_option
        if option is None:
            return None
        return PortChoice(None if option.id == VIRTUAL else option.id, self._line())

    def action_choose(self) -> None:
        choice = self.choice()
        if choice is None:
            self.query_one("#port-error", Static).update("pick a port or type a path first")
            return
        problem = network_url_problem(choice.port) if choice.port else None
        if problem:  # say it here, where it can be fixed, not after a failed connect
            self.query_one("#port-error", Static).update(Text(problem, "red"))
            return
        self.dismiss(choice)

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.query_one("#port-path", Input).value = ""
        self.action_choose()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.action_choose()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "port-connect":
            self.action_choose()
        elif event.button.id == "port-rescan":
            self.action_rescan()
        else:
            self.dismiss(None)


class ConfirmOverrideScreen(TypeAhead, SerialDialog[bool]):
    """A move the safety check refused: send it anyway only if the user types ``yes``."""

    DEFAULT_CSS = """
    ConfirmOverrideScreen > Vertical { border: heavy $error; border-title-color: $error; }
    ConfirmOverrideScreen #override-command { text-style: bold; }
    ConfirmOverrideScreen #override-reason { color: $error; margin-bottom: 1; }
    ConfirmOverrideScreen #override-answer { background: $boost; }
    """

    def __init__(self, blocked: Blocked, details: Sequence[str] = ()) -> None:
        super().__init__()
        self.blocked = blocked
        self.details = list(details)

    def compose(self) -> ComposeResult:
        b = self.blocked
        with Vertical() as box:
            box.border_title = "Refused by the safety check"
            yield Static(Text(b.command.text), id="override-command")
            yield Static(Text(f"{b.move}: {b.reason}"), id="override-reason")
            for line in self.details:
                yield Static(Text(line))
            yield Static(
                "Nothing has been sent. Sending it anyway can damage the arm or what is around "
                "it, and the override is written to the console log. Type yes and press Enter "
                "to send it; anything else, or Esc, cancels.",
                classes="dialog-text",
            )
            yield PromptInput(
                placeholder="yes to send it anyway", id="override-answer", compact=True
            )

    def on_mount(self) -> None:
        self.query_one(Input).focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.dismiss(event.value.strip().lower() == "yes")


class PromptScreen(TypeAhead, SerialDialog[str | None]):
    """One line of input with a check: ``check(value)`` returns an error text or None."""

    def __init__(
        self,
        title: str,
        text: str,
        value: str = "",
        *,
        check: Callable[[str], str | None] | None = None,
        placeholder: str = "",
        max_length: int = 0,
    ) -> None:
        super().__init__()
        self.title_text = title
        self.text = text
        self.value = value
        self.check = check
        self.placeholder = placeholder
        self.max_length = max_length

    def compose(self) -> ComposeResult:
        with Vertical() as box:
            box.border_title = self.title_text
            yield Static(self.text, classes="dialog-text")
            yield PromptInput(
                self.value,
                placeholder=self.placeholder,
                max_length=self.max_length,
                id="prompt-value",
                compact=True,
            )
            yield Static("", classes="dialog-error", id="prompt-error")

    def on_mount(self) -> None:
        self.query_one(Input).focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        value = event.value.strip()
        problem = self.check(value) if self.check is not None else None
        if problem:
            self.query_one("#prompt-error", Static).update(problem)
            return
        self.dismiss(value)
