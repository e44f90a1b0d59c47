import numpy as np
import pytest

from deltagas import DeltaModel, collide, energy_change, precollision
from deltagas.model import solid_angle

from naive import collide_pair


def _pairs(dim, n=500, seed=1):
    rng = np.random.default_rng(seed)
    v1, v2 = rng.normal(size=(2, n, dim))
    s = rng.normal(size=(n, dim))
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    # orient sigma_hat so that the pair approaches, g . s < 0 (the seed's convention)
    g = v1 - v2
    s *= -np.sign(np.sum(g * s, axis=1, keepdims=True))
    return v1, v2, s


@pytest.mark.parametrize("alpha,delta", [(1.0, 0.0), (0.7, 0.0), (0.8, 0.3), (0.3, 1.5)])
def test_collision_rule_invariants(dim, alpha, delta):
    v1, v2, s = _pairs(dim)
    a, b = collide(v1, v2, s, alpha, delta)
    # momentum conserved to round-off
    assert np.max(np.abs(a + b - v1 - v2)) < 1e-13
    # outgoing normal relative speed alpha |g_n| + 2 Delta
    gn = np.sum((v1 - v2) * s, axis=1)
    gnp = np.sum((a - b) * s, axis=1)
    np.testing.assert_allclose(gnp, alpha * np.abs(gn) + 2 * delta, rtol=0, atol=1e-12)
    # tangential relative velocity unchanged
    t = (v1 - v2) - gn[:, None] * s
    tp = (a - b) - gnp[:, None] * s
    np.testing.assert_allclose(tp, t, atol=1e-12)
    # energy change (2.9)
    de = 0.5 * np.sum(a**2 + b**2 - v1**2 - v2**2, axis=1)
    np.testing.assert_allclose(energy_change(v1, v2, s, alpha, delta), de, rtol=1e-12, atol=1e-12)
    # inverse rule (2.3)-(2.4) restores the pre-collisional velocities
    r1, r2 = precollision(a, b, s, alpha, delta)
    np.testing.assert_allclose(r1, v1, atol=1e-12)
    np.testing.assert_allclose(r2, v2, atol=1e-12)


def test_vectorised_rule_matches_pairwise_reference(dim):
    v1, v2, s = _pairs(dim, n=50, seed=7)
    a, b = collide(v1, v2, s, 0.85, 0.2)
    for i in range(50):
        ra, rb = collide_pair(v1[i], v2[i], s[i], 0.85, 0.2)
        np.testing.assert_allclose(a[i], ra, atol=1e-14)
        np.testing.assert_allclose(b[i], rb, atol=1e-14)


def test_elastic_collision_conserves_energy(dim):
    v1, v2, s = _pairs(dim)
    a, b = collide(v1, v2, s, 1.0, 0.0)
    np.testing.assert_allclose(np.sum(a**2 + b**2, axis=1), np.sum(v1**2 + v2**2, axis=1), rtol=1e-13)


def test_delta_model_parameters_and_reduced_units():
    m = DeltaModel(alpha=0.9, delta=0.5, dim=3, sigma=2.0, mass=3.0)
    T = 1.7
    assert m.v0(T) == pytest.approx(np.sqrt(2 * T / 3.0))
    assert m.delta_star(T) == pytest.approx(0.5 / np.sqrt(2 * T / 3.0))
    assert m.temperature(m.delta_star(T)) == pytest.approx(T)
    assert m.as_dict()["dim"] == 3
    assert solid_angle(2) == pytest.approx(2 * np.pi)
    assert solid_angle(3) == pytest.approx(4 * np.pi)


@pytest.mark.parametrize(
    "kw,name",
    [({"alpha": 0.0}, "alpha"), ({"alpha": 1.2}, "alpha"), ({"alpha": float("nan")}, "alpha"),
     ({"alpha": 0.9, "delta": -1.0}, "delta"), ({"alpha": 0.9, "dim": 1}, "dim"),
     ({"alpha": 0.9, "dim": 2.5}, "dim"), ({"alpha": 0.9, "sigma": 0.0}, "sigma"),
     ({"alpha": 0.9, "mass": -2.0}, "mass"), ({"alpha": "0.9"}, "alpha")],
)
def test_bad_parameters_name_the_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        DeltaModel(**kw)


def test_collide_rejects_non_unit_normals_and_shape_mismatch():
    with pytest.raises(ValueError, match="unit"):
        collide(np.zeros((2, 2)), np.ones((2, 2)), np.ones((2, 2)), 0.9, 0.1)
    with pytest.raises(ValueError, match="shape"):
        collide(np.zeros((2, 3)), np.ones((2, 2)), np.eye(2), 0.9, 0.1)
    with pytest.raises(ValueError, match="alpha"):
        collide(np.zeros(2), np.ones(2), np.array([1.0, 0.0]), 1.5, 0.1)
