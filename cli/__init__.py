"""The ``wai-font`` command line (package ``wai_font_cli``); see :mod:`wai_font_cli.main`.

OpenMP's default wait policy spins a worker thread while it waits for the next parallel region. On a
machine whose cores are busy with other work, a spinning or descheduled worker stalls every one of the
rasterizer's many small parallel ops: measured on 2 cores under load, a forward + backward took 600 ms
with 2 threads against 26 ms with 1, and 30-40 ms with ``OMP_WAIT_POLICY=PASSIVE``. The policy is read
once, when torch first starts OpenMP, so the command line sets it here, before anything imports torch;
a value the user set is kept (docs/rasterizer.md).

:func:`run` is the console script: it imports the command line inside a guard, so a Ctrl-C while the
imports load (0.3 to 3 s on a cold start) is one ``error: interrupted`` line and exit code 130, as it is
once a command runs.
"""

import os
import sys

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

INTERRUPTED = 130
"""The exit code of a command stopped by Ctrl-C (128 + SIGINT), as shells report it."""


def run() -> None:
    """The ``wai-font`` console script and ``python -m wai_font``: :func:`wai_font_cli.main.main`, guarded."""
    try:
        from wai_font_cli.main import main

        main()
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted; no font was written\n")
        sys.exit(INTERRUPTED)
