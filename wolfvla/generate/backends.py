"""Where the chunks run: worker processes (``process``, the default; spawned, so each
worker starts with the package's EGL and thread settings) or Ray tasks (``ray``, one
CPU each, on a local instance or the cluster at ``address``). Either way the chunks
come back as they finish, with their index, and the caller writes them in order."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path

from wolfvla.generate.slots import Chunk, run_chunk

BACKENDS = ("process", "ray")


def check_backend(backend: str) -> None:
    """ValueError when the backend cannot run here (Ray not installed)."""
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; use process or ray")
    if backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise ValueError("--backend ray needs Ray, which cannot be imported here "
                             "(pip install -e '.[ray]'); or use --backend process") from None


def run_jobs(config, staging_root: Path, jobs: list[Chunk], workers: int, backend: str, address: str | None):
    """(index in ``jobs``, the chunk's slot records) for every job, as they finish."""
    if backend == "ray":
        yield from _run_ray(config, staging_root, jobs, workers, address)
        return
    if backend != "process":
        raise ValueError(f"unknown backend {backend!r}; use process or ray")
    if workers <= 1:
        for index, job in enumerate(jobs):
            yield index, run_chunk(config, str(staging_root), job)
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(run_chunk, config, str(staging_root), job): i for i, job in enumerate(jobs)}
        for future in as_completed(futures):
            yield futures[future], future.result()


def _run_ray(config, staging_root: Path, jobs: list[Chunk], workers: int, address: str | None):
    import ray

    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address)
        else:
            ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)
    remote = ray.remote(num_cpus=1)(run_chunk)
    try:
        index = {remote.remote(config, str(staging_root), job): i for i, job in enumerate(jobs)}
        pending = list(index)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            yield index[ready[0]], ray.get(ready[0])
    finally:
        if started:
            ray.shutdown()
