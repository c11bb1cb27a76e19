"""The Word-As-Image optimisation loop: Adam on the control points of one or more glyphs.

Each glyph is an independent problem (docs/method.md, the repository's account of the method): its
control points θ are moved so that the rendered letter, seen through random augmentations, scores well
under Stable Diffusion for the concept prompt, while two regularisers keep it a legible letter in the
font's style::

    L(θ) = L_SDS(θ) + α · L_acap(θ) + β_t · L_tone(θ)                        (docs/method.md eq. 1)

Paper symbol -> name here:

    θ        control points in canvas pixels          ``points`` (one (N_g, 2) leaf tensor per glyph)
    x = R(θ) rendered glyph, black on white            ``images`` (from ``coverage``, the rasterizer output)
    L_SDS    score distillation (guidance/sds.py)     ``sds``, weighted by ``sds_weight`` (1 in the paper)
    α        ACAP weight, 0.5                         ``acap_weight``
    β_t      tone weight, a Gaussian bump over steps  :func:`wai_font.losses.tone_schedule` (scaled with the run)
    lr(t)    learning-rate schedule                   :func:`learning_rate`

Several glyphs (and, optionally, several augmented views of each) share one batched guidance call,
which is only a speed lever: the SDS surrogate is a mean over the batch, so it is multiplied by the
number of glyphs to give every glyph the gradient it would get alone (averaged over its views). Each
glyph has its own random stream (one ``torch.Generator`` per glyph, the caller's): its views, timesteps
and noise are drawn from it alone, so a glyph's result does not depend on the glyphs batched with it
(up to the last bits that batched kernels may round differently). Only the point tensors, Adam's moments
and the streams cross iterations; the triangulation, the reference angles and the blurred reference
render are computed once from the initial outlines.

A glyph whose gradient is not finite skips that step (Adam leaves its points and moments alone), never
fatal (the official code aborts the whole run on one NaN); the other glyphs of the batch take their step,
as they would alone. A step any glyph skipped is counted.

Tied outlines (``tied``, ``--vary joint``): the masters of a variable font's glyph share one displacement
``d`` from their own starts, outline ``i`` drawn at ``start_i + s_i · d`` (``s_i`` the master's stroke weight
relative to the optimised location, as :func:`wai_font.fontio.varying.carry_displacement` carries ``d``).
Every master is rendered into the same guidance batch with its own ACAP and tone references, and ``d``
gets the sum of their gradients, so the concept must read at the extremes too, not only where the
optimiser looks. Then the parameters are the displacements, one per tied group.

What a step reports (:class:`StepReport`) is what a person can read: the ACAP and tone losses (real
distances, zero at the start), the norm of each glyph's point gradient after the whole backward pass
(SDS, ACAP and tone together, before Adam's step) and the timesteps score distillation drew. The SDS
surrogate's value is never reported: it is ``mean(residual.detach() * z)``, whose gradient is the SDS
gradient but whose value depends on the latent's arbitrary offset and means nothing (docs/method.md).
:func:`diagnostics_series` condenses a run's reports into a small series for the build report.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import torch

from wai_font.augment import AugmentConfig, augment
from wai_font.errors import ConfigError, check_number
from wai_font.geometry import Outline, triangulate
from wai_font.guidance.sds import SDSOutput
from wai_font.losses import acap_losses, gaussian_blur, tone_loss, tone_schedule, triangle_angles
from wai_font.render import rasterize_outlines


class Guidance(Protocol):
    """Anything that maps a batch of RGB images in [0, 1] to a scalar whose gradient is the guidance; image
    ``b`` draws its randomness from ``generators[b]`` alone.

    :class:`~wai_font.guidance.ScoreDistillation` returns an :class:`~wai_font.guidance.SDSOutput` (the
    surrogate and the timesteps it drew); a plain scalar tensor (a synthetic guidance in tests and
    benchmarks) reports no timesteps.
    """

    def __call__(self, images: torch.Tensor, generators: Sequence[torch.Generator]) -> torch.Tensor | SDSOutput: ...


MAX_STEPS = 1_000_000
"""Far beyond any run (the paper's is 500): a larger count is a mistake, not a plan."""
MAX_VIEWS = 1024
"""Augmented views per glyph and step; each is one UNet batch element."""


@dataclass(frozen=True)
class OptimizeConfig:
    """The loop's numbers; the defaults are the paper's (docs/method.md, section 2)."""

    steps: int = 500
    """Number of optimisation steps."""
    lr: float = 1.0
    """Peak learning rate in canvas pixels; :func:`learning_rate` scales it per step."""
    lr_warmup_fraction: float = 0.2
    """Share of the run spent in the sine warm-up from ``lr_warmup_start`` to 1 (the paper: 100 of 500
    steps), so a short trial run reaches the peak learning rate too."""
    lr_warmup_start: float = 0.1
    """Warm-up multiplier at step 0."""
    lr_final_ratio: float = 0.4
    """Learning rate at the last step relative to the peak (official: 0.0008 / 0.002)."""
    adam_betas: tuple[float, float] = (0.9, 0.9)
    """Adam's moment decay rates."""
    adam_eps: float = 1e-6
    """Adam's denominator epsilon."""
    sds_weight: float = 1.0
    """Weight of the score-distillation loss; 0 runs the regularisers alone (no model needed)."""
    acap_weight: float = 0.5
    """α, the weight of the as-conformal-as-possible angle loss; 0 disables it."""
    tone_peak: float = 100.0
    """Peak of the tone weight β_t; 0 disables the tone loss."""
    tone_center_fraction: float = 0.6
    """Where in the run β_t peaks, as a share of ``steps`` (the paper: step 300 of 500), so a short run
    gets its tone bump too, as it gets its learning-rate warm-up."""
    tone_width_fraction: float = 0.06
    """Width (standard deviation) of the β_t bump as a share of ``steps`` (the paper: 30 of 500)."""
    tone_sigma: float = 30.0
    """Gaussian blur sigma of the tone loss, in canvas pixels."""
    tone_kernel: int = 201
    """Gaussian blur kernel size of the tone loss, in canvas pixels (odd)."""
    canvas_size: int = 600
    """Side of the square canvas the glyphs are rendered on, in pixels."""
    views: int = 1
    """Augmented views of each glyph per step, all in one guidance batch (the paper: 1). More views
    average the score over more crops and timesteps: less noisy steps for more UNet work."""
    augment: AugmentConfig = field(default_factory=AugmentConfig)
    """Random perspective and crop applied before guidance."""

    def __post_init__(self) -> None:
        # Each wrong value is one ConfigError naming its field (a front end shows its own flag for it).
        check_number("steps", self.steps, low=1, high=MAX_STEPS, integer=True)
        check_number("views", self.views, low=1, high=MAX_VIEWS, integer=True)
        check_number("lr", self.lr, above=0, hint="the paper's peak is 1 canvas pixel")
        for name in ("lr_warmup_fraction", "lr_warmup_start"):
            check_number(name, getattr(self, name), low=0, high=1)
        for name in ("lr_final_ratio", "sds_weight", "acap_weight", "tone_peak", "tone_center_fraction"):
            check_number(name, getattr(self, name), low=0)
        for beta in self.adam_betas:
            check_number("adam_betas", beta, low=0, below=1)
        for name in ("adam_eps", "tone_width_fraction", "tone_sigma"):
            check_number(name, getattr(self, name), above=0)
        check_number("canvas_size", self.canvas_size, low=self.augment.crop_size, integer=True,
                     hint="the canvas must hold the augmentation's crop")
        check_number("tone_kernel", self.tone_kernel, low=1, integer=True)
        if self.tone_kernel % 2 == 0:
            raise ConfigError(f"{{field:tone_kernel}} must be odd, got {self.tone_kernel}", option="tone_kernel")


@dataclass
class LoopState:
    """Everything needed to continue a run exactly where it stopped (``--resume``)."""

    step: int
    """The next step to run."""
    points: list[torch.Tensor]
    """Current control points per glyph, canvas pixels, shape (N_g, 2)."""
    adam: dict
    """Adam's per-glyph state, ``torch.optim.Adam.state_dict()["state"]``: glyph index -> ``step``,
    ``exp_avg``, ``exp_avg_sq`` (no entry before a glyph's first step). The hyperparameters come from
    the config."""
    generators: list[torch.Tensor]
    """``torch.Generator.get_state()`` of each glyph's stream after the last completed step."""
    skipped: int
    """Steps some glyph skipped so far because its gradient was not finite."""


@dataclass(frozen=True)
class StepReport:
    """What one step did, for progress bars and the JSON report."""

    step: int
    steps: int
    lr: float
    acap: tuple[float, ...]
    """ACAP loss per glyph (unweighted): 0 while every triangle keeps its angles."""
    tone: tuple[float, ...]
    """Tone loss per glyph (unweighted): 0 while the blurred render equals the original's."""
    tone_weight: float
    grad_norm: tuple[float, ...]
    """L2 norm of each glyph's control-point gradient (canvas pixels) after the SDS + ACAP + tone
    backward pass, before the optimiser step; NaN or inf on a skipped step."""
    timesteps: tuple[int, ...]
    """The diffusion timesteps drawn this step, one per guidance batch element (glyph-major: the views
    of glyph 0, then glyph 1, ...); empty when no diffusion model guides the run."""
    skipped: bool
    seconds: float


@dataclass(frozen=True)
class OptimizeResult:
    """The optimised outlines (canvas pixels) and how the run went."""

    outlines: tuple[Outline, ...]
    history: tuple[StepReport, ...]
    skipped_steps: int


def learning_rate(step: int, steps: int, *, warmup_fraction: float = 0.2, warmup_start: float = 0.1,
                  final_ratio: float = 0.4) -> float:
    """Multiplier of the peak learning rate at ``step`` of ``steps`` (the official mip-NeRF-style schedule).

    A sine warm-up from ``warmup_start`` to 1 over the first ``warmup_fraction`` of the run, times a
    log-linear decay from 1 to ``final_ratio`` over the whole run. Both parts are scaled to the step
    count, so the curve has one shape whatever the length: at 500 steps (the paper) it is 0.1 at step 0,
    about 0.84 at step 92 and 0.4 at step 499; at 20 steps it peaks at step 4.
    """
    progress = min(max(step / max(steps, 1), 0.0), 1.0)
    warmed = min(progress / warmup_fraction, 1.0) if warmup_fraction > 0 else 1.0
    warmup = warmup_start + (1.0 - warmup_start) * math.sin(0.5 * math.pi * warmed)
    return warmup * math.exp(progress * math.log(final_ratio))


def optimize(outlines: Sequence[Outline], guidance: Guidance | None, config: OptimizeConfig,
             generators: Sequence[torch.Generator], *, resume: LoopState | None = None,
             on_step: Callable[[StepReport], None] | None = None,
             on_checkpoint: Callable[[LoopState], None] | None = None, checkpoint_every: int = 0,
             y_limits: Sequence[tuple[float, float]] | None = None,
             tied: Sequence[tuple[int, float]] | None = None) -> OptimizeResult:
    """Optimise the control points of ``outlines`` (canvas pixels) towards the guidance's concept.

    ``generators`` are the only source of randomness (augmentations, timesteps, noise): one per glyph
    (per tied group with ``tied``), on the device of the outlines; glyph ``g``'s views draw from
    ``generators[g]`` alone, in the same order whatever else is in the batch. ``guidance`` may be None only when ``config.sds_weight`` is 0.
    ``on_checkpoint`` receives the loop state every ``checkpoint_every`` steps (0: never).
    ``y_limits`` gives per glyph the canvas rows ``(y_min, y_max)`` its control points must stay within
    (the font's Windows ascent and descent: ink beyond them is clipped there). A cubic lies inside the
    convex hull of its control points, so clamping the points after each step keeps the ink inside.
    ``tied`` gives per outline ``(group, scale)``: the outlines of one group move by one shared
    displacement times their scale (module docstring); the state and the reports are then per group.

    Shape:
        - outlines[g].points: (N_g, 2), canvas pixels, y down.
    """
    if config.sds_weight != 0 and guidance is None:
        raise ValueError("optimize() needs a guidance model unless sds_weight is 0")
    size = config.canvas_size
    # References, computed once from the initial outlines.
    triangles = [triangulate(outline) for outline in outlines]
    reference_angles = [triangle_angles(o.points.detach(), tri) for o, tri in zip(outlines, triangles)]
    with torch.no_grad():
        reference = rasterize_outlines(list(outlines), size, size)
        reference_blurred = gaussian_blur(reference[:, None], config.tone_sigma, config.tone_kernel)[:, 0]

    starts = [o.points.detach() for o in outlines]
    if tied is None:
        points = [start.clone().requires_grad_(True) for start in starts]
    else:
        groups = sorted({group for group, _ in tied})
        assert groups == list(range(len(groups))), "tied groups are numbered 0..G-1"
        points = [torch.zeros_like(starts[[g for g, _ in tied].index(group)]).requires_grad_(True) for group in groups]

    # Each guidance batch element's stream: its glyph's (or its tied group's), once per view.
    owners = range(len(outlines)) if tied is None else [group for group, _ in tied]
    if len(generators) != len(points):
        raise ValueError(f"optimize() takes one generator per glyph: {len(points)} glyphs, {len(generators)} generators")
    streams = [generators[owner] for owner in owners for _ in range(config.views)]

    def drawn() -> list[torch.Tensor]:
        """Each outline's current points: its own parameter, or its start plus its group's scaled displacement."""
        if tied is None:
            return points
        return [start + scale * points[group] for start, (group, scale) in zip(starts, tied, strict=True)]

    adam = torch.optim.Adam(points, lr=config.lr, betas=config.adam_betas, eps=config.adam_eps)
    first, skipped = 0, 0
    if resume is not None:
        with torch.no_grad():
            for p, saved in zip(points, resume.points, strict=True):
                p.copy_(saved)
        adam.load_state_dict({**adam.state_dict(), "state": resume.adam})
        for generator, state in zip(generators, resume.generators, strict=True):
            generator.set_state(state)
        first, skipped = resume.step, resume.skipped

    history: list[StepReport] = []
    for step in range(first, config.steps):
        started = time.perf_counter()
        # 1. Learning rate and tone weight for this step.
        lr = config.lr * learning_rate(step, config.steps, warmup_fraction=config.lr_warmup_fraction,
                                       warmup_start=config.lr_warmup_start, final_ratio=config.lr_final_ratio)
        for group in adam.param_groups:
            group["lr"] = lr
        beta = tone_schedule(step, config.steps, peak=config.tone_peak, center_fraction=config.tone_center_fraction,
                             width_fraction=config.tone_width_fraction)
        # 2. Render every glyph, black on white.
        current = [o.with_points(p) for o, p in zip(outlines, drawn())]
        coverage = rasterize_outlines(current, size, size)
        images = (1.0 - coverage)[:, None].expand(-1, 3, -1, -1)
        # 3. Score distillation on augmented views, one batched call for all glyphs.
        loss = coverage.new_zeros(())
        timesteps: tuple[int, ...] = ()
        if config.sds_weight != 0:
            views = augment(images.repeat_interleave(config.views, dim=0), streams,
                            distortion=config.augment.distortion, p=config.augment.p,
                            crop_size=config.augment.crop_size, fill=config.augment.fill)
            output = guidance(views, streams)
            if isinstance(output, SDSOutput):
                output, timesteps = output.loss, tuple(output.timesteps.tolist())
            loss = loss + config.sds_weight * output * len(outlines)
        # 4. Regularisers, per glyph.
        unused = coverage.new_zeros(len(outlines))
        acap = acap_losses([o.points for o in current], triangles, reference_angles) if config.acap_weight else unused
        tone = tone_loss(coverage, reference_blurred, config.tone_sigma, config.tone_kernel) if beta else unused
        loss = loss + config.acap_weight * acap.sum() + beta * tone.sum()
        # 5. Gradient step of every glyph whose gradient is finite; the others skip it (counted).
        adam.zero_grad(set_to_none=True)
        loss.backward()
        grad_norm = tuple(0.0 if p.grad is None else float(p.grad.norm()) for p in points)
        finite = [p.grad is None or bool(torch.isfinite(p.grad).all()) for p in points]
        for p in (p for p, good in zip(points, finite) if not good):
            p.grad = None  # Adam steps no parameter without a gradient
        if any(finite):
            adam.step()
            if y_limits is not None:
                _clamp_rows(points, starts, y_limits, tied)
        ok = all(finite)
        skipped += 0 if ok else 1
        report = StepReport(step=step, steps=config.steps, lr=lr, skipped=not ok,
                            acap=tuple(acap.detach().tolist()), tone=tuple(tone.detach().tolist()),
                            tone_weight=beta, grad_norm=grad_norm, timesteps=timesteps,
                            seconds=time.perf_counter() - started)
        history.append(report)
        if on_checkpoint is not None and checkpoint_every > 0 and (step + 1) % checkpoint_every == 0:
            on_checkpoint(_state(step + 1, points, adam, generators, skipped))
        if on_step is not None:
            on_step(report)

    final = tuple(o.with_points(p.detach()) for o, p in zip(outlines, drawn()))
    return OptimizeResult(outlines=final, history=tuple(history), skipped_steps=skipped)


@torch.no_grad()
def _clamp_rows(points: Sequence[torch.Tensor], starts: Sequence[torch.Tensor],
                y_limits: Sequence[tuple[float, float]], tied: Sequence[tuple[int, float]] | None) -> None:
    """Keep every outline's points within its rows; a shared displacement within what all its outlines allow."""
    if tied is None:
        for p, (y_min, y_max) in zip(points, y_limits, strict=True):
            p[:, 1].clamp_(y_min, y_max)
        return
    low = [torch.full_like(p[:, 1], -math.inf) for p in points]
    high = [torch.full_like(p[:, 1], math.inf) for p in points]
    for start, (group, scale), (y_min, y_max) in zip(starts, tied, y_limits, strict=True):
        if scale > 0:
            low[group] = torch.maximum(low[group], (y_min - start[:, 1]) / scale)
            high[group] = torch.minimum(high[group], (y_max - start[:, 1]) / scale)
    for p, lo, hi in zip(points, low, high):
        p[:, 1].copy_(torch.minimum(torch.maximum(p[:, 1], lo), torch.maximum(lo, hi)))


def _state(step: int, points: Sequence[torch.Tensor], adam: torch.optim.Adam,
           generators: Sequence[torch.Generator], skipped: int) -> LoopState:
    return LoopState(step=step, points=[p.detach().clone() for p in points], adam=copy.deepcopy(adam.state_dict()["state"]),
                     generators=[g.get_state() for g in generators], skipped=skipped)


def _spread(values: Sequence[float]) -> list[float] | None:
    """[min, median, max] of the finite ``values`` to 4 significant digits; None when there are none."""
    finite = sorted(v for v in values if math.isfinite(v))
    if not finite:
        return None
    middle = len(finite) // 2
    median = finite[middle] if len(finite) % 2 else 0.5 * (finite[middle - 1] + finite[middle])
    return [float(f"{v:.4g}") for v in (finite[0], median, finite[-1])]


def diagnostics_series(history: Sequence[StepReport], bins: int = 10) -> list[dict]:
    """A run's gradient norms and timesteps in at most ``bins`` consecutive runs of steps, for the report.

    Each entry covers steps ``[first, last]`` (0-based, inclusive) and gives ``[min, median, max]`` of the
    point-gradient norms of every glyph over those steps (finite ones only: skipped steps are counted in
    ``skipped``), of the timesteps drawn (None without a diffusion model), and the largest tone weight
    β_t of those steps (where the tone loss acted). Ten entries describe a
    500-step run in a few hundred bytes: whether the gradient grows or collapses, and where.
    """
    if not history:
        return []
    count = min(bins, len(history))
    edges = [round(i * len(history) / count) for i in range(count + 1)]
    series = []
    for start, stop in zip(edges[:-1], edges[1:]):
        part = history[start:stop]
        series.append({"steps": [part[0].step, part[-1].step],
                       "grad_norm": _spread([g for h in part for g in h.grad_norm]),
                       "timestep": _spread([float(t) for h in part for t in h.timesteps]),
                       "tone_weight_max": max(h.tone_weight for h in part),
                       "skipped": sum(h.skipped for h in part)})
    return series
