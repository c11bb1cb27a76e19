"""Optimise one group: a plan's glyphs together, one batched guidance call per step, into the store.

    plan -> the glyph copies still to optimise -> canvas outlines -> (resume from a checkpoint)
         -> guidance -> optimize() -> font units, cleaned -> each glyph's entry into the glyph cache at once

A *group* is one font x one concept: its glyphs are independent problems batched into one UNet call
per step (:func:`wai_font.optimize.optimize`). Each glyph copy (a glyph, or one of its ``--candidates``)
has a random stream of its own, seeded by :func:`stream_seed` from the seed, the concept, the glyph and
the candidate, so its result does not depend on what it was batched with: it has a cache key of its own
(:func:`glyph_cache_keys`), and a group optimises only the copies the cache lacks (``todo``). ``wai-font
build`` runs its one group here in this process; a batch worker runs each group it is given here too
(:func:`optimise_stored_group`).

Everything torch-bound of the job lives in this module and :mod:`wai_font.pipeline.canvas`; both import
torch inside the functions that need it.
"""

from __future__ import annotations

import hashlib
import logging
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from wai_font.errors import ConfigError, GlyphError, OutputError, WaiFontError
from wai_font.fontio import CubicGlyph, atomic_write_bytes
from wai_font.pipeline.canvas import canvas_outlines, with_masters, y_limits
from wai_font.pipeline.job import BuildConfig, BuildPlan, Device
from wai_font.store.cache import GlyphCache, GlyphEntry, glyph_key, store_group
from wai_font.store.canonical import canonical_json
from wai_font.store.checkpoint import Checkpoint, checkpoint_bytes, read_checkpoint

if TYPE_CHECKING:
    import torch

    from wai_font.guidance import ScoreDistillation, SDComponents, SDSConfig
    from wai_font.optimize import LoopState, OptimizeConfig, StepReport

log = logging.getLogger(__name__)


Copy = tuple[int, int]
"""One problem of a group: (the plan's glyph index, the candidate, 0-based)."""


@dataclass(frozen=True)
class GroupRun:
    """An optimised group: its entries (one per copy optimised, in ``todo`` order), the loop's history, timings."""

    entries: tuple[GlyphEntry, ...]
    history: tuple[StepReport, ...]
    timings: Mapping[str, float]
    """``load_model_s`` and ``optimize_s``."""


def optimise_stored_group(config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig, device: torch.device, *,
                          keys: Sequence[str] | None, checkpoint: Path | None, todo: Sequence[Copy] | None = None,
                          resume: LoopState | None = None,
                          load: Callable[..., SDComponents] | None = None,
                          on_step: Callable[[StepReport], None] | None = None,
                          profile: Mapping[str, object] | None = None) -> GroupRun:
    """Optimise the group's ``todo`` copies (None: all, :func:`all_copies`) and store each under its key
    (``keys``, one per copy optimised) in ``config.cache`` at once.

    ``checkpoint``: where the loop saves its state every ``config.checkpoint_every`` steps (None: never);
    ``resume``: the state to continue from; ``load``: how to get the model (a batch worker keeps one
    loaded); ``profile``: under which the step times are recorded in the cache (None: not recorded).
    """
    timings: dict[str, float] = {}
    started = time.perf_counter()
    guidance = load_guidance(config, device, load) if loop.sds_weight != 0 else None
    timings["load_model_s"] = time.perf_counter() - started
    todo = list(todo if todo is not None else all_copies(plan, config.candidates))
    settings = settings_fingerprint(config, loop, plan, todo)

    def save(state: LoopState) -> None:
        checkpoint.parent.mkdir(parents=True, exist_ok=True)  # type: ignore[union-attr]
        write_checkpoint(checkpoint, plan.input_fingerprint, settings, loop.steps, state)  # type: ignore[arg-type]

    started = time.perf_counter()
    log.info("optimising %s (%s, %d steps)", ", ".join(dict.fromkeys(plan.names[g] for g, _ in todo)), config.concept,
             loop.steps)
    entries, history = optimise_group(config, plan, loop, guidance, device, todo=todo, resume=resume,
                                      on_step=on_step, on_checkpoint=save if checkpoint else None)
    timings["optimize_s"] = time.perf_counter() - started
    cache = GlyphCache(config.cache) if config.cache and keys else None
    try:
        if cache and profile is not None:
            # The first step also warms the kernels up; the later ones are what a long run is made of.
            timed = history[1:] or history
            cache.record_steps(profile, sum(h.seconds for h in timed), len(timed) * len(todo) * loop.views)
        if cache and keys:
            store_group(cache, keys, entries, [plan.names[g] for g, _ in todo], config.concept)
    except (OSError, WaiFontError) as error:  # the optimisation is worth more than its cache entry
        log.warning("the glyph cache %s could not be written (%s); the font is written without it", config.cache,
                    getattr(error, "strerror", None) or error)
    return GroupRun(entries=tuple(entries), history=history, timings=timings)


def optimise_group(config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig, guidance: ScoreDistillation | None,
                   device: torch.device, *, todo: Sequence[Copy] | None = None, resume: LoopState | None = None,
                   on_step: Callable[[StepReport], None] | None = None,
                   on_checkpoint: Callable[[LoopState], None] | None = None,
                   ) -> tuple[list[GlyphEntry], tuple[StepReport, ...]]:
    """Optimise the plan's ``todo`` copies together and bring them back to font units, cleaned up.

    ``todo`` (None: :func:`all_copies`) names each copy by glyph and candidate; each draws from its own
    stream (:func:`stream_generators`), and the entries come back in its order. Back to font units is
    the exact inverse of the canvas frame; the clean-up is what designers expect (no collapsed segments,
    whole straight lines, points at extrema). A run whose outlines are not finite (every step diverged)
    is a :class:`~wai_font.errors.GlyphError`, never a cache entry. With ``config.candidates`` N each
    glyph is in the batch N times, each copy with its own stream
    (:func:`wai_font.pipeline.finish.ranked_candidates` orders them).
    """
    from wai_font.geometry import clean_outline
    from wai_font.optimize import optimize

    todo = list(todo if todo is not None else all_copies(plan, config.candidates))
    which = [g for g, _ in todo]
    frames, outlines = canvas_outlines(plan, loop.canvas_size, device)
    frames, outlines, names = [frames[g] for g in which], [outlines[g] for g in which], [plan.names[g] for g in which]
    limits = [y_limits(o, f, plan.font.metrics) for o, f in zip(outlines, frames)]
    tied = None
    if config.vary == "joint":  # every other master joins the batch, moved by its glyph's displacement
        outlines, limits, tied = with_masters(plan, frames, outlines, limits, device, which)
    # Each copy its own stream: its views, timesteps and noise are the same whatever it is batched with.
    generators = stream_generators(config, plan, todo, device)
    result = optimize(outlines, guidance, loop, generators, resume=resume, on_step=on_step,
                      checkpoint_every=config.checkpoint_every, on_checkpoint=on_checkpoint,
                      y_limits=limits, tied=tied)
    last = result.history[-1] if result.history else None
    entries = []
    for i, (name, frame, outline) in enumerate(zip(names, frames, result.outlines)):
        points = outline.to_numpy()
        if not all(np.isfinite(c).all() for c in points):
            raise GlyphError(f"glyph {name!r} of {plan.font.path.name} ({config.concept}): the optimisation diverged "
                             f"({result.skipped_steps} of {loop.steps} steps were not finite); lower {{field:lr}} or "
                             "{field:guidance_scale}", path=plan.font.path, glyph=name, option="lr")
        points_font = [frame.canvas_to_font(c) for c in points]
        entries.append(GlyphEntry(contours=tuple(points_font if plan.masters is not None else clean_outline(points_font)),
                                  acap_final=last.acap[i] if last else None, tone_final=last.tone[i] if last else None,
                                  sds_final=None, steps=loop.steps,
                                  skipped_steps=result.skipped_steps))
    return entries, result.history


def loop_settings(*, steps: int | None = None, lr: float | None = None, acap_weight: float | None = None,
                  tone_weight: float | None = None, views: int | None = None, augment_fill: float | None = None,
                  guidance_scale: float | None = None) -> tuple[OptimizeConfig, SDSConfig]:
    """The loop's and the guidance's configs from the command line's (and a manifest's) names; None: the paper's."""
    from wai_font.augment import AugmentConfig
    from wai_font.guidance import SDSConfig
    from wai_font.optimize import OptimizeConfig

    given = {"steps": steps, "lr": lr, "acap_weight": acap_weight, "tone_peak": tone_weight, "views": views}
    loop = OptimizeConfig(**{name: value for name, value in given.items() if value is not None})
    if augment_fill is not None:
        loop = replace(loop, augment=AugmentConfig(fill=augment_fill))
    sds = SDSConfig(**({"guidance_scale": guidance_scale} if guidance_scale is not None else {}))
    return loop, sds


def default_loop(config: BuildConfig) -> OptimizeConfig:
    """``config.optimize``, else the paper's loop."""
    from wai_font.optimize import OptimizeConfig

    return config.optimize or OptimizeConfig()


def load_guidance(config: BuildConfig, device: torch.device,
                  load: Callable[..., SDComponents] | None = None) -> ScoreDistillation:
    """The concept's score distillation; ``load``: how to get the model (a batch worker keeps one loaded)."""
    from wai_font.guidance import DEFAULT_PROMPT, ScoreDistillation, SDSConfig, format_prompt, load_components
    from wai_font.guidance import resolve_precision

    weights_dtype, autocast_dtype = resolve_precision(config.precision, device)
    components = (load or load_components)(config.model, device=device, dtype=weights_dtype,
                                           allow_pickle=config.allow_pickle)
    return ScoreDistillation.from_components(
        components, prompt=format_prompt(config.prompt or DEFAULT_PROMPT, config.concept),
        negative_prompt=config.negative_prompt, config=config.sds or SDSConfig(), autocast_dtype=autocast_dtype)


def resolve_device(choice: Device) -> torch.device:
    import torch

    match choice:
        case "auto":
            return torch.device("cuda" if torch.cuda.is_available() else "cpu")
        case "cuda" if not torch.cuda.is_available():
            raise ConfigError("{field:device} cuda was asked for but no CUDA GPU is available; use {field:device} cpu",
                              option="device")
        case "cpu" | "cuda":
            return torch.device(choice)
    raise ConfigError(f"{{field:device}} {choice!r} is not one of auto, cpu, cuda", option="device")


def all_copies(plan: BuildPlan, candidates: int) -> list[Copy]:
    """Every glyph's every candidate, glyph-major: the order of a group's entries and cache keys."""
    return [(g, k) for g in range(len(plan.names)) for k in range(candidates)]


def stream_seed(seed: int, concept: str, glyph: CubicGlyph, candidate: int) -> int:
    """The seed of one glyph copy's random stream: 64 bits of a digest of the build's seed, the concept,
    the glyph's character (its name when it has none) and the candidate (0-based).

    The same letter under the same seed and concept draws the same stream in any group and any font, and
    candidate 0 is what a single-candidate build draws.
    """
    label = f"U+{glyph.unicode:04X}" if glyph.unicode is not None else glyph.name
    value = {"seed": seed, "concept": concept, "glyph": label, "candidate": candidate}
    return int.from_bytes(hashlib.sha256(canonical_json(value)).digest()[:8], "big")


def stream_generators(config: BuildConfig, plan: BuildPlan, todo: Sequence[Copy],
                      device: torch.device) -> list[torch.Generator]:
    """One seeded ``torch.Generator`` on ``device`` per copy of ``todo`` (:func:`stream_seed`)."""
    import torch

    return [torch.Generator(device=device).manual_seed(stream_seed(config.seed, config.concept, plan.glyphs[g], k))
            for g, k in todo]


def glyph_cache_keys(config: BuildConfig, loop: OptimizeConfig, plan: BuildPlan,
                     device: torch.device) -> tuple[str, ...] | None:
    """The key in the glyph cache of each copy of :func:`all_copies` (glyph-major); None while the model's
    weights cannot be identified. A copy's key names its own stream, so it is the same in any group."""
    from wai_font.guidance import DEFAULT_PROMPT, SDSConfig, format_prompt, resolve_precision

    identity = GlyphCache(config.cache or Path()).model_identity(plan.model) if plan.model else None
    if plan.model and identity is None:
        return None
    settings = {"concept": config.concept, "prompt": format_prompt(config.prompt or DEFAULT_PROMPT, config.concept),
                "negative_prompt": config.negative_prompt, "seed": config.seed, "loop": asdict(loop),
                "sds": asdict(config.sds or SDSConfig()), "model": identity, "device": device.type,
                "uncleaned": plan.masters is not None, "vary": config.vary,
                "precision": [str(dtype) for dtype in resolve_precision(config.precision, device)]}

    def masters(g: int) -> list | None:
        if config.vary != "joint" or not plan.masters:
            return None
        return [np.asarray(c).tolist() for m in plan.masters[g].masters for c in m.contours]

    return tuple(glyph_key(plan.glyphs[g], plan.font.metrics,
                           {**settings, "candidate": k, "masters": masters(g),
                            "stream": stream_seed(config.seed, config.concept, plan.glyphs[g], k)})
                 for g, k in all_copies(plan, config.candidates))


def step_profile(cache: GlyphCache, config: BuildConfig, plan: BuildPlan,
                 device: torch.device) -> dict[str, object] | None:
    """What decides how long a step takes: the model's weights, the device type, the precision."""
    from wai_font.guidance import resolve_precision

    identity = cache.model_identity(plan.model) if plan.model else None
    if plan.model and identity is None:
        return None
    return {"model": identity, "device": device.type,
            "precision": [str(dtype) for dtype in resolve_precision(config.precision, device)]}


def settings_fingerprint(config: BuildConfig, loop: OptimizeConfig, plan: BuildPlan, todo: Sequence[Copy]) -> str:
    """Everything besides the input that changes the result, with the streams of the copies optimised
    (resuming under other settings, or for other copies, is refused)."""
    from wai_font.guidance import DEFAULT_PROMPT, SDSConfig

    settings = (config.model, config.prompt or DEFAULT_PROMPT, config.negative_prompt, config.seed,
                config.sds or SDSConfig(), loop, config.vary,
                [stream_seed(config.seed, config.concept, plan.glyphs[g], k) for g, k in todo])
    return hashlib.sha256(repr(settings).encode()).hexdigest()


def write_checkpoint(path: Path, input_fingerprint: str, settings: str, steps: int, state: LoopState) -> None:
    """The loop's state as a checkpoint file (:mod:`wai_font.store.checkpoint`), written atomically."""
    data = checkpoint_bytes(
        input_fingerprint=input_fingerprint, settings=settings, steps=steps, step=state.step, skipped=state.skipped,
        points=[p.detach().cpu().numpy() for p in state.points],
        adam=[{key: np.asarray(value.detach().cpu().numpy()) for key, value in state.adam.get(i, {}).items()}
              for i in range(len(state.points))],
        generators=[g.cpu().numpy() for g in state.generators])
    atomic_write_bytes(path, data)
    log.info("checkpoint at step %d written to %s", state.step, path)


def resume_state(checkpoint: Checkpoint, config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig,
                 device: torch.device, todo: Sequence[Copy] | None = None) -> LoopState:
    """The checkpoint as the loop's state, once it is known to fit this build's settings and the outlines
    of its ``todo`` copies (None: all)."""
    import torch

    from wai_font.optimize import LoopState

    todo = list(todo if todo is not None else all_copies(plan, config.candidates))
    outlines = canvas_outlines(plan, loop.canvas_size, device)[1]
    checkpoint.check_fits(settings_fingerprint(config, loop, plan, todo), loop.steps,
                          [len(outlines[g].points) for g, _ in todo])
    adam = {i: {"step": torch.tensor(float(state["step"][0])), "exp_avg": torch.from_numpy(state["exp_avg"]).to(device),
                "exp_avg_sq": torch.from_numpy(state["exp_avg_sq"]).to(device)}
            for i, state in enumerate(checkpoint.adam) if state}
    return LoopState(step=checkpoint.step, points=[torch.from_numpy(p).to(device) for p in checkpoint.points],
                     adam=adam, generators=[torch.from_numpy(g.copy()) for g in checkpoint.generators],
                     skipped=checkpoint.skipped)


def resume_if_fits(path: Path, config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig,
                   device: torch.device, todo: Sequence[Copy] | None = None) -> LoopState | None:
    """The loop state of the checkpoint at ``path`` for the ``todo`` copies (None: all); None (with a
    warning) when there is none or it does not fit."""
    todo = list(todo if todo is not None else all_copies(plan, config.candidates))
    if not path.is_file():
        return None
    try:
        checkpoint = read_checkpoint(path, input_fingerprint=plan.input_fingerprint, glyphs=len(todo))
        state = resume_state(checkpoint, config, plan, loop, device, todo)
    except OutputError as error:
        log.warning("%s; the group starts again", error)
        return None
    log.info("continuing %s from step %d of its checkpoint %s", ", ".join(dict.fromkeys(plan.names[g] for g, _ in todo)),
             state.step, path)
    return state


_LOADED: dict[tuple, object] = {}
"""This process's loaded model (one at a time): a batch worker loads it once and keeps it between groups."""


def load_components_once(model: str, *, device: torch.device, dtype: torch.dtype, allow_pickle: bool) -> SDComponents:
    """:func:`wai_font.guidance.load_components`, kept for the next group of the same model, device and dtype."""
    from wai_font.guidance import load_components

    key = (model, str(device), str(dtype), allow_pickle)
    if key not in _LOADED:
        _LOADED.clear()
        _LOADED[key] = load_components(model, device=device, dtype=dtype, allow_pickle=allow_pickle)
    return _LOADED[key]  # type: ignore[return-value]
