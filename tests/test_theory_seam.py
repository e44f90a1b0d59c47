"""The theory seam: theories as objects, a new theory as one class, caches that cannot go stale."""

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from toy_theory import Maxwellian

import deltagas
from deltagas import DeltaModel, FirstSonine, config
from deltagas.hydro import Closure, linear_modes, reference_state
from deltagas.theory import THEORIES, coefficients, make_theory, normal_solutions, resolve_theory, steady_state

PACKAGE = Path(deltagas.__file__).parent


# ------------------------------------------------------------------------------ identity
def test_theories_are_values():
    assert FirstSonine() == FirstSonine("verified") != FirstSonine("seed")
    assert hash(FirstSonine()) == hash(FirstSonine("verified"))
    assert FirstSonine("seed").describe() == {"name": "first-sonine", "formulas": "seed"}
    assert make_theory("first-sonine", formulas="seed") == FirstSonine("seed")
    assert resolve_theory(None, "seed") == FirstSonine("seed")
    with pytest.raises(ValueError, match="formulas"):
        resolve_theory(FirstSonine("seed"), "verified")
    with pytest.raises(ValueError, match="theory"):
        make_theory("third-sonine")
    with pytest.raises(ValueError, match="phi"):
        make_theory("first-sonine", phi=0.2)


def test_theory_argument_equals_formulas_argument(dim):
    a = steady_state(0.8, dim, "normal", "seed")
    b = steady_state(0.8, dim, "normal", theory=FirstSonine("seed"))
    assert a.as_dict() == b.as_dict()
    assert a.theory == {"name": "first-sonine", "formulas": "seed"}
    c = coefficients(0.8, 0.1, dim, theory="first-sonine", formulas="seed")
    assert c.eta == coefficients(0.8, 0.1, dim, "seed").eta and c.a3 == 0.0


def test_the_total_slope_is_the_partial_plus_the_moment_terms(dim):
    th, alpha, x = FirstSonine(), 0.7, 0.2
    a2 = th.moments(alpha, dim)["a2"]
    partial, da = th.zeta0_bar_partials(alpha, x, {"a2": a2(x)}, dim)
    total = th.zeta0_bar_slope(alpha, x, {"a2": a2(x)}, {"a2": a2.derivative_s(x)}, dim)
    assert total == partial + da["a2"] * a2.derivative_s(x)
    # against a numerical derivative of zeta0_bar along a2(Delta*)
    h = 1e-6
    f = lambda t: th.zeta0_bar(alpha, t, {"a2": a2(t)}, dim)  # noqa: E731
    assert total == pytest.approx(x * (f(x + h) - f(x - h)) / (2 * h), rel=1e-7)
    assert abs(total - partial) > 1e-3 * abs(total)


# ------------------------------------------------------------------------------ a new theory
def test_a_toy_theory_runs_through_steady_state_coefficients_closure_and_modes(dim):
    toy = Maxwellian()
    alpha = 0.8
    st = steady_state(alpha, dim, theory=toy)
    # Delta*_st of the Maxwellian: the positive root of (1 - alpha^2)/2 - alpha (pi/2)^(1/2) x - x^2
    b = alpha * math.sqrt(math.pi / 2)
    x_st = (-b + math.sqrt(b * b + 2 * (1 - alpha**2))) / 2
    assert st.delta_star == pytest.approx(x_st, rel=1e-12)
    assert st.a2 == 0.0 and st.mu == 0.0 and st.theory["name"] == "maxwellian"
    st_n = steady_state(alpha, dim, "normal", theory=toy)
    assert st_n.delta_star == pytest.approx(x_st, rel=1e-12) and st_n.eta == pytest.approx(st.eta, rel=1e-12)
    # normal solutions: at the steady point they reduce to the closed forms
    c = coefficients(alpha, x_st, dim, theory=toy)
    assert c.eta == pytest.approx(st.eta, rel=1e-8) and c.kappa == pytest.approx(st.kappa, rel=1e-8)
    # within a few per cent of first Sonine (a2 is small), and different from it
    fs = steady_state(alpha, dim)
    assert st.eta == pytest.approx(fs.eta, rel=0.03) and st.eta != fs.eta
    # hydrodynamic closure and linear modes, untouched
    clo = Closure(DeltaModel(alpha, delta=1.0, dim=dim), theory=toy)
    v = clo(0.01, clo.steady_temperature)
    assert abs(v.zeta0) < 1e-10 and v.eta > 0 and abs(v.mu) < 1e-10 * v.kappa  # mu_bar = 0 without a2
    ref = reference_state(alpha, dim, theory=toy)
    assert ref.theory["name"] == "maxwellian" and ref.z_T > 0
    lm = linear_modes(alpha, dim, np.geomspace(1e-3, 0.5, 30), theory=toy)
    assert lm.verdict()["stable"]


def test_a_registered_toy_theory_is_reachable_from_the_command_line(monkeypatch, capsys):
    import json

    from deltagas.cli import main

    monkeypatch.setitem(THEORIES, "maxwellian", Maxwellian)
    assert main(["steady", "--alpha", "0.8", "--theory", "maxwellian", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["theory"]["name"] == "maxwellian" and out["a2"] == 0.0


# ------------------------------------------------------------------------------ caches
def test_changing_a_tunable_after_a_first_call_gives_new_solutions(monkeypatch):
    base = normal_solutions(0.8, 2)
    assert normal_solutions(0.8, 2) is base  # cached
    monkeypatch.setattr(config, "NODE_HALF_WIDTH", config.NODE_HALF_WIDTH * 4)
    new = normal_solutions(0.8, 2)
    assert new is not base
    x = base.delta_star_st * 1.0001  # inside the bridged window: the bridge width shows
    assert new.eta(x) != base.eta(x)
    monkeypatch.undo()
    assert normal_solutions(0.8, 2) is base


def test_paper_settings_are_part_of_the_cache_key(monkeypatch):
    base = normal_solutions(0.9, 2, method="paper")
    n0 = len(base.trajectories["eta"])
    monkeypatch.setitem(config.PAPER_INITIAL_VALUES, "eta", (0.0, 10.0))
    new = normal_solutions(0.9, 2, method="paper")
    assert new is not base and len(new.trajectories["eta"]) < n0


def test_closure_range_follows_the_tolerance():
    m = DeltaModel(0.8, delta=1.0)
    wide, narrow = Closure(m, tolerance=1e-2), Closure(m, tolerance=1e-6)
    assert narrow.range.delta_star_hi < wide.range.delta_star_hi


# ------------------------------------------------------------------------------ boundaries
def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            base = node.module
            if node.level:  # resolve relative imports against the file's package
                pkg = path.relative_to(PACKAGE.parent).with_suffix("").parts[:-1]
                base = ".".join(pkg[: len(pkg) - node.level + 1] + (node.module,))
            for alias in node.names:
                yield base, alias.name


def test_nothing_outside_the_theory_package_imports_a_private_theory_name():
    bad = []
    for path in PACKAGE.rglob("*.py"):
        if "theory" in path.relative_to(PACKAGE).parts:
            continue
        for module, name in _imports(path):
            if module.startswith("deltagas.theory") and (name.startswith("_") or
                                                          any(p.startswith("_") for p in module.split("."))):
                bad.append(f"{path.relative_to(PACKAGE)}: {module}.{name}")
    assert not bad, bad


def test_the_total_cooling_rate_slope_is_defined_once():
    hits = [p for p in PACKAGE.rglob("*.py") if "def zeta0_bar_slope" in p.read_text()]
    assert [p.relative_to(PACKAGE).as_posix() for p in hits] == ["theory/base.py"]
    users = [p for p in PACKAGE.rglob("*.py") if "_zeta0_bar_da2" in p.read_text()]
    assert sorted(p.relative_to(PACKAGE).as_posix() for p in users) == ["theory/first_sonine.py", "theory/sonine.py"]


def _module_name(path):
    return ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts).removesuffix(".__init__")


def _dependencies(path):
    """deltagas modules imported anywhere in the file (function-level imports too)."""
    mod = _module_name(path)
    pkg = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
    deps = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(pkg[: len(pkg) - node.level + 1] + ([node.module] if node.module else []))
            if not base.startswith("deltagas"):
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                is_module = (PACKAGE.parent / (sub.replace(".", "/") + ".py")).exists() or \
                    (PACKAGE.parent / sub.replace(".", "/")).is_dir()
                deps.add(sub if is_module else base)
        elif isinstance(node, ast.Import):
            deps |= {a.name for a in node.names if a.name.startswith("deltagas")}
    return deps - {mod}


def test_no_import_cycle_in_the_package():
    graph = {_module_name(p): _dependencies(p) for p in PACKAGE.rglob("*.py")}

    def is_parent(a, b):  # importing a.b.c runs a/__init__ and a/b/__init__ first
        return b.startswith(a + ".")

    cycles, state = [], {}

    def visit(m, stack):
        state[m] = 1
        for d in sorted(graph.get(m, ())):
            if is_parent(d, m) or is_parent(m, d):
                continue
            if state.get(d) == 1:
                cycles.append(stack[stack.index(d):] + [d])
            elif state.get(d) is None:
                visit(d, stack + [d])
        state[m] = 2

    for m in sorted(graph):
        if state.get(m) is None:
            visit(m, [m])
    assert not cycles, cycles


def test_validation_rows_carry_every_theory_and_name_the_closer():
    from deltagas.campaigns.validate import TheorySet, _md_table

    ts = TheorySet([FirstSonine(), Maxwellian()])
    fs = steady_state(0.8, 2)
    c = ts.compare("DSMC steady", "a2,st", 0.8, 2, -0.07, 1e-4, lambda t: ts.steady(t, 0.8, 2).a2, "(4.5)")
    assert c.theory == fs.a2 and c.alternatives == {"maxwellian": 0.0}  # the toy has a2 = 0
    assert c.primary == "first-sonine" and c.closer == "first-sonine"  # -0.064 is closer to -0.07 than 0
    d = ts.compare("DSMC steady", "a2,st", 0.8, 2, -0.01, 1e-4, lambda t: ts.steady(t, 0.8, 2).a2, "(4.5)")
    assert d.closer == "maxwellian"
    head, rule, row_c, row_d = _md_table([c, d]).splitlines()
    assert "theory (first-sonine)" in head and "| maxwellian |" in head and "closer" in head
    assert head.count("|") == rule.count("|") == row_c.count("|") == row_d.count("|")
    assert row_c.split("|")[-4].strip() == "first-sonine" and row_d.split("|")[-4].strip() == "maxwellian"
    with pytest.raises(ValueError, match="distinct"):
        TheorySet([FirstSonine(), FirstSonine("seed")])
