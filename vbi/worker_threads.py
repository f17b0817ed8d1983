"""One BLAS thread in each worker process of the package's process pools.

The measured-data loop (:mod:`vbi.loop.passages`) and the sweep engine
(:mod:`studies.sweep_run`) run as many worker processes as the machine has cores. numpy's
BLAS (OpenBLAS) starts its own thread per core in every process, so ``n`` workers hold ``n^2``
busy threads on ``n`` cores, and OpenBLAS's spinning threads then wait on each other: on two
cores a seed 003 CMS reduction (dense eigen-problems) took 8.8 s beside another process, 0.12 s
with one BLAS thread. :func:`process_pool` makes the pools, :func:`limit_blas_threads` is
their workers' ``initializer``; Dask's workers already start with ``OPENBLAS_NUM_THREADS=1``
(``distributed.nanny.pre-spawn-environ``).

References
----------
.. [1] threadpoolctl, https://github.com/joblib/threadpoolctl (``threadpool_limits``).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from multiprocessing.context import BaseContext

from threadpoolctl import threadpool_info, threadpool_limits

__all__ = ["blas_threads", "limit_blas_threads", "process_pool"]


def process_pool(
    max_workers: int, mp_context: BaseContext, max_tasks_per_child: int | None = None
) -> ProcessPoolExecutor:
    """A :class:`~concurrent.futures.ProcessPoolExecutor` of ``max_workers`` processes started
    by ``mp_context``, each with one BLAS thread (:func:`limit_blas_threads`) and, with
    ``max_tasks_per_child`` (not with ``fork``), replaced after that many tasks (pydrake keeps
    Python LeafSystems alive after their Diagram, RobotLocomotion/drake#22515)."""
    return ProcessPoolExecutor(
        max_workers=max_workers,
        mp_context=mp_context,
        initializer=limit_blas_threads,
        max_tasks_per_child=max_tasks_per_child,
    )


def limit_blas_threads(n_threads: int = 1) -> None:
    """Limit the BLAS and OpenMP thread pools of this process to ``n_threads`` threads, for
    the rest of its life (a process pool's ``initializer``)."""
    threadpool_limits(limits=int(n_threads))


def blas_threads() -> int:
    """The largest thread count of this process's BLAS libraries (0 if none is loaded)."""
    return max((i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"), default=0)
