"""The app on a network serial port: ``tm-tui --port rfc2217://...`` and ``socket://...`` connect,
read the arm and move it, as with a cable."""

from __future__ import annotations

import pytest

from tests.rfc2217_server import Rfc2217Server
from tests.ui.serial_helpers import until
from tests.wire import SPEEDUP
from tm_tui.core.arm import default_profile
from tm_tui.emulator import start_virtual_arm
from tm_tui.ui.app import TmTuiApp
from tm_tui.workbench.session import ArmState

PROFILE = default_profile()


@pytest.mark.parametrize("how", ["rfc2217", "socket"])
async def test_the_app_connects_and_moves_the_arm_over_a_network_port(how):
    tcp = 0 if how == "socket" else None
    with start_virtual_arm(PROFILE, speedup=SPEEDUP, tcp_port=tcp) as arm:
        server = Rfc2217Server(arm.port) if how == "rfc2217" else None
        url = server.url if server else arm.port
        try:
            app = TmTuiApp(port=url)
            async with app.run_test(size=(100, 30)) as pilot:
                s = app.session
                assert await until(lambda: s.connection.state is ArmState.IDLE), s.message
                await pilot.pause()
                assert url in str(app.query_one("#session-header").render())
                await pilot.press("X", "i")  # jog the target, then implement it on the arm
                assert await until(lambda: arm.arm.counters != (0,) * 6 and not arm.arm.moving)
                assert await until(lambda: s.connection.state is ArmState.IDLE)
        finally:
            if server is not None:
                server.close()


async def test_a_url_typed_in_the_port_picker_connects_over_rfc2217():
    from tm_tui.ui.serial.dialogs import PortPickerScreen

    with start_virtual_arm(PROFILE, speedup=SPEEDUP) as arm, Rfc2217Server(arm.port) as server:
        app = TmTuiApp(speedup=SPEEDUP)  # starts on the built-in virtual arm
        async with app.run_test(size=(120, 40)) as pilot:
            s = app.session
            assert await until(lambda: s.connection.state is ArmState.IDLE)
            await pilot.press("f5", "ctrl+o")
            assert isinstance(app.screen, PortPickerScreen)
            path = app.screen.query_one("#port-path")
            path.focus()
            path.value = "rfc2217://127.0.0.1"  # no port: said in the dialog, which stays
            await pilot.press("enter")
            await pilot.pause()
            assert isinstance(app.screen, PortPickerScreen)
            error = str(app.screen.query_one("#port-error").render())
            assert "rfc2217://HOST:PORT" in error
            path.value = server.url
            await pilot.press("enter")
            assert await until(
                lambda: s.connection.device == server.url and s.connection.state is ArmState.IDLE
            ), s.message
            assert b"@READ\r" in arm.history  # the arm behind the server was read
