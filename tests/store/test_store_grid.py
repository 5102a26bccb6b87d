import math

import numpy as np
import pytest

from r2opt import Arm, forward
from store import Grid


def round_half_away(v: float, nd: int = 2) -> float:
    f = 10**nd
    return math.copysign(math.floor(abs(v) * f + 0.5) / f, v)


# Table 1 of the paper: discretised A = (-1.00, -0.20) and B = (1.40, 1.40)
TABLE1 = {
    4: ((-1.00, -1.00), (1.00, 1.00)),
    16: ((-1.50, -0.50), (1.41, 1.41)),
    64: ((-1.25, -0.25), (1.25, 1.25)),
    256: ((-1.13, -0.13), (1.38, 1.38)),
}


@pytest.mark.parametrize("n", sorted(TABLE1))
def test_table1_discretised_points(n):
    g = Grid(n)
    for point, expected in zip(((-1.0, -0.2), (1.4, 1.4)), TABLE1[n]):
        rep = g.representative(g.cell_of(np.array(point)))
        assert np.allclose(rep, expected, atol=0.005 + 1e-12)
        assert tuple(round_half_away(v) for v in rep) == expected


@pytest.mark.parametrize("bad", [0, 1, 2, 8, 32, 100, 4.0, True, "16", -4])
def test_bad_cell_counts(bad):
    with pytest.raises(ValueError, match="power of 4"):
        Grid(bad)


@pytest.mark.parametrize("n,reachable", [(4, 4), (16, 16), (64, 60), (256, 224)])
def test_reachable_cells(n, reachable):
    g = Grid(n)
    assert len(g.cells) == reachable
    assert g.k == round(math.log(n, 4)) and g.side == 2**g.k


def test_codes_follow_the_paper():
    g = Grid(16)
    # the point (01, 00) of the 4x4 grid has code 0100; the leaf key [0100:1110] is 01001110
    assert g.code(0b0100) == "0100"
    assert g.cell_from_code("1110") == 0b1110
    ix, iy = divmod(g.cell_from_code("0100"), g.side)
    assert (ix, iy) == (1, 0)
    x0, x1, y0, y1 = g.bounds(g.cell_from_code("0100"))
    assert (x0, x1, y0, y1) == (-1.0, 0.0, -2.0, -1.0)
    with pytest.raises(ValueError):
        g.cell_from_code("012")
    with pytest.raises(ValueError):
        g.code(16)


def test_half_open_cells():
    g = Grid(16)
    # x = -1 lies on a boundary: it belongs to the lower cell ]-2, -1]
    assert g.axis_index(-1.0) == 0
    assert g.axis_index(-1.0 + 1e-12) == 1
    assert g.axis_index(-2.0) == 0  # the outer edge belongs to the first cell
    assert g.axis_index(2.0) == 3


@pytest.mark.parametrize("n", [4, 16, 64, 256, 1024])
def test_representatives_lie_in_their_cells(n):
    g = Grid(n)
    arm = g.arm
    for c in g.cells.tolist():
        p = g.representative(c)
        assert np.hypot(*p) <= arm.reach * (1 + 1e-12)
        assert g.cell_of(p) == c
        x0, x1, y0, y1 = g.bounds(c)
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        if np.hypot(*centre) <= arm.reach:
            assert np.array_equal(p, centre)
        for b in (1, -1):
            assert np.allclose(forward(arm, g.config(c, b)), p, atol=1e-12)
            assert b * g.config(c, b)[1] >= -1e-12


def test_unreachable_cells_and_bad_points():
    g = Grid(64)
    corner = 0  # the cell at (-2, -2) lies outside the disc
    assert not g.is_reachable(corner)
    with pytest.raises(ValueError, match="does not meet"):
        g.representative(corner)
    with pytest.raises(ValueError, match="out of reach"):
        g.cell_of(np.array([1.9, 1.9]))
    with pytest.raises(ValueError, match="not finite"):
        g.cell_of(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError):
        g.config(g.cells[0], branch=0)


def test_other_arm_changes_the_grid():
    g = Grid(16, Arm(l1=1.0, l2=0.5))
    assert g.width == pytest.approx(2 * 1.5 / 4)
    for c in g.cells.tolist():
        r = np.hypot(*g.representative(c))
        assert 0.5 - 1e-9 <= r <= 1.5 + 1e-12


def test_a_grid_of_4_to_the_8_cells_has_8_bits_per_axis(monkeypatch):
    """The power-of-four parse past 4^7 (only k is under test: the representatives are skipped)."""
    monkeypatch.setattr(Grid, "_representative", lambda self, c: None)
    for k in (7, 8, 9):
        g = Grid(4**k)
        assert (g.k, g.side, g.n_cells) == (k, 2**k, 4**k)
        assert g.width == 4.0 / 2**k and len(g.cells) == 0
        assert g.code(4**k - 1) == "1" * (2 * k)


@pytest.mark.parametrize("n", [4, 16, 64, 1024])
def test_indices_are_clipped_to_the_grid_at_the_slack_edge_and_beyond(n):
    g = Grid(n)
    outer = g.arm.reach * (1.0 + 1e-12)  # reachable (the workspace slack), past the last boundary
    assert g.axis_index(outer) == g.side - 1 and g.axis_index(-outer) == 0
    np.testing.assert_array_equal(g.axis_index([10.0, 2.0 * outer, -10.0]), [g.side - 1, g.side - 1, 0])
    assert g.cell_of(np.array([outer, 0.0])) == (g.side - 1) * g.side + g.side // 2 - 1
    assert g.cell_of(np.array([0.0, outer])) == (g.side // 2 - 1) * g.side + g.side - 1
    assert g.cells_of_unchecked(np.array([[outer, outer], [-outer, -outer]])).tolist() == [n - 1, 0]


def test_cell_of_one_point_is_an_int_and_of_a_batch_an_array():
    g = Grid(16)
    c = g.cell_of(np.array([0.3, 0.4]))
    assert type(c) is int and c == 10
    pts = np.array([[0.3, 0.4], [-1.5, -0.5], [1.4, 1.4]])
    one = g.cell_of(pts[:1])
    assert isinstance(one, np.ndarray) and one.shape == (1,) and one.tolist() == [10]
    many = g.cell_of(pts)
    assert isinstance(many, np.ndarray) and many.shape == (3,) and many.tolist() == [10, 1, 15]
    grid = g.cell_of(np.stack([pts, -pts]))
    assert grid.shape == (2, 3) and grid[0].tolist() == [10, 1, 15]


@pytest.mark.parametrize("code", ["", "000", "00000", "01001", "0a01", "01 0", 5, None, b"0100"])
def test_cell_from_code_refuses_anything_but_2k_binary_digits(code):
    with pytest.raises(ValueError, match="is 4 binary digits, got"):
        Grid(16).cell_from_code(code)
