"""`wai-font batch --executor dask://HOST:PORT` against a real scheduler, and a worker killed mid-group.

The cluster is a ``distributed.LocalCluster`` started here, its workers declaring ``GPU=1`` as
docs/batch.md tells people to start theirs; the batch connects to its address like to a remote one.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.batch.test_batch import batch, digests, jsonl, quicksand_bear_cantarell_cat

distributed = pytest.importorskip("distributed")

JOBS = "checkpoint_every = 1\n" + quicksand_bear_cantarell_cat()
KILL_AT_STEP = 2


def jobs_file(tmp_path: Path, model: Path) -> Path:
    path = tmp_path / "jobs.toml"
    path.write_text(f'[defaults]\nsteps = 4\nmodel = "{model}"\n{JOBS}')
    return path


@pytest.fixture(scope="module")
def cluster():
    """Two single-threaded worker processes with one GPU resource each, as `dask worker --resources GPU=1`."""
    import logging

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, resources={"GPU": 1},
                                  dashboard_address=None, silence_logs=logging.CRITICAL) as running:
        yield running


@pytest.fixture(scope="module")
def serial(tiny_model_dir, tmp_path_factory) -> tuple[Path, dict[str, str]]:
    """The same manifest run by the local executor: the bytes every other run must give."""
    folder = tmp_path_factory.mktemp("serial")
    jobs = jobs_file(folder, tiny_model_dir)
    result = batch(jobs, folder / "out", folder / "cache", "-q")
    assert result.exit_code == 0, result.output
    return jobs, digests(folder / "out")


class KillFirstCheckpointedWorker(distributed.WorkerPlugin):
    """On every worker: the first group to save its checkpoint at KILL_AT_STEP ends its worker's process.

    ``flag`` is created exclusively, so exactly one worker dies, once, in the middle of a group.
    """

    name = "kill-first-checkpointed-worker"

    def __init__(self, flag: str) -> None:
        self.flag = flag

    def setup(self, worker) -> None:
        import wai_font.optimize as optimize_module

        real, flag = optimize_module.optimize, self.flag

        def optimize(*positional, **keywords):
            save = keywords.get("on_checkpoint")

            def checkpoint_then_die(state):
                save(state)
                if state.step == KILL_AT_STEP:
                    try:
                        os.close(os.open(flag, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
                    except FileExistsError:
                        return
                    os._exit(1)

            return real(*positional, **{**keywords, "on_checkpoint": checkpoint_then_die if save else None})

        optimize_module.optimize = optimize


def test_a_running_scheduler_gives_the_same_bytes_as_local(cluster, serial, tmp_path):
    jobs, expected = serial
    result = batch(jobs, tmp_path / "out", tmp_path / "cache", "--progress", "jsonl",
                   "--executor", f"dask://{cluster.scheduler_address.removeprefix('tcp://')}")
    assert result.exit_code == 0, result.output
    assert [e["status"] for e in jsonl(result) if e["event"] == "job"] == ["ok", "ok"]
    assert digests(tmp_path / "out") == expected and len(expected) == 2


def test_a_worker_killed_mid_group_is_replaced_and_the_group_resumes(cluster, serial, tmp_path):
    jobs, expected = serial
    flag = tmp_path / "killed"
    with distributed.Client(cluster) as client:
        client.register_plugin(KillFirstCheckpointedWorker(str(flag)))
        try:
            result = batch(jobs, tmp_path / "out", tmp_path / "cache", "--progress", "jsonl",
                           "--executor", f"dask://{cluster.scheduler_address.removeprefix('tcp://')}")
        finally:
            client.unregister_worker_plugin(KillFirstCheckpointedWorker.name)
    assert flag.exists(), "no worker was killed"
    assert result.exit_code == 0, result.output
    events = [e for e in jsonl(result) if e["event"] == "job"]
    assert [e["status"] for e in events] == ["ok", "ok"]
    assert [e.get("resumed_from_step") for e in events].count(KILL_AT_STEP) == 1, events
    assert digests(tmp_path / "out") == expected and len(expected) == 2
    assert not any((tmp_path / "cache" / "checkpoints").iterdir())


def test_a_scheduler_without_gpu_workers_or_none_at_all_is_one_line(tiny_model_dir, tmp_path, monkeypatch):
    import socket

    import wai_font.batch.executors as executors

    jobs = jobs_file(tmp_path, tiny_model_dir)
    with distributed.LocalCluster(n_workers=1, processes=False, protocol="tcp", dashboard_address=None) as plain:
        address = plain.scheduler_address.removeprefix("tcp://")
        result = batch(jobs, tmp_path / "out", tmp_path / "cache", "--executor", f"dask://{address}")
    assert result.exit_code == 2 and result.stderr.strip().splitlines() == [
        f"error: --executor dask://{address}: the scheduler has 1 workers, none offering a GPU resource; start one "
        f"per GPU with `dask worker tcp://{address} --resources GPU=1 --nthreads 1`"]
    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT_S", 1)
    result = batch(jobs, tmp_path / "out", tmp_path / "cache", "--executor", f"dask://127.0.0.1:{port}")
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 2 and len(lines) == 1, result.stderr
    assert lines[0].startswith(f"error: --executor dask://127.0.0.1:{port}: no Dask scheduler answers at ")
    assert not (tmp_path / "out").exists()  # refused before any font was opened
