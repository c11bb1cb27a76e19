"""A seeded, bounded fuzz harness for the ``wai-font`` command line.

A fuzzer is only as good as what it claims, so this one states its claims as checks a user would care
about, for every mutant it makes from the sample fonts (:mod:`tests.fuzz.mutators`):

* **no traceback**: ``inspect`` and ``add`` end with exit 0 or with the exit code of a
  :class:`wai_font.errors.WaiFontError`, reported as one ``error:`` line;
* **no hang**: each command finishes within a time bound (an alarm stops it otherwise);
* **no broken output**: an input that OTS accepts never comes out as a font OTS rejects;
* **no damage**: the input is byte-for-byte the same afterwards, and ``add`` never blames the
  optimiser for a user's file.

Mutants are structural (tables dropped, duplicated, truncated, swapped; offsets and counts
corrupted; composite cycles and deep chains; broken LangSys indices; bad name bytes; ``unitsPerEm``
0; a CFF charstring that faults; NaN-ish values in a UFO's plists and glifs), random byte flips, and
malformed SVG outlines. Mutant ``i`` of seed ``s`` depends on nothing else, so any failure is
reproduced alone (:func:`tests.fuzz.harness.make_mutant`). ``tests/fuzz/test_fuzz.py`` runs a short
seeded batch with the tests; ``benchmarks/fuzz.py`` runs as many as asked and prints the counts.
"""
