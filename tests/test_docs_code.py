"""Every code block of the site's pages runs as written (issue 24: guides with runnable code).

The guides and the getting-started page (``docs/**/*.md``) show ``bash`` commands, ``python``
scripts and ``toml`` files. Each page's blocks are run here in their order, in a scratch folder
laid out like a checkout (``examples/``, ``studies/`` and ``../shared`` linked in), so that a
renamed example, key, option or function in a guide fails a test instead of a reader:

- a ``toml`` block is written to ``<its name>.toml`` (its ``name = "..."``), where the commands
  after it read it;
- a ``bash``/``sh`` line runs through the ``vbi`` command's entry point
  (:func:`vbi.cli.main`: exit code 0 asserted, or ``N`` where the page's comment says
  ``# exits N``) or ``python -m``; ``pip install`` lines and
  lines with a placeholder in capitals (``DIR``, ``ADDRESS``) are not run;
- a ``python`` block is executed (matplotlib's ``Agg`` backend).

A few commands are too long for a test and are listed in :data:`NOT_RUN` with where the same
work is tested. The pages run in slow tests (minutes in all: simulations, studies, CMS).
"""

from __future__ import annotations

import os
import re
import runpy
import shlex
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SHARED = ROOT.parent / "shared"

#: commands of the pages not run here (a prefix of the joined command line) and why
NOT_RUN = {
    "vbi loop ../shared/datasets/lerelva_stringer": "the loop on the real records, 10-20 "
    "minutes: tests/vbi/loop/test_lerelva.py runs it with these settings",
    "vbi study run studies/seed004_steps_speed.toml": "seed 004's time-step study, hours on 2 "
    "cores: tests/studies/test_seed004_steps*.py run its cases",
    "vbi bridge modes seed003_mixed_line --model shell": "the shell model's Craig-Bampton "
    "reduction, minutes: tests/bridges/test_line_cms.py reduces the shell lines",
    "vbi study run speed_sweep.toml --workers 2 --dask": "a Dask LocalCluster: "
    "tests/studies/test_sweep_backends.py runs one",
}

_FENCE = re.compile(r"^```(\w+)[^\n]*\n(.*?)^```", re.M | re.S)


def _pages() -> list[Path]:
    pages = [p for p in sorted(DOCS.rglob("*.md")) if "_build" not in p.parts]
    return [p for p in pages if _FENCE.search(p.read_text(encoding="utf-8"))]


def _blocks(page: Path) -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in _FENCE.finditer(page.read_text(encoding="utf-8"))]


def _commands(text: str) -> list[tuple[str, int]]:
    """The command lines of a shell block with the exit code each must give (0, or ``N`` where
    the page's comment says ``# exits N``): continuations joined, comments dropped."""
    joined = re.sub(r"\\\n\s*", " ", text)
    out = []
    for line in joined.splitlines():
        code = re.search(r"#\s*exits (\d+)", line)
        line = re.sub(r"\s+#.*$", "", line).strip()
        if line and not line.startswith("#"):
            out.extend(
                (part.strip(), int(code.group(1)) if code else 0) for part in line.split("&&")
            )
    return out


def _run_command(line: str, expected: int) -> str | None:
    """Run one command line, asserting its exit code ``expected``; ``None`` when run, else why
    not."""
    for prefix, why in NOT_RUN.items():
        if line.startswith(prefix):
            return why
    if line.startswith("pip install"):
        return "an install"
    if re.search(r"\b[A-Z]{3,}\b", line.split(" ", 1)[-1]):
        return "a placeholder"
    argv = shlex.split(line)
    if argv[0] == "vbi":
        from vbi.cli import main

        code = main(argv[1:])
        assert code == expected, f"`{line}` exited {code}, not {expected}"
    elif argv[:2] == ["python", "-m"]:
        saved = sys.argv
        sys.argv = argv[2:]
        try:
            runpy.run_module(argv[2], run_name="__main__")
        except SystemExit as exc:
            assert not exc.code, f"`{line}` exited {exc.code}"
        finally:
            sys.argv = saved
    else:
        raise AssertionError(f"a command the test does not know how to run: `{line}`")
    return None


@pytest.mark.slow
@pytest.mark.parametrize("page", _pages(), ids=lambda p: str(p.relative_to(DOCS)))
def test_the_code_blocks_of_the_page_run(page, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    work = tmp_path / "repo"
    work.mkdir()
    for name in ("examples", "studies"):
        (work / name).symlink_to(ROOT / name)
    if SHARED.is_dir():
        (tmp_path / "shared").symlink_to(SHARED)
    monkeypatch.chdir(work)
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    ran, skipped = 0, []
    for lang, text in _blocks(page):
        if lang == "toml":
            import tomllib

            table = tomllib.loads(text)
            assert "name" in table, f"a toml block without a name: {text[:60]!r}"
            (work / f"{table['name']}.toml").write_text(text, encoding="utf-8")
        elif lang in ("bash", "sh", "console", "shell"):
            for line, expected in _commands(text):
                if "../shared" in line and not SHARED.is_dir():
                    skipped.append((line, "../shared is not beside the repository"))
                    continue
                why = _run_command(line, expected)
                ran += why is None
                if why is not None:
                    skipped.append((line, why))
        elif lang == "python":
            # a module of its own in sys.modules: a dataclass looks its module up there
            module = types.ModuleType(f"docs_{page.stem}")
            monkeypatch.setitem(sys.modules, module.__name__, module)
            exec(compile(text, f"{page.name}:python", "exec"), module.__dict__)
            ran += 1
    print(f"{page.relative_to(DOCS)}: {ran} run; not run: {skipped}")
    assert ran > 0 or skipped, page
    assert os.getcwd() == str(work)
