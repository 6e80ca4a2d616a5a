"""A numpy braille rasteriser: lines and text on a grid of terminal cells.

Each cell holds 2 x 4 dots (Unicode braille, U+2800..U+28FF), so a 40 x 12 cell canvas is an
80 x 48 dot picture with square-ish dots (a terminal cell is about twice as tall as wide). With
``ascii=True`` the same dots are drawn with ``- | / \\ . +`` for terminals without braille.

Everything is vectorised: a call draws any number of segments at once (one numpy pass, no
per-dot Python), and a whole row of cells becomes one string through a single numpy view.
Colour is per cell (a terminal cannot colour single dots): the writer with the highest priority
wins, and among equal priorities the last one. Text labels always win over dots.

Coordinates: dots, origin top-left, x right, y down. Floats are fine; they are rounded.
The module needs numpy and rich only (no Textual), so it also renders to plain Rich ``Text``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache

import numpy as np
from rich.segment import Segment
from rich.style import Style
from rich.text import Text

BRAILLE_BASE = 0x2800
SPACE = 0x20
# bit of each dot in a braille cell, indexed [row][col] (Unicode's dot numbering 1-8)
_BRAILLE_BITS = np.array([[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]], dtype=np.uint16)


def _ascii_char(pattern: int) -> str:
    """The ASCII character that best resembles one cell's 2 x 4 dot pattern."""
    dots = [(c, r) for r in range(4) for c in range(2) if pattern & int(_BRAILLE_BITS[r, c])]
    if not dots:
        return " "
    if len(dots) == 1:
        return "'" if dots[0][1] == 0 else "."
    cols = {c for c, _ in dots}
    rows = {r for _, r in dots}
    if len(cols) == 1:
        return "|" if max(rows) - min(rows) >= 2 else ":"
    if max(rows) - min(rows) <= 1:
        return "_" if min(rows) >= 2 else "-"
    # both columns and several rows: the sign of the covariance tells / from \
    mx = sum(c for c, _ in dots) / len(dots)
    my = sum(r for _, r in dots) / len(dots)
    cov = sum((c - mx) * (r - my) for c, r in dots)
    if cov < -0.25:
        return "/"
    if cov > 0.25:
        return "\\"
    return "+"


# 256-entry lookup: dot pattern -> code point, for each mode (built once, on first use)
@cache
def _lookup(ascii: bool) -> np.ndarray:
    if ascii:
        return np.array([ord(_ascii_char(p)) for p in range(256)], dtype=np.uint32)
    table = BRAILLE_BASE + np.arange(256, dtype=np.uint32)
    table[0] = SPACE  # an empty cell is a plain space: cleaner copies and snapshots
    return table


@cache
def parse_style(style: str | None) -> Style:
    return Style.parse(style) if style else Style()


@cache
def _blank_safe(style: str | None) -> bool:
    """Whether a space in ``style`` looks like a space in the default style (no background,
    no reverse, no lines through, under or over it)."""
    st = parse_style(style)
    shows = st.bgcolor is not None or st.reverse or st.underline or st.underline2
    return not (shows or st.strike or st.overline or st.blink or st.blink2)


class BrailleCanvas:
    """A ``width`` x ``height`` cell canvas of 2 x 4 dots per cell, with per-cell colour."""

    def __init__(self, width: int, height: int, *, ascii: bool = False):
        self.width = max(0, int(width))
        self.height = max(0, int(height))
        self.ascii = ascii
        self._styles: list[str | None] = [None]  # palette; index 0 is the default style
        self._style_index: dict[str | None, int] = {None: 0}
        self.dots = np.zeros((self.height * 4, self.width * 2), dtype=bool)
        self.color = np.zeros((self.height, self.width), dtype=np.uint8)
        self.prio = np.full((self.height, self.width), np.iinfo(np.int16).min, dtype=np.int16)
        self.chars = np.zeros((self.height, self.width), dtype=np.uint32)
        self.char_color = np.zeros((self.height, self.width), dtype=np.uint8)
        # ASCII mode: the glyph of the line that last drew in each cell (0: judge by the dots)
        self.glyph = np.zeros((self.height, self.width), dtype=np.uint32) if ascii else None

    # --- geometry ------------------------------------------------------------------------------

    @property
    def dot_width(self) -> int:
        return self.width * 2

    @property
    def dot_height(self) -> int:
        return self.height * 4

    def clear(self) -> None:
        self.dots[:] = False
        self.color[:] = 0
        self.prio[:] = np.iinfo(np.int16).min
        self.chars[:] = 0
        self.char_color[:] = 0
        if self.glyph is not None:
            self.glyph[:] = 0

    @property
    def styles(self) -> tuple[str | None, ...]:
        """The palette: the style of each colour index in ``cell_codes()`` (0 is the default)."""
        return tuple(self._styles)

    def copy(self) -> BrailleCanvas:
        """A canvas with the same picture, to draw more on (the still layer's cache)."""
        other = BrailleCanvas.__new__(BrailleCanvas)
        other.width, other.height, other.ascii = self.width, self.height, self.ascii
        other._styles = list(self._styles)
        other._style_index = dict(self._style_index)
        for name in ("dots", "color", "prio", "chars", "char_color", "glyph"):
            value = getattr(self, name)
            setattr(other, name, None if value is None else value.copy())
        return other

    def _color_id(self, style: str | None) -> int:
        idx = self._style_index.get(style)
        if idx is None:
            if len(self._styles) >= 255:
                raise ValueError("a canvas holds at most 254 distinct styles")
            idx = len(self._styles)
            self._styles.append(style)
            self._style_index[style] = idx
        return idx

    # --- drawing -------------------------------------------------------------------------------

    def points(self, xs, ys, style: str | None = None, priority: int = 0, *, glyphs=None) -> None:
        """Set dots at (xs, ys) (arrays, dot coordinates); points off the canvas are dropped.

        ``glyphs`` (code points, one per point) is what ASCII mode draws in those cells.
        """
        x = np.rint(np.asarray(xs, dtype=float)).astype(np.int64).ravel()
        y = np.rint(np.asarray(ys, dtype=float)).astype(np.int64).ravel()
        keep = (x >= 0) & (x < self.dot_width) & (y >= 0) & (y < self.dot_height)
        x, y = x[keep], y[keep]
        if x.size == 0:
            return
        self.dots[y, x] = True
        cy, cx = y >> 2, x >> 1
        # the cell takes this colour (and ASCII glyph) where nothing of higher priority is
        win = self.prio[cy, cx] <= priority
        cy, cx = cy[win], cx[win]
        if self.glyph is not None:
            g = np.broadcast_to(np.asarray(glyphs if glyphs is not None else 0), keep.shape)
            self.glyph[cy, cx] = g[keep][win]
        self.color[cy, cx] = self._color_id(style)
        self.prio[cy, cx] = priority

    def lines(self, x0, y0, x1, y1, style: str | None = None, priority: int = 0) -> None:
        """Draw segments (x0[i], y0[i]) -> (x1[i], y1[i]), all at once."""
        seg = np.column_stack(
            [np.asarray(a, dtype=float).ravel() for a in (x0, y0, x1, y1)]
        ).reshape(-1, 4)
        seg = self._clip(seg)
        if seg.shape[0] == 0:
            return
        dx = seg[:, 2] - seg[:, 0]
        dy = seg[:, 3] - seg[:, 1]
        # one sample per dot along the longer axis, so lines have no gaps
        n = np.ceil(np.maximum(np.abs(dx), np.abs(dy))).astype(np.int64) + 1
        idx = np.repeat(np.arange(seg.shape[0]), n)
        start = np.repeat(np.cumsum(n) - n, n)
        t = (np.arange(idx.size) - start) / np.maximum(n - 1, 1)[idx]
        glyphs = None
        if self.glyph is not None:
            glyphs = _line_glyphs(dx, dy)[idx]
        self.points(
            seg[idx, 0] + t * dx[idx], seg[idx, 1] + t * dy[idx], style, priority, glyphs=glyphs
        )

    def polyline(self, xy, style: str | None = None, priority: int = 0, closed: bool = False):
        """Draw a polyline through the (N, 2) dot coordinates ``xy``; NaN rows break it."""
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        if closed and len(p) > 2:
            p = np.vstack((p, p[:1]))
        if len(p) == 1:
            self.points(p[:, 0], p[:, 1], style, priority)
            return
        a, b = p[:-1], p[1:]
        ok = ~(np.isnan(a).any(axis=1) | np.isnan(b).any(axis=1))
        self.lines(a[ok, 0], a[ok, 1], b[ok, 0], b[ok, 1], style, priority)

    def _clip(self, seg: np.ndarray) -> np.ndarray:
        """Clip segments to the canvas (Liang-Barsky, vectorised) so off-canvas parts cost
        nothing; segments entirely outside are dropped."""
        if seg.shape[0] == 0:
            return seg
        xs, ys = seg[:, 0::2], seg[:, 1::2]
        if (
            xs.min() >= -0.5
            and ys.min() >= -0.5
            and xs.max() <= self.dot_width - 0.5
            and ys.max() <= self.dot_height - 0.5
        ):
            return seg  # the usual case: everything inside, nothing to clip
        # to the first and last dot centres, not the canvas edges: a line clipped at x = -0.5
        # would be sampled at half dots, which round to even dots only (a dotted line), or to
        # every dot, as float noise decides (one picture for a heading, another for the next)
        lo = np.array([0.0, 0.0])
        hi = np.array([self.dot_width - 1.0, self.dot_height - 1.0])
        # an end within half a dot of an edge dot is drawn on that dot, as before clipping
        seg = seg.copy()
        for axis, top in ((0, hi[0]), (1, hi[1])):
            v = seg[:, axis::2]
            v[(v >= -0.5) & (v < 0.0)] = 0.0
            v[(v > top) & (v <= top + 0.5)] = top
        p0, d = seg[:, :2], seg[:, 2:] - seg[:, :2]
        t0 = np.zeros(len(seg))
        t1 = np.ones(len(seg))
        with np.errstate(divide="ignore", invalid="ignore"):
            for axis in (0, 1):
                da = d[:, axis]
                ta = (lo[axis] - p0[:, axis]) / da
                tb = (hi[axis] - p0[:, axis]) / da
                tmin = np.where(da == 0, -np.inf, np.minimum(ta, tb))
                tmax = np.where(da == 0, np.inf, np.maximum(ta, tb))
                # a segment parallel to this axis and outside its range is dropped
                outside = (da == 0) & ((p0[:, axis] < lo[axis]) | (p0[:, axis] > hi[axis]))
                t0 = np.maximum(t0, tmin)
                t1 = np.minimum(t1, np.where(outside, -1.0, tmax))
        keep = t0 <= t1
        p0, d, t0, t1 = p0[keep], d[keep], t0[keep, None], t1[keep, None]
        return np.hstack((p0 + t0 * d, p0 + t1 * d))

    def text(self, col: int, row: int, text: str, style: str | None = None) -> None:
        """Write ``text`` at cell (col, row); it replaces the dots there. Clipped at the edges."""
        if not 0 <= row < self.height or not text:
            return
        codes = np.frombuffer(text.encode("utf-32-le"), dtype=np.uint32)
        start = max(0, -col)
        col = max(col, 0)
        codes = codes[start : start + max(0, self.width - col)]
        if codes.size == 0:
            return
        self.chars[row, col : col + codes.size] = codes
        self.char_color[row, col : col + codes.size] = self._color_id(style)

    # --- output --------------------------------------------------------------------------------

    def cell_codes(self) -> tuple[np.ndarray, np.ndarray]:
        """(height, width) code points and palette indices of the finished picture."""
        d = self.dots.reshape(self.height, 4, self.width, 2)
        bits = np.einsum("ryxc,yc->rx", d.astype(np.uint16), _BRAILLE_BITS)
        codes = _lookup(self.ascii)[bits]
        if self.glyph is not None:
            codes = np.where((self.glyph > 0) & (bits > 0), self.glyph, codes)
        color = np.where(bits > 0, self.color, 0).astype(np.uint8)
        text = self.chars > 0
        codes = np.where(text, self.chars, codes)
        color = np.where(text, self.char_color, color)
        return codes, color

    def styles_used(self) -> set[str | None]:
        """The styles of every visible cell (what a user would see coloured)."""
        _, color = self.cell_codes()
        return {self._styles[i] for i in np.unique(color)}

    def row_strings(self) -> list[str]:
        """Each row of the picture as a string (no colour)."""
        codes, _ = self.cell_codes()
        return _rows(codes)

    def segment_rows(
        self, base: Style | None = None, rows: Sequence[int] | None = None
    ) -> list[list[Segment]]:
        """Each row (or only ``rows``) as Rich segments, as few as the picture allows.

        ``base`` (e.g. the widget's background) is combined under every style. A terminal
        writes a colour code before every segment, so runs of one colour are merged, and a
        blank cell takes the colour of the cell before it (or after it, at a row's start):
        a space shows only the background, so its colour is free.
        """
        codes, color = self.cell_codes()
        return self.segments(codes, color, base, rows)

    def segments(
        self,
        codes: np.ndarray,
        color: np.ndarray,
        base: Style | None = None,
        rows: Sequence[int] | None = None,
    ) -> list[list[Segment]]:
        """Rich segments of the rows of ``cell_codes()`` output (all rows, or ``rows``)."""
        picked = range(self.height) if rows is None else rows
        if self.width == 0:
            return [[] for _ in picked]
        base = base or Style()
        styles = [base + parse_style(s) for s in self._styles]
        color = self._blanks_take_neighbours(codes, color)
        strings = _rows(codes[list(picked)])
        out: list[list[Segment]] = []
        for text, crow in zip(strings, color[list(picked)], strict=True):
            cuts = np.flatnonzero(crow[1:] != crow[:-1]) + 1
            bounds = [0, *cuts.tolist(), self.width]
            out.append(
                [
                    Segment(text[a:b], styles[crow[a]])
                    for a, b in zip(bounds[:-1], bounds[1:], strict=True)
                ]
            )
        return out

    def _blanks_take_neighbours(self, codes: np.ndarray, color: np.ndarray) -> np.ndarray:
        """The colours to write: each blank cell takes the colour of the nearest drawn cell on
        its left in the row (on its right before the first one), when both colours set only
        the foreground and text attributes that a space does not show."""
        safe = np.array([_blank_safe(s) for s in self._styles], dtype=bool)
        free = (codes == SPACE) & safe[color]
        if not free.any() or free.all():
            return color
        cols = np.arange(self.width)
        # the index of the last drawn cell at or before each cell, and the first at or after
        left = np.maximum.accumulate(np.where(free, -1, cols), axis=1)
        right = np.minimum.accumulate(np.where(free, self.width, cols)[:, ::-1], axis=1)[:, ::-1]
        source = np.where(left >= 0, left, right)
        has_source = source < self.width
        rows_idx = np.arange(self.height)[:, None]
        adopted = color[rows_idx, np.where(has_source, source, 0)]
        take = free & has_source & safe[adopted]
        return np.where(take, adopted, color).astype(np.uint8)

    def to_text(self) -> Text:
        """The picture as Rich ``Text`` (one line per row), for printing outside Textual."""
        result = Text()
        for i, row in enumerate(self.segment_rows()):
            if i:
                result.append("\n")
            for seg in row:
                result.append(seg.text, seg.style)
        return result


_TAN_22 = math.tan(math.radians(22.5))
_TAN_67 = math.tan(math.radians(67.5))


def _line_glyphs(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """The ASCII character for each segment's direction (dots are square, y down)."""
    adx, ady = np.abs(dx), np.abs(dy)
    slope = np.where(adx > 0, ady / np.where(adx > 0, adx, 1), np.inf)
    diag = np.where(dx * dy < 0, ord("/"), ord("\\"))
    out = np.where(slope < _TAN_22, ord("-"), np.where(slope > _TAN_67, ord("|"), diag))
    out = np.where((adx == 0) & (ady == 0), ord("."), out)
    return out.astype(np.uint32)


def _rows(codes: np.ndarray) -> list[str]:
    """(H, W) code points to H strings via one numpy view (no per-cell Python)."""
    h, w = codes.shape
    if w == 0:
        return [""] * h
    flat = np.ascontiguousarray(codes, dtype="<u4").view(f"<U{w}").ravel()
    # numpy drops trailing NULs only; every code here is >= 0x20 so lengths are kept
    return flat.tolist()


def circle_points(cx: float, cy: float, radius: float, n: int | None = None) -> np.ndarray:
    """(n + 1, 2) closed polyline of a circle in dot coordinates."""
    n = n or max(8, int(2 * np.pi * radius))
    t = np.linspace(0.0, 2 * np.pi, n + 1)
    return np.column_stack((cx + radius * np.cos(t), cy + radius * np.sin(t)))


def cross(canvas: BrailleCanvas, x: float, y: float, r: float, style, priority: int = 0):
    """A diagonal X of half-size r dots centred on (x, y)."""
    canvas.lines([x - r, x - r], [y - r, y + r], [x + r, x + r], [y + r, y - r], style, priority)


def plus(canvas: BrailleCanvas, x: float, y: float, r: float, style, priority: int = 0):
    canvas.lines([x - r, x], [y, y - r], [x + r, x], [y, y + r], style, priority)


__all__ = ["BrailleCanvas", "circle_points", "cross", "plus", "parse_style"]
