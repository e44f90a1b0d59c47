"""Sphinx extension of the deltagas manual.

* **API pages from ``__all__``.**  At ``builder-inited`` every public package and module of ``deltagas``
  (found by walking the package, so new ones appear without editing the manual) gets a page in
  ``docs/api/`` (generated, not committed): its docstring, a table of its public names with their summary
  lines, and the full entry of every name documented there.  The public names of a package are its
  ``__all__``; of a module, its ``__all__`` or else the functions and classes defined in it and the
  constants with a ``#:`` comment.  An object re-exported by several packages is documented once, in the
  deepest package that exports it (``deltagas.steady_state`` is ``deltagas.theory.steady_state``); the
  other tables link there.
* **Names in the chapters become links.**  An inline literal of a chapter (docs/*.md, README.md) that names
  a documented object -- ``deltagas.steady_state``, ``theory.sonine.A0`` (relative to ``deltagas``),
  ``FirstSonine.steady_coefficients`` -- links to its entry; ``docs/dsmc.md`` links to the chapter.
* **``tutorial-script``**: renders a script written in cells (``# %%`` lines, the comment lines that open
  a cell become text, the rest code), so that the tutorial is one runnable file.
"""

from __future__ import annotations

import importlib
import inspect
import os
import pkgutil
import re
from dataclasses import dataclass, field
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import directives
from sphinx import addnodes
from sphinx.transforms import SphinxTransform
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)

ROOT_PACKAGE = "deltagas"
API_DIR = "api"  # relative to the source folder


# --------------------------------------------------------------------------------------------------
# inventory: which names are public, and where each object is documented
# --------------------------------------------------------------------------------------------------

@dataclass
class Page:
    """One API page: a package or a module, its public names, those documented on it."""

    modname: str
    is_package: bool
    names: list[str] = field(default_factory=list)  # public names, in the module's order
    documented: list[str] = field(default_factory=list)  # the names whose entry is on this page


@dataclass
class Inventory:
    pages: dict[str, Page]
    canonical: dict[int, str]  # id(object) -> the dotted name of its entry
    data: dict[tuple[str, int], str]  # (name, id(constant)) -> the dotted name of its entry


def _public(modname: str) -> bool:
    return not any(part.startswith("_") for part in modname.split("."))


def _walk(root: str) -> list[str]:
    pkg = importlib.import_module(root)
    names = [root]
    for info in pkgutil.walk_packages(pkg.__path__, prefix=root + "."):
        if _public(info.name):
            names.append(info.name)
    return sorted(names)


def _attr_docs(modname: str) -> dict[str, str]:
    """Module constants with a ``#:`` documentation comment: {name: the comment}."""
    from sphinx.pycode import ModuleAnalyzer

    try:
        docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
    except Exception:  # noqa: BLE001 - no source: no documented constants
        return {}
    return {name: " ".join(line.strip() for line in lines).strip() for (scope, name), lines in docs.items()
            if scope == ""}


def _public_names(mod) -> list[str]:
    if hasattr(mod, "__all__"):
        return [n for n in mod.__all__ if not n.startswith("__")]
    documented_data = _attr_docs(mod.__name__)
    out = []
    for name, obj in vars(mod).items():
        if name.startswith("_"):
            continue
        if (inspect.isclass(obj) or callable(obj)) and getattr(obj, "__module__", None) == mod.__name__:
            out.append(name)
        elif name in documented_data:
            out.append(name)
    return out


def _import_all(names: list[str]) -> dict:
    mods = {}
    for name in names:
        try:
            mods[name] = importlib.import_module(name)
        except ImportError as exc:  # a module the manual cannot show: a warning (an error under -W)
            logger.warning("deltagas manual: cannot import %s (%s); it has no API page", name, exc)
    return mods


def build_inventory(root: str = ROOT_PACKAGE) -> Inventory:
    mods = _import_all(_walk(root))
    pages = {name: Page(name, hasattr(mod, "__path__"), _public_names(mod)) for name, mod in mods.items()}
    attr_docs = {name: _attr_docs(name) for name in mods}
    canonical: dict[int, str] = {}
    data: dict[tuple[str, int], str] = {}

    def document(page, name, obj):
        page.documented.append(name)

    # functions and classes: in the deepest package that exports them, else in their module
    order = sorted(pages.values(), key=lambda p: (not p.is_package, -p.modname.count("."), p.modname))
    for page in order:
        for name in page.names:
            obj = getattr(mods[page.modname], name)
            if f"{page.modname}.{name}" in pages:  # a function named as its module: documented in the module
                continue
            if not inspect.ismodule(obj) and (inspect.isclass(obj) or callable(obj)) and id(obj) not in canonical:
                canonical[id(obj)] = f"{page.modname}.{name}"
                document(page, name, obj)
    # constants: where they carry their #: comment, else in the deepest package naming them
    for page in order:
        for name in list(page.names):
            obj = getattr(mods[page.modname], name)
            if inspect.ismodule(obj) or inspect.isclass(obj) or callable(obj) or (name, id(obj)) in data:
                continue
            owner = next((m for m in mods if name in attr_docs[m] and vars(mods[m]).get(name) is obj), None)
            home = pages[owner] if owner is not None else page
            if name not in home.names:
                home.names.append(name)
            data[(name, id(obj))] = f"{home.modname}.{name}"
            document(home, name, obj)
    return Inventory(pages, canonical, data)


def _private_base(klass) -> bool:
    mod = getattr(klass, "__module__", "") or ""
    return mod.split(".")[0] == ROOT_PACKAGE and (not _public(mod) or klass.__name__.startswith("_"))


def drop_private_bases(app, name, obj, options, bases) -> None:
    """``Bases:`` names the public classes of the package and built-in ones only (what the manual can link
    to): any other base is replaced by its own bases."""
    out = []
    for b in bases:
        stack = [b]
        while stack:
            k = stack.pop(0)
            if _private_base(k) or getattr(k, "__module__", "").split(".")[0] not in (ROOT_PACKAGE, "builtins"):
                stack[:0] = [x for x in k.__bases__ if x is not object]
            elif k not in out:
                out.append(k)
    bases[:] = out


def _summary(inv: Inventory, obj) -> str:
    doc = inspect.getdoc(obj) or ""
    first = doc.strip().split("\n\n")[0].replace("\n", " ").strip()
    modname = obj.__name__ if inspect.ismodule(obj) else getattr(obj, "__module__", None)
    return qualify_roles(inv, first, modname, getattr(obj, "__qualname__", None) if inspect.isclass(obj) else None)


def _target(inv: Inventory, page: Page, name: str, obj) -> tuple[str, str]:
    """(role, dotted target) of a name listed on a page."""
    if inspect.ismodule(obj):
        return "mod", obj.__name__
    if inspect.isclass(obj) or callable(obj):
        return "obj", inv.canonical.get(id(obj), f"{page.modname}.{name}")
    return "obj", inv.data.get((name, id(obj)), f"{page.modname}.{name}")


def _rst_page(inv: Inventory, page: Page) -> str:
    mod = importlib.import_module(page.modname)
    title = f"``{page.modname}``"
    lines = [title, "=" * len(title), "", f".. automodule:: {page.modname}", "   :no-members:", ""]
    if page.names:
        lines += [".. list-table::", "   :widths: 30 70", "   :class: api-summary", ""]
        for name in page.names:
            obj = getattr(mod, name)
            role, target = _target(inv, page, name, obj)
            if inspect.isclass(obj) or callable(obj) or inspect.ismodule(obj):
                summary = _summary(inv, obj)
            else:  # a constant: its #: comment, where it is documented
                home = target.rsplit(".", 1)[0]
                summary = qualify_roles(inv, _attr_docs(home).get(name, "").split(". ")[0], home)
            summary = summary.replace("|", r"\|")
            lines += [f"   * - :py:{role}:`{name} <{target}>`", f"     - {summary}" if summary else "     -"]
        lines.append("")
    subs = sorted(p for p in inv.pages if p.rsplit(".", 1)[0] == page.modname and p != page.modname)
    if page.is_package and subs:
        lines += [".. rubric:: Modules", "", ".. toctree::", "   :maxdepth: 1", ""]
        lines += [f"   {s}.rst" for s in subs] + [""]  # the suffix: ``deltagas.md`` is no Markdown file
    for name in page.documented:
        obj = getattr(mod, name)
        full = f"{page.modname}.{name}"
        if inspect.isclass(obj):
            kind = "autoexception" if issubclass(obj, BaseException) else "autoclass"
            lines += [f".. {kind}:: {full}", "   :members:", "   :show-inheritance:"]
            if any(_private_base(b) for b in obj.__mro__[1:]):
                lines.append("   :inherited-members:")  # what a private base gives is documented here
            lines.append("")
        elif callable(obj):
            lines += [f".. autofunction:: {full}", ""]
        else:
            lines += [f".. autodata:: {full}", ""]
    return "\n".join(lines)


def _rst_index(inv: Inventory) -> str:
    lines = ["API reference", "=============", "",
             "Generated from the docstrings.  Every package and module of ``deltagas`` has a page listing its",
             "public names (a package's ``__all__``); an object exported by several packages is documented",
             "once, in the deepest of them, and the other pages link there.", "",
             ".. toctree::", "   :maxdepth: 2", ""]
    lines.append(f"   {ROOT_PACKAGE}.rst")
    return "\n".join(lines) + "\n"


def _write_if_changed(path: Path, text: str) -> None:
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def generate_api(app) -> None:
    inv = build_inventory()
    app.deltagas_inventory = inv
    out = Path(app.srcdir) / API_DIR
    out.mkdir(exist_ok=True)
    wanted = {"index.rst": _rst_index(inv)}
    for page in inv.pages.values():
        wanted[f"{page.modname}.rst"] = _rst_page(inv, page)
    for name, text in wanted.items():
        _write_if_changed(out / name, text)
    for stale in out.glob("*.rst"):
        if stale.name not in wanted:
            stale.unlink()


# --------------------------------------------------------------------------------------------------
# roles of the docstrings, resolved where the docstring was written
# --------------------------------------------------------------------------------------------------

_ROLE = re.compile(r"(:(?:py:)?(?:func|meth|class|attr|data|mod|obj|exc|const):`)(~?)([A-Za-z_][\w.]*)(`)")


def qualify_roles(inv: Inventory, text: str, modname: str | None, classname: str | None = None,
                  more: tuple = ()) -> str:
    """Roles of a docstring name objects as seen from the module (and class) that defines it:
    ``:func:`normal_solutions``` in ``deltagas.theory.api``.  Each such name is replaced by the entry the
    object is documented under (shown as written); names that resolve to nothing are left for Sphinx to
    report.  ``more``: further (module, class) contexts (an inherited docstring's)."""
    contexts = [(modname, classname), *more]
    contexts = [(m, c) for m, c in contexts if m and m.startswith(ROOT_PACKAGE)]
    if not contexts:
        return text

    def repl(m):
        head, tilde, target, tail = m.groups()
        cands = []
        for mod, cls in contexts:
            if cls:
                cands.append(f"{mod}.{cls}.{target}")
            cands.append(f"{mod}.{target}")
            parts = mod.split(".")
            cands += [".".join(parts[:i] + [target]) for i in range(len(parts) - 1, 0, -1)]
        cands.append(target)
        for cand in cands:
            hit = _resolve(inv, cand)
            if hit is not None:
                shown = target.rsplit(".", 1)[-1] if tilde else target
                return f"{head}{shown} <{hit[1]}>{tail}"
        return m.group(0)

    out, in_table = [], False
    for line in text.split("\n"):
        if not line.strip():
            in_table = False
        elif _TABLE_RULE.match(line) and (not out or not out[-1].strip()):
            in_table = True  # a simple table: a block that opens with a rule
        # inside a simple table a longer role would break the columns: Sphinx resolves it as written
        out.append(line if in_table else _ROLE.sub(repl, line))
    return "\n".join(out)


_TABLE_RULE = re.compile(r"^\s*=+( +=+)+\s*$")
_MEMBER_KINDS = ("method", "attribute", "property", "classmethod", "staticmethod")


def qualify_docstring(app, what, name, obj, options, lines) -> None:
    inv = getattr(app, "deltagas_inventory", None)
    if inv is None:
        return
    more = ()
    if what == "module":
        modname, classname = name, None
    elif what in _MEMBER_KINDS:
        owner, member = name.rsplit(".", 1)
        klass = _import_dotted(owner)
        modname = getattr(klass, "__module__", None)
        classname = getattr(klass, "__qualname__", None)
        if inspect.isclass(klass):  # an inherited docstring is read where it was written
            more = tuple((k.__module__, k.__qualname__) for k in klass.__mro__[1:] if member in vars(k))
    else:
        modname = getattr(obj, "__module__", None)
        classname = getattr(obj, "__qualname__", None) if inspect.isclass(obj) else None
    lines[:] = qualify_roles(inv, "\n".join(lines), modname, classname, more).split("\n")


def _import_dotted(dotted: str):
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr, None)
        return obj
    return None


# --------------------------------------------------------------------------------------------------
# inline literals of the chapters -> links
# --------------------------------------------------------------------------------------------------

_DOTTED = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*(\(\))?$")
_SOURCE_PATH = re.compile(r"^([a-z_][a-z0-9_]*(?:/[a-z_][a-z0-9_]*)*)(?:\.py|/)$")
_CHAPTER = re.compile(r"^(?:docs/)?([a-z0-9_-]+)\.md$")


def _resolve(inv: Inventory, text: str) -> tuple[str, str] | None:
    """(role, target) of a literal naming a documented object, or None."""
    text = text.removesuffix("()")
    for dotted in (text, f"{ROOT_PACKAGE}.{text}"):
        if not dotted.startswith(ROOT_PACKAGE + ".") and dotted != ROOT_PACKAGE:
            continue
        parts = dotted.split(".")
        # longest importable module prefix
        for i in range(len(parts), 0, -1):
            modname = ".".join(parts[:i])
            if modname in inv.pages:
                break
        else:
            continue
        obj = importlib.import_module(modname)
        rest = parts[i:]
        if not rest:
            return "mod", modname
        owner = None
        for k, attr in enumerate(rest):
            if not hasattr(obj, attr):
                if inspect.isclass(obj) and k == len(rest) - 1 and id(obj) in inv.canonical and (
                        any(attr in getattr(c, "__annotations__", {}) for c in obj.__mro__)
                        or f"``{attr}``" in (obj.__doc__ or "")):
                    # a field or an instance attribute (documented in the class docstring): the class
                    return "obj", inv.canonical[id(obj)]
                obj = None
                break
            owner, obj = obj, getattr(obj, attr)
        if obj is None:
            continue
        if inspect.ismodule(obj) and obj.__name__ in inv.pages:
            return "mod", obj.__name__
        if id(obj) in inv.canonical and (inspect.isclass(obj) or callable(obj)):
            return "obj", inv.canonical[id(obj)]
        if inspect.isclass(owner) and not rest[-1].startswith("_"):
            for klass in owner.__mro__:
                if rest[-1] in vars(klass) and id(klass) in inv.canonical:
                    return "obj", f"{inv.canonical[id(klass)]}.{rest[-1]}"
        if (rest[-1], id(obj)) in inv.data:
            return "obj", inv.data[(rest[-1], id(obj))]
    return None


class LinkLiterals(SphinxTransform):
    """Inline literals of the chapters that name documented objects or chapters become links."""

    default_priority = 100

    def apply(self, **kwargs) -> None:
        docname = self.env.docname
        if docname.startswith(API_DIR + "/"):
            return
        inv = getattr(self.app, "deltagas_inventory", None)
        if inv is None:
            return
        chapters = set(self.env.found_docs)
        for lit in list(self.document.findall(nodes.literal)):
            if isinstance(lit.parent, (nodes.reference, addnodes.pending_xref)) or "code" in lit.get("classes", []):
                continue
            text = lit.astext()
            m = _CHAPTER.match(text)
            if m and m.group(1) in chapters:
                ref = addnodes.pending_xref("", refdomain="std", reftype="doc", reftarget="/" + m.group(1),
                                            refexplicit=True, refdoc=docname)
                lit.replace_self(ref)
                ref += lit
                continue
            m = _SOURCE_PATH.match(text)
            if m:  # deltagas/theory/base.py, theory/base.py (relative to the package), deltagas/md/
                text = m.group(1).replace("/", ".")
            elif not _DOTTED.match(text):
                continue
            hit = _resolve(inv, text)
            if hit is None:
                continue
            role, target = hit
            ref = addnodes.pending_xref("", refdomain="py", reftype=role, reftarget=target, refexplicit=True,
                                        refdoc=docname, refwarn=True)
            ref["deltagas_literal"] = True
            lit.replace_self(ref)
            ref += lit


def resolve_by_object(app, env, node, contnode):
    """A reference by a name the object is not documented under (``normal_solutions`` inside
    ``deltagas.theory.api``, ``deltagas.model.collide``, ``deltagas.steady_state``) resolves to the entry of
    the object itself; a literal naming an undocumented attribute of a documented class, to the class."""
    if node.get("refdomain") != "py":
        return None
    inv = getattr(app, "deltagas_inventory", None)
    if inv is None:
        return None
    target = node["reftarget"].lstrip("~.")
    modname, classname = node.get("py:module"), node.get("py:class")
    candidates = [target]
    if modname:
        if classname:
            candidates.append(f"{modname}.{classname}.{target}")
        candidates.append(f"{modname}.{target}")
        # names of the package a module belongs to (docstrings cite siblings by their short names)
        parts = modname.split(".")
        candidates += [".".join(parts[:i] + [target]) for i in range(len(parts) - 1, 0, -1)]
    domain = env.get_domain("py")
    for cand in candidates:
        hit = _resolve(inv, cand)
        if hit is None:
            continue
        role, resolved = hit
        found = domain.resolve_xref(env, node["refdoc"], app.builder, role, resolved, node, contnode)
        if found is not None:
            return found
    if node.get("deltagas_literal"):
        while "." in target:
            target = target.rsplit(".", 1)[0]
            found = domain.resolve_xref(env, node["refdoc"], app.builder, "obj", target, node, contnode)
            if found is not None:
                return found
    return None


# --------------------------------------------------------------------------------------------------
# docstrings: plain-text mathematics
# --------------------------------------------------------------------------------------------------

_COLUMNS = re.compile(r"\S {2,}\S")
_NUMPYDOC_SECTIONS = {"Parameters", "Returns", "Yields", "Receives", "Raises", "Warns", "Other Parameters",
                      "Attributes", "Methods", "See Also", "Notes", "Warnings", "References", "Examples"}


def preformat_column_sections(lines: list[str]) -> list[str]:
    """A module docstring's own sections laid out in aligned columns (``Public API``, ``Layout``: name,
    gap, description) are plain-text tables; they are shown as written, under a rubric."""
    out, i = [], 0
    while i < len(lines):
        title = lines[i].strip()
        underlined = (i + 1 < len(lines) and title and set(lines[i + 1].strip()) == {"-"}
                      and len(lines[i + 1].strip()) >= len(title))
        if not underlined or title in _NUMPYDOC_SECTIONS:
            out.append(lines[i])
            i += 1
            continue
        j = i + 2
        while j < len(lines) and not (j + 1 < len(lines) and lines[j].strip() and
                                      set(lines[j + 1].strip()) == {"-"}):
            j += 1
        body = lines[i + 2:j]
        while body and not body[-1].strip():
            body.pop()
        if any(_COLUMNS.search(line) for line in body):
            out += [f".. rubric:: {title}", "", "::", ""] + ["    " + line for line in body] + [""]
        else:
            out += lines[i:j]
        i = j
    return out


def escape_bars(app, what, name, obj, options, lines) -> None:
    """The docstrings write mathematics as plain text, where ``|g|`` is an absolute value, not a
    reStructuredText substitution (the package defines none): outside literals, code and tables, a bar
    is escaped so that it renders as written."""
    if what == "module":
        lines[:] = preformat_column_sections(lines)
    literal_indent = None
    in_literal = False  # inside ``...``, which may span lines
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if literal_indent is not None:
            if not stripped or indent > literal_indent:
                continue
            literal_indent = None
        if stripped.startswith((">>>", "...", "| ", "+-", "+=")) or stripped == "|":
            pass
        else:
            parts = line.split("``")
            for k in range(len(parts)):
                if (k % 2 == 1) == in_literal:  # outside a literal
                    parts[k] = parts[k].replace("|", "\\|")
            lines[i] = "``".join(parts)
            in_literal ^= (len(parts) - 1) % 2 == 1
        if not stripped:
            in_literal = False  # a literal never crosses a paragraph
        if line.rstrip().endswith("::"):
            literal_indent = indent


# --------------------------------------------------------------------------------------------------
# a tutorial script in cells
# --------------------------------------------------------------------------------------------------

def split_cells(source: str) -> list[tuple[str, str]]:
    """[(text, code)] of a script in ``# %%`` cells; the leading comment lines of a cell are its text.

    What precedes the first ``# %%`` (the module docstring, the shebang) is not shown."""
    cells = re.split(r"^# %%.*$\n?", source, flags=re.M)[1:]
    out = []
    for cell in cells:
        lines = cell.splitlines()
        text = []
        while lines and (lines[0].startswith("#") or not lines[0].strip()):
            line = lines.pop(0)
            text.append(line[1:].removeprefix(" ") if line.startswith("#") else "")
        out.append(("\n".join(text).strip(), "\n".join(lines).strip("\n")))
    return out


class TutorialScript(SphinxDirective):
    """``tutorial-script PATH``: the cells of a script as text and highlighted code."""

    required_arguments = 1
    option_spec = {"language": directives.unchanged}

    def run(self):
        rel, path = self.env.relfn2path(self.arguments[0])
        self.env.note_dependency(rel)
        source = Path(path).read_text(encoding="utf-8")
        result = []
        for text, code in split_cells(source):
            if text:
                container = nodes.container()
                self.state.nested_parse(self._rst_lines(text), self.content_offset, container)
                result.extend(container.children)
            if code:
                block = nodes.literal_block(code, code, language="python")
                result.append(block)
        return result

    def _rst_lines(self, text):
        from docutils.statemachine import StringList

        return StringList(text.splitlines(), source=self.arguments[0])


def setup(app):
    app.connect("builder-inited", generate_api)
    app.add_transform(LinkLiterals)
    app.connect("missing-reference", resolve_by_object)
    app.connect("autodoc-process-bases", drop_private_bases)
    app.connect("autodoc-process-docstring", escape_bars, priority=400)
    app.connect("autodoc-process-docstring", qualify_docstring, priority=401)
    app.add_directive("tutorial-script", TutorialScript)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
