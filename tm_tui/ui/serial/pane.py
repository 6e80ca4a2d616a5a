"""The Serial pane: a TeachMover-aware serial console (chapter 4.5 (iii) of the report).

It shares the app's link: it listens to every byte the arm controller sends and receives
(Command-pane moves included) and sends what the user types through the controller's lane, so a
hand-typed command never interleaves with another pane's move. The link's listener runs on the
link's thread; it only pushes into an ``Inbox`` and wakes the pane once per batch, and the pane
drains at most every ``DRAIN_S`` (Toolong's pattern): no polling while the line is quiet.

Typed lines are parsed (``protocol.commands.parse_command``) and carried out by
``execute`` (``serial/commands.py``) on the lane; @STEP, @RUN and @CLOSE are checked from
counters read first, and a refused move is sent only after the user types ``yes`` in the
override dialog (the override is logged in the console and the log file).
"""

from __future__ import annotations

import time
from functools import partial
from pathlib import Path

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.message import Message
from textual.suggester import Suggester
from textual.widgets import Input, Static

from tm_tui.protocol import commands as cmd
from tm_tui.protocol.commands import COMMAND_WORDS, CommandLine, parse_command
from tm_tui.protocol.decode import Decoder, describe_joints
from tm_tui.protocol.errors import CommandError, LinkTimeoutError
from tm_tui.ui.serial.bindings import SERIAL_BINDINGS
from tm_tui.ui.serial.commands import Blocked, Done, StaleCheckError, execute, execute_override
from tm_tui.ui.serial.dialogs import (
    ConfirmOverrideScreen,
    PortChoice,
    PortPickerScreen,
    PromptScreen,
)
from tm_tui.ui.serial.log import (
    DECODED,
    ERROR,
    INFO,
    MODES,
    OVERRIDE,
    WARNING,
    ConsoleLog,
    Inbox,
    to_ascii,
)
from tm_tui.ui.serial.view import ConsoleView
from tm_tui.ui.widgets.pendant import virtual_pendant
from tm_tui.ui.widgets.prompt import SteadyInput
from tm_tui.ui.widgets.session_signal import on_session_change
from tm_tui.workbench.session import CONNECTION, ArmState

DRAIN_S = 0.05  # at most this often the pane takes what the link thread pushed
HISTORY_MAX = 500
USAGE = {
    cmd.STEP: "@STEP sp,j1,j2,j3,j4,j5,j6[,out]: move all six motors by these half-steps "
    "(relative) at speed sp 0-240; checked before it is sent",
    cmd.READ: "@READ: the six step counters (shown as joint angles and grip)",
    cmd.CLOSE: "@CLOSE: close the gripper until the grip switch trips",
    cmd.SET: "@SET: hand control to the teach pendant",
    cmd.RESET: "@RESET: zero the counters where the arm stands and cut motor current",
    cmd.QWRITE: "@QWRITE l1,...,l8: store one program step (step, 255-speed<<8|1, positions)",
    cmd.QDUMP: "@QDUMP: list the program stored in the arm",
    cmd.RUN: "@RUN: play the stored program once; every step is checked first",
    cmd.ARM: "@ARM c: give the arm the command symbol c (daisy chains); tm-tui follows",
    cmd.DELAY: "@DELAY n: the arm waits between the characters it sends",
}
TAKES_ARGS = (cmd.STEP, cmd.QWRITE, cmd.ARM, cmd.DELAY)


def _split_word(text: str) -> tuple[str, str, str]:
    """(symbol or "", the letters of the command word so far, the rest)."""
    sym = text[:1] if text[:1] and not text[:1].isalpha() else ""
    body = text[len(sym) :]
    n = 0
    while n < len(body) and body[n].isalpha():
        n += 1
    return sym, body[:n], body[n:]


def completions(text: str, symbol: str = "@") -> list[str]:
    """The command lines ``text`` can complete to (the ten words, by their first letters),
    with the symbol typed or, if none was, ``symbol``."""
    sym, word, rest = _split_word(text.lstrip())
    if rest:
        return []  # past the command word
    word = word.upper()
    return [
        f"{sym or symbol}{w}{' ' if w in TAKES_ARGS else ''}"
        for w in COMMAND_WORDS
        if w.startswith(word)
    ]


class CommandSuggester(Suggester):
    """Grey completion of the command word as the user types (Right accepts it)."""

    def __init__(self, pane: SerialPane) -> None:
        super().__init__(use_cache=False, case_sensitive=True)
        self.pane = pane

    async def get_suggestion(self, value: str) -> str | None:
        sym, word, rest = _split_word(value.lstrip())
        if not word or rest:
            return None
        found = completions(value, self.pane.symbol)
        if not found:
            return None
        # what was typed (in its case), then the rest of the first matching word
        return value + found[0].lstrip()[len(sym or self.pane.symbol) + len(word) :]


class History:
    """Lines sent, oldest first; ``back``/``forward`` walk them, keeping the line being typed."""

    def __init__(self, limit: int = HISTORY_MAX) -> None:
        self.lines: list[str] = []
        self.limit = limit
        self._pos: int | None = None
        self._draft = ""

    def add(self, line: str) -> None:
        if not self.lines or self.lines[-1] != line:
            self.lines.append(line)
            del self.lines[: -self.limit]
        self._pos = None

    def back(self, current: str) -> str:
        if not self.lines:
            return current
        if self._pos is None:
            self._draft = current
            self._pos = len(self.lines)
        self._pos = max(0, self._pos - 1)
        return self.lines[self._pos]

    def forward(self, current: str) -> str:
        if self._pos is None:
            return current
        self._pos += 1
        if self._pos >= len(self.lines):
            self._pos = None
            return self._draft
        return self.lines[self._pos]


class SerialPane(Vertical, can_focus=True):
    """The serial console: status, the log, the selected line in full, find, the command line."""

    BINDINGS = SERIAL_BINDINGS

    class Wake(Message):
        """The link's thread pushed bytes into the inbox."""

    def __init__(self, *, capacity: int | None = None, id: str | None = None) -> None:
        super().__init__(id=id)
        self.console: ConsoleLog | None = None
        self._capacity = capacity
        self.inbox = Inbox()
        self.history = History()
        self._hooked = None  # the controller we listen to
        self._last_drain = 0.0
        self.wakes = 0  # hops from the link's thread to the UI (one per batch, not per line)
        self._last_connection = None
        self._completion: list[str] = []
        self._completion_index = 0
        self._completion_pick = ""
        self._last_state: ArmState | None = None
        self.view: ConsoleView | None = None

    # --- layout and life cycle ---------------------------------------------------------------

    @property
    def session(self):
        return self.app.session

    @property
    def controller(self):
        return getattr(self.app, "controller", None)

    @property
    def symbol(self) -> str:
        ctl = self.controller
        return ctl.symbol if ctl is not None else self.session.profile.serial.command_symbol

    @property
    def ascii(self) -> bool:
        return bool(getattr(self.app, "ascii", False))

    def compose(self) -> ComposeResult:
        profile = self.app.session.profile
        kw = {"capacity": self._capacity} if self._capacity else {}
        self.console = ConsoleLog(Decoder(profile), **kw)
        self.view = ConsoleView(self.console, ascii=self.ascii, id="serial-log")
        yield Static(id="serial-status")
        yield self.view
        yield Static(id="serial-info")
        yield SteadyInput(placeholder="find in the log", id="serial-find", compact=True)
        yield SteadyInput(
            # fits 80 columns: the keys a first-time user needs most come first
            placeholder="type a command, e.g. @READ: Enter sends, Tab completes, Up/Down history",
            id="serial-command",
            suggester=CommandSuggester(self),
            compact=True,
        )

    def on_mount(self) -> None:
        self.query_one("#serial-find").display = False
        on_session_change(self, self._on_session)
        self._hook()
        self._show_status()
        self._show_info()
        self.call_after_refresh(self._claim_focus)

    def _claim_focus(self) -> None:
        # the app mounts hidden panes after its first frame: when the tab was chosen before
        # that (F5 at start-up), nothing has the focus yet, so the command line takes it
        if self.app.focused is None and self.region.width > 0:
            self.command_input.focus()

    def cancel_edit(self) -> None:
        """Esc (besides stopping the arm): close the find bar, or clear a half-typed line."""
        if self.find_input.display:
            self._close_find()
        elif self.command_input.value:
            self.command_input.value = ""

    def on_unmount(self) -> None:
        if self._hooked is not None:
            self._hooked.remove_listener(self.hear)
        if self.console is not None:
            self.console.stop_file("the app closed")

    def on_focus(self) -> None:
        # the app focuses the pane on its tab: typing goes to the command line
        self.command_input.focus()

    @property
    def keys_target(self) -> Input:
        """What the app focuses when it shows this pane: typing goes to the command line."""
        return self.command_input

    @property
    def command_input(self) -> Input:
        return self.query_one("#serial-command", Input)

    @property
    def find_input(self) -> Input:
        return self.query_one("#serial-find", Input)

    # --- the link -> the log -----------------------------------------------------------------

    def _hook(self) -> None:
        """Listen to the controller's links (it may appear after the pane mounts)."""
        ctl = self.controller
        if ctl is not None and ctl is not self._hooked:
            if self._hooked is not None:
                self._hooked.remove_listener(self.hear)
            ctl.add_listener(self.hear)
            self._hooked = ctl

    def hear(self, direction: str, data: bytes, ts: float) -> None:
        """The link's listener, on the link's thread: hand the bytes over; wake the pane once
        per batch (the pane drains them on the UI thread)."""
        if self.inbox.push((direction, data, ts)):
            self.post_message(self.Wake())

    def on_serial_pane_wake(self, message: Wake) -> None:
        self.wakes += 1
        wait = self._last_drain + DRAIN_S - time.monotonic()
        if wait > 0:
            self.set_timer(wait, self.drain)
        else:
            self.drain()

    def drain(self) -> int:
        """Take what the link pushed into the log; returns how many entries were added."""
        self._last_drain = time.monotonic()
        added = 0
        for direction, data, ts in self.inbox.take():
            added += self.console.feed(direction, data, ts)
        if added:
            self._lines_added()
        return added

    def note(self, text: str, level: str = INFO) -> None:
        """A line of the console's own (not on the wire), also in the log file."""
        self.drain()  # what came before it first
        self.console.note(text, level)
        # a refusal shows in full on the info line until the command line is edited
        self._refusal = self.console[len(self.console) - 1] if level == ERROR else None
        self._lines_added()
        if level != INFO:  # a refusal or a warning: the message history (F6) keeps it whole
            history_level = level if level in ("warning", "error") else "warning"
            self.session.messages.add(text, history_level, "Serial")

    def _lines_added(self) -> None:
        self.view.update_lines()
        self._show_status()
        self._show_info()

    # --- the session -------------------------------------------------------------------------

    def _on_session(self, topics: frozenset[str]) -> None:
        if CONNECTION not in topics:
            return
        self._hook()
        c = self.session.connection
        key = (c.state, c.device, c.message)
        if key != self._last_connection:
            self._last_connection = key
            self._note_connection(c)
        self._show_status()

    def _note_connection(self, c) -> None:
        ctl = self.controller
        where = c.device or (ctl.port if ctl and ctl.port else "the virtual arm")
        if c.state is ArmState.IDLE and c.message == "connected":
            line = ctl.link.line.label if ctl is not None and ctl.link is not None else ""
            self.note(f"connected to {where} {line}".rstrip())
        elif c.state is ArmState.ERROR:
            text = c.message or "the link failed"
            last = self.console[len(self.console) - 1] if len(self.console) else None
            if last is None or text not in last.note_text:  # not just said by a failed command
                self.note(text, ERROR)
        elif c.state is ArmState.OFFLINE and c.message:
            self.note(c.message)
        self._last_state = c.state

    # --- status and info rows ----------------------------------------------------------------

    def _show_status(self) -> None:
        c = self.session.connection
        ctl = self.controller
        bar = " | " if self.ascii else " │ "
        styles = {
            ArmState.IDLE: "green",
            ArmState.MOVING: "bold cyan",
            ArmState.CONNECTING: "yellow",
            ArmState.ERROR: "bold red",
            ArmState.OFFLINE: "dim",
        }
        t = Text(no_wrap=True, overflow="ellipsis")
        t.append("● " if not self.ascii else "* ", styles[c.state])
        t.append(c.state.value, styles[c.state])
        t.append(" ")
        t.append(c.label, "bold")
        if ctl is not None and ctl.link is not None:
            t.append(f" {ctl.link.url if c.kind == 'virtual' else ''}", "dim")
            t.append(f" {ctl.link.line.label}")
        t.append(bar, "dim")
        t.append("arm ", "dim")
        t.append(self.symbol, "bold")
        t.append(bar, "dim")
        t.append(self.view.mode if self.view else DECODED, "bold")
        t.append(bar, "dim")
        f = self.console.file if self.console else None
        t.append("log ", "dim")
        t.append(f"→ {f.path.name}" if f else "off", "bold magenta" if f else "")
        t.append(bar, "dim")
        n = len(self.console) if self.console else 0
        t.append(f"{n:,} lines", "dim")
        if self.view is not None and not self.view.follow:
            t.append(" (scrolled back: PgDn to the end follows)", "yellow")
        self.query_one("#serial-status", Static).update(t)

    def _show_info(self) -> None:
        """The cursor line in full when the log has one; help while a command is typed;
        otherwise the newest line in full."""
        info = self.query_one("#serial-info", Static)
        view, console = self.view, self.console
        entry = None
        if view is not None and view.cursor is not None:
            i = console.index_of(view.cursor)
            entry = console[i] if i is not None else None
        value = self.command_input.value
        if entry is None:
            entry = getattr(self, "_refusal", None)
        if entry is None and not value.strip() and len(console):
            entry = console[len(console) - 1]
        if entry is None:
            info.update(Text(self._usage(value), "dim"))
            return
        t, arrow, body, meaning = console.columns(entry, view.mode, ascii=self.ascii)
        text = Text()
        text.append(f"line {entry.seq + 1}, {t} ", "dim")
        text.append(f"{arrow} {body}", "bold")
        meaning = to_ascii(entry.meaning) if self.ascii else entry.meaning
        if meaning:  # the meaning in full, in every view
            text.append(f"  {meaning}", "italic")
        info.update(text)

    def _usage(self, value: str) -> str:
        sym, word, rest = _split_word(value.strip())
        word = word.upper()
        if word in USAGE and (rest or not any(w != word and w.startswith(word) for w in USAGE)):
            return USAGE[word].replace("@", sym or self.symbol, 1)
        found = completions(value, self.symbol) if value.strip() else []
        if len(found) == 1:
            one = _split_word(found[0])[1]
            return "Tab completes " + USAGE[one].replace("@", sym or self.symbol, 1)
        if found:
            return "Tab: " + "  ".join(f.strip() for f in found)
        if value.strip():
            return "not one of the ten commands: " + " ".join(f"@{w}" for w in COMMAND_WORDS)
        c = self.session.connection
        if not (self.controller and self.controller.connected):
            return f"no arm connected ({c.message or c.state.value}): Ctrl+O picks a port"
        return "the ten commands: " + " ".join(f"{self.symbol}{w}" for w in COMMAND_WORDS)

    def on_input_changed(self, event: Input.Changed) -> None:
        if event.input.id == "serial-command":
            self._refusal = None
            if event.value != self._completion_pick:
                self._completion = []  # typed: Tab starts over from what is there
            if self.view.cursor is not None:
                self.view.set_cursor(None, scroll=False)
            self._show_info()
        elif event.input.id == "serial-find":
            self.view.set_search(event.value)
            self._find(backwards=True, from_end=True)

    def on_console_view_cursor_moved(self, message: ConsoleView.CursorMoved) -> None:
        self._show_info()
        self._show_status()

    # --- sending -----------------------------------------------------------------------------

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        if event.input.id == "serial-command":
            self.send(event.value)
        elif event.input.id == "serial-find":
            self._find(backwards=True)

    def action_send(self) -> None:
        self.send(self.command_input.value)

    def send(self, text: str) -> bool:
        """Parse a typed line and run it on the arm (through the lane); False if not sent.

        A line that cannot be sent stays in the command line to be corrected."""
        text = text.strip()
        if not text:
            return False
        try:
            command = parse_command(text, self.symbol)
        except CommandError as exc:
            self.note(f"not sent: {exc}", ERROR)
            return False
        ctl = self.controller
        if ctl is None or not ctl.connected:
            c = self.session.connection
            self.note(
                f"not sent: no arm connected ({c.message or c.state.value}); Ctrl+O picks a port, "
                f"Ctrl+R connects again",
                ERROR,
            )
            return False
        self.history.add(text)
        self.command_input.value = ""
        self.view.follow_end()
        ctl.run(
            partial(execute, command=command),
            done=partial(self._done, command),
            failed=partial(self._failed, command),
            moving=command.moves,
        )
        return True

    def _done(self, command: CommandLine, outcome: Done | Blocked) -> None:
        self.drain()
        if isinstance(outcome, Blocked):
            self._blocked(outcome)
            return
        pos = outcome.position
        if pos is not None:
            self.session.set_actual(pos.q_deg, pos.grip_mm)
        if command.word == cmd.ARM:
            self.note(f"the arm now answers {command.new_symbol}; tm-tui talks to it with that")
        self._show_status()

    def _failed(self, command: CommandLine, exc: BaseException) -> None:
        self.drain()
        if isinstance(exc, LinkTimeoutError):
            self.console.expire()
        level = WARNING if isinstance(exc, StaleCheckError) else ERROR
        self.note(f"{command.text}: {exc}", level)

    # --- refused moves and overrides ---------------------------------------------------------

    def _blocked(self, blocked: Blocked) -> None:
        c = blocked.command
        self.note(f"refused {c.text}: {blocked.move}: {blocked.reason}. Nothing was sent.", ERROR)
        if not blocked.overridable:
            self.note("this cannot be overridden: a step counter would overflow", ERROR)
            return
        if blocked.kind == "reset" and virtual_pendant(self.app) is not None:
            # the hazard says "pose the arm there with the pendant first": this one is on screen
            self.note("the virtual arm's pendant is F7: jog it home there, then z (MODE+ZERO)")
        details = []
        profile = self.session.profile
        if blocked.start is not None and blocked.target is not None:
            details.append("from " + describe_joints(profile, blocked.start))
            details.append("to   " + describe_joints(profile, blocked.target))
        elif blocked.start is not None:  # @RESET away from home: where "home" would be
            details.append("here " + describe_joints(profile, blocked.start))
        self.app.push_screen(
            ConfirmOverrideScreen(blocked, details), partial(self._override_answer, blocked)
        )

    def _override_answer(self, blocked: Blocked, confirmed: bool | None) -> None:
        c = blocked.command
        if not confirmed:
            self.note(f"override of {c.text} cancelled; nothing was sent")
            return
        self.note(
            f"OVERRIDE confirmed by the user: sending {c.text} despite the safety check "
            f"({blocked.move}: {blocked.reason})",
            OVERRIDE,
        )
        ctl = self.controller
        if ctl is None:
            return
        ctl.run(
            partial(execute_override, blocked=blocked),
            done=partial(self._done, c),
            failed=partial(self._failed, c),
            moving=True,
        )

    # --- command line keys -------------------------------------------------------------------

    def check_action(self, action: str, parameters: tuple) -> bool | None:
        focused = self.app.focused
        if action == "send":
            return focused is self.view
        if action == "complete":
            return focused is not None and focused.id == "serial-command"
        if action == "up_down":
            return focused is not None and focused.id in ("serial-command", "serial-find")
        return True

    def action_up_down(self, delta: int) -> None:
        if self.app.focused is self.find_input:
            self._find(backwards=delta < 0)  # walk the matches: up older, down newer
            return
        inp = self.command_input
        inp.value = self.history.back(inp.value) if delta < 0 else self.history.forward(inp.value)
        inp.cursor_position = len(inp.value)

    def action_complete(self) -> None:
        inp = self.command_input
        if not self._completion:
            self._completion = completions(inp.value, self.symbol)
            self._completion_index = 0
            if not self._completion:
                return
        else:
            self._completion_index = (self._completion_index + 1) % len(self._completion)
        pick = self._completion[self._completion_index]
        self._completion_pick = pick
        inp.value = pick
        inp.cursor_position = len(pick)
        if len(self._completion) == 1:
            self._completion = []  # complete: the next Tab looks at the line afresh

    def action_page(self, direction: int) -> None:
        view = self.view
        if direction < 0:
            view.follow = False
            view.scroll_page_up(animate=False)
        else:
            view.scroll_page_down(animate=False)
        self._show_status()

    # --- view, find, log file, port, arm -----------------------------------------------------

    def action_cycle_view(self) -> None:
        mode = MODES[(MODES.index(self.view.mode) + 1) % len(MODES)]
        self.view.set_mode(mode)
        self._show_status()
        self._show_info()

    def action_find(self) -> None:
        find = self.find_input
        if find.display and find.has_focus:
            self._close_find()
            return
        find.display = True
        find.focus()

    def _close_find(self) -> None:
        """Back to typing, the log following its newest line again."""
        self.find_input.display = False
        self.view.set_search("")
        self.view.follow_end()
        self.command_input.focus()

    def _find(self, *, backwards: bool, from_end: bool = False) -> None:
        query = self.find_input.value
        view = self.view
        if not query:
            view.set_cursor(None, scroll=False)
            return
        start = None
        if not from_end and view.cursor is not None:
            start = self.console.index_of(view.cursor)
        i = self.console.search(query, view.mode, start, backwards=backwards, ascii=self.ascii)
        self.find_input.set_class(i is None, "-no-match")
        if i is None:
            self.query_one("#serial-info", Static).update(
                Text(f"no line contains {query!r} (in the {view.mode} view)", "yellow")
            )
            return
        view.set_cursor(self.console[i].seq)

    def action_toggle_log_file(self) -> None:
        console = self.console
        if console.file is not None:
            f = console.stop_file("stopped by the user")
            self.note(f"log file closed: {f.path} ({f.lines} lines)")
            self._show_status()
            return
        default = Path.cwd() / time.strftime("tm-tui-serial-%Y%m%d-%H%M%S.log")
        self.app.push_screen(
            PromptScreen(
                "Log to a file",
                "Every line sent and received from now on, with its time and meaning, is "
                "appended to this file (each line is written at once). Ctrl+L again stops.",
                str(default),
                check=_check_log_path,
            ),
            self.start_log_file,
        )

    def start_log_file(self, path: str | None) -> None:
        if not path:
            return
        ctl = self.controller
        where = ""
        if ctl is not None and ctl.link is not None:
            where = f"{ctl.link.url} {ctl.link.line.label}"
        try:
            f = self.console.start_file(path, where)
        except OSError as exc:
            self.note(f"cannot write the log to {path}: {exc.strerror or exc}", ERROR)
            return
        self.note(f"logging to {f.path}")
        self._show_status()

    def action_pick_port(self) -> None:
        ctl = self.controller
        current = None
        if ctl is not None:
            from tm_tui.protocol.link import LineSettings

            current = PortChoice(ctl.port, ctl.line or LineSettings(ctl.baud))
        self.app.push_screen(PortPickerScreen(current), self.connect_to)

    def connect_to(self, choice: PortChoice | None) -> None:
        """Connect to the port chosen (None: nothing)."""
        if choice is None:
            return
        self.note(f"connecting to {choice.label} ...")
        ctl = self.controller
        if ctl is None:
            app = self.app
            app.port, app.baud = choice.port, choice.line.baud
            app.start_controller()
            self._hook()
            if choice.line.framing != "8N1":
                app.controller.reconnect(choice.port, choice.line)
            return
        ctl.reconnect(choice.port, choice.line)

    def action_toggle_connection(self) -> None:
        ctl = self.controller
        state = self.session.connection.state
        if ctl is not None and state in (ArmState.IDLE, ArmState.MOVING, ArmState.CONNECTING):
            ctl.disconnect()
            return
        if ctl is None:
            self.app.start_controller()
            self._hook()
        else:
            ctl.reconnect(ctl.port, ctl.line)

    def action_choose_arm(self) -> None:
        def check(value: str) -> str | None:
            try:
                cmd.check_symbol(value)
            except CommandError as exc:
                return str(exc)
            return None

        self.app.push_screen(
            PromptScreen(
                "Which arm on the chain",
                "Each arm on a daisy chain answers only lines that start with its own command "
                "symbol (@ at power-on). tm-tui will start every command with this symbol; "
                "nothing is sent to change an arm's symbol (type @ARM c for that).",
                self.symbol,
                check=check,
                max_length=1,
            ),
            self.choose_arm,
        )

    def choose_arm(self, symbol: str | None) -> None:
        ctl = self.controller
        if not symbol or ctl is None:
            return
        ctl.set_symbol(symbol)
        self.note(f"talking to the arm answering {symbol}; reading its counters ...")
        self._show_status()
        ctl.run(
            lambda ops: ops.read_position(),
            done=lambda pos: self._arm_answered(symbol, pos),
            failed=lambda exc: self.note(f"no answer from an arm {symbol}: {exc}", ERROR),
        )

    def _arm_answered(self, symbol: str, pos) -> None:
        self.drain()
        self.session.set_actual(pos.q_deg, pos.grip_mm)
        self.note(f"the arm {symbol} answers")


def _check_log_path(value: str) -> str | None:
    if not value:
        return "type a file name"
    path = Path(value).expanduser()
    if path.is_dir():
        return f"{path} is a folder: add a file name"
    if not path.parent.exists():
        return f"there is no folder {path.parent}"
    return None
