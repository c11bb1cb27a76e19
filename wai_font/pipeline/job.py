"""A job: what ``wai-font build`` is asked to do (:class:`BuildConfig`), what planning found
(:class:`BuildPlan`), and what finishing wrote (:class:`BuildResult`).

:class:`BuildConfig` is the one config bag of the project: the command line, a report (``--config``) and
a batch manifest entry all become one, and the pipeline's stages (:mod:`wai_font.pipeline.plan`,
:mod:`~wai_font.pipeline.optimise`, :mod:`~wai_font.pipeline.finish`) read it. Everything below the
pipeline takes explicit arguments. This module imports neither torch nor the loop: the loop's and the
guidance's configs are named for type checking only.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from wai_font.errors import ConfigError, check_number
from wai_font.fontio import CubicGlyph, FontSource
from wai_font.fontio.types import AxisLocation, VaryingOutline
from wai_font.model_source import DEFAULT_MODEL, ModelSource
from wai_font.store.checkpoint import Checkpoint

if TYPE_CHECKING:
    from wai_font.guidance import Precision, SDSConfig
    from wai_font.optimize import OptimizeConfig

Device = Literal["auto", "cpu", "cuda"]
Vary = Literal["plain", "joint"]


@dataclass(frozen=True)
class BuildConfig:
    """Everything ``wai-font build`` was asked to do."""

    font: Path
    """Input font: .ttf, .otf, .woff(2), a face of a .ttc/.otc, or .ufo."""
    concept: str
    """What the glyphs should depict (``bear``); names the stylistic set and the glyph suffix."""
    glyphs: tuple[str, ...]
    """Characters or glyph names to turn into alternates, all in one stylistic set."""
    output: Path | None = None
    """Output font; default ``FamilyConcept-Style.ext`` next to the input."""
    family_name: str | None = None
    """Family name of the output; default family + concept (``Quicksand Bear``), kept when wai-font wrote the input."""
    keep_family: bool = False
    """Leave every name record and CFF name as the input has them (a foundry's release build)."""
    preview_dir: Path | None = None
    """Where the SVG, PNG and JSON go; default the output font's directory."""
    face: int | None = None
    """Which font of a collection (.ttc/.otc), 0-based; None for a single font."""
    include_root: Path | None = None
    """A UFO or designspace source: the folder its feature-file includes may reach into; None: its project
    root (the nearest folder above it holding ``.git``, else its folder)."""
    model: str = DEFAULT_MODEL
    """Hub id or local diffusers folder of a Stable Diffusion v1.x model."""
    allow_pickle: bool = False
    """Read ``.bin`` (pickle) weights of a model folder that has no safetensors."""
    prompt: str | None = None
    """Prompt template with ``{concept}``; None: the paper's (:data:`wai_font.guidance.DEFAULT_PROMPT`)."""
    negative_prompt: str = ""
    """Unconditional prompt of classifier-free guidance."""
    seed: int = 0
    """Seed of the run: each glyph's (and candidate's) own torch.Generator is seeded from it, the concept,
    the glyph and the candidate (:func:`wai_font.pipeline.optimise.stream_seed`)."""
    device: Device = "auto"
    """``auto`` picks CUDA when available."""
    precision: Precision = "auto"
    """Model precision; ``auto`` is fp16 on CUDA, fp32 on CPU."""
    sds: SDSConfig | None = None
    """Score-distillation settings; None: the paper's (``SDSConfig()``)."""
    optimize: OptimizeConfig | None = None
    """Loop settings (steps, learning rate, loss weights, augmentation); None: the paper's."""
    force: bool = False
    """Replace existing outputs."""
    checkpoint_every: int = 0
    """Save a resumable checkpoint every N steps (0: never)."""
    resume: bool = False
    """Continue from the checkpoint next to the output."""
    cache: Path | None = None
    """Glyph cache folder (:mod:`wai_font.store.cache`): a group optimised before is reused; None: no cache."""
    simplify_em: float = 0.001
    """How far (in em) the written glyph may move when runs of its curve segments are joined into one
    (:func:`wai_font.geometry.simplify_outline`); the SVG keeps the optimiser's points; 0: no joining."""
    location: tuple[tuple[str, float], ...] = ()
    """Where in a variable font's design space the optimiser looks at the glyphs, in design coordinates
    (``(("wght", 700.0),)``); () is the default location. The alternate varies with the base either way."""
    vary: Vary = "plain"
    """How the alternate varies in a variable font: ``plain`` optimises it where the optimiser looks and
    carries the displacement to every master; ``joint`` renders every master in the same guidance batch,
    moved by one shared displacement, so the concept reads at the extremes too (a batch as many times
    larger as the font has masters)."""
    word: str | None = None
    """The word the glyphs come from (``--word Bear``): the proof shows it with each letter replaced and with all."""
    morph_axis: bool = False
    """Add the private axis MRPH (0 the letter, 100 the concept drawing) along which only the alternates
    vary (:mod:`wai_font.fontio.morph`); TrueType outlines only."""
    candidates: int = 1
    """Candidates per glyph, optimised in the same batch (each its own random stream: candidate 1 is what a
    one-candidate build makes, and more candidates add to those already cached) and
    written best first by legibility, then style: the best is the alternate in the stylistic set and
    ``salt`` 1, the others ``B.bear.2``, ``B.bear.3`` at the next salt values; binary outputs only."""

    def __post_init__(self) -> None:
        # Each wrong value is one ConfigError naming its field (the command line shows its flag for it).
        for name, choices in (("device", ("auto", "cpu", "cuda")), ("precision", ("auto", "fp32", "fp16", "bf16")),
                              ("vary", ("plain", "joint"))):
            if getattr(self, name) not in choices:
                raise ConfigError(f"{{field:{name}}} {getattr(self, name)!r} is not one of {', '.join(choices)}",
                                  option=name)
        check_number("seed", self.seed, low=-(2**63), high=2**64 - 1, integer=True,
                     hint="torch.Generator takes a 64-bit seed")
        check_number("candidates", self.candidates, low=1, integer=True)
        check_number("checkpoint_every", self.checkpoint_every, low=0, integer=True)
        check_number("simplify_em", self.simplify_em, low=0, hint="0 keeps the optimiser's points")
        if self.face is not None:
            check_number("face", self.face, low=0, integer=True)


@dataclass(frozen=True)
class BuildResult:
    """The files a build wrote and its report."""

    font: Path
    svgs: tuple[Path, ...]
    """The SVG of each alternate, then those of the further candidates (``--candidates``)."""
    proof: Path
    report: Path
    warnings: tuple[str, ...]
    skipped_steps: int
    specimen: Path
    """The HTML specimen page (:mod:`wai_font.proof.specimen`)."""


@dataclass(frozen=True)
class OutputPaths:
    """Where a build writes: the font, one SVG per alternate, the proof, the report, the checkpoint."""

    font: Path
    svgs: tuple[Path, ...]
    proof: Path
    report: Path
    checkpoint: Path
    specimen: Path
    candidate_svgs: tuple[tuple[Path, ...], ...] = ()
    """Per glyph, the SVG of each further candidate (``--candidates``), rank 2 first: ``Bear.B.bear.2.svg``;
    empty with one candidate."""


@dataclass(frozen=True)
class BuildPlan:
    """What :func:`~wai_font.pipeline.plan.plan_build` found: the build can run, and will be able to write its outputs."""

    font: FontSource
    names: tuple[str, ...]
    """Base glyph names, in the order given."""
    glyphs: tuple[CubicGlyph, ...]
    paths: OutputPaths
    alternates: dict[str, str]
    """Base glyph name -> alternate name, as the dry run of the writer gave them."""
    model: ModelSource | None
    """The checked model source; None when the build needs no model (``sds_weight`` 0)."""
    input_fingerprint: str
    checkpoint: Checkpoint | None
    """The checkpoint to resume from (``resume``), checked for integrity and for this input."""
    masters: tuple[VaryingOutline, ...] | None = None
    """Each base glyph at every master of a variable font or designspace; None for a static font."""
    location: AxisLocation = ()
    """``config.location`` normalised: where ``glyphs`` were drawn for the optimiser."""
