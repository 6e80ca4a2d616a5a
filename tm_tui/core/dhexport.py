"""D-H tables and matrices as text people paste into homework, and the elementary step-through.

- ``markdown_table`` / ``latex_table``: the D-H table, symbolic in the joint variables (theta_4 +
  90 deg) as in a textbook, or numeric at a configuration q. The modified (Craig) convention uses
  Craig's columns: alpha_{i-1}, a_{i-1}, theta_i, d_i.
- ``params_text``: the m x 4 table (d, theta, a, alpha) at q, the original D-H Assist's output.
- ``matrices_text``: every frame's A_i (relative to its parent) and T_0i, as plain text.
- ``elementary_steps``: the four elementary motions that build one frame from its parent, each
  with its matrix and the intermediate frame; their product is ``chain.A(i, qi)``.

q values are in the Python API's units: radians for revolute joints, mm for prismatic ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tm_tui.core.dh import DHChain, DHLink

CONVENTION_TITLES = {"standard": "standard D-H", "modified": "modified D-H (Craig)"}


def num(value: float, decimals: int = 4) -> str:
    """A number as a person writes it: 177.8, 90, -0.5 (no trailing zeros, no -0)."""
    text = f"{value:.{decimals}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def angle_deg(rad: float) -> float:
    """Degrees without the binary noise of the round trip (90, not 90.00000000000001)."""
    return round(math.degrees(rad), 9) + 0.0


# --- the table ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class ParamRow:
    """One frame's parameters at a configuration: lengths mm, angles degrees."""

    index: int  # 1-based frame number
    name: str
    joint: str
    d: float
    theta: float
    a: float
    alpha: float


def param_rows(chain: DHChain, q: Sequence[float] | None = None) -> list[ParamRow]:
    """The m x 4 table at q (joint variables included); q = None means all joints at 0."""
    qs = [0.0] * chain.n if q is None else [float(v) for v in np.ravel(q)]
    if len(qs) != chain.n:
        raise ValueError(f"expected {chain.n} joint values, got {len(qs)}")
    rows = []
    for i, (lk, qi) in enumerate(zip(chain.links, qs, strict=True)):
        d, th = lk.params(qi)
        rows.append(
            ParamRow(
                i + 1, lk.name, lk.joint, d + 0.0, angle_deg(th), lk.a + 0.0, angle_deg(lk.alpha)
            )
        )
    return rows


def params_text(chain: DHChain, q: Sequence[float] | None = None) -> str:
    """The m x 4 matrix (d, theta, a, alpha; mm and degrees), one row per frame, aligned."""
    rows = param_rows(chain, q)
    cells = [[num(r.d), num(r.theta), num(r.a), num(r.alpha)] for r in rows]
    head = ["d (mm)", "theta (deg)", "a (mm)", "alpha (deg)"]
    widths = [max(len(h), *(len(c[k]) for c in cells)) for k, h in enumerate(head)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(head, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)) for row in cells]
    return "\n".join(lines)


def _variable(lk: DHLink, i: int, latex: bool) -> tuple[str, str]:
    """Symbolic (d, theta) cells of link i (1-based) with the joint variable as a symbol."""
    if lk.is_revolute:
        const = angle_deg(lk.theta + lk.offset)
        sym = rf"\theta_{{{i}}}" if latex else f"θ{i}"
        theta = _sym_plus(sym, const, r"^\circ" if latex else "°", latex)
        d = num(lk.d)
        return (f"${d}$" if latex else d), theta
    const = lk.d + lk.offset
    sym = f"d_{{{i}}}" if latex else f"d{i}"
    d = _sym_plus(sym, const, "", latex)
    theta = _deg(angle_deg(lk.theta), latex)
    return d, theta


def _sym_plus(sym: str, const: float, unit: str, latex: bool) -> str:
    if const == 0:
        text = sym
    else:
        sign = "-" if const < 0 else "+"
        text = f"{sym} {sign} {num(abs(const))}{unit}"
    return f"${text}$" if latex else text


def _deg(value: float, latex: bool) -> str:
    return f"${num(value)}^\\circ$" if latex else f"{num(value)}°"


def table_cells(
    chain: DHChain, q: Sequence[float] | None = None, latex: bool = False
) -> list[dict[str, str]]:
    """Every frame's cells (i, name, joint, d, theta, a, alpha) as text: symbolic in the joint
    variables when q is None, numbers at q otherwise."""
    out = []
    numeric = param_rows(chain, q) if q is not None else None
    for i, lk in enumerate(chain.links, start=1):
        if numeric is not None:
            r = numeric[i - 1]
            d = f"${num(r.d)}$" if latex else num(r.d)
            theta = _deg(r.theta, latex)
        else:
            d, theta = _variable(lk, i, latex)
        a = f"${num(lk.a)}$" if latex else num(lk.a)
        out.append(
            {
                "i": str(i),
                "name": _latex_escape(lk.name) if latex else lk.name,
                "joint": "R" if lk.is_revolute else "P",
                "d": d,
                "theta": theta,
                "a": a,
                "alpha": _deg(angle_deg(lk.alpha), latex),
            }
        )
    return out


def table_columns(convention: str, latex: bool = False) -> list[tuple[str, str]]:
    """(key, header) of the parameter columns; Craig's order for the modified convention."""
    if latex:
        if convention == "modified":
            return [
                ("alpha", r"$\alpha_{i-1}$"),
                ("a", r"$a_{i-1}$ (mm)"),
                ("theta", r"$\theta_i$"),
                ("d", r"$d_i$ (mm)"),
            ]
        return [
            ("d", r"$d_i$ (mm)"),
            ("theta", r"$\theta_i$"),
            ("a", r"$a_i$ (mm)"),
            ("alpha", r"$\alpha_i$"),
        ]
    if convention == "modified":
        return [("alpha", "α(i-1)"), ("a", "a(i-1) (mm)"), ("theta", "θi"), ("d", "di (mm)")]
    return [("d", "di (mm)"), ("theta", "θi"), ("a", "ai (mm)"), ("alpha", "αi")]


def table_title(chain: DHChain, q: Sequence[float] | None) -> str:
    title = f"{chain.name or 'D-H chain'}, {CONVENTION_TITLES[chain.convention]}"
    if q is not None:
        title += f", at q = ({q_text(chain, q)})"
    return title


def limits_text(lk: DHLink) -> str:
    """A joint's range as a person reads it: '-90..90°', '304.8..1270 mm' or 'none'."""
    if lk.qlim is None:
        return "none"
    low, high = lk.qlim
    if lk.is_revolute:
        return f"{num(angle_deg(low), 3)}..{num(angle_deg(high), 3)}°"
    return f"{num(low, 3)}..{num(high, 3)} mm"


def q_text(chain: DHChain, q: Sequence[float]) -> str:
    """Joint values as a person reads them: degrees for revolute, mm for prismatic joints."""
    parts = []
    for lk, qi in zip(chain.links, np.ravel(q), strict=True):
        parts.append(f"{num(angle_deg(qi), 3)}°" if lk.is_revolute else f"{num(qi, 3)} mm")
    return ", ".join(parts)


def _table(chain: DHChain, q: Sequence[float] | None, *, latex: bool) -> tuple[list, list]:
    """The columns (key, heading) and the rows of cells of an exported table."""
    cols = [
        ("i", "$i$" if latex else "i"),
        ("name", "name"),
        ("joint", "joint"),
        *table_columns(chain.convention, latex),
    ]
    return cols, table_cells(chain, q, latex=latex)


def markdown_table(chain: DHChain, q: Sequence[float] | None = None) -> str:
    """The D-H table in Markdown: symbolic joint variables, or numbers at q."""
    cols, rows = _table(chain, q, latex=False)
    lines = [
        f"**{table_title(chain, q)}**",
        "",
        "| " + " | ".join(h for _, h in cols) + " |",
        "|" + "|".join("---:" if k in ("i", "d", "a") else "---" for k, _ in cols) + "|",
    ]
    for r in rows:
        lines.append("| " + " | ".join(r[k].replace("|", "\\|") for k, _ in cols) + " |")
    return "\n".join(lines) + "\n"


def latex_table(chain: DHChain, q: Sequence[float] | None = None) -> str:
    """The D-H table as a LaTeX ``tabular`` (plain \\hline rules: no extra packages)."""
    cols, rows = _table(chain, q, latex=True)
    lines = [
        f"% {table_title(chain, q)}",
        r"\begin{tabular}{"
        + " ".join("c" if k in ("i", "joint") else "l" if k == "name" else "r" for k, _ in cols)
        + "}",
        r"\hline",
        " & ".join(h for _, h in cols) + r" \\",
        r"\hline",
    ]
    for r in rows:
        lines.append(" & ".join(r[k] for k, _ in cols) + r" \\")
    lines += [r"\hline", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


def _latex_escape(text: str) -> str:
    repl = {
        "\\": r"\textbackslash{}",
        "&": r"\&",
        "%": r"\%",
        "$": r"\$",
        "#": r"\#",
        "_": r"\_",
        "{": r"\{",
        "}": r"\}",
        "~": r"\textasciitilde{}",
        "^": r"\textasciicircum{}",
    }
    return "".join(repl.get(ch, ch) for ch in text)


# --- matrices ----------------------------------------------------------------------------------


def matrix_text(T: np.ndarray, digits: int = 3, indent: str = "") -> str:
    """A matrix as aligned rows of fixed-point numbers (no -0.000)."""
    cells = [[f"{(0.0 if abs(v) < 0.5 * 10**-digits else v):.{digits}f}" for v in row] for row in T]
    # one width for every matrix up to -9999.999 mm, so matrices printed together line up
    width = max(digits + 6, *(len(c) for row in cells for c in row))
    return "\n".join(indent + " ".join(c.rjust(width) for c in row) for row in cells)


def frame_label(chain: DHChain, i: int) -> str:
    """'frame 2 (shoulder)': frames are numbered from 1; frame 0 is the base."""
    if i == 0:
        return "frame 0 (base)"
    name = chain.links[i - 1].name
    return f"frame {i} ({name})" if name else f"frame {i}"


def matrices_text(
    chain: DHChain, q: Sequence[float], digits: int = 3, *, title: bool = True
) -> str:
    """Every frame's A_i (relative to its parent) and cumulative T_0i at q, as plain text."""
    qs = [float(v) for v in np.ravel(q)]
    frames = chain.fkine_all(qs)
    parts = [table_title(chain, qs), ""] if title else []
    for i in range(1, chain.n + 1):
        parts.append(f"{frame_label(chain, i)}")
        parts.append(f"  A{i}: frame {i} in frame {i - 1}")
        parts.append(matrix_text(chain.A(i - 1, qs[i - 1]), digits, "    "))
        parts.append(f"  T0{i}: frame {i} in the base frame")
        parts.append(matrix_text(frames[i], digits, "    "))
        parts.append("")
    x, y, z = frames[-1][:3, 3]
    parts.append(f"last frame origin: x = {num(x, 3)} mm, y = {num(y, 3)} mm, z = {num(z, 3)} mm")
    return "\n".join(parts) + "\n"


# --- the elementary step-through -----------------------------------------------------------------


def rot_z(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0, 0, 0, 1.0]])


def rot_x(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0], [0, 0, 0, 1.0]])


def trans_z(d: float) -> np.ndarray:
    T = np.eye(4)
    T[2, 3] = d
    return T


def trans_x(a: float) -> np.ndarray:
    T = np.eye(4)
    T[0, 3] = a
    return T


@dataclass(frozen=True)
class ElementaryStep:
    """One of the four motions that build frame i from frame i-1."""

    op: str  # "Rz", "Tz", "Tx", "Rx"
    param: str  # "theta", "d", "a", "alpha"
    value: float  # radians for rotations, mm for translations
    matrix: np.ndarray  # the elementary 4x4 transform
    frame: np.ndarray  # the frame after this step, relative to frame i-1
    text: str  # what the student reads: "rotate θ = 90° about z0"

    @property
    def value_text(self) -> str:
        return _value_text(self.op, self.value)

    @property
    def label(self) -> str:
        """'Rz(θ = 90°)': the elementary matrix with its argument."""
        return f"{self.op}({_SYMBOL[self.param]} = {self.value_text})"


def elementary_steps(chain: DHChain, i: int, qi: float) -> list[ElementaryStep]:
    """The four elementary motions of link i (0-based) at joint value qi, in the order applied.

    standard: Rz(theta) Tz(d) Tx(a) Rx(alpha); modified (Craig): Rx(alpha) Tx(a) Rz(theta) Tz(d).
    Each step's ``frame`` is the product so far (relative to frame i); the last one is
    ``chain.A(i, qi)``. Numbers: i and i+1 are the parent and child frames as people number them.
    """
    lk = chain.links[i]
    d, theta = lk.params(float(qi))
    parent, child = i, i + 1
    if chain.convention == "standard":
        plan = [
            ("Rz", "theta", theta, rot_z, f"rotate θ about z{parent}"),
            ("Tz", "d", d, trans_z, f"translate d along z{parent}"),
            ("Tx", "a", lk.a, trans_x, f"translate a along the new x (x{child})"),
            ("Rx", "alpha", lk.alpha, rot_x, f"rotate α about x{child}: z becomes z{child}"),
        ]
    else:
        plan = [
            ("Rx", "alpha", lk.alpha, rot_x, f"rotate α about x{parent}"),
            ("Tx", "a", lk.a, trans_x, f"translate a along x{parent}"),
            ("Rz", "theta", theta, rot_z, f"rotate θ about the new z (z{child})"),
            ("Tz", "d", d, trans_z, f"translate d along z{child}"),
        ]
    steps = []
    frame = np.eye(4)
    for op, param, value, make, text in plan:
        M = make(value)
        frame = frame @ M
        shown = _value_text(op, value)
        sym = _SYMBOL[param]
        # 'rotate θ about z0' -> 'rotate θ = 90° about z0'
        steps.append(
            ElementaryStep(
                op, param, value, M, frame, text.replace(f" {sym} ", f" {sym} = {shown} ", 1)
            )
        )
    return steps


_SYMBOL = {"theta": "θ", "d": "d", "a": "a", "alpha": "α"}


def _value_text(op: str, value: float) -> str:
    return f"{num(angle_deg(value), 3)}°" if op.startswith("R") else f"{num(value, 3)} mm"
