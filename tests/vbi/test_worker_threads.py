"""Each worker of the loop's and the sweep's process pools runs one BLAS thread
(vbi.worker_threads): with n workers on n cores, OpenBLAS's default of a thread per core in
every process makes n^2 spinning threads (a CMS reduction 8.8 s against 0.12 s, measured on
two cores beside another job)."""

import multiprocessing

import pytest

from studies.sweep_run import _context
from vbi.loop.dataset import load_dataset
from vbi.loop.passages import PassageSimulator
from vbi.loop.synthetic import half_car_dataset
from vbi.scenario import load_scenario
from vbi.worker_threads import blas_threads, process_pool


def _pool_threads(pool) -> list[int]:
    with pool:
        return [pool.submit(blas_threads).result() for _ in range(2)]


def test_the_sweep_pool_workers_run_one_blas_thread():
    # the sweep's own start method: forkserver with the engine preloaded (else spawn)
    assert _pool_threads(process_pool(2, _context())) == [1, 1]


@pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="no fork")
def test_the_loop_pool_workers_run_one_blas_thread_and_the_parent_keeps_its_own(tmp_path):
    before = blas_threads()
    root = half_car_dataset(tmp_path / "d", passages=({"vehicle.speed_kmh": 50.0},))
    ds = load_dataset(root)
    runner = PassageSimulator(load_scenario(ds.scenario), ds, workers=2)
    try:
        got = [runner._executor().submit(blas_threads).result() for _ in range(2)]
    finally:
        runner.close()
    assert got == [1, 1]
    assert blas_threads() == before  # the limit is the workers', not the user's process
