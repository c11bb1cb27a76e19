"""The optimisation loop: schedules, regularisers alone, guidance, skipped steps, determinism, resume."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest
import torch

from wai_font.fontio import open_font, read_glyph, resolve_glyph
from wai_font.geometry import Outline, fit_frame, subdivide
from wai_font.optimize import LoopState, OptimizeConfig, StepReport, diagnostics_series, learning_rate, optimize
from wai_font.render import rasterize_outlines

SMALL = replace(OptimizeConfig(), steps=3)


def design_lr(t: int) -> float:
    """docs/method.md section 2, written out independently of the implementation."""
    warm = 0.1 + 0.9 * math.sin(math.pi / 2 * min(max(t / 100, 0), 1))
    return warm * math.exp((1 - t / 500) * math.log(0.002) + (t / 500) * math.log(0.0008)) / 0.002


def canvas_outline(font_path, char: str, target: int = 60) -> Outline:
    font = open_font(font_path)
    glyph = read_glyph(font, resolve_glyph(font, char))
    frame = fit_frame(glyph.contours, font.metrics)
    outline = Outline.from_contours([frame.font_to_canvas(c) for c in glyph.contours])
    return subdivide(outline, target)


@pytest.fixture(scope="module")
def glyph_b(quicksand) -> Outline:
    return canvas_outline(quicksand, "B")


@pytest.fixture(scope="module")
def tiny_guidance(tiny_model_dir):
    from wai_font.guidance import ScoreDistillation, SDSConfig, load_components

    components = load_components(str(tiny_model_dir), device=torch.device("cpu"), dtype=torch.float32)
    return ScoreDistillation.from_components(components, prompt="a bear", config=SDSConfig())


def generator(seed: int = 0) -> torch.Generator:
    return torch.Generator().manual_seed(seed)


# smoke


def test_smoke_tiny_model_moves_points(glyph_b, tiny_guidance):
    result = optimize([glyph_b], tiny_guidance, SMALL, [generator()])
    assert len(result.history) == 3 and result.skipped_steps == 0
    assert not torch.equal(result.outlines[0].points, glyph_b.points)
    assert torch.isfinite(result.outlines[0].points).all()


# bad input


def test_guidance_required_unless_sds_weight_is_zero(glyph_b):
    with pytest.raises(ValueError, match="sds_weight"):
        optimize([glyph_b], None, SMALL, [generator()])


# shapes


def test_batch_of_two_glyphs_keeps_structure(quicksand, glyph_b, tiny_guidance):
    glyph_o = canvas_outline(quicksand, "o", target=45)
    result = optimize([glyph_b, glyph_o], tiny_guidance, replace(SMALL, steps=2), [generator(), generator(1)])
    assert [o.segments for o in result.outlines] == [glyph_b.segments, glyph_o.segments]
    assert [o.points.shape for o in result.outlines] == [glyph_b.points.shape, glyph_o.points.shape]
    assert all(len(h.acap) == 2 and len(h.tone) == 2 for h in result.history)


def test_several_views_per_glyph_go_into_one_guidance_batch(quicksand, glyph_b):
    glyph_o = canvas_outline(quicksand, "o", target=45)
    batches = []

    def recording(images: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        batches.append(tuple(images.shape))
        return images.mean()

    optimize([glyph_b, glyph_o], recording, replace(SMALL, steps=1, views=3), [generator(), generator(1)])
    assert batches == [(6, 3, 512, 512)]


# behaviour


@pytest.mark.parametrize("step", [0, 92, 300, 499])
def test_learning_rate_matches_design(step):
    assert learning_rate(step, 500) == pytest.approx(design_lr(step), rel=1e-12)


def test_learning_rate_landmarks():
    assert learning_rate(0, 500) == pytest.approx(0.1)
    assert learning_rate(92, 500) == pytest.approx(0.84, abs=0.005)
    assert learning_rate(499, 500) == pytest.approx(0.4, abs=0.001)


@pytest.mark.parametrize("steps", [10, 20, 50, 100])
def test_learning_rate_schedule_scales_with_the_step_count(steps):
    """A short trial follows the paper's 500-step curve squeezed to its length, so it reaches the same peak."""
    scale = 500 // steps
    curve = [learning_rate(t, steps) for t in range(steps)]
    assert curve == pytest.approx([learning_rate(t * scale, 500) for t in range(steps)], rel=1e-12)
    assert curve[0] == pytest.approx(0.1)
    assert max(curve) > 0.83  # the paper's run peaks at about 0.84 (step 92); a fixed 100-step warm-up: 0.44 at 20
    assert curve[-1] == pytest.approx(0.4 ** ((steps - 1) / steps), rel=1e-9)


def test_ten_step_run_moves_points_at_the_peak_rate(glyph_b):
    """The loop itself uses the scaled schedule: at 10 steps, step 2 runs at the peak."""
    result = optimize([glyph_b], None, replace(OptimizeConfig(), steps=10, sds_weight=0.0), [generator()])
    rates = [h.lr for h in result.history]
    assert rates.index(max(rates)) == 2 and max(rates) == pytest.approx(0.4 ** 0.2)


def test_regularisers_alone_leave_the_glyph_where_it_is(glyph_b):
    # ACAP and tone are both at their minimum for the initial outline, so nothing may move.
    result = optimize([glyph_b], None, replace(SMALL, sds_weight=0.0), [generator()])
    assert torch.equal(result.outlines[0].points, glyph_b.points)
    assert all(a == pytest.approx(0.0, abs=1e-10) for h in result.history for a in h.acap)


def test_guidance_that_wants_more_ink_makes_the_glyph_bolder(glyph_b):
    def darker(images: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        return images.mean()

    config = replace(SMALL, steps=5, acap_weight=0.0, tone_peak=0.0)
    result = optimize([glyph_b], darker, config, [generator()])
    before = rasterize_outlines([glyph_b], 600, 600).sum()
    after = rasterize_outlines(list(result.outlines), 600, 600).sum()
    assert after > before * 1.01


def test_points_stay_within_the_y_limits(glyph_b):
    def darker(images: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        return images.mean()

    config = replace(SMALL, steps=5, lr=10.0, acap_weight=0.0, tone_peak=0.0)
    y = glyph_b.points[:, 1]
    limits = (float(y.min()), float(y.max()))
    free = optimize([glyph_b], darker, config, [generator()]).outlines[0].points[:, 1]
    held = optimize([glyph_b], darker, config, [generator()], y_limits=[limits]).outlines[0].points[:, 1]
    assert free.min() < limits[0] - 0.5 and free.max() > limits[1] + 0.5
    assert held.min() >= limits[0] and held.max() <= limits[1]


def test_non_finite_guidance_skips_steps_instead_of_crashing(glyph_b):
    def broken(images: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        return images.sum() * float("nan")

    result = optimize([glyph_b], broken, SMALL, [generator()])
    assert result.skipped_steps == 3 and all(h.skipped for h in result.history)
    assert torch.equal(result.outlines[0].points, glyph_b.points)


def test_same_seed_same_points_other_seed_other_points(glyph_b, tiny_guidance):
    a = optimize([glyph_b], tiny_guidance, SMALL, [generator(7)]).outlines[0].points
    b = optimize([glyph_b], tiny_guidance, SMALL, [generator(7)]).outlines[0].points
    c = optimize([glyph_b], tiny_guidance, SMALL, [generator(8)]).outlines[0].points
    assert torch.equal(a, b)
    assert not torch.equal(a, c)


def test_a_glyph_moves_the_same_alone_or_batched_with_others(quicksand, glyph_b, tiny_guidance):
    """Issue 21: each glyph draws its views, timesteps and noise from its own generator, so its batch mates
    change nothing but the last bits of the batched kernels."""
    glyph_o = canvas_outline(quicksand, "o", target=45)
    config = replace(SMALL, steps=1, views=2)
    alone = optimize([glyph_b], tiny_guidance, config, [generator(4)])
    batched = optimize([glyph_o, glyph_b], tiny_guidance, config, [generator(9), generator(4)])
    torch.testing.assert_close(batched.outlines[1].points, alone.outlines[0].points, atol=1e-4, rtol=0)
    assert [h.timesteps for h in alone.history] == [h.timesteps[2:] for h in batched.history]
    assert not torch.equal(alone.outlines[0].points, glyph_b.points)


def test_a_glyph_whose_gradient_is_not_finite_skips_alone(quicksand, glyph_b):
    """Issue 21: a diverging batch mate costs the other glyphs nothing; they step as they would alone."""
    glyph_o = canvas_outline(quicksand, "o", target=45)
    config = replace(SMALL, steps=2, acap_weight=0.0, tone_peak=0.0)

    def broken_first(images: torch.Tensor, gen) -> torch.Tensor:  # the loop multiplies by the 2 glyphs
        return images[0].sum() * float("nan") + images[1].mean() / 2

    alone = optimize([glyph_b], lambda images, gen: images[0].mean(), config, [generator(1)])
    batched = optimize([glyph_o, glyph_b], broken_first, config, [generator(0), generator(1)])
    assert torch.equal(batched.outlines[0].points, glyph_o.points) and batched.skipped_steps == 2
    torch.testing.assert_close(batched.outlines[1].points, alone.outlines[0].points, atol=1e-4, rtol=0)
    assert not torch.equal(alone.outlines[0].points, glyph_b.points)


def test_resume_after_interrupt_equals_an_uninterrupted_run(glyph_b, tiny_guidance):
    config = replace(SMALL, steps=4)
    straight = optimize([glyph_b], tiny_guidance, config, [generator(3)]).outlines[0].points

    saved: list[LoopState] = []

    def interrupt(report) -> None:
        if report.step == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        optimize([glyph_b], tiny_guidance, config, [generator(3)], on_step=interrupt,
                 on_checkpoint=saved.append, checkpoint_every=2)
    assert [s.step for s in saved] == [2]
    resumed = optimize([glyph_b], tiny_guidance, config, [generator(999)], resume=saved[0])
    assert torch.equal(resumed.outlines[0].points, straight)
    assert [h.step for h in resumed.history] == [2, 3]


# diagnostics


def test_step_reports_point_gradient_norm_and_timesteps(glyph_b, tiny_guidance):
    """The grad norm is that of the points' gradient after the whole backward; the timesteps are SDS's draws."""
    config = replace(SMALL, steps=2, views=2)
    seen = []

    def recording(images, gen):
        output = tiny_guidance(images, gen)
        seen.append(output.timesteps.tolist())
        return output

    result = optimize([glyph_b], recording, config, [generator(5)])
    assert [list(h.timesteps) for h in result.history] == seen
    assert all(len(h.timesteps) == 2 and all(50 <= t <= 948 for t in h.timesteps) for h in result.history)
    assert all(len(h.grad_norm) == 1 and h.grad_norm[0] > 0 for h in result.history)
    assert not hasattr(result.history[0], "sds")


def test_grad_norm_is_the_norm_of_the_gradient_adam_receives(glyph_b):
    """A guidance of mean ink with ACAP and tone off: the gradient is that of images.mean() alone."""
    def darker(images: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        return images.mean()

    config = replace(SMALL, steps=1, acap_weight=0.0, tone_peak=0.0, augment=replace(SMALL.augment, p=0.0,
                                                                                      crop_size=600))
    report = optimize([glyph_b], darker, config, [generator()]).history[0]
    points = glyph_b.points.clone().requires_grad_(True)
    coverage = rasterize_outlines([glyph_b.with_points(points)], 600, 600)
    (1.0 - coverage)[:, None].expand(-1, 3, -1, -1).mean().backward()
    assert report.timesteps == ()
    assert report.grad_norm[0] == pytest.approx(float(points.grad.norm()), rel=1e-5)


def test_skipped_steps_report_non_finite_grad_norms(glyph_b):
    def broken(images: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        return images.sum() * float("nan")

    history = optimize([glyph_b], broken, replace(SMALL, steps=2), [generator()]).history
    assert all(not math.isfinite(h.grad_norm[0]) for h in history)
    series = [{k: v for k, v in part.items() if k != "tone_weight_max"} for part in diagnostics_series(history)]
    assert series == [{"steps": [0, 0], "grad_norm": None, "timestep": None, "skipped": 1},
                      {"steps": [1, 1], "grad_norm": None, "timestep": None, "skipped": 1}]


def test_diagnostics_series_is_ten_spreads_of_a_long_run():
    reports = [StepReport(step=i, steps=500, lr=1.0, acap=(0.0, 0.0), tone=(0.0, 0.0), tone_weight=0.0,
                          grad_norm=(float(i), float(i) + 0.5), timesteps=(100 + i,), skipped=False, seconds=0.0)
               for i in range(500)]
    series = diagnostics_series(reports)
    assert len(series) == 10 and [s["steps"] for s in series][:2] == [[0, 49], [50, 99]]
    assert series[0]["grad_norm"] == [0.0, 24.75, 49.5]
    assert series[-1]["timestep"] == [550.0, 574.5, 599.0]
    assert all(s["skipped"] == 0 for s in series)
    assert len(json.dumps(series)) < 1500
    assert len(diagnostics_series(reports[:3])) == 3 and diagnostics_series([]) == []


def test_tied_outlines_move_by_one_scaled_displacement(glyph_b):
    """--vary joint: two masters of one glyph share d, the second drawn at half of it, both in the batch."""
    def darker(images: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
        assert images.shape[0] == 2  # both masters are scored in the one guidance call
        return images.mean()

    thin = glyph_b.with_points(glyph_b.points * 0.9 + 20.0)
    config = replace(SMALL, steps=4, acap_weight=0.0, tone_peak=0.0)
    result = optimize([glyph_b, thin], darker, config, [generator()], tied=[(0, 1.0), (0, 0.5)],
                      y_limits=[(0.0, 600.0), (0.0, 600.0)])
    moved = result.outlines[0].points - glyph_b.points
    assert moved.abs().max() > 0.5
    torch.testing.assert_close(result.outlines[1].points - thin.points, 0.5 * moved, atol=1e-4, rtol=0)  # float32 sums
    assert len(result.history[0].grad_norm) == 1 and len(result.history[0].acap) == 2
