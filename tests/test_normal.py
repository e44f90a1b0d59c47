"""The normal-solution machinery on singular ODEs whose normal solution is known exactly."""


import numpy as np
import pytest

from deltagas.theory.normal import SingularLinearODE, common_part, find_nodes, solve_normal, trajectory
from deltagas.theory import hydrodynamic_a2
from deltagas.theory.first_sonine import a2_equation

from naive import a2_left_branch_radau


def exact(x):
    return 1.0 / (1.0 + x) + x * x


def dexact(x):
    return -1.0 / (1.0 + x) ** 2 + 2.0 * x


def synthetic(eps, q):
    """An ODE eps x y' = p + q y with p chosen so that y = exact(x) solves it."""
    p = lambda x: eps(x) * x * dexact(x) - q(x) * exact(x)
    return SingularLinearODE("synthetic", eps, p, q)


XC = 0.45


def test_attracting_node_regular_left_branch_is_exact():
    ode = synthetic(lambda x: XC - x, lambda x: -20.0 + 0 * x)
    sol = solve_normal(ode, 10.0)
    (node,) = sol.nodes
    assert node.kind == "attracting" and node.delta_star == pytest.approx(XC, rel=1e-12)
    assert node.exponent == pytest.approx(20.0 / XC, rel=1e-4)
    assert node.value == pytest.approx(exact(XC), rel=1e-12)
    x = np.linspace(0.0, XC * 0.999, 200)
    np.testing.assert_allclose(sol(x), exact(x), rtol=2e-7, atol=2e-7)
    assert np.all(np.abs(sol(x[1:]) - exact(x[1:])) <= sol.uncertainty(x[1:]))
    # the identification uncertainty is negligible on a regular branch
    assert np.max(sol.uncertainty(x[1:])) < 1e-5


def test_right_branch_error_is_bounded_by_the_reported_uncertainty():
    # no regularity condition on the right: the start error at Delta*_max decays like
    # ((x - x_c)/x)^(k/x_c); the reported uncertainty must cover the true error everywhere
    ode = synthetic(lambda x: XC - x, lambda x: -20.0 + 0 * x)
    sol = solve_normal(ode, 10.0)
    x = np.geomspace(XC * 1.001, 5.0, 400)
    err = np.abs(sol(x) - exact(x))
    assert np.all(err <= sol.uncertainty(x) + 1e-8)
    # and it is not a gross overestimate near the node
    assert np.max(sol.uncertainty(x[x < 0.6])) < 1e-6
    near = x < 1.0
    assert np.max(err[near]) < 1e-7 and np.max(sol.uncertainty(x[near])) < 1e-6
    assert np.min(sol.uncertainty(np.array([6.0, 8.0, 10.0]))) > 1.0  # far from the node: not identified


def test_no_nan_across_the_node_and_continuity():
    ode = synthetic(lambda x: XC - x, lambda x: -20.0 + 0 * x)
    sol = solve_normal(ode, 10.0)
    x = XC * np.exp(np.linspace(-0.01, 0.01, 2001))
    y = sol(x)
    assert np.all(np.isfinite(y)) and np.all(np.isfinite(sol.derivative_s(x)))
    assert np.max(np.abs(np.diff(y))) < 1e-4
    np.testing.assert_allclose(y[np.abs(x - XC) < 1e-3], exact(x[np.abs(x - XC) < 1e-3]), atol=1e-7)


def test_repelling_node_is_integrated_away_from():
    # eps = x - x_c with q < 0: kappa < 0, only one bounded solution, both branches regular
    ode = synthetic(lambda x: x - XC, lambda x: -20.0 + 0 * x)
    sol = solve_normal(ode, 5.0)
    assert sol.nodes[0].kind == "repelling"
    x = np.concatenate([np.linspace(0.01, XC * 0.99, 50), np.linspace(XC * 1.01, 5.0, 50)])
    np.testing.assert_allclose(sol(x), exact(x), rtol=2e-7, atol=2e-7)


def test_hydrodynamic_window_selects_the_smooth_solution():
    # lambda > 0 only on (x_c, x_l), x_l = 2: above x_l deviations grow as the gas heats, and the
    # normal solution is the smoothest member on the window
    xl = 2.0
    ode = synthetic(lambda x: XC - x, lambda x: -20.0 * (1.0 - x / xl))
    sol = solve_normal(ode, 10.0)
    seg = [s for s in sol.info["segments"] if s["branch"] == "weak"][0]
    lo, hi = seg["hydrodynamic_window"]
    assert hi == pytest.approx(xl, rel=2e-3)
    x = np.linspace(XC * 1.01, 1.9, 200)
    err = np.abs(sol(x) - exact(x))
    assert np.max(err[x < 0.6]) < 1e-6  # identified near the node
    assert np.all(err <= sol.uncertainty(x) + 1e-8)  # and honest about it further up
    # beyond the window the value is a continuation with at least an O(1) uncertainty
    assert np.all(sol.uncertainty(np.array([3.0, 6.0])) >= 1.0)


def test_a2_cooling_branch_matches_a_generic_stiff_solver(dim):
    for alpha in (0.5, 0.9):
        a2 = hydrodynamic_a2(alpha, dim, 10.0)
        xc = a2.nodes[0].delta_star
        x = np.linspace(1e-3, 0.97 * xc, 40)
        ref = a2_left_branch_radau(alpha, dim, 0.97 * xc)
        np.testing.assert_allclose(a2(x), ref(x)[0], rtol=1e-7, atol=1e-9)


def test_seed_trajectories_converge_to_the_normal_solution(dim):
    alpha = 0.8
    a2 = hydrodynamic_a2(alpha, dim, 10.0)
    ode = a2_equation(alpha, dim)
    trajs = [trajectory(ode, 0.005, v, 10.0) for v in (-0.5, 0.0, 0.5)]
    for tr in trajs:
        assert tr.info["stopped_at"] < a2.nodes[0].delta_star  # stopped before the singular point
    x = np.linspace(0.05, 0.95 * a2.nodes[0].delta_star, 30)
    centre, spread, count = common_part(trajs, x)
    assert np.all(count == 3)
    np.testing.assert_allclose(centre, a2(x), atol=1e-6)
    assert np.max(spread) < 1e-6
    # close to the start they have not yet forgotten their initial values
    c0, s0, _ = common_part(trajs, np.array([0.0051]))
    assert s0[0] > 0.1


def test_find_nodes_and_input_checks():
    ode = synthetic(lambda x: (0.2 - x) * (1.0 - x), lambda x: -5.0 + 0 * x)
    assert [round(n.delta_star, 12) for n in find_nodes(ode, 1e-6, 3.0)] == [0.2, 1.0]
    sol = solve_normal(ode, 3.0)
    with pytest.raises(ValueError, match="delta_star"):
        sol(4.0)
    with pytest.raises(ValueError, match="delta_star"):
        sol(-1.0)
    with pytest.raises(ValueError, match="delta_star_max"):
        solve_normal(ode, 1e-7)


def _graded_loop(length, h, d0, growth=1.05):
    """The obvious construction of the graded distances, point by point."""
    out, step = [0.0], min(d0, h)
    while out[-1] < length:
        out.append(out[-1] + step)
        step = min(step * growth, h)
    d = np.array(out)
    d[-1] = length
    return d


def test_graded_distances_are_those_of_the_point_by_point_loop_to_the_last_bit():
    from deltagas.theory.normal import _graded

    rng = np.random.default_rng(7)
    cases = [(12.0, 0.01, 1e-5, 1.05), (0.0, 0.01, 1e-3, 1.05), (-1.0, 0.1, 0.1, 1.05), (1e-4, 0.01, 1e-3, 1.05),
             (0.5, 0.01, 0.02, 1.05), (3.0, 0.05, 0.05, 1.2)]
    for _ in range(2000):
        h = float(10 ** rng.uniform(-3, 0))
        cases.append((float(rng.uniform(0, 20)), h, float(h * 10 ** rng.uniform(-4, 0.3)),
                      float(rng.choice([1.001, 1.05, 1.2]))))
    for length, h, d0, g in cases:
        ref, got = _graded_loop(length, h, d0, g), _graded(length, h, d0, g)
        assert got.shape == ref.shape and np.array_equal(got, ref), (length, h, d0, g)
