"""Can this terminal show braille and box drawing? Decided from the environment alone.

The Linux text console (TERM=linux), a vt100, a dumb terminal and any terminal whose locale is
not UTF-8 (LANG=C, LC_ALL=POSIX) cannot: there the app draws with ASCII unless ``--unicode``
says otherwise. Plain Python, no Textual: it runs before the app is made.
"""

from __future__ import annotations

from collections.abc import Mapping

# terminals that have no braille or box-drawing glyphs, whatever the locale says
PLAIN_TERMS = ("linux", "vt52", "vt100", "vt102", "vt220", "dumb", "cons25", "ansi")


def utf8_locale(env: Mapping[str, str]) -> bool:
    """Is the locale UTF-8? The first of LC_ALL, LC_CTYPE, LANG that is set decides (as in C);
    with none set, Python's own default (UTF-8 mode in a bare C locale) is no guide: not UTF-8."""
    for name in ("LC_ALL", "LC_CTYPE", "LANG"):
        value = env.get(name, "")
        if value:
            return "utf-8" in value.lower() or "utf8" in value.lower()
    return False


def plain_terminal(env: Mapping[str, str]) -> bool:
    """True where the terminal cannot show braille: draw with ASCII there."""
    term = env.get("TERM", "").lower()
    if term.split("-")[0] in PLAIN_TERMS:
        return True
    return not utf8_locale(env)


def use_ascii(ascii_flag: bool, unicode_flag: bool, env: Mapping[str, str]) -> bool:
    """``--ascii`` forces ASCII, ``--unicode`` forces braille; otherwise the terminal decides."""
    if ascii_flag:
        return True
    if unicode_flag:
        return False
    return plain_terminal(env)
