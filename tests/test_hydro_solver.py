import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from deltagas import DeltaModel
from deltagas.checkpoint import CheckpointError
from deltagas.hydro import Closure, ClosureRangeError, HydroSolver, PositivityError, StabilityError, load_config


def cfg1d(kind="shear", N=32, L=32.0, alpha=0.9, dim=2, t_end=20.0, amplitude=1e-4, **extra):
    c = {"model": {"alpha": alpha, "dim": dim}, "domain": {"cells": [N], "length": [L]},
         "initial": {"waves": [{"kind": kind, "mode": [1], "amplitude": amplitude}]},
         "time": {"t_end": t_end, "output_every": t_end}}
    for sec, v in extra.items():
        c.setdefault(sec, {}).update(v)
    return c


def rate_error(cfg, mode):
    r = HydroSolver(cfg).run()
    m = r.summary["probes"][0]["modes"][mode]
    return m["rel_err_rate"], m["rel_err_frequency"], r


def test_shear_wave_decays_at_the_linear_rate_with_second_order_convergence():
    errs = [rate_error(cfg1d("shear", N), "shear")[0] for N in (8, 16, 32)]
    orders = np.log2(np.abs(np.array(errs[:-1]) / np.array(errs[1:])))
    assert np.all(np.abs(orders - 2.0) < 0.1), (errs, orders)
    # the error is the one of the discrete Laplacian: k^2 -> k^2 (1 - (k h)^2/12) (HLLC adds nothing)
    kh = 2 * math.pi / 32
    assert errs[-1] == pytest.approx(kh**2 / 12, rel=0.05)


def test_heat_and_sound_modes_decay_at_the_linear_rates(dim):
    heat = [rate_error(cfg1d("heat", N, alpha=0.8, dim=dim), "heat")[0] for N in (32, 64)]
    assert abs(heat[1]) < 5e-4 and 1.5 < math.log2(abs(heat[0] / heat[1])) < 2.5
    snd = [rate_error(cfg1d("sound+", N, alpha=0.8, dim=dim), "sound+") for N in (16, 32)]
    (r16, f16, _), (r32, f32, _) = snd
    # the sound rate converges at third order (the upwind dissipation of the interface flux, O(h^3), leads)
    assert abs(r32) < 1.5e-2 and math.log2(abs(r16 / r32)) > 2.5
    assert abs(f32) < 5e-3 and abs(f32) < abs(f16)


def test_oblique_wave_in_two_dimensions():
    cfg = {"model": {"alpha": 0.9, "dim": 3}, "domain": {"cells": [24, 24], "length": [32.0, 32.0]},
           "initial": {"waves": [{"kind": "shear", "mode": [1, 1], "amplitude": 1e-4}]},
           "time": {"t_end": 15.0, "output_every": 15.0}}
    err, _, r = rate_error(cfg, "shear")
    assert abs(err) < 0.06
    c = r.summary["conservation"]
    assert c["mass_rel_change"] < 1e-13 and c["momentum_x_change"] < 1e-15 and c["momentum_y_change"] < 1e-15


def test_mass_and_momentum_are_conserved_to_round_off_and_energy_in_the_elastic_gas():
    base = {"domain": {"cells": [20, 16], "length": [40.0, 32.0]},
            "initial": {"noise": 0.25, "seed": 7, "noise_modes": 2}, "time": {"t_end": 30.0, "output_every": 30.0}}
    s = HydroSolver(dict(base, model={"alpha": 0.8, "dim": 2}))
    r = s.run()
    S = r.series
    mass0 = S[0, 1]
    assert r.steps > 40
    # per-step round-off accumulates like a random walk: bound by 20 eps sqrt(cells * stages * steps)
    bound = 20 * np.finfo(float).eps * math.sqrt(20 * 16 * 3 * r.steps)
    assert np.max(np.abs(S[:, 1] / mass0 - 1)) < bound
    assert np.max(np.abs(S[:, 2] - S[0, 2])) / mass0 < bound and np.max(np.abs(S[:, 3] - S[0, 3])) / mass0 < bound
    assert abs(S[-1, 4] / S[0, 4] - 1) > 1e-6  # granular: the energy is not conserved ...
    el = HydroSolver(dict(base, model={"alpha": 1.0, "delta": 0.0, "dim": 2}, state={"temperature": 1.0})).run()
    E = el.series[:, 4]
    assert np.max(np.abs(E / E[0] - 1)) < bound  # ... but it is in the elastic gas
    assert el.summary["extremes"]["n_max"] > 1.1  # a genuinely nonlinear flow


def test_homogeneous_relaxation_follows_the_cooling_law(dim):
    # a uniform gas at T0 = 1.4 T_st relaxes by dT/dt = -zeta^(0)(T) T (2.19)
    alpha = 0.8
    cl = Closure(DeltaModel(alpha, 1.0, dim))
    T0 = 1.4 * cl.steady_temperature
    errs = []
    for dt in (1.0, 0.5):
        cfg = {"model": {"alpha": alpha, "dim": dim}, "state": {"temperature": T0},
               "domain": {"cells": [4], "length": [8.0]}, "time": {"t_end": 12.0, "output_every": 4.0, "dt": dt}}
        s = HydroSolver(cfg)
        r = s.run()
        tau = s.units.time
        sol = solve_ivp(lambda t, T: -float(cl(1.0, T[0]).zeta0) * T, (0, 12.0 * tau), [T0],
                        t_eval=r.series[:, 0] * tau, rtol=1e-12, atol=1e-12)
        T_num = r.series[:, 7] * T0
        errs.append(np.max(np.abs(T_num / sol.y[0] - 1)))
        assert T_num[-1] < 0.9 * T0  # it did relax
    # SSP-RK3: third order in the time step
    assert errs[1] < 5e-5 and 2.6 < math.log2(errs[0] / errs[1]) < 3.4, errs


def test_checkpoint_resume_is_bit_identical(tmp_path):
    cfg = cfg1d("density", 32, t_end=30.0, amplitude=0.05, alpha=0.8)
    cfg["time"]["output_every"] = 10.0
    cfg["output"] = {"checkpoint_every": 7}
    a = HydroSolver(cfg).run(tmp_path / "a")
    b1 = HydroSolver(cfg).run(tmp_path / "b", max_steps=25)
    assert not b1.completed and b1.steps == 25
    b = HydroSolver(cfg).run(tmp_path / "b", resume=True)
    assert b.completed and b.steps == a.steps and b.t == a.t
    for j in range(4):
        fa, fb = np.load(tmp_path / "a" / f"fields_{j:05d}.npz"), np.load(tmp_path / "b" / f"fields_{j:05d}.npz")
        for key in ("n", "ux", "uy", "T"):
            assert np.array_equal(fa[key], fb[key]), (j, key)
    assert (tmp_path / "a" / "series.csv").read_bytes() == (tmp_path / "b" / "series.csv").read_bytes()
    # another physics parameter: refused, naming it
    other = json.loads(json.dumps(cfg))
    other["model"]["alpha"] = 0.81
    with pytest.raises(CheckpointError, match="model"):
        HydroSolver(other).run(tmp_path / "b", resume=True)
    with pytest.raises(CheckpointError, match="does not exist"):
        HydroSolver(cfg).run(tmp_path / "c", resume=True)
    with pytest.raises(ValueError, match="already holds a run"):  # a finished run is not overwritten
        HydroSolver(cfg).run(tmp_path / "a")


def test_output_files_carry_parameters_and_version(tmp_path):
    r = HydroSolver(cfg1d("shear", 16, t_end=10.0)).run(tmp_path)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["checkpoint.npz", "fields_00000.npz", "fields_00001.npz", "run.json", "series.csv",
                     "summary.json"]  # no temporary files left behind
    f = np.load(tmp_path / "fields_00001.npz")
    meta = json.loads(str(f["meta"]))
    assert meta["version"] and meta["parameters"]["model"]["alpha"] == 0.9 and float(f["t"]) == 10.0
    assert f["T"].mean() == pytest.approx(r.units.temperature, rel=1e-6)
    summ = json.loads((tmp_path / "summary.json").read_text())
    assert summ["version"] and summ["parameters"]["domain"]["cells"] == [16]
    assert abs(summ["probes"][0]["modes"]["shear"]["rel_err_rate"]) < 0.02
    head = (tmp_path / "series.csv").read_text().splitlines()[0].split(",")
    assert head[:3] == ["t", "mass", "momentum_x"] and "k1_uperp_re" in head


@pytest.mark.parametrize(
    "patch,name",
    [
        ({"state": {"density": -1.0}}, "state.density"),
        ({"state": {"temperature": 0.0}}, "state.temperature"),
        ({"state": {"temperature": -3.0}}, "state.temperature"),
        ({"model": {"alpah": 0.9}}, "model.alpah"),
        ({"modle": {"alpha": 0.9}}, "modle"),
        ({"model": {"alpha": 1.5}}, "model.alpha"),
        ({"model": {"dim": 4}}, "model.dim"),
        ({"domain": {"cells": [2]}}, "domain.cells"),
        ({"domain": {"length": [32.0, 32.0]}}, "domain.length"),
        ({"time": {"t_end": -1.0}}, "time.t_end"),
        ({"time": {"cfl": 1.5}}, "time.cfl"),
        ({"time": {"dt": "small"}}, "time.dt"),
        ({"numerics": {"limiter": "superbee"}}, "numerics.limiter"),
        ({"initial": {"waves": [{"kind": "shear", "mode": [0], "amplitude": 1e-3}]}}, "initial.waves[0].mode"),
        ({"initial": {"waves": [{"kind": "shaer", "mode": [1], "amplitude": 1e-3}]}}, "initial.waves[0].kind"),
        ({"initial": {"waves": [{"kind": "shear", "mode": [1], "amp": 1e-3}]}}, "initial.waves[0].amp"),
        ({"initial": {"waves": [{"kind": "density", "mode": [1], "amplitude": 1.5}]}}, "initial.waves"),
        ({"initial": {"waves": [{"kind": "temperature", "mode": [1], "amplitude": 1.2}]}}, "initial.waves"),
        ({"model": {"alpha": 1.0}}, "state.temperature"),
    ],
)
def test_bad_configurations_name_the_parameter(patch, name):
    cfg = cfg1d("shear", 16)
    for sec, v in patch.items():
        if isinstance(cfg.get(sec), dict):
            cfg[sec] = {**cfg[sec], **v}
        else:
            cfg[sec] = v
    with pytest.raises(ValueError) as exc:
        HydroSolver(cfg)
    assert name in str(exc.value) and len(str(exc.value).splitlines()) == 1


def test_missing_required_keys():
    with pytest.raises(ValueError, match="domain.cells"):
        load_config({"model": {"alpha": 0.9}, "domain": {"length": [1.0]}, "time": {"t_end": 1.0}})
    with pytest.raises(ValueError, match="model.alpha"):
        load_config({"domain": {"cells": [8], "length": [1.0]}, "time": {"t_end": 1.0}})
    with pytest.raises(ValueError, match="not valid TOML"):
        load_config("[model\nalpha = 0.9\n")


def test_time_step_beyond_the_stability_limit_is_refused():
    s = HydroSolver(cfg1d("shear", 32))
    _, prim = s.rhs(s.U, 0.0)
    lim, parts = s.stability_limit(prim)
    assert lim == pytest.approx(1 / sum(1 / v for v in parts.values()))
    with pytest.raises(StabilityError, match="time.dt"):
        HydroSolver(cfg1d("shear", 32, time={"dt": 1.01 * lim})).run()
    # at the limit itself the scheme is stable and accurate
    err, _, r = rate_error(cfg1d("shear", 32, time={"dt": 0.99 * lim}), "shear")
    assert abs(err) < 5e-3 and r.steps == math.ceil(20.0 / (0.99 * lim))
    # and the limit is not loose by much: well beyond it the scheme does blow up (caught, never NaN)
    s = HydroSolver(cfg1d("sound+", 32, amplitude=1e-3))
    s.fixed_dt = 3.0 * lim
    s.stability_limit = lambda prim: (math.inf, parts)  # disable the check to see what it protects against
    with pytest.raises(PositivityError):
        s.run()


def test_positivity_guard_names_the_field_and_never_returns_nan():
    s = HydroSolver(cfg1d("shear", 16))
    U = s.U.copy()
    s.U[0, 5] = -0.1
    with pytest.raises(PositivityError, match="density"):
        s.advance(1.0)
    s.U = U.copy()
    s.U[3, 3] = np.nan
    with pytest.raises(PositivityError, match="temperature .*non-finite"):
        s.advance(1.0)
    # a violent nonlinear flow (Mach ~ 5 streams) stays positive thanks to the first-order fallback
    cfg = cfg1d("velocity", 32, L=64.0, alpha=1.0, t_end=20.0, amplitude=6.0)
    cfg["model"]["delta"] = 0.0
    cfg["state"] = {"temperature": 1.0}
    r = HydroSolver(cfg).run()
    assert r.summary["extremes"]["n_min"] > 0 and r.summary["extremes"]["T_min"] > 0
    assert all(np.all(np.isfinite(v)) for v in r.fields.values())


def test_cold_regions_outside_the_identified_range():
    cfg = cfg1d("temperature", 32, t_end=5.0, amplitude=0.6)
    with pytest.raises(ClosureRangeError, match="temperature"):
        HydroSolver(cfg)
    cfg["numerics"] = {"out_of_range": "warn"}
    with pytest.warns(RuntimeWarning, match="identified"):
        r = HydroSolver(cfg).run()
    assert r.summary["closure"]["out_of_range_points"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["shear", "heat", "sound+"])
def test_fine_grid_convergence_orders(dim, mode):
    errs = [rate_error(cfg1d(mode, N, alpha=0.9, dim=dim, amplitude=1e-5), mode) for N in (64, 128, 256)]
    rates = np.array([e[0] for e in errs])
    orders = np.log2(np.abs(rates[:-1] / rates[1:]))
    assert np.all(np.abs(rates) < 2e-3)
    if mode == "sound+":  # O(h^3) upwind dissipation + O(h^2) viscous discretisation: between 2 and 3
        assert np.all((orders > 1.9) & (orders < 3.1)), orders
        f = np.array([e[1] for e in errs])
        assert np.all(np.abs(np.log2(np.abs(f[:-1] / f[1:])) - 2) < 0.15)
    else:
        assert np.all(np.abs(orders - 2) < 0.15), orders


@pytest.mark.slow
def test_two_dimensional_convergence():
    errs = []
    for N in (16, 32, 64):
        cfg = {"model": {"alpha": 0.9, "dim": 2}, "domain": {"cells": [N, N], "length": [32.0, 32.0]},
               "initial": {"waves": [{"kind": "heat", "mode": [1, 1], "amplitude": 1e-5}]},
               "time": {"t_end": 15.0, "output_every": 15.0}}
        errs.append(rate_error(cfg, "heat")[0])
    orders = np.log2(np.abs(np.array(errs[:-1]) / np.array(errs[1:])))
    assert np.all(np.abs(orders - 2) < 0.2) and abs(errs[-1]) < 1e-3
