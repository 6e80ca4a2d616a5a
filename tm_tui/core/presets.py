"""Built-in D-H tables: the TeachMover and textbook arms, ready to open in D-H Assist.

Each preset is a TOML file inside the package (``tm_tui/core/data/dh/KEY.toml``), so it works
after a non-editable install; the same file ships as an editable copy in ``programs/dh/`` (a
test checks the two agree byte for byte). Lengths mm, angles degrees in the files.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from importlib import resources

from tm_tui.core.dh import DHChain
from tm_tui.core.dhfile import loads_dh


@dataclass(frozen=True)
class Preset:
    key: str  # the name a person types: ``tm-tui dh puma560``
    title: str
    summary: str  # one line for pickers and ``tm-tui dh`` with no table

    @property
    def filename(self) -> str:
        return f"{self.key}.toml"


PRESETS: tuple[Preset, ...] = (
    Preset("teachmover", "Microbot TeachMover", "5R, Table 4.1 of the report"),
    Preset("planar2r", "Planar 2R", "two revolute joints in the x-y plane"),
    Preset("planar3r", "Planar 3R", "three revolute joints in the x-y plane"),
    Preset("scara", "SCARA (Adept Cobra 600)", "RRPR, a prismatic quill"),
    Preset("stanford", "Stanford arm", "RRPRRR, a prismatic boom and a spherical wrist"),
    Preset("puma560", "PUMA 560", "6R, Corke's standard D-H model"),
)


def preset_keys() -> tuple[str, ...]:
    return tuple(p.key for p in PRESETS)


def find_preset(name: str) -> Preset | None:
    """The preset a person means by ``name``: case, spaces, dashes and underscores ignored.

    Accepts the key (``puma560``), the title (``PUMA 560``) or ``planar-2r``.
    """
    wanted = _squash(name)
    for p in PRESETS:
        if wanted in (_squash(p.key), _squash(p.title)):
            return p
    return None


def preset_text(key: str) -> str:
    """The TOML text of a built-in preset (as shipped, comments included)."""
    preset = _get(key)
    return resources.files("tm_tui.core.data.dh").joinpath(preset.filename).read_text("utf-8")


@cache
def load_preset(key: str) -> DHChain:
    """The D-H chain of a built-in preset (DHChain is immutable, so one copy serves all)."""
    preset = _get(key)
    return loads_dh(preset_text(preset.key), f"<built-in preset {preset.key}>")


def _get(key: str) -> Preset:
    preset = find_preset(key)
    if preset is None:
        raise KeyError(f"no built-in D-H preset {key!r}; choose from {', '.join(preset_keys())}")
    return preset


def _squash(text: str) -> str:
    return "".join(ch for ch in text.lower() if ch.isalnum())
