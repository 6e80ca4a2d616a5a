"""What kind of port a name is: a device (``/dev/ttyUSB0``, ``COM3``, a pty) or a pyserial URL,
and whether a network URL (``socket://HOST:PORT``, ``rfc2217://HOST:PORT``) is complete. Only
the standard library: the port picker checks a typed URL with it before pyserial is loaded."""

from __future__ import annotations

from urllib.parse import urlsplit

NETWORK_SCHEMES = ("socket", "rfc2217")


def url_scheme(url: str) -> str:
    """``rfc2217`` for ``rfc2217://host:4000``; ``""`` for a device path or a COM name."""
    if "://" not in url:
        return ""
    return url.split("://", 1)[0].lower()


def is_network_url(url: str) -> bool:
    return url_scheme(url) in NETWORK_SCHEMES


def host_port(url: str) -> str:
    """``host:4000`` of a network URL (for messages); the URL itself when it has none."""
    try:
        parts = urlsplit(url)
        if parts.hostname and parts.port is not None:
            return f"{parts.hostname}:{parts.port}"
    except ValueError:
        pass
    return url


def network_url_problem(url: str) -> str | None:
    """Why a network URL cannot be opened as written (no host, no port, a port beyond
    65535), or None when it is complete (or not a network URL at all)."""
    scheme = url_scheme(url)
    if scheme not in NETWORK_SCHEMES:
        return None
    try:
        parts = urlsplit(url)
        complete = bool(parts.hostname) and parts.port is not None
    except ValueError:  # a port beyond 65535, a malformed address
        complete = False
    if complete:
        return None
    return f"write a network port as {scheme}://HOST:PORT (like {scheme}://192.168.1.20:4000)"


def supports_write_timeout(url: str) -> bool:
    """Whether the backend for ``url`` takes a ``write_timeout`` (pyserial's RFC 2217 client
    does not: its writes go out with ``sendall``, which has no such bound)."""
    return url_scheme(url) != "rfc2217"
