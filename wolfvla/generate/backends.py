"""Where the chunks run: worker processes (``process``, the default; spawned, so each
worker starts with the package's EGL and thread settings) or Ray tasks (``ray``, one
CPU each, on a local instance or the cluster at ``address``). Either way the chunks
come back as they finish, with their index, and the caller writes them in order
(``in_order``). The job a chunk runs is generation's ``run_chunk`` unless another
``runner`` is given (a DAgger round's, ``wolfvla.dagger.collect``): a top-level function
``runner(config, staging_root, chunk) -> records``."""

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


def run_jobs(config, staging_root: Path, jobs: list[Chunk], workers: int, backend: str, address: str | None,
             runner=run_chunk):
    """(index in ``jobs``, the chunk's slot records) for every job, as they finish."""
    if backend == "ray":
        yield from _run_ray(config, staging_root, jobs, workers, address, runner)
        return
    if backend != "process":
        raise ValueError(f"unknown backend {backend!r}; use process or ray")
    if workers <= 1:
        for index, job in enumerate(jobs):
            yield index, runner(config, str(staging_root), job)
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(runner, config, str(staging_root), job): i for i, job in enumerate(jobs)}
        for future in as_completed(futures):
            yield futures[future], future.result()


def in_order(finished, on_arrival=None):
    """(index, result) of ``run_jobs``'s results in index order, each as soon as every
    earlier one has come (``on_arrival(index, result)`` is told of each as it comes):
    the order episodes are written in, whatever order the workers finish in."""
    waiting, next_index = {}, 0
    for index, result in finished:
        if on_arrival is not None:
            on_arrival(index, result)
        waiting[index] = result
        while next_index in waiting:
            yield next_index, waiting.pop(next_index)
            next_index += 1


def _run_ray(config, staging_root: Path, jobs: list[Chunk], workers: int, address: str | None, runner=run_chunk):
    import ray

    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address)
        else:
            ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)
    remote = ray.remote(num_cpus=1)(runner)
    try:
        index = {remote.remote(config, str(staging_root), job): i for i, job in enumerate(jobs)}
        pending = list(index)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            yield index[ready[0]], ray.get(ready[0])
    finally:
        if started:
            ray.shutdown()
