"""Homogeneous DSMC: steady state against the theory, homogeneous cooling (Haff, a2), homogeneous
hydrodynamics, the cooling rate from the collisions, checkpoints and bit-identical resume, bad input."""

import json

import numpy as np
import pytest

from deltagas import a2_hcs, normal_solutions, steady_state, zeta0_bar
from deltagas.checkpoint import CheckpointError
from deltagas.dsmc import cooling, relax, simulate, steady


@pytest.mark.parametrize(
    "kw,name",
    [({"alpha": 0.0}, "alpha"), ({"alpha": 1.2}, "alpha"), ({"alpha": 0.9, "delta": -1.0}, "delta"),
     ({"alpha": 0.9, "dim": 4}, "dim"), ({"alpha": 0.9, "n": 10}, "n"), ({"alpha": 0.9, "dtau": 5.0}, "dtau"),
     ({"alpha": 0.9, "replicas": 0}, "replicas"), ({"alpha": 0.9, "seed": -1}, "seed"),
     ({"alpha": 0.9, "t_max": 0.0}, "t_max"), ({"alpha": 0.9, "initial": "gauss"}, "initial"),
     ({"alpha": 0.9, "n": 10**9}, "n")],
)
def test_bad_input_is_a_value_error_naming_the_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        simulate(**kw)


def test_steady_needs_a_steady_state():
    with pytest.raises(ValueError, match="no steady state"):
        steady(1.0, delta=1.0)
    with pytest.raises(ValueError, match="no steady state"):
        steady(0.9, delta=0.0)


def test_steady_state_against_the_theory(dim):
    """Delta*_st within 1 % of the first-Sonine theory (4.1); the steady state is stationary (the cooling rate
    measured from the collisions (2.9) vanishes within error); <g^2> at collisions equals its exact value
    2 d T/m (the Delta*-linear term of (ap1.13) carries no a2)."""
    res = steady(0.7, dim=dim, n=20_000, replicas=2, seed=3, t_run=300)
    th = steady_state(0.7, dim)
    assert abs(res.delta_star.mean / th.delta_star - 1) < 0.01
    assert res.delta_star.err < 2e-3 * th.delta_star
    assert abs(res.zeta_bar.mean) < 4 * res.zeta_bar.err
    assert abs(res.g2.mean - 1) < 4 * res.g2.err + 2e-4
    # a2 is negative and of the theory's size; the collision frequency follows it as 1 - a2/16
    assert -2 * abs(th.a2) < res.a2.mean < 0
    assert abs(res.nu_ratio.mean - (1 - res.a2.mean / 16)) < 5 * res.nu_ratio.err + 5e-4
    assert res.T.mean == pytest.approx(th.temperature(1.0), rel=0.03)
    d = json.loads(res.to_json())
    for key in ("delta_star", "a2", "T"):
        assert set(d[key]) >= {"mean", "err"}
    assert d["parameters"]["seed"] == 3 and d["version"] and d["collisions"] > 0 and d["wall_s"] > 0


def test_elastic_gas_is_its_own_steady_state():
    res = steady(1.0, delta=0.0, n=10_000, replicas=2, seed=1, t_run=100, t_equil=10)
    assert res.energy_drift < 1e-12
    assert abs(res.a2.mean) < 4 * res.a2.err + 1e-3
    assert abs(res.nu_ratio.mean - 1) < 4 * res.nu_ratio.err + 3e-4


def test_homogeneous_cooling_state_haff_law_and_a2():
    """Delta = 0: T^(-1/2) grows linearly in t (Haff) with the rate the collisions measure; a2 settles near
    the first-Sonine HCS value (DSMC: about 7 % larger in magnitude at alpha = 0.9)."""
    res = cooling(0.9, n=50_000, replicas=2, seed=2, t_max=45, transient=15)
    assert res.temperature_decrease < 0.05
    assert res.zeta_bar_haff.mean == pytest.approx(res.zeta_bar.mean, rel=0.01)
    assert res.haff_max_residual < 0.02
    assert abs(res.a2.mean - a2_hcs(0.9)) < 0.005
    assert res.zeta_bar.mean == pytest.approx(res.zeta_bar_sonine, rel=0.01)


def test_cooling_rate_from_collisions_equals_minus_dlnT_dt_and_the_theory():
    traj = simulate(0.8, delta=1.0, n=20_000, replicas=2, seed=5, temperature=30 * 21.16, t_max=20, dtau=0.1)
    zc = traj.zeta_bar_collisions()
    zl = traj.zeta_bar_dlnT()
    assert np.all(zc > 0)  # hot start: the gas cools
    np.testing.assert_allclose(zc, zl, rtol=5e-3)  # the same energy, two book-keepings (O(dt^2) apart)
    zt = traj.zeta_bar_theory()
    zt_mid = 0.5 * (zt[:, 1:] + zt[:, :-1])
    late = slice(50, None)  # after the a2 transient the first-Sonine rate with the measured a2 is within 2 %
    assert abs(zc[:, late].mean() / zt_mid[:, late].mean() - 1) < 0.02
    # (per step the measurement is noisy: about 1000 collisions a step)
    assert np.std(zc[:, late] / zt_mid[:, late]) < 0.1


def test_relaxation_follows_the_normal_solution_after_a_transient():
    res = relax(0.8, 10.0, n=50_000, replicas=2, seed=1, t_max=40, transient=10)
    keep = res.s >= 10
    assert np.all(np.diff(res.T_ratio) < 0.01)  # cooling towards T_st
    assert res.T_ratio[-1] < 0.5 * res.T_ratio[0]
    # a2 follows the normal solution to within the first-Sonine error (DSMC a2 ~ 15 % larger in magnitude)
    assert np.max(np.abs(res.a2[keep] - res.a2_normal[keep])) < 0.015
    assert res.zeta_identity_max < 2e-3
    sols = normal_solutions(0.8)
    assert res.a2_normal[0] == pytest.approx(float(sols.a2(res.delta_star[0])))
    header, rows = res.csv_rows()
    assert len(rows) == len(res.s) and "a2_normal" in header


def test_zeta_theory_uses_the_seed_formula():
    traj = simulate(0.9, delta=1.0, n=2000, replicas=1, seed=1, temperature=50.0, t_max=2)
    np.testing.assert_allclose(traj.zeta_bar_theory()[0, 0], zeta0_bar(0.9, traj.delta_star[0, 0], traj.a2[0, 0]))


# ------------------------------------------------------------------------------ checkpoints
def _run(tmp_path=None, **kw):
    base = dict(alpha=0.75, delta=1.0, n=3000, replicas=2, seed=4, temperature=5.0, t_max=12, dtau=0.2,
                chunk_steps=7)
    base.update(kw)
    return simulate(**base)


def test_interrupted_and_resumed_run_is_bit_identical(tmp_path):
    ref = _run()
    ck = tmp_path / "run.npz"
    part = _run(checkpoint=ck, max_chunks=3)
    assert not part.complete and part.steps == 21
    done = _run(checkpoint=ck, resume=True)
    assert done.complete
    for name in ("temperature", "a2", "a3", "t", "n_coll", "sum_gn", "sum_gn2", "momentum"):
        np.testing.assert_array_equal(getattr(done, name), getattr(ref, name))
    np.testing.assert_array_equal(done._final_velocities, ref._final_velocities)
    # an interrupt (Ctrl-C) raised after a chunk: the checkpoint holds a consistent state
    ck2 = tmp_path / "run2.npz"

    def interrupt(step, n_steps):
        if step >= 35:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(checkpoint=ck2, callback=interrupt)
    done2 = _run(checkpoint=ck2, resume=True, chunk_steps=11)  # another chunking: same result
    np.testing.assert_array_equal(done2.temperature, ref.temperature)
    np.testing.assert_array_equal(done2._final_velocities, ref._final_velocities)


def test_resume_refuses_other_parameters_and_corrupt_checkpoints(tmp_path):
    ck = tmp_path / "run.npz"
    _run(checkpoint=ck, max_chunks=1)
    with pytest.raises(CheckpointError, match="alpha"):
        _run(checkpoint=ck, resume=True, alpha=0.7)
    with pytest.raises(CheckpointError, match="seed"):
        _run(checkpoint=ck, resume=True, seed=5)
    raw = bytearray(ck.read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    (tmp_path / "bad.npz").write_bytes(bytes(raw))
    with pytest.raises(ValueError, match="corrupt|truncated|checksum"):
        _run(checkpoint=tmp_path / "bad.npz", resume=True)
    with pytest.raises(ValueError, match="does not exist"):
        _run(checkpoint=tmp_path / "missing.npz", resume=True)
    with pytest.raises(ValueError, match="checkpoint"):
        _run(resume=True)
