"""The Python examples of README.md and docs/*.md run.

Every fenced ``python`` block of a page is executed, in order, in one namespace per page (later blocks may
use what earlier ones defined), in a scratch folder.  A block that is not to be run says so, with the
reason, on the line just above its fence::

    <!-- not run: minutes on 2 cores; tests/test_dsmc_homogeneous.py runs it at small N -->

(an HTML comment: invisible on GitHub and in the manual).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

_FENCE = re.compile(r"^(```+|~~~+)\s*(\{code-block\}\s*)?([\w+-]*)")
_NOT_RUN = re.compile(r"^<!--\s*not run:(.*?)-->\s*$")
PYTHON = {"python", "py", "python3"}


def blocks(path: Path):
    """[(line number, language, source, reason not run or None)] of the fenced blocks of a page."""
    lines = path.read_text(encoding="utf-8").splitlines()
    out, i = [], 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, lang = m.group(1), m.group(3).lower()
        start = i
        i += 1
        body = []
        while i < len(lines) and not lines[i].startswith(fence):
            body.append(lines[i])
            i += 1
        i += 1
        prev = next((lines[k] for k in range(start - 1, -1, -1) if lines[k].strip()), "")
        marker = _NOT_RUN.match(prev.strip())
        out.append((start + 1, lang, "\n".join(body) + "\n", marker.group(1).strip() if marker else None))
    return out


def test_the_collector_finds_blocks_and_markers(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("text\n\n```python\nx = 1\n```\n\n<!-- not run: needs a cluster -->\n```python\nboom()\n```\n"
                    "\n```bash\nls\n```\n")
    assert blocks(page) == [(3, "python", "x = 1\n", None), (8, "python", "boom()\n", "needs a cluster"),
                            (12, "bash", "ls\n", None)]


def test_every_not_run_marker_gives_a_reason_and_sits_on_a_python_block():
    for page in PAGES:
        text = page.read_text(encoding="utf-8").splitlines()
        marked = {k + 1 for k, line in enumerate(text) if _NOT_RUN.match(line.strip())}
        for line, lang, _, reason in blocks(page):
            if reason is not None:
                assert lang in PYTHON, f"{page.name}:{line}: a 'not run' marker on a {lang or 'plain'} block"
                assert reason, f"{page.name}:{line}: 'not run' without a reason"
        found = sum(1 for _, _, _, r in blocks(page) if r is not None)
        assert found == len(marked), f"{page.name}: a 'not run' marker not directly above a fence"


def _runnable(page):
    return [(line, source) for line, lang, source, reason in blocks(page) if lang in PYTHON and reason is None]


def test_the_pages_have_examples_that_run():
    assert {p.name for p in PAGES if _runnable(p)} >= {"README.md", "dsmc.md", "md.md"}


@pytest.mark.parametrize("page", [p for p in PAGES if _runnable(p)], ids=lambda p: p.name)
def test_python_blocks_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__doc_example__"}
    for line, source in _runnable(page):
        code = compile(source, f"{page.relative_to(ROOT)}:{line}", "exec")
        exec(code, namespace)  # noqa: S102 - the documentation's own examples
