"""The documentation's key reference is generated from the registry: every key ``vbi keys``
lists is on the page, in its table (issue 24).

``docs/gen_keys.py`` writes ``docs/reference/keys.md`` at each build of the site from the list
``vbi keys`` prints (:func:`vbi.cli.key_tables`); this test reads the command's own output and
the generated page and requires every vehicle kind and every key of every table on it, so that
a key added to a table, or a kind registered, cannot be missing from the site.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

from vbi.cli import main
from vbi.kinds import kind_names
from vbi.scenario import TABLES

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _gen_keys():
    spec = importlib.util.spec_from_file_location("gen_keys", DOCS / "gen_keys.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _listed(text: str) -> tuple[list[str], dict[str, list[str]]]:
    """The kinds and the keys per table of ``vbi keys``'s output."""
    kinds, tables, table = [], {}, None
    for line in text.splitlines():
        heading = re.fullmatch(r"\[(.+)\]", line)
        if heading:
            table = " ".join(heading.group(1).split())
            tables[table] = []
            continue
        entry = re.match(r"  (?! )(\S+)", line)
        if not entry or line.startswith("  defaults of "):
            continue
        (kinds if table is None else tables[table]).append(entry.group(1))
    return kinds, tables


def _sections(page: str) -> dict[str, str]:
    """The page's text under each ``## `[table]``` heading."""
    parts = re.split(r"^## `\[(.+?)\]`$", page, flags=re.M)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts), 2)}


def test_every_key_of_vbi_keys_is_on_the_generated_key_page(capsys, tmp_path):
    assert main(["keys"]) == 0
    kinds, tables = _listed(capsys.readouterr().out)
    page = _gen_keys().write(tmp_path / "keys.md").read_text(encoding="utf-8")
    sections = _sections(page)
    # the parser read the listing: the scenario's own tables and every kind are there
    assert set(TABLES) <= set(tables) and len(kinds) == len(kind_names())
    kind_rows = page.split("## `[", 1)[0]
    missing = [k for k in kinds if f"| `{k}` |" not in kind_rows]
    assert not missing, f"kinds of `vbi keys` not on the page: {missing}"
    assert set(tables) <= set(sections), sorted(set(tables) - set(sections))
    missing = [
        f"[{table}] {key}"
        for table, keys in tables.items()
        for key in keys
        if f"\n| `{key}` |" not in sections[table]
    ]
    assert not missing, f"keys of `vbi keys` not on the page: {missing}"
    assert sum(map(len, tables.values())) > 100
