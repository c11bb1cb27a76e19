"""The pipeline: one job in three stages, each a function with typed inputs and outputs.

    BuildConfig --plan_build--> BuildPlan          every check, no torch, a dry run of the write
                --optimise_stored_group--> entries the group's glyphs optimised together, into the cache
                --finish--> Finished               the font with every concept, SVGs, proof, specimen, report

- :mod:`wai_font.pipeline.job`: the job's types (:class:`~wai_font.pipeline.job.BuildConfig`, the plan,
  the result);
- :mod:`wai_font.pipeline.plan`: plan one concept (:func:`~wai_font.pipeline.plan.plan_build`) or every
  concept of one font (:func:`~wai_font.pipeline.plan.plan_font`);
- :mod:`wai_font.pipeline.canvas`: the glyphs on the optimiser's canvas (frames, starting outlines,
  split plans) that optimising and finishing share;
- :mod:`wai_font.pipeline.optimise`: optimise one group, with the cache and checkpoints of
  :mod:`wai_font.store`;
- :mod:`wai_font.pipeline.finish`: write one font with all its concepts and everything beside it.

``wai-font build`` (:mod:`wai_font.build`) runs one plan here; ``wai-font batch``
(:mod:`wai_font.batch.jobs`) runs many through an executor; both finish through :func:`finish`.
Importing this package imports none of the stages, so nothing heavy loads with it.
"""
