"""Which client addresses may connect: an allow-list of networks (``--allow 10.1.2.0/24``).

Without one only this machine may connect (the listener is bound to 127.0.0.1 then anyway);
with one, only the networks it names, loopback included only if named. Everything else is
refused at connect, before a byte is read.
"""

from __future__ import annotations

import ipaddress
from collections.abc import Iterable, Sequence

LOOPBACK = (ipaddress.ip_network("127.0.0.0/8"), ipaddress.ip_network("::1/128"))

Network = ipaddress.IPv4Network | ipaddress.IPv6Network


def parse_network(text: str) -> Network:
    """``10.1.2.0/24``, ``10.1.2.7`` (one machine) or ``fd00::/8``; ``ValueError`` otherwise."""
    try:
        return ipaddress.ip_network(text.strip(), strict=False)
    except ValueError:
        raise ValueError(
            f"{text!r} is not a network: write it like 10.1.2.0/24 (a lab's subnet) or "
            f"10.1.2.7 (one machine)"
        ) from None


class AllowList:
    def __init__(self, networks: Iterable[Network] = ()):
        self.networks: Sequence[Network] = tuple(networks) or LOOPBACK

    def allows(self, address: str) -> bool:
        try:
            ip = ipaddress.ip_address(address.split("%", 1)[0])
        except ValueError:
            return False
        if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
            ip = ip.ipv4_mapped
        return any(ip.version == net.version and ip in net for net in self.networks)

    def __str__(self) -> str:
        return ", ".join(str(n) for n in self.networks)
