"""Shared fixtures: paths of the bundled examples; a private modal-model cache per session.

One BLAS thread per test process (``OPENBLAS_NUM_THREADS=1`` unless set): the suite runs one
process per core (pytest-xdist ``-n auto``), and OpenBLAS's default of one thread per core then
puts two threads on each core; they spin waiting for each other. Measured 2026-12-16 on the
2-core machine beside another job: one CMS reduction of the seed003_mixed_line frame (paper, 30
modes per substructure) took 8.8 s with two BLAS threads and 0.12 s with one. Set here, before
numpy is imported (no plugin imports it): the xdist workers and every process a test starts
inherit it.
"""

import os
from pathlib import Path

import pytest

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

EXAMPLES = Path(__file__).resolve().parents[1] / "vbi" / "examples"


@pytest.fixture(autouse=True, scope="session")
def _private_cache_dir(tmp_path_factory):
    """Tests never read or write the user's ~/.cache/vbi (bridges.cache honours VBI_CACHE_DIR)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("VBI_CACHE_DIR", str(tmp_path_factory.mktemp("vbi_cache")))
    yield
    mp.undo()


@pytest.fixture
def examples_dir() -> Path:
    return EXAMPLES


@pytest.fixture(scope="session")
def sms_tyre_cases():
    """Seed 003 sec. 4's tyre-model runs of ``sms_tyre_iwtcm_vs_fiala`` (whole example, 30
    modes): IWTCM and FIALA at 3, 5, 7 MN/m, shared by the table and the spectra tests (both
    in the slow suite: the four runs take about 45 s)."""
    from studies.tyre_model import run_tyre_cases
    from vbi.scenario import load_scenario

    return run_tyre_cases(load_scenario(EXAMPLES / "sms_tyre_iwtcm_vs_fiala.toml"))


@pytest.hookimpl(tryfirst=True)  # before xdist reads the marks (--dist loadgroup, pyproject)
def pytest_collection_modifyitems(config, items):
    """The tests of a module that share module-scoped fixtures run on one xdist worker.

    Each item gets the mark ``xdist_group("<module>:<its module-scoped fixtures>")``. With
    ``--dist load`` the tests of a module were spread over both workers and each computed the
    module's fixture (measured 2026-12-16: the convergence study's six-run mode table on both);
    with ``--dist loadgroup`` a group goes to one worker and the other tests are balanced as
    before. Items that carry their own ``xdist_group`` mark keep it.
    """
    if not config.pluginmanager.hasplugin("xdist"):
        return
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None or item.get_closest_marker("xdist_group") is not None:
            continue
        shared = sorted(
            name
            for name in info.names_closure
            if any(d.scope == "module" for d in info.name2fixturedefs.get(name, ()))
        )
        if shared:
            module = item.nodeid.split("::")[0]
            item.add_marker(pytest.mark.xdist_group(f"{module}:{'+'.join(shared)}"))
