"""Where a batch's groups run: this process, or the workers of a Dask cluster.

An executor is a function ``execute(tasks, plans)`` that yields ``(task index, result or error,
seconds)`` as groups finish (:func:`wai_font.batch.jobs.run_batch` consumes it):

- ``local`` (the default): one group after the other in this process, on the device the build finds;
  nothing beyond the ``[generate]`` dependencies.
- ``dask-local:N``: a ``distributed.LocalCluster`` of N worker processes on this machine
  (``pip install "wai-font[dask]"``). When CUDA is available every worker declares one ``GPU`` resource
  and every group asks for one, so no two groups share a GPU; on a CPU-only machine neither does.
- ``dask://HOST:PORT``: the workers of a running Dask scheduler (docs/batch.md): each started with
  ``--resources GPU=1 --nthreads 1``, one per GPU, and every group asks for ``{"GPU": 1}``. The fonts,
  the model folder, the cache folder and the outputs' folders must be at the same paths on every worker
  (a network disk): a group is sent as its config, and the worker reads the font and writes the cache.

Each worker loads the model once and keeps it between groups (:func:`wai_font.batch.jobs.run_group`).
When a worker dies mid-group (killed, out of memory, its machine gone) the scheduler gives the group to
another worker; the dead worker loses only that group's unfinished steps. The new worker continues
from the group's last checkpoint in the shared cache folder (``checkpoint_every``), so the result is the
same bytes as an uninterrupted run. A group is given up after :data:`ALLOWED_FAILURES` deaths of its
worker (Dask's ``distributed.scheduler.allowed-failures``, which the scheduler reads at its start), and
an exception that escapes a group is tried :data:`RETRIES` more times (``retries``).

A :class:`~wai_font.errors.WaiFontError` raised on a worker comes back as the same class with its
message and fields (:mod:`wai_font.errors`), so it still prints as one line. A numeric or runtime failure
inside torch (``RuntimeError``, ``ArithmeticError``, ``ValueError``) fails its group only, as one line
naming the exception; anything else is a bug and propagates with its traceback.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Iterator, Mapping, Sequence

from wai_font.batch.jobs import GroupResult, GroupTask, run_group
from wai_font.pipeline.job import BuildPlan
from wai_font.errors import ConfigError, WaiFontError
from wai_font.extras import INSTALL_DASK

log = logging.getLogger(__name__)

Outcome = tuple[int, "GroupResult | WaiFontError", float]
Executor = Callable[[Sequence[GroupTask], Mapping[int, BuildPlan]], Iterator[Outcome]]

RETRIES = 2
"""How often a group whose run raised an unexpected exception is tried again."""
ALLOWED_FAILURES = 3
"""How many of a group's workers may die before the group is given up (``dask-local``)."""
GPU = {"GPU": 1}
"""What every group asks of a ``dask://`` worker (started with ``--resources GPU=1``)."""
CONNECT_TIMEOUT_S = 10


def _timed_group(task: GroupTask, plan: BuildPlan | None = None,
                 setup: Callable[[], None] | None = None) -> tuple[GroupResult | WaiFontError, float]:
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


def _distributed():
    try:
        import distributed
    except ImportError:
        raise ConfigError(f"--executor dask needs Dask: {INSTALL_DASK}") from None
    return distributed


def _on_client(client, tasks: Sequence[GroupTask], setup: Callable[[], None] | None,
               resources: dict[str, int] | None) -> Iterator[Outcome]:
    """Submit every group to ``client``'s cluster and yield each as it finishes."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    futures = {client.submit(_timed_group, task, None, setup, key=f"wai-font-group-{task.index}-{os.getpid()}",
                             pure=False, retries=RETRIES, resources=resources): task.index for task in tasks}
    try:
        for future in as_completed(futures):
            try:
                outcome, seconds = future.result()
            except KilledWorker as error:  # every worker that took this group died
                outcome, seconds = WaiFontError(f"every worker that ran this group died ({error}); look at the "
                                                "workers' logs (out of memory?)"), 0.0
            yield futures[future], outcome, seconds
    finally:
        client.cancel(list(futures))


def dask_local_executor(workers: int, setup: Callable[[], None] | None = None) -> Executor:
    """A LocalCluster of ``workers`` single-threaded processes; see the module docstring."""
    distributed = _distributed()

    def execute(tasks: Sequence[GroupTask], plans: Mapping[int, BuildPlan]) -> Iterator[Outcome]:
        if not tasks:
            return
        import dask
        import torch

        resources = dict(GPU) if torch.cuda.is_available() else None
        # Each worker one thread: the model's ops parallelise inside; N workers share the machine.
        with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}), \
                distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                         dashboard_address=None, resources=resources,
                                         silence_logs=logging.ERROR) as cluster, \
                distributed.Client(cluster) as client:
            yield from _on_client(client, tasks, setup, resources)

    return execute


def dask_executor(address: str, setup: Callable[[], None] | None = None) -> Executor:
    """The workers of the scheduler at ``address`` (``tcp://HOST:PORT``); every group asks for one GPU.

    It connects at once, so a scheduler that is not there, or has no GPU worker, is one line before
    any font is opened.
    """
    client = connect(_distributed(), address)

    def execute(tasks: Sequence[GroupTask], plans: Mapping[int, BuildPlan]) -> Iterator[Outcome]:
        try:
            if tasks:
                yield from _on_client(client, tasks, setup, dict(GPU))
        finally:
            client.close()

    return execute


def connect(distributed, address: str):
    """A client of the scheduler at ``address`` that has at least one worker offering a ``GPU`` resource."""
    try:
        client = distributed.Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError) as error:
        raise ConfigError(f"--executor dask://{address.removeprefix('tcp://')}: no Dask scheduler answers at "
                          f"{address} ({type(error).__name__}); start one with `dask scheduler` "
                          "(docs/batch.md)") from None
    workers = client.scheduler_info(n_workers=-1).get("workers", {})
    if not any(w.get("resources", {}).get("GPU", 0) >= 1 for w in workers.values()):
        client.close()
        found = f"{len(workers)} workers, none" if workers else "no worker"
        raise ConfigError(f"--executor dask://{address.removeprefix('tcp://')}: the scheduler has {found} offering "
                          f"a GPU resource; start one per GPU with `dask worker {address} --resources GPU=1 "
                          "--nthreads 1`")
    return client


def executor_for(spec: str, setup: Callable[[], None] | None = None) -> Executor:
    """``local``, ``dask-local:N`` or ``dask://HOST:PORT``."""
    if spec == "local":
        return local_executor(setup)
    if spec.startswith("dask-local:"):
        count = spec.split(":", 1)[1]
        if not count.isdigit() or not 1 <= int(count) <= (os.cpu_count() or 1) * 8:
            raise ConfigError(f"--executor {spec}: N must be a number of workers from 1, e.g. dask-local:2")
        return dask_local_executor(int(count), setup)
    if spec.startswith("dask://"):
        host, _, port = spec.removeprefix("dask://").rpartition(":")
        if not host or not port.isdigit() or not 0 < int(port) < 65536:
            raise ConfigError(f"--executor {spec}: give the scheduler as dask://HOST:PORT, e.g. dask://gpu-box:8786")
        return dask_executor(f"tcp://{host}:{port}", setup)
    raise ConfigError(f"--executor {spec!r} is not local, dask-local:N or dask://HOST:PORT")
