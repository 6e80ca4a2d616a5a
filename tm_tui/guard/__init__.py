"""``tm-tui guard``: one process owns the arm and checks every move, whoever sends it.

The guard holds the arm's real port exclusively and serves the TeachMover protocol, unchanged,
to any client: tm-tui, a stock serial terminal, a student's script. On a local pseudo-terminal
(``frontends.LocalLink``) and on TCP, raw or RFC 2217 (``frontends.TcpFrontend``), bound to
127.0.0.1 unless the lab names an address and an allow-list. Every line goes through
``service.Guard``: parsed as tm-tui's decoder parses it, checked by tm-tui's own safety checks
(``arm.GuardedArm``), sent only when safe and only for the client that holds the arm
(``hold.DriverHold``), and logged (``lablog.LabLog``).

``start_guard`` wires them up and returns a ``RunningGuard`` (close it when done).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from tm_tui.core.arm import ArmProfile


@dataclass(frozen=True)
class Endpoint:
    """One TCP listener: address, port (0: any free one), and its protocol."""

    host: str
    port: int
    rfc2217: bool = True


@dataclass(frozen=True)
class GuardConfig:
    port: str
    baud: int = 9600
    link: Path | None = None
    group: str | None = None
    endpoints: Sequence[Endpoint] = ()
    allow: Sequence[str] = ()
    idle_release_s: float = 120.0
    log_path: Path | None = None
    log_bytes: int = 1_000_000
    log_keep: int = 10
    echo: bool = False
    timing_scale: float = 1.0  # the arm's moves this much faster (a sped-up virtual arm in tests)


class RunningGuard:
    """A started guard: ``.urls`` and ``.link_device`` say where clients connect."""

    def __init__(self, guard, link, frontends, local, log):
        self.guard = guard
        self.link = link
        self.frontends = frontends
        self.local = local
        self.log = log

    @property
    def urls(self) -> list[str]:
        return [f.url for f in self.frontends]

    @property
    def arm(self):
        return self.guard.arm

    def close(self) -> None:
        for f in self.frontends:
            with contextlib.suppress(Exception):
                f.close()
        if self.local is not None:
            with contextlib.suppress(Exception):
                self.local.close()
        with contextlib.suppress(Exception):
            self.link.close()
        self.log.event("guard", "stopped")
        self.log.close()

    def __enter__(self) -> RunningGuard:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def start_guard(
    config: GuardConfig,
    profile: ArmProfile,
    *,
    on_lost: Callable[[str], None] | None = None,
) -> RunningGuard:
    """Open the arm's port, read its counters, start every front end. Raises ``LinkError``
    (the port), ``OSError`` (a listener or the link) or ``FileExistsError`` (``--link``)."""
    from tm_tui.guard.allow import AllowList, parse_network
    from tm_tui.guard.arm import GuardedArm
    from tm_tui.guard.frontends import LocalLink, TcpFrontend, _FixedLine
    from tm_tui.guard.hold import DriverHold
    from tm_tui.guard.lablog import LabLog
    from tm_tui.guard.service import Guard
    from tm_tui.protocol.link import Link
    from tm_tui.protocol.operations import Timing

    allow = AllowList(parse_network(n) for n in config.allow)
    log = LabLog(
        config.log_path, max_bytes=config.log_bytes, keep=config.log_keep, echo=config.echo
    )
    link = Link.open(config.port, config.baud, exclusive=True)
    frontends: list = []
    local = None
    try:
        arm = GuardedArm(link, profile, timing=Timing(time_scale=config.timing_scale))
        counters = arm.start()
        log.event(
            "guard",
            f"holding {config.port}; the arm's counters read {','.join(map(str, counters))}",
        )
        guard = Guard(arm, DriverHold(config.idle_release_s), log)
        guard.on_lost = on_lost
        line = _FixedLine(link.line.baud, link.line.bytesize, link.line.parity, link.line.stopbits)
        for e in config.endpoints:
            f = TcpFrontend(guard, e.host, e.port, allow, rfc2217=e.rfc2217, line=line)
            frontends.append(f)
            log.event("guard", f"serving {f.url} to {allow}")
        if config.link is not None:
            local = LocalLink(guard, config.link, group=config.group, quiet_s=config.idle_release_s)
            log.event("guard", f"serving {local.device} (also {local.path})")
    except BaseException:
        for f in frontends:
            f.close()
        link.close()
        log.close()
        raise
    return RunningGuard(guard, link, frontends, local, log)
