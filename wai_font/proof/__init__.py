"""Proofs of written fonts: what a shaper, a rasterizer and a browser make of them.

A proof checks what was written rather than what was meant to be written, so everything here reads
the output file (:mod:`wai_font.fontio` reads and writes fonts; this package only looks at them):

* :mod:`~wai_font.proof.image`: a PNG of the same text shaped by HarfBuzz without and with the
  features, rasterized by FreeType (:func:`proof_image`, :func:`word_proof_image`, :func:`save_png`;
  :func:`candidates_proof_image` one row per salt value, :func:`stacked` one proof under another), of a
  variable font at its default and every axis end (:func:`proof_at_axis_ends`);
* :mod:`~wai_font.proof.specimen`: an HTML page that embeds the font and shows every alternate at
  reading sizes, with a slider per axis (:func:`specimen_html`, :func:`write_specimen`);
* :mod:`~wai_font.proof.preview`: a UFO or designspace compiled in memory for either
  (:func:`compile_ufo_for_preview`).
"""

from wai_font.proof.image import (
    axis_end_locations,
    candidates_proof_image,
    proof_at_axis_ends,
    proof_image,
    save_png,
    stacked,
    word_proof_image,
)
from wai_font.proof.preview import compile_ufo_for_preview, is_source
from wai_font.proof.specimen import SpecimenAxis, specimen_html, write_specimen

__all__ = [
    "SpecimenAxis",
    "axis_end_locations",
    "candidates_proof_image",
    "compile_ufo_for_preview",
    "is_source",
    "proof_at_axis_ends",
    "proof_image",
    "save_png",
    "specimen_html",
    "stacked",
    "word_proof_image",
    "write_specimen",
]
