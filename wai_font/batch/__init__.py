"""Batch runs: many fonts, concepts and glyphs from one manifest, with a content-addressed cache.

- :mod:`wai_font.batch.manifest`: reading and checking a ``JOBS.toml``;
- :mod:`wai_font.batch.jobs`: planning the jobs, running them, writing one font per input;
- :mod:`wai_font.batch.executors`: where the optimisation runs (this process, or Dask workers).

The glyph cache and checkpoints they use live below, in :mod:`wai_font.store`; planning, optimising a
group and finishing a font are the pipeline's (:mod:`wai_font.pipeline`), the same as ``wai-font build``'s.
A batch is a driver: it imports no loop, guidance or augmentation module. Importing this package imports
none of its modules.
"""
