"""A guard in front of the virtual arm, as a lab runs it: the virtual arm on a real pty, the guard
holding it through the real Link, clients on loopback TCP (raw and RFC 2217) and on the guard's
local pseudo-terminal."""

from __future__ import annotations

import os
import select
import socket
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.wire import SPEEDUP
from tm_tui.core.arm import default_profile
from tm_tui.emulator import start_virtual_arm
from tm_tui.guard import Endpoint, GuardConfig, RunningGuard, start_guard

PROFILE = default_profile()


class RawClient:
    """A student's script or a serial terminal on raw TCP: bytes out, the reply's lines in."""

    def __init__(self, url: str):
        host, port = url.removeprefix("socket://").rsplit(":", 1)
        self.sock = socket.create_connection((host, int(port)), timeout=10)
        self.name = "{}:{}".format(*self.sock.getsockname()[:2])

    def ask(self, data: bytes, lines: int = 1) -> bytes:
        """Send ``data``; the reply once it holds ``lines`` CRs (b"" if the guard hung up)."""
        self.sock.sendall(data)
        return self.read(lines)

    def read(self, lines: int) -> bytes:
        buf = b""
        while buf.count(b"\r") < lines:
            chunk = self.sock.recv(4096)
            if not chunk:
                return buf
            buf += chunk
        return buf

    def close(self) -> None:
        self.sock.close()


class PtyClient:
    """A stock serial terminal on the guard's local link (the device opened raw)."""

    def __init__(self, device: str | Path):
        import tty

        self.fd = os.open(device, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(self.fd)

    def ask(self, data: bytes, lines: int = 1) -> bytes:
        os.write(self.fd, data)
        buf = b""
        deadline = time.monotonic() + 10
        while buf.count(b"\r") < lines:
            left = deadline - time.monotonic()
            ready, _, _ = select.select([self.fd], [], [], max(0.0, left))
            if not ready:
                break
            buf += os.read(self.fd, 4096)
        return buf

    def close(self) -> None:
        os.close(self.fd)


@dataclass
class Guarded:
    arm: object  # the VirtualArmServer behind the guard
    guard: RunningGuard
    log: Path

    @property
    def raw_url(self) -> str:
        return next(u for u in self.guard.urls if u.startswith("socket://"))

    @property
    def rfc2217_url(self) -> str:
        return next(u for u in self.guard.urls if u.startswith("rfc2217://"))

    def log_lines(self) -> list[list[str]]:
        return [ln.split("\t") for ln in self.log.read_text(encoding="utf-8").splitlines()]

    def arm_lines(self, word: bytes) -> list[bytes]:
        """What reached the virtual arm with this command word (the guard's own reads too)."""
        return [ln for ln in self.arm.history if ln[1:].upper().startswith(word)]


def start(tmp_path: Path, *, speedup: float = SPEEDUP, **config) -> tuple:
    arm = start_virtual_arm(PROFILE, speedup=speedup)
    log = tmp_path / "lab.log"
    settings = {
        "port": arm.port,
        "endpoints": [Endpoint("127.0.0.1", 0, rfc2217=False), Endpoint("127.0.0.1", 0)],
        "log_path": log,
        "timing_scale": 1.0 / speedup,
        **config,
    }
    try:
        guard = start_guard(GuardConfig(**settings), PROFILE)
    except BaseException:
        arm.close()
        raise
    return arm, guard, log


@pytest.fixture
def guarded(tmp_path):
    arm, guard, log = start(tmp_path, link=tmp_path / "arm")
    try:
        yield Guarded(arm, guard, log)
    finally:
        guard.close()
        arm.close()


@pytest.fixture
def clients():
    made: list = []

    def make(kind, where):
        c = kind(where)
        made.append(c)
        return c

    yield make
    for c in made:
        try:
            c.close()
        except OSError:
            pass
