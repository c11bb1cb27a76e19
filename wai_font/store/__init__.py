"""State below the job: what outlives one run, kept in files, read and checked without torch.

- :mod:`wai_font.store.cache`: the content-addressed glyph cache (entries, step timings, checkpoints'
  folder) that ``build`` and ``batch`` share;
- :mod:`wai_font.store.checkpoint`: the resumable checkpoint's file format and its checks;
- :mod:`wai_font.store.model_identity`: what identifies a model's weights (a part of every cache key);
- :mod:`wai_font.store.canonical`: the canonical JSON the store hashes.

The store knows files and digests, not the optimisation: the pipeline (:mod:`wai_font.pipeline`) turns
its records into loop state and back. Importing this package imports none of them.
"""
