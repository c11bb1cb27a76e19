"""The ``wai-font`` command line (package ``wai_font_cli``); see :mod:`wai_font_cli.main`.

OpenMP's default wait policy spins a worker thread while it waits for the next parallel region. On a
machine whose cores are busy with other work, a spinning or descheduled worker stalls every one of the
rasterizer's many small parallel ops: measured on 2 cores under load, a forward + backward took 600 ms
with 2 threads against 26 ms with 1, and 30-40 ms with ``OMP_WAIT_POLICY=PASSIVE``. The policy is read
once, when torch first starts OpenMP, so the command line sets it here, before anything imports torch;
a value the user set is kept (docs/rasterizer.md).
"""

import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
