"""wai-font: Word-As-Image semantic typography that writes real, installable fonts.

Layers, top to bottom (a module imports only from its layer or below; docs/architecture.md)::

    wai_font.build, wai_font.batch   the two drivers of the one pipeline
    wai_font.pipeline                the job: plan, optimise one group, finish one font
    wai_font.store                   glyph cache, checkpoints, model identity
    wai_font.evaluate, wai_font.proof   measures and proofs of written fonts
    wai_font.optimize                the loop: Adam on control points
    wai_font.guidance                Stable Diffusion score distillation
    wai_font.losses                  ACAP angle loss and tone loss
    wai_font.augment                 random perspective and crop before guidance
    wai_font.render                  differentiable exact-coverage rasterizer
    wai_font.geometry                Outline type, font <-> canvas, subdivision, triangulation
    wai_font.fontio                  fonts in and out, one subpackage per format

``import wai_font`` loads none of torch's heavy companions (diffusers, transformers).
"""

from wai_font.errors import WaiFontError

__version__ = "0.1.0"
__all__ = ["WaiFontError", "__version__"]
