"""Batch runs: many fonts, concepts and glyphs from one manifest, with a content-addressed cache.

- :mod:`wai_font.batch.cache`: the glyph cache (also used by :func:`wai_font.build.build`);
- :mod:`wai_font.batch.manifest`: reading and checking a ``JOBS.toml``;
- :mod:`wai_font.batch.jobs`: planning the jobs, running them, writing one font per input;
- :mod:`wai_font.batch.executors`: where the optimisation runs (this process, or Dask workers).

Importing this package imports none of them, so :mod:`wai_font.build` can use the cache without a cycle.
"""
