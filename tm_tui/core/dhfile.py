"""D-H table files (TOML): any serial arm, one ``[[link]]`` per frame.

```toml
format = "tm-tui-dh"
version = 1
name = "Planar 2R"
convention = "standard"        # or "modified" (Craig)

[[link]]
name = "shoulder"
joint = "revolute"             # or "prismatic"
d_mm = 0.0
theta_deg = 0.0                # value at q = 0 (the joint variable adds to it)
a_mm = 250.0
alpha_deg = 0.0
offset_deg = 0.0               # optional; offset_mm for a prismatic joint
q_min_deg = -170.0             # optional joint limits; q_min_mm / q_max_mm for a prismatic
q_max_deg = 170.0              # joint, which must have them
```
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from tm_tui.core.dh import CONVENTIONS, PRISMATIC, REVOLUTE, DHChain, DHLink
from tm_tui.core.errors import DHFileError
from tm_tui.core.tomlio import (
    atomic_write_text,
    check_format,
    dumps_toml,
    key_error,
    parse_toml,
    read_toml,
    reject_unknown,
    require,
    require_tables,
)

DH_FORMAT = "tm-tui-dh"
DH_VERSION = 1
MAX_LINKS = 32
_LINK_KEYS = (
    "name",
    "joint",
    "d_mm",
    "theta_deg",
    "a_mm",
    "alpha_deg",
    "offset_deg",
    "offset_mm",
    "q_min_deg",
    "q_max_deg",
    "q_min_mm",
    "q_max_mm",
)


# The bounds the table editor applies to a typed value (core/dhtable.py): they catch typos (a
# 2 km link, a 7-turn twist) and keep a chain's transforms finite (two 1e308 mm links overflow).
MAX_LENGTH_MM = 10_000.0
MAX_ANGLE_DEG = 360.0
MAX_LIMIT_DEG = 720.0


def _bound(key: str) -> tuple[float, str]:
    if key.endswith("_mm"):
        return MAX_LENGTH_MM, "mm"
    return (MAX_LIMIT_DEG if key.startswith("q_") else MAX_ANGLE_DEG), "deg"


def chain_from_dict(data: dict[str, Any], text: str = "", path: object = "<dh>") -> DHChain:
    fail = key_error(DHFileError, path, text)
    check_format(data, DH_FORMAT, DH_VERSION, fail)
    reject_unknown(data, ("format", "version", "name", "convention", "link"), where="", fail=fail)
    name = require(data, "name", str, where="", fail=fail, default="")
    convention = require(data, "convention", str, where="", fail=fail, default="standard")
    if convention not in CONVENTIONS:
        raise fail("convention", f"expected 'standard' or 'modified', got {convention!r}")
    need = "a D-H table needs at least one [[link]]"
    rows = require_tables(data, "link", most=MAX_LINKS, need=need, fail=fail)
    links = []
    for i, row in enumerate(rows, start=1):
        where = f"link.{i}"
        reject_unknown(row, _LINK_KEYS, where=where, fail=fail)
        joint = require(row, "joint", str, where=where, fail=fail, default=REVOLUTE)
        if joint not in (REVOLUTE, PRISMATIC):
            raise fail(f"{where}.joint", f"expected 'revolute' or 'prismatic', got {joint!r}")

        def num(key: str, default: float = 0.0, _row=row, _where=where) -> float:
            value = require(_row, key, float, where=_where, fail=fail, default=default)
            bound, unit = _bound(key)
            if abs(value) > bound:
                raise fail(f"{_where}.{key}", f"must be within ±{bound:g} {unit}, got {value:g}")
            return value

        revolute = joint == REVOLUTE
        if revolute and "offset_mm" in row:
            raise fail(f"{where}.offset_mm", "a revolute joint's offset is an angle: offset_deg")
        if not revolute and "offset_deg" in row:
            raise fail(f"{where}.offset_deg", "a prismatic joint's offset is a length: offset_mm")
        unit = "deg" if revolute else "mm"
        wrong = "mm" if revolute else "deg"
        for bound in ("min", "max"):
            if f"q_{bound}_{wrong}" in row:
                raise fail(
                    f"{where}.q_{bound}_{wrong}",
                    f"a {joint} joint's limits are q_min_{unit} and q_max_{unit}",
                )
        has = [f"q_{b}_{unit}" in row for b in ("min", "max")]
        qlim = None
        if all(has):
            low, high = num(f"q_min_{unit}"), num(f"q_max_{unit}")
            if not low <= high:
                raise fail(
                    f"{where}.q_min_{unit}", f"q_min_{unit} {low:g} is above q_max_{unit} {high:g}"
                )
            qlim = (math.radians(low), math.radians(high)) if revolute else (low, high)
        elif any(has):
            missing = "q_max" if has[0] else "q_min"
            raise fail(f"{where}.{missing}_{unit}", "give both limits or neither")
        elif not revolute:
            raise fail(
                f"{where}.q_min_mm", "a prismatic joint needs finite limits: q_min_mm and q_max_mm"
            )
        offset = math.radians(num("offset_deg")) if revolute else num("offset_mm")
        links.append(
            DHLink(
                d=num("d_mm"),
                theta=math.radians(num("theta_deg")),
                a=num("a_mm"),
                alpha=math.radians(num("alpha_deg")),
                joint=joint,
                offset=offset,
                qlim=qlim,
                name=require(row, "name", str, where=where, fail=fail, default=""),
            )
        )
    return DHChain(links, convention, name=name)


def chain_to_dict(chain: DHChain) -> dict[str, Any]:
    rows = []
    for lk in chain.links:
        row: dict[str, Any] = {}
        if lk.name:
            row["name"] = lk.name
        row["joint"] = lk.joint
        row["d_mm"] = _clean(lk.d)
        row["theta_deg"] = _clean(math.degrees(lk.theta))
        row["a_mm"] = _clean(lk.a)
        row["alpha_deg"] = _clean(math.degrees(lk.alpha))
        if lk.offset:
            if lk.is_revolute:
                row["offset_deg"] = _clean(math.degrees(lk.offset))
            else:
                row["offset_mm"] = _clean(lk.offset)
        if lk.qlim is not None:
            low, high = lk.qlim
            if lk.is_revolute:
                row["q_min_deg"], row["q_max_deg"] = (
                    _clean(math.degrees(low)),
                    _clean(math.degrees(high)),
                )
            else:
                row["q_min_mm"], row["q_max_mm"] = _clean(low), _clean(high)
        rows.append(row)
    return {
        "format": DH_FORMAT,
        "version": DH_VERSION,
        "name": chain.name,
        "convention": chain.convention,
        "link": rows,
    }


def _clean(value: float) -> float:
    """Round away binary noise from degree/radian round trips (1e-9 of a unit)."""
    return float(round(value, 9)) + 0.0


def load_dh(path: Path | str) -> DHChain:
    data, text = read_toml(path, DHFileError)
    return chain_from_dict(data, text, path)


def loads_dh(text: str, path: object = "<dh>") -> DHChain:
    return chain_from_dict(parse_toml(text, path, DHFileError), text, path)


def dumps_dh(chain: DHChain) -> str:
    return dumps_toml(chain_to_dict(chain))


def save_dh(chain: DHChain, path: Path | str) -> None:
    """Atomic save: the file is the old one or the whole new one."""
    atomic_write_text(path, dumps_dh(chain))
