"""Where a batch's groups run: this process, or the workers of a Dask cluster.

An executor is a function ``execute(tasks, plans)`` that yields ``(task index, entries or error,
seconds)`` as groups finish (:func:`wai_font.batch.jobs.run_batch` consumes it):

- ``local`` (the default): one group after the other in this process, on the device the build finds;
  nothing beyond the ``[generate]`` dependencies.
- ``dask-local:N``: a ``distributed.LocalCluster`` of N worker processes (``pip install "wai-font[dask]"``).
  Each worker loads the model once and keeps it between groups (:func:`wai_font.batch.jobs.run_group`).
  When CUDA is available every worker declares one ``GPU`` resource and every group asks for one, so no
  two groups share a GPU; on a CPU-only machine neither does. A group whose worker dies is retried on
  another worker (``retries``); the groups it already finished are in the cache, and a retried group
  starts from its beginning, so the result is the same bytes.

A :class:`~wai_font.errors.WaiFontError` raised on a worker comes back as the same class with the same
message (it pickles as its message), so it still prints as one line. A numeric or runtime failure
inside torch (``RuntimeError``, ``ArithmeticError``, ``ValueError``) fails its group only, as one line
naming the exception; anything else is a bug and propagates with its traceback.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Iterator, Mapping, Sequence

from wai_font.batch.cache import GlyphEntry
from wai_font.batch.jobs import GroupTask, run_group
from wai_font.build import BuildPlan
from wai_font.errors import ConfigError, WaiFontError

log = logging.getLogger(__name__)

Outcome = tuple[int, "list[GlyphEntry] | WaiFontError", float]
Executor = Callable[[Sequence[GroupTask], Mapping[int, BuildPlan]], Iterator[Outcome]]

RETRIES = 2
"""How often a group is tried again on another worker after its worker died."""


def _timed_group(task: GroupTask, plan: BuildPlan | None = None,
                 setup: Callable[[], None] | None = None) -> tuple[list[GlyphEntry] | WaiFontError, float]:
    started = time.perf_counter()
    if setup is not None:
        setup()
    try:
        return run_group(task, plan), time.perf_counter() - started
    except WaiFontError as error:
        return error, time.perf_counter() - started
    except (ArithmeticError, RuntimeError, ValueError) as error:
        # A bug or a numeric blow-up in one group must not cost the night's other groups.
        log.debug("group %d failed", task.index, exc_info=True)
        first = str(error).strip().splitlines()[0] if str(error).strip() else ""
        return (WaiFontError(f"the optimisation stopped with {type(error).__name__}: {first} (run this font alone "
                             "with `wai-font build -vv` to see where)"), time.perf_counter() - started)


def local_executor(setup: Callable[[], None] | None = None) -> Executor:
    """Run the groups here, one after the other (``setup``: process-wide switches, once)."""

    def execute(tasks: Sequence[GroupTask], plans: Mapping[int, BuildPlan]) -> Iterator[Outcome]:
        if setup is not None and tasks:
            setup()
        for task in tasks:
            outcome, seconds = _timed_group(task, plans.get(task.index))
            yield task.index, outcome, seconds

    return execute


def dask_local_executor(workers: int, setup: Callable[[], None] | None = None) -> Executor:
    """A LocalCluster of ``workers`` single-threaded processes; see the module docstring."""
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ConfigError("--executor dask-local needs Dask: pip install \"wai-font[dask]\"") from None

    def execute(tasks: Sequence[GroupTask], plans: Mapping[int, BuildPlan]) -> Iterator[Outcome]:
        if not tasks:
            return
        import torch

        gpu = torch.cuda.is_available()
        resources = {"GPU": 1} if gpu else None
        # Each worker one thread: the model's ops parallelise inside; N workers share the machine.
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                          resources=resources, silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            futures = {client.submit(_timed_group, task, None, setup, key=f"group-{task.index}", pure=False,
                                     retries=RETRIES, resources=resources): task.index for task in tasks}
            for future in as_completed(futures):
                outcome, seconds = future.result()
                yield futures[future], outcome, seconds

    return execute


def executor_for(spec: str, setup: Callable[[], None] | None = None) -> Executor:
    """``local`` or ``dask-local:N``."""
    if spec == "local":
        return local_executor(setup)
    if spec.startswith("dask-local:"):
        count = spec.split(":", 1)[1]
        if not count.isdigit() or not 1 <= int(count) <= (os.cpu_count() or 1) * 8:
            raise ConfigError(f"--executor {spec}: N must be a number of workers from 1, e.g. dask-local:2")
        return dask_local_executor(int(count), setup)
    raise ConfigError(f"--executor {spec!r} is not local or dask-local:N")
