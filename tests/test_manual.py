"""The manual (docs/, Sphinx) builds with warnings as errors, lists every public name, links the theory map.

The build is the README's command, run on a scratch output folder: any broken reference, malformed
docstring or missing figure is a warning, and a warning fails the build.
"""

from __future__ import annotations

import html
import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
for _mod in ("sphinx", "myst_parser", "numpydoc"):
    pytest.importorskip(_mod, reason='the manual needs pip install ".[docs]"')

PACKAGES = ("deltagas", "deltagas.theory", "deltagas.dsmc", "deltagas.md", "deltagas.hydro", "deltagas.campaigns")


@pytest.fixture(scope="module")
def manual(tmp_path_factory):
    out = tmp_path_factory.mktemp("manual")
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", "-d", str(out / "doctrees"),
         str(ROOT / "docs"), str(out / "html")],
        capture_output=True, text=True, cwd=ROOT, env={**__import__("os").environ, "MPLBACKEND": "Agg"})
    return proc, out / "html"


@pytest.fixture(scope="module")
def inventory():
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        ext = importlib.import_module("deltagas_manual")
    finally:
        sys.path.remove(str(ROOT / "docs" / "_ext"))
    return ext, ext.build_inventory()


def test_the_manual_builds_without_a_warning(manual):
    proc, html_dir = manual
    assert proc.returncode == 0 and not proc.stderr.strip(), proc.stderr[-3000:]
    assert (html_dir / "index.html").exists() and (html_dir / "api" / "deltagas.theory.html").exists()


def _anchors(html_dir: Path) -> set[str]:
    ids = set()
    for page in (html_dir / "api").glob("*.html"):
        ids |= set(re.findall(r'<dt class="sig[^"]*" id="([^"]+)"', page.read_text(encoding="utf-8")))
    return ids


def test_every_public_name_has_an_entry(manual, inventory):
    """Each name in the ``__all__`` of the packages is documented: a module has its page, every other name
    an entry (under the deepest package that exports it), read from the built HTML."""
    proc, html_dir = manual
    assert proc.returncode == 0
    ext, inv = inventory
    ids = _anchors(html_dir)
    missing = []
    for pkg_name in PACKAGES:
        pkg = importlib.import_module(pkg_name)
        for name in pkg.__all__:
            if name.startswith("__"):
                continue
            obj = getattr(pkg, name)
            if hasattr(obj, "__path__") or type(obj).__name__ == "module":
                if not (html_dir / "api" / f"{obj.__name__}.html").exists():
                    missing.append(f"{pkg_name}.{name} (module page)")
                continue
            role, target = ext._target(inv, inv.pages[pkg_name], name, obj)
            if target not in ids:
                missing.append(f"{pkg_name}.{name} -> {target}")
    assert not missing, missing


def test_a_new_public_name_gets_an_entry_without_editing_the_manual(inventory, monkeypatch):
    """The pages come from ``__all__`` at build time: a function added to a package appears."""
    ext, _ = inventory
    import deltagas.theory as theory

    def brand_new_theory_function(alpha):
        """A function another module adds later."""
        return alpha

    brand_new_theory_function.__module__ = "deltagas.theory.api"
    monkeypatch.setattr(theory, "brand_new_theory_function", brand_new_theory_function, raising=False)
    monkeypatch.setattr(theory, "__all__", [*theory.__all__, "brand_new_theory_function"])
    inv = ext.build_inventory()
    assert inv.canonical[id(brand_new_theory_function)] == "deltagas.theory.brand_new_theory_function"
    assert ".. autofunction:: deltagas.theory.brand_new_theory_function" in ext._rst_page(inv, inv.pages["deltagas.theory"])


def test_the_equation_map_links_every_function(manual):
    """docs/theory.md: every implementation named in the map (``theory.sonine.A0``, ``model.collide``,
    ``FirstSonine.steady_coefficients`` ...) is a link into the API reference."""
    proc, html_dir = manual
    assert proc.returncode == 0
    page = (html_dir / "theory.html").read_text(encoding="utf-8")
    table = page[page.index("<table"):page.index("</table>")]
    linked, unlinked = [], []
    for m in re.finditer(r'(<a class="reference internal" href="(api/[^"]+)"[^>]*>)?'
                         r'<code class="[^"]*literal[^"]*"><span class="pre">([^<]+)</span>', table):
        text = html.unescape(m.group(3))
        if not re.fullmatch(r"[A-Za-z_][\w.]*\.[\w.]+", text):
            continue  # ("zeta0"), formulas="seed": not names
        (linked if m.group(1) else unlinked).append(text)
    assert not unlinked, unlinked
    assert len(linked) >= 40 and "theory.sonine.A0" in linked and "FirstSonine.steady_coefficients" in linked
