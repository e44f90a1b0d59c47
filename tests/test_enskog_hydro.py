"""A dense layer in the hydrodynamics: the Enskog theory through the closure, the linear modes and the solver."""

import math

import numpy as np
import pytest
from test_hydro_solver import cfg1d, rate_error

from deltagas import DeltaModel
from deltagas.hydro import Closure, HydroSolver, linear_modes, load_config, reference_state
from deltagas.hydro.modes import full_matrix, longitudinal_matrix
from deltagas.theory import Enskog, gas, steady_state


def test_dense_reference_state_carries_the_equation_of_state_and_the_bulk_viscosity(dim):
    th = Enskog(0.25)
    ref = reference_state(0.8, dim, theory=th)
    st = steady_state(0.8, dim, "normal", theory=th)
    assert ref.z == pytest.approx(st.z, rel=1e-12) and ref.eta_bulk == pytest.approx(st.eta_bulk, rel=1e-7)
    assert ref.p_n > ref.z > ref.p_T > 1.0 and ref.phi == 0.25
    assert ref.b == pytest.approx(2 * st.z / dim + ref.zeta1, rel=1e-12)
    assert ref.z_n == pytest.approx(0.0, abs=1e-12)  # the steady state is homogeneous in n too
    dil = reference_state(0.8, dim)
    assert (dil.z, dil.p_n, dil.p_T, dil.eta_bulk, dil.nu_b) == (1.0, 1.0, 1.0, 0.0, 0.0)


def test_full_and_longitudinal_matrices_agree_for_a_dense_gas(dim):
    ref = reference_state(0.7, dim, theory=Enskog(0.3))
    for k in (0.01, 0.3):
        w_full = np.linalg.eigvals(full_matrix([k], ref))
        w_long = np.linalg.eigvals(longitudinal_matrix(k, ref))
        expect = np.concatenate([w_long, [-ref.nu_s * k * k] * (dim - 1)])
        for w in w_full:
            assert np.min(np.abs(expect - w)) < 1e-10 * abs(w)
        for w in expect:
            assert np.min(np.abs(w_full - w)) < 1e-10 * abs(w)


def test_small_k_asymptotics_of_the_dense_modes(dim):
    ref = reference_state(0.8, dim, theory=Enskog(0.2))
    sk = ref.small_k()
    k = 1e-3
    lm = linear_modes(None, dim, np.geomspace(1e-5, k, 20), reference=ref)
    s = lm.eigenvalues["sound+"][-1]
    assert s.imag / k == pytest.approx(sk["sound_speed"], rel=1e-5)
    assert -s.real / k**2 == pytest.approx(sk["sound_damping"], rel=1e-3)
    h = lm.eigenvalues["heat"][-1]
    assert (-h.real - sk["heat_gap"]) / k**2 == pytest.approx(sk["heat_k2"], rel=1e-3)


@pytest.mark.parametrize("phi", [0.1, 0.3])
def test_elastic_dense_sound_speed_is_the_hard_sphere_one(dim, phi):
    # c^2 = (T/m) [d(nZ)/dn + (2/d) Z^2] for elastic hard disks/spheres (no potential energy)
    ref = reference_state(1.0, dim, theory=Enskog(phi))
    z = float(gas.z_eos(phi, dim))
    h = 1e-6
    dnz = ((phi + h) * float(gas.z_eos(phi + h, dim)) - (phi - h) * float(gas.z_eos(phi - h, dim))) / (2 * h)
    assert ref.p_n == pytest.approx(dnz, rel=1e-8) and ref.p_T == pytest.approx(z, rel=1e-14)
    assert ref.c_adiabatic**2 == pytest.approx(0.5 * (dnz + 2 / dim * z * z), rel=1e-8)  # in v0 = (2T/m)^(1/2)


def test_dense_closure_evaluates_at_the_local_density():
    m = DeltaModel(0.9, delta=1.0, dim=2)
    cl = Closure(m, theory=Enskog(0.2))
    T = cl.steady_temperature
    n = np.array([0.1, 0.2, 0.3]) / gas.particle_volume(2)  # phi = 0.1, 0.2, 0.3
    v = cl(n, T)
    for i, phi in enumerate((0.1, 0.2, 0.3)):
        w = Closure(m, theory=Enskog(phi))(n[i], T)
        assert v.eta[i] == pytest.approx(float(w.eta), rel=1e-13)
        assert v.eta_bulk[i] == pytest.approx(float(w.eta_bulk), rel=1e-13)
        assert v.pressure[i] == pytest.approx(n[i] * T * float(steady_state(0.9, 2, "normal", theory=Enskog(phi)).z), rel=1e-9)
    dil = Closure(m)(n, T)  # the dilute closure: eta does not depend on n, p = nT
    assert np.all(dil.eta == dil.eta[0]) and np.all(dil.pressure == n * T) and np.all(dil.eta_bulk == 0.0)


def _dense(kind, N=32, L=32.0, alpha=0.8, dim=2, phi=0.2, **kw):
    return cfg1d(kind, N, L, alpha, dim, model={"theory": "enskog", "phi": phi}, **kw)


def test_dense_layer_config():
    cfg = load_config(_dense("shear"))
    assert cfg["state"]["density"] == pytest.approx(0.2 / gas.particle_volume(2), rel=1e-15)
    with pytest.raises(ValueError, match="model.phi"):
        load_config(cfg1d("shear", model={"phi": 0.2}))
    with pytest.raises(ValueError, match="state.density"):
        load_config(_dense("shear", state={"density": 1.0}))
    with pytest.raises(ValueError, match="model.phi"):
        load_config(_dense("shear", phi=1.2))
    s = HydroSolver(_dense("shear"))
    assert s.theory == Enskog(0.2) and s.closure.is_dense and s.reference.phi == 0.2


@pytest.mark.parametrize("kind,dim", [("shear", 2), ("sound+", 2), ("heat", 2), ("sound+", 3)])
def test_dense_waves_follow_the_dense_linear_modes(kind, dim):
    # the nonlinear solver with the dense equation of state, bulk viscosity and local coefficients
    # against the linear modes of the same theory; the dilute modes would be far off
    err_r, err_f, r = rate_error(_dense(kind, 32, dim=dim, t_end=20.0), kind)
    assert abs(err_r) < 2e-2, err_r
    if err_f is not None:
        assert abs(err_f) < 5e-3, err_f
    dil = reference_state(0.8, dim)
    dense = HydroSolver(_dense(kind, 32, dim=dim)).reference
    k = 2 * math.pi / 32
    lam = {n: linear_modes(None, dim, [k], reference=ref).eigenvalues[kind][0] for n, ref in
           (("dil", dil), ("dense", dense))}
    assert abs(lam["dense"] - lam["dil"]) > 0.1 * abs(lam["dense"])
