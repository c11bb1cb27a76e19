"""wai_font.render.coverage: cutting chords at pixel cells, accumulating winding, fill rules."""

from __future__ import annotations

import pytest
import torch

from wai_font.render.coverage import (
    accumulate_differences,
    apply_fill_rule,
    cut_at_cells,
    fill_rows,
    fill_rule_slope,
    split_at_cells,
)


def test_pieces_lie_in_one_cell_and_rebuild_the_chord() -> None:
    generator = torch.Generator().manual_seed(0)
    starts = torch.rand(50, 2, generator=generator, dtype=torch.float64) * 14 - 2
    ends = torch.rand(50, 2, generator=generator, dtype=torch.float64) * 14 - 2
    piece_starts, piece_ends, chord = split_at_cells(starts, ends, 10, 10)
    assert piece_starts.shape == piece_ends.shape and chord.shape == (len(piece_starts),)
    lo, hi = torch.minimum(piece_starts, piece_ends), torch.maximum(piece_starts, piece_ends)
    on_canvas = ((lo >= 0) & (hi <= 10)).all(dim=1)
    assert (torch.floor(lo[on_canvas] + 1e-9) >= torch.ceil(hi[on_canvas] - 1e-9) - 1).all()
    # Pieces of one chord are contiguous, chained end to start, from the chord's start to its end.
    new_chord = torch.cat([torch.tensor([True]), chord[1:] != chord[:-1]])
    torch.testing.assert_close(piece_starts[new_chord], starts)
    torch.testing.assert_close(piece_starts[~new_chord], piece_ends[torch.nonzero(~new_chord)[:, 0] - 1])


def test_winding_of_a_unit_square_and_of_its_reverse() -> None:
    corners = torch.tensor([[1.0, 1.0], [1.0, 2.0], [2.0, 2.0], [2.0, 1.0]])
    starts, ends = corners, corners.roll(-1, 0)
    differences = accumulate_differences(starts, ends, torch.zeros(4, dtype=torch.long), 1, 3, 3)
    assert differences.shape == (1, 3, 4)
    expected = torch.zeros(1, 3, 3)
    expected[0, 1, 1] = 1
    torch.testing.assert_close(differences.cumsum(-1)[..., :3], expected)
    reverse = accumulate_differences(ends, starts, torch.zeros(4, dtype=torch.long), 1, 3, 3)
    torch.testing.assert_close(reverse, -differences)
    torch.testing.assert_close(fill_rows(reverse, "nonzero"), expected)


def test_fill_rules() -> None:
    winding = torch.tensor([0.0, 0.25, -0.5, 1.0, 1.5, -2.0, 2.75, 3.0])
    torch.testing.assert_close(apply_fill_rule(winding, "nonzero"), torch.tensor([0, 0.25, 0.5, 1, 1, 1, 1, 1.0]))
    torch.testing.assert_close(apply_fill_rule(winding, "evenodd"), torch.tensor([0, 0.25, 0.5, 1, 0.5, 0, 0.75, 1.0]))
    with pytest.raises(ValueError, match="fill_rule"):
        apply_fill_rule(winding, "positive")
    with pytest.raises(ValueError, match="fill_rule"):
        fill_rows(torch.zeros(1, 2, 3), "positive")


def test_cells_follow_the_floor_rule_and_chords_on_lines_reach_into_the_next_cell() -> None:
    # A chord ending on the row line y = 3 and one starting there; one through the corner (2, 2).
    starts = torch.tensor([[1.5, 2.5], [1.5, 3.0], [0.5, 0.5]], dtype=torch.float64)
    ends = torch.tensor([[1.5, 3.0], [1.5, 3.5], [3.5, 3.5]], dtype=torch.float64)
    pieces = cut_at_cells(starts, ends, 5, 5)
    cells = pieces.cells.tolist()
    assert pieces.chord.tolist() == [0, 0, 1, 2, 2, 2, 2, 2, 2, 2]
    assert cells[:3] == [[1, 2], [1, 3], [1, 3]]  # zero-length piece of chord 0 in row 3
    torch.testing.assert_close(pieces.starts[1], pieces.ends[1])
    # Through the corners (1, 1), (2, 2), (3, 3): the x cut first, then the y cut, at each.
    assert cells[3:] == [[0, 0], [1, 0], [1, 1], [2, 1], [2, 2], [3, 2], [3, 3]]
    for piece in range(len(pieces.chord)):
        low = torch.minimum(pieces.starts[piece], pieces.ends[piece])
        high = torch.maximum(pieces.starts[piece], pieces.ends[piece])
        cell = pieces.cells[piece].to(torch.float64)
        assert (low >= cell).all() and (high <= cell + 1).all()


def test_cut_points_lie_exactly_on_their_lines_and_pieces_end_at_chord_ends() -> None:
    generator = torch.Generator().manual_seed(1)
    starts = torch.rand(40, 2, generator=generator) * 30 - 5
    ends = torch.rand(40, 2, generator=generator) * 30 - 5
    pieces = cut_at_cells(starts, ends, 20, 20)
    new_chord = torch.cat([torch.tensor([True]), pieces.chord[1:] != pieces.chord[:-1]])
    last = torch.cat([new_chord[1:], torch.tensor([True])])
    assert torch.equal(pieces.starts[new_chord], starts) and torch.equal(pieces.ends[last], ends)
    cut = pieces.starts[~new_chord]
    assert ((cut == cut.round()).any(dim=1)).all()


def test_cells_are_counted_not_read_from_rounded_midpoints() -> None:
    """A piece 1e-7 px long just below a line (float32): its cell comes from the cuts, not from rounding."""
    starts = torch.tensor([[0.25, 1.0 - 1e-7]], dtype=torch.float32)
    ends = torch.tensor([[0.75, 3.5]], dtype=torch.float32)
    pieces = cut_at_cells(starts, ends, 4, 4)
    assert pieces.cells[:, 1].tolist() == [0, 1, 2, 3]


def test_fill_rule_slope_at_whole_windings() -> None:
    # Empty pixels take the shape's sign (its total winding), full ones pass the gradient.
    winding = torch.tensor([[0.0, 1e-9, 0.5, 1.0, 1.0 + 1e-9, 1.5, 2.0]], dtype=torch.float64)
    torch.testing.assert_close(fill_rule_slope(winding, "nonzero"), torch.tensor([[1.0, 1, 1, 1, 1, 0, 0]], dtype=torch.float64))
    torch.testing.assert_close(fill_rule_slope(-winding, "nonzero"), -fill_rule_slope(winding, "nonzero"))
    torch.testing.assert_close(fill_rule_slope(winding, "evenodd"), torch.tensor([[1.0, 1, 1, 1, 1, -1, -1]], dtype=torch.float64))
    # A shape whose winding is -1: its empty pixels' slope is -1, in float32 rounding too.
    negative = torch.tensor([[-1.0, -0.5, 3e-7, -2e-7]], dtype=torch.float32)
    assert fill_rule_slope(negative, "nonzero").tolist() == [[-1.0, -1.0, -1.0, -1.0]]
    with pytest.raises(ValueError, match="fill_rule"):
        fill_rule_slope(winding, "positive")


@pytest.mark.parametrize("fill_rule", ["nonzero", "evenodd"])
def test_gradcheck_fill_rule_between_kinks(fill_rule) -> None:
    winding = torch.tensor([0.3, -0.6, 1.4, -2.7, 0.05], dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda w: apply_fill_rule(w, fill_rule), (winding,))
    assert torch.autograd.gradcheck(lambda w: apply_fill_rule(w, fill_rule), (winding,), check_forward_ad=True)


def test_gradcheck_cut_points() -> None:
    generator = torch.Generator().manual_seed(2)
    starts = (torch.rand(6, 2, generator=generator, dtype=torch.float64) * 8).requires_grad_()
    ends = (torch.rand(6, 2, generator=generator, dtype=torch.float64) * 8).requires_grad_()

    def points(a: torch.Tensor, b: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        pieces = cut_at_cells(a, b, 8, 8)
        return pieces.starts, pieces.ends

    assert torch.autograd.gradcheck(points, (starts, ends))
