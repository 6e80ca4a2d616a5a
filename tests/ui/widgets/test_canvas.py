"""The braille rasteriser: what the user sees in the views, cell by cell."""

import numpy as np
import pytest

from tm_tui.ui.widgets.canvas import BRAILLE_BASE, BrailleCanvas, circle_points, cross


def test_empty_canvas_is_spaces():
    c = BrailleCanvas(5, 2)
    assert c.row_strings() == ["     ", "     "]


def test_single_dots_map_to_unicode_braille_bits():
    c = BrailleCanvas(1, 1)
    c.points([0], [0])  # dot 1
    assert c.row_strings() == [chr(BRAILLE_BASE + 0x01)]
    c.points([1], [3])  # dot 8
    assert c.row_strings() == [chr(BRAILLE_BASE + 0x81)]


def test_horizontal_line_fills_every_dot_of_its_row():
    c = BrailleCanvas(4, 1)
    c.lines([0], [0], [7], [0])
    # top dot row of each cell: dots 1 and 4
    assert c.row_strings() == [chr(BRAILLE_BASE + 0x09) * 4]


def test_diagonal_has_no_gaps_and_stays_inside():
    c = BrailleCanvas(10, 5)
    c.lines([0], [0], [19], [19])
    d = c.dots
    assert d.sum() == 20
    assert all(d[i, i] for i in range(20))


def test_many_segments_in_one_call_and_clipping():
    c = BrailleCanvas(10, 5)
    # one segment far outside, one crossing the whole canvas and beyond
    c.lines([-1000, -1000], [-1000, 10], [-900, 1000], [-900, 10])
    assert c.dots[10].all() and c.dots.sum() == 20


def test_vertical_line_off_canvas_is_dropped():
    c = BrailleCanvas(4, 2)
    c.lines([50], [0], [50], [7])
    assert not c.dots.any()


def test_colour_priority_then_last_writer_wins():
    c = BrailleCanvas(2, 1)
    c.points([0], [0], "red", priority=5)
    c.points([1], [1], "blue", priority=1)  # same cell, lower priority: red stays
    c.points([2], [0], "green", priority=0)
    c.points([3], [0], "yellow", priority=0)  # same cell, equal priority: last wins
    row = c.segment_rows()[0]
    assert [(s.text, str(s.style.color.name)) for s in row] == [
        (row[0].text, "red"),
        (row[1].text, "yellow"),
    ]


def test_text_replaces_dots_and_is_clipped():
    c = BrailleCanvas(6, 1)
    c.lines([0], [0], [11], [0], "red")
    c.text(4, 0, "abc", "bold")
    c.text(-2, 0, "xyz")
    s = c.row_strings()[0]
    assert s[0] == "z" and s[4:] == "ab"
    styles = [seg.style for seg in c.segment_rows()[0]]
    assert any(st.bold for st in styles)


def test_ascii_mode_draws_recognisable_lines():
    c = BrailleCanvas(6, 6, ascii=True)
    c.lines([0], [1], [11], [1])  # horizontal
    c.lines([1], [4], [1], [23])  # vertical
    rows = c.row_strings()
    assert set(rows[0][1:]) == {"-"}
    assert all(r[0] == "|" for r in rows[1:])
    assert all(ord(ch) < 128 for r in rows for ch in r)
    d = BrailleCanvas(6, 3, ascii=True)
    d.lines([0], [11], [11], [0])  # rising to the right
    assert "/" in "".join(d.row_strings())


def test_circle_and_cross_helpers():
    c = BrailleCanvas(10, 5)
    c.polyline(circle_points(10, 10, 6), "green")
    cross(c, 10, 10, 3, "red", 9)
    assert c.dots[10, 10]  # the X passes through the centre
    assert c.dots[10, 16] and c.dots[10, 4]  # the ring's left and right ends


def test_polyline_nan_breaks_the_line():
    c = BrailleCanvas(10, 1)
    c.polyline(np.array([[0, 0], [5, 0], [np.nan, np.nan], [10, 0], [19, 0]]))
    assert c.dots[0, :6].all() and not c.dots[0, 6:10].any() and c.dots[0, 10:].all()


@pytest.mark.parametrize("ascii", [False, True])
def test_to_text_has_one_line_per_row(ascii):
    c = BrailleCanvas(7, 3, ascii=ascii)
    c.lines([0], [0], [13], [11], "cyan")
    text = c.to_text()
    assert text.plain.count("\n") == 2 and all(len(r) == 7 for r in text.plain.split("\n"))


def test_blank_cells_take_their_neighbours_colour_unless_a_space_would_show_it():
    c = BrailleCanvas(8, 2)
    c.points([0, 14], [0, 0], "red")  # two dots far apart on row 0
    c.text(3, 1, " x ", "on blue")  # spaces with a background of their own
    c.points([0], [4], "green")
    top, bottom = c.segment_rows()
    assert len(top) == 1 and top[0].text.startswith("⠁") and top[0].style.color.name == "red"
    assert c.row_strings()[0] == "⠁      ⠁"  # the picture is the same
    # the blue cells keep their background; the blanks beside them are written green
    assert [(s.text, s.style.bgcolor and s.style.bgcolor.name) for s in bottom] == [
        ("⠁  ", None),
        (" x ", "blue"),
        ("  ", None),
    ]
    assert {s.style.color.name for s in bottom if s.style.color} == {"green"}


def test_a_line_clipped_at_the_edges_keeps_every_dot():
    # clipped at the canvas edges it was sampled at half dots, which round to even dots only
    c = BrailleCanvas(10, 3)
    c.lines([-100.0], [5.0], [100.0], [5.0])
    assert c.dots[5].all() and c.dots.sum() == 20
    c = BrailleCanvas(3, 10)
    c.lines([2.0], [-60.0], [2.0], [90.0])
    assert c.dots[:, 2].all() and c.dots.sum() == 40
