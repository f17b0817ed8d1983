"""Sphinx configuration of the vbi documentation.

Build from the repository root with ``sphinx-build -W docs docs/_build/html`` (after
``pip install -e ".[docs]"``). Three pages are generated here on every build, never written
by hand: the scenario key reference (``reference/keys.md``, by :mod:`gen_keys` from the registry
of kinds, the same list ``vbi keys`` prints), the gallery (sphinx-gallery runs the scripts of
``docs/gallery/``) and the API pages (autosummary). The notebooks of ``notebooks/`` are copied
beside the pages and executed by myst-nb.
"""

from __future__ import annotations

import importlib
import inspect
import os
import shutil
import sys
import types
import typing
import warnings
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS))
os.environ.setdefault("MPLBACKEND", "Agg")

import gen_keys  # noqa: E402

import vbi  # noqa: E402

project = "vbi"
author = "the vbi developers"
copyright = "2026, the vbi developers"
release = version = vbi.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
    "sphinx_gallery.gen_gallery",
]

exclude_patterns = [
    "_build",
    "**.ipynb_checkpoints",
    "gallery/GALLERY_HEADER.rst",
    # sphinx-gallery writes each example as a notebook too (the download): not a page to run
    "auto_gallery/*.ipynb",
    "sg_execution_times.rst",
    "auto_gallery/sg_execution_times.rst",
]
templates_path = ["_templates"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}

# -- generated pages ------------------------------------------------------------------------
gen_keys.write(DOCS / "reference" / "keys.md")
shutil.copytree(ROOT / "notebooks", DOCS / "notebooks", dirs_exist_ok=True)

# -- API reference: autosummary + numpydoc; a broken reference is an error under -W ----------
autosummary_generate = True
autosummary_imported_members = False
# every public name a module defines (its constants too: docstrings refer to them); a module's
# __all__ is ignored, so that a name it re-exports is documented where it is defined only
autodoc_default_options = {"members": True, "undoc-members": True, "ignore-module-all": True}
autodoc_typehints = "none"  # the numpydoc sections carry the types with their units
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()
# numpydoc drops a section it does not know (a "Ports" heading) with a Python warning only:
# in the package's own docstrings that is a build error
warnings.filterwarnings(
    "error",
    message=r"Unknown section .* in the docstring of .* in .*/(vbi|bridges|vehicles|studies)/",
    category=UserWarning,
)
nitpicky = True
# numpydoc renames every References entry per docstring; an entry the text does not cite is
# not a broken reference
suppress_warnings = ["ref.citation"]
# names outside this package (no intersphinx: the build reads no network); a reference to
# anything of vbi, bridges, vehicles or studies that does not resolve stays an error
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|scipy|pandas|pd|pydrake|matplotlib|xarray|dask|pyarrow)(\..*)?"),
    (r"py:.*", r"(typing|collections|pathlib|os|dataclasses|enum|concurrent|abc|argparse)(\..*)?"),
    (r"py:.*", r"(difflib|time|functools|itertools|json|tomllib|multiprocessing)(\..*)?"),
    (r"py:.*", r"(Path|Any|Callable|Sequence|Mapping|Iterable|Iterator|ndarray|DataFrame)"),
    (r"py:.*", r"(Diagram|DiagramBuilder|Context|LeafSystem|Simulator|MultibodyPlant)"),
    (r"py:class", r"(float|int|str|bool|dict|list|tuple|None|object|type|bytes|complex)"),
]

# -- notebooks (myst-nb): executed at build time, ~45 s for both on 2 cores ----------------------
# VBI_DOCS_FAST=1 (writing the pages): notebooks and gallery not executed
FAST = os.environ.get("VBI_DOCS_FAST") == "1"
nb_execution_mode = "off" if FAST else "force"
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_execution_show_tb = True
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# -- gallery (sphinx-gallery): each script runs at build time; an example that raises fails -----
sphinx_gallery_conf = {
    "examples_dirs": [str(DOCS / "gallery")],
    "gallery_dirs": [str(DOCS / "auto_gallery")],
    "filename_pattern": r"/plot_",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "min_reported_time": 1,
    "plot_gallery": not FAST,
}

# -- HTML --------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"vbi {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "navbar_align": "left",
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_static_path: list[str] = []
html_show_sourcelink = False


# -- short names and re-exported names in docstrings ---------------------------------------------
_OURS = ("vbi", "bridges", "vehicles", "studies")


def _canonical(target: str) -> str | None:
    """The dotted name where ``target`` (``bridges.slab_track.SlabTrackParameters``, a name a
    module re-exports) is defined, found by importing it; None if it is not an object."""
    parts = target.split(".")
    for i in range(len(parts) - 1, 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        rest = parts[i:]
        for k, name in enumerate(rest):
            obj = getattr(obj, name, None)
            if obj is None:
                return None
            owner = getattr(obj, "__module__", None)
            qual = getattr(obj, "__qualname__", None)
            if (inspect.isclass(obj) or inspect.isroutine(obj)) and owner and qual:
                return ".".join([owner, qual, *rest[k + 1 :]])
        return None
    return None


def _resolve_short_name(app, env, node, contnode):
    """Resolve a reference that names an object of the package without its module
    (``:class:`ModalModel```: the one object whose dotted name ends with it) or through a
    module that re-exports it (``bridges.slab_track.SlabTrackParameters``, defined in
    ``bridges.slab_track_params``); an unknown or ambiguous name stays unresolved (a build
    error under -W)."""
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "").lstrip(".~")
    if not target:
        return None
    domain = env.get_domain("py")
    if target.split(".")[0] in _OURS:
        found = _canonical(target)
        matches = [found] if found in domain.objects and found != target else []
    else:
        matches = [n for n in domain.objects if n == target or n.endswith("." + target)]
    if len(matches) != 1:
        return None
    return domain.resolve_xref(
        env, node["refdoc"], app.builder, node["reftype"], matches[0], node, contnode
    )


def _skip_foreign(app, what, name, obj, skip, options):
    """A module's page documents what the module defines: a class or function it imports
    from numpy, scipy or Drake (``from scipy.spatial import cKDTree``) is skipped, and so is a
    type alias (``Outcome = tuple[...]``), which autodoc cannot sign."""
    if what != "module":
        return None
    if isinstance(obj, types.GenericAlias | typing._GenericAlias):  # type: ignore[attr-defined]
        return True
    if inspect.isclass(obj) or inspect.isroutine(obj):
        module = getattr(obj, "__module__", None) or ""
        if module.split(".")[0] not in _OURS:
            return True
    return None


def setup(app):
    app.connect("missing-reference", _resolve_short_name)
    app.connect("autodoc-skip-member", _skip_foreign)
