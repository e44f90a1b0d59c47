"""kappa_bar and mu_bar from the slab DSMC: the inversion through the linearised matrix and the regressions on
synthetic data, the k = 0 gap, short runs of both methods in d = 2 and 3, the extrapolation, the command line,
and the converged Boltzmann values of the elastic gas."""

import dataclasses
import json
import math

import numpy as np
import pytest

from deltagas import config
from deltagas.dsmc import heat as C
from deltagas.hydro.modes import longitudinal_matrix, reference_state
from deltagas.stats import MeanErr


def test_mode_fit_inverts_the_linearised_matrix(dim):
    """Series made by exp(L t) from a known L (other D, M, nu_l, b than the theory's) give those back."""
    ref = reference_state(0.8, dim)
    k = 0.6
    true = dataclasses.replace(ref, D=0.8 * ref.D, M=-0.02, nu_l=1.3 * ref.nu_l, b=1.1 * ref.b)
    A = longitudinal_matrix(k, true)
    t = np.linspace(0, 12, 40)
    data = [C._propagate(A, t, c0) for c0 in (np.array([0, 0, 0.1]), np.array([0.1, 0.01j, 0]))]
    guess = [-(ref.D * k * k + ref.z_T), -ref.M * k * k, -ref.nu_l * k * k, ref.b]
    p, rms = C.fit_modes(ref, k, t, data, np.ones(3), guess)
    want = [-(true.D * k * k + true.z_T), -true.M * k * k, -true.nu_l * k * k, true.b]
    np.testing.assert_allclose(p, want, rtol=1e-7, atol=1e-9)
    assert rms < 1e-8


def test_flux_regression_and_the_jackknife_combination():
    rng = np.random.default_rng(1)
    T = rng.normal(size=50) + 1j * rng.normal(size=50)
    n = rng.normal(size=50) + 1j * rng.normal(size=50)
    u = rng.normal(size=50) + 1j * rng.normal(size=50)
    y = 0.83 * T - 0.05 * n + 0.3 * (1j * 0.5 * u)
    np.testing.assert_allclose(C._regress(y, [T, n, 1j * 0.5 * u]), [0.83, -0.05, 0.3], atol=1e-12)
    # two perfectly correlated estimates with different noise: the combination is the less noisy one
    a_loo = 1.0 + 0.2 * rng.normal(size=20)
    b_loo = 1.0 + 0.5 * (a_loo - 1.0) + 0.01 * rng.normal(size=20)
    c = C._combine(1.0, a_loo, 1.0, b_loo)
    b_err = math.sqrt(19 / 20 * np.sum((b_loo - b_loo.mean()) ** 2))
    assert c.err <= b_err * 1.0001


def test_transient_regression_recovers_a_heat_flux_that_relaxes_from_zero(dim):
    """Fields from exp(L t) (the theory's heat and sound modes, a temperature and a density wave); the heat
    flux is the constitutive one plus the kinetic transient that makes it vanish at the local-equilibrium
    start, decaying at the first-Sonine nu_kappa.  Method (b) with the transient gives the coefficients and
    the rate back from t = 2 tau on; the plain regression from the same start is biased low (by ~ the
    transient's weight in the window), and from 10 tau it is within 1 %."""
    from deltagas import nu_kappa_bar, steady_state
    from deltagas.dsmc.observables import frequency_constant

    ref = reference_state(0.8, dim)
    st = steady_state(0.8, dim)
    k = 0.57
    A = longitudinal_matrix(k, ref)
    fc = frequency_constant(dim)
    rate = nu_kappa_bar(0.8, st.delta_star, st.a2, dim=dim) / fc  # 1/tau
    t = np.arange(1.0, 31.0)  # mean free times
    kappa, mu, beta = 0.9, -0.08, 0.35
    ys, regs = [], []
    for c0 in (np.array([0, 0, 0.1]), np.array([0.1, 0, 0])):
        c = C._propagate(A, t / fc, c0)  # reduced times
        x = [c[:, 2], c[:, 0], 1j * k * c[:, 1]]
        c_start = C._propagate(A, np.zeros(1), c0)[0]
        q0 = kappa * c_start[2] + mu * c_start[0] + beta * 1j * k * c_start[1]
        ys.append(kappa * x[0] + mu * x[1] + beta * x[2] - q0 * np.exp(-rate * t))
        regs.append(x)
    win = t >= 2
    got, lam = C.regress_transient([y[win] for y in ys], [[r[win] for r in x] for x in regs], [t[win]] * 2)
    np.testing.assert_allclose(got, [kappa, mu, beta], rtol=1e-5, atol=1e-6)
    assert lam == pytest.approx(rate, rel=1e-4)

    def plain(start):
        w = t >= start
        return C._regress(np.concatenate([y[w] for y in ys]), [np.concatenate([x[j][w] for x in regs])
                                                                for j in range(3)])[0]

    assert plain(2) < 0.95 * kappa
    assert plain(10) == pytest.approx(kappa, rel=0.01)


def test_heat_jobs_hold_the_windows_and_the_kernel():
    """The dsmc.heat and dsmc.gap job ids change with every window parameter and hold the kernel version
    (a store never reuses a record of another window or kernel); a job naming another kernel is refused."""
    from deltagas.campaigns.kinds import check_params
    from deltagas.campaigns.validate import heat_jobs
    from deltagas.dsmc.slab import KERNEL_VERSION

    spec = {"points": {(0.8, 2): ((0.2, 0.25, 0.1),)}, "replicas": 8, "kicks": 2, "seed": 1,
            "gap": {"n": 2500, "replicas": 4, "kicks": 1}}
    heat, gap = heat_jobs(spec)
    for job in heat + gap:
        check_params(job.kind, job.parameters)
        assert job.parameters["kernel"] == KERNEL_VERSION
    assert heat[0].parameters["t_skip"] == 10.0 and gap[0].parameters["t_skip"] == 5.0
    assert heat[0].parameters["t_flux"] == 2.0 and heat[0].parameters["t_plain"] == 10.0
    for key, val in (("t_skip", 5.0), ("t_flux", 3.0), ("t_plain", 12.0), ("decays", 3.0)):
        h2, g2 = heat_jobs({**spec, key: val})
        assert h2[0].id != heat[0].id, key
        assert g2[0].id == gap[0].id, key  # the gap's window is its own
    assert heat_jobs({**spec, "gap": {**spec["gap"], "t_skip": 8.0}})[1][0].id != gap[0].id
    with pytest.raises(ValueError, match="kernel"):
        C.heat_point(0.8, 2, 0.3, replicas=4, kicks=1, kernel="slab-1")
    with pytest.raises(ValueError, match="kernel"):
        C.gap_run(0.8, 2, 0.1, replicas=4, kicks=1, kernel="slab-0")
    with pytest.raises(ValueError, match="t_flux"):
        C.heat_point(0.8, 2, 0.3, replicas=4, kicks=1, t_flux=-1.0)


def test_repeated_heat_realisations_keep_the_first_one_and_draw_new_seeds():
    """A repeated realisation of a heat design adds jobs with new seeds and the same parameters; the first
    realisation's ids are those of the plain design (its stored records stay valid); the gap runs are shared."""
    from deltagas.campaigns.validate import heat_jobs

    pts = ((0.2, 0.25, 0.1), (0.3, 0.25, 0.1), (0.2, 0.25, 0.2, 0.5))
    spec = {"points": {(0.8, 2): pts, (0.9, 2): pts}, "replicas": 8, "kicks": 2, "seed": 1,
            "gap": {"n": 2500, "replicas": 4, "kicks": 1}}
    heat, gap = heat_jobs(spec)
    heat3, gap3 = heat_jobs({**spec, "realisations": {(0.8, 2): 3}})
    assert [j.id for j in gap3] == [j.id for j in gap]
    assert len(heat3) == len(heat) + 2 * len(pts)
    ids = {j.id for j in heat}
    assert ids <= {j.id for j in heat3}
    extra = [j for j in heat3 if j.id not in ids]
    assert all(j.parameters["alpha"] == 0.8 for j in extra)
    seeds = [j.seed for j in heat3 if j.parameters["alpha"] == 0.8]
    assert len(set(seeds)) == len(seeds) == 3 * len(pts)
    assert {j.seed for j in heat3}.isdisjoint({j.seed for j in gap3})
    with pytest.raises(ValueError, match="realisations"):
        heat_jobs({**spec, "realisations": {(0.8, 2): 0}})


def test_heat_records_of_an_older_layout_are_refused_and_current_ones_are_read():
    """A record of the current layout reads back to the same run; one without the layout (method (b)
    without the transient, written before it) is refused with a message that says why and what to do;
    GapRun records of the same time read unchanged."""
    r = _synthetic_runs()[0]
    d = json.loads(json.dumps(r.as_dict()))
    back = C.HeatRun.from_dict(d)
    assert back.layout == C.HEAT_LAYOUT and back.kappa_bar_flux == r.kappa_bar_flux and back.k_l == r.k_l
    old = {k: v for k, v in d.items() if k not in ("layout", "transient_rate", "kappa_bar_flux_plain",
                                                   "mu_bar_flux_plain", "flux_window", "plain_window")}
    with pytest.raises(ValueError, match="layout 1.*re-run the job"):
        C.HeatRun.from_dict(old)
    nan = {"mean": 0.25, "err": 0.001, "n": 4}
    g = C.GapRun.from_dict({"alpha": 0.8, "delta": 1.0, "dim": 2, "dt": 0.1, "cell": 0.25, "n": 2500, "replicas": 4,
                            "kicks": 1, "seed": 1, "amplitude": 0.1, "z_T": nan, "z_T_decay": nan, "z_T_source": nan,
                            "z_T_theory": 0.2533, "T": nan, "T_ref": 1.0, "fit_window": [5, 20], "t": [1.0],
                            "decay": [1.0], "decay_err": [0.0], "collisions": 1, "wall_s": 1.0, "complete": True,
                            "parameters": {}, "version": "0.1.0+unknown"})
    assert g.z_T.mean == 0.25


def test_gap_run_relaxes_at_the_theory_rate_roughly():
    g = C.gap_run(0.8, 2, 0.1, n=2500, replicas=8, kicks=3, amplitude=0.2, seed=2)
    assert g.z_T.mean == pytest.approx(g.z_T_theory, rel=0.05) and g.z_T.err < 0.01
    assert g.z_T_decay.mean == pytest.approx(g.z_T_source.mean, abs=4 * math.hypot(g.z_T_decay.err, g.z_T_source.err))
    assert g.T.mean / g.T_ref == pytest.approx(1.0, abs=0.02)
    with pytest.raises(ValueError, match="gap"):
        C.gap_run(1.0)
    with pytest.raises(ValueError, match="replicas"):
        C.gap_run(0.8, replicas=5)


def test_heat_point_both_methods_in_both_dimensions(dim):
    """A short run at k l = 0.3: kappa_bar by both methods near the theory (20 %), mu_bar small, the heat
    flux mostly kinetic at dx = l/4, the source's z_T near the gap, the sound damping's viscosity near 1."""
    r = C.heat_point(0.8, dim, 0.3, replicas=16, kicks=3, seed=3)
    th = r.theory
    for q in ("kappa_bar_flux", "kappa_bar_modes", "kappa_bar"):
        me = getattr(r, q)
        assert me.err < 0.15 and abs(me.mean - th["kappa_bar_theory_verified"]) < 0.2 + 3 * me.err, (q, me)
    assert abs(r.mu_bar_flux.mean) < 0.2 + 3 * r.mu_bar_flux.err
    assert 0.95 < r.kinetic_fraction.mean < 1.05
    assert r.z_T_source.mean == pytest.approx(th["z_T_theory"], rel=0.15)
    assert abs(r.z_n_source.mean) < 0.03
    assert 0.5 < r.eta_bar_longitudinal.mean < 1.5
    assert r.heat_rate.mean > 0 and r.sound_frequency.mean > 0
    # method (b)'s transient relaxes on the kinetic time of the heat flux (first Sonine: nu_kappa, 0.6 / tau),
    # not on a hydrodynamic one; the plain regression from 10 tau agrees with it
    assert 0.3 < r.transient_rate.mean < 1.5 and r.flux_window[0] == pytest.approx(2.0, abs=1.0)
    assert abs(r.kappa_bar_flux_plain.mean - r.kappa_bar_flux.mean) < 3 * math.hypot(r.kappa_bar_flux_plain.err,
                                                                                      r.kappa_bar_flux.err)
    json.dumps(r.as_dict())  # the series are JSON-ready
    # a measured gap replaces the theory's: method (a) moves by delta z / ((2/d) c_kappa k^2), (b) does not
    z = MeanErr(th["z_T_theory"] * 1.01, 0.001, 8)
    r2 = C.apply_gap(r, z)
    unit = 2.0 / dim * C._units(dim)[0] * r.k**2
    assert r2.kappa_bar_modes.mean == pytest.approx(r.kappa_bar_modes.mean - 0.01 * th["z_T_theory"] / unit)
    assert r2.kappa_bar_modes.err > r.kappa_bar_modes.err and r2.kappa_bar_flux == r.kappa_bar_flux


def test_elastic_gas_has_no_mu_and_a_boltzmann_conductivity():
    r = C.heat_point(1.0, 2, 0.3, replicas=16, kicks=3, seed=4)
    assert r.z_T.mean == 0.0
    assert abs(r.mu_bar_flux.mean) < 3 * r.mu_bar_flux.err + 0.02
    assert abs(r.kappa_bar_flux.mean - 1.03) < 0.12 + 3 * r.kappa_bar_flux.err
    assert abs(r.z_T_source.mean) < 0.01  # the elastic gas has no energy source


def _synthetic_runs():
    """HeatRuns of a star design on kappa(k, dx, dt) = 0.85 - 0.3 (k l)^2 + 0.1 dx^2 + 0.2 dt^2 (and mu)."""
    proto = C.HeatRun.__dataclass_fields__
    runs = []
    for kl, dx, dt in C.star_design((0.15, 0.2, 0.3), (0.25, 0.5, 1.0), (0.1, 0.2, 0.4)):
        val = 0.85 - 0.3 * kl**2 + 0.1 * dx**2 + 0.2 * dt**2
        mu = -0.05 + 0.2 * kl**2
        me = lambda v: MeanErr(v, 0.01, 16)  # noqa: E731
        kw = {f: me(0.0) for f, fd in proto.items() if fd.type == "MeanErr"}
        kw.update(kappa_bar_modes=me(val), kappa_bar_flux=me(val), kappa_bar=me(val), mu_bar_modes=me(mu),
                  mu_bar_flux=me(mu), mu_bar=me(mu), z_T=MeanErr(0.25, 0.002, 16))
        runs.append(C.HeatRun(alpha=0.8, delta=1.0, dim=2, k_l=kl, k=kl / 0.3536, cell=dx, dt=dt, per_cell=40,
                              n_cells=100, n=4000, replicas=16, kicks=4, seed=0, amplitude=0.2, T_ref=1.0,
                              fit_rms=1.0, fit_window=(5, 20), theory=C.theory(0.8, 2), t=np.zeros(1), series={},
                              collisions=1, wall_s=1.0, complete=True, parameters={"cell_asked": dx}, **kw))
    return runs


def test_extrapolation_of_a_synthetic_design():
    """Design points built on kappa(k, dx, dt) = 0.85 - 0.3 (k l)^2 + 0.1 dx^2 + 0.2 dt^2 (and mu likewise)
    extrapolate to the intercepts; the gap's error is propagated into method (a)."""
    res = C.extrapolate_conductivity(_synthetic_runs())
    assert res.kappa_bar_flux.mean == pytest.approx(0.85, abs=1e-9)
    assert res.mu_bar.mean == pytest.approx(-0.05, abs=1e-9)
    assert res.slopes["kappa_bar_flux"]["k_l^2"][0] == pytest.approx(-0.3, abs=1e-9)
    assert res.kappa_bar_modes.err > res.kappa_bar_flux.err  # the gap's error
    assert abs(res.agreement["kappa_bar"]) < 1e-6
    assert res.sigmas["kappa_bar_verified"] == pytest.approx((0.85 - res.kappa_bar_theory_verified) / res.kappa_bar.err)
    assert "verified" in res.table()


def test_conductivity_command_line(capsys):
    from deltagas.cli import main

    rc = main(["dsmc", "conductivity", "--alpha", "0.8", "--dim", "3", "--k-l", "0.4", "--cell", "0.5", "--dt", "0.2",
               "--replicas", "4", "--kicks", "1", "--gap-n", "1000", "--gap-replicas", "4", "--gap-kicks", "1",
               "--quiet", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["dim"] == 3
    for key in ("kappa_bar", "kappa_bar_modes", "kappa_bar_flux", "mu_bar", "mu_bar_modes", "mu_bar_flux"):
        assert set(d[key]) >= {"mean", "err"}, key
    for key in ("kappa_bar_theory_verified", "kappa_bar_theory_seed", "mu_bar_theory_verified", "mu_bar_theory_seed"):
        assert isinstance(d[key], float), key
    assert d["kappa_bar_theory_verified"] != d["kappa_bar_theory_seed"]


@pytest.mark.parametrize("argv,name", [
    (["conductivity", "--alpha", "0.8", "--dim", "4"], "dim"),
    (["conductivity", "--alpha", "0.8", "--replicas", "5"], "replicas"),
    (["conductivity", "--alpha", "0.8", "--checkpoint", "x.npz"], "checkpoint"),
    (["conductivity", "--alpha", "0.8", "--amplitude", "0.6"], "amplitude"),
    (["conductivity", "--alpha", "0.5"], "--k-l"),  # no default k arm above the gap crossover
    (["viscosity", "--alpha", "0.9", "--dim", "5"], "dim"),
    (["figure", "--dim", "4"], "dim"),
])
def test_dsmc_commands_refuse_bad_input_naming_the_parameter(capsys, argv, name):
    from deltagas.cli import main

    rc = main(["dsmc", *argv, "--quiet"] if argv[0] != "figure" else ["dsmc", *argv])
    err = capsys.readouterr().err
    assert rc == 2 and name in err and len(err.strip().splitlines()) == 1


def test_every_dsmc_subcommand_accepts_dim_3():
    import argparse

    from deltagas.dsmc.cli import register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers(dest="cmd"))
    sub = next(a for a in parser._subparsers._group_actions[0].choices["dsmc"]._subparsers._group_actions)
    for name, p in sub.choices.items():
        args = p.parse_args(["--alpha", "0.8", "--dim", "3"] + (["--t0-ratio", "2"] if name == "relax" else [])
                            if name != "figure" else ["--dim", "3"])
        assert args.dim == 3, name


def test_elastic_sonine_series_reproduces_the_hard_sphere_values():
    from deltagas.verify.sonine_series import elastic_sonine_series

    s3 = elastic_sonine_series(3, 4, n_radial=40, n_angle=24)
    assert s3.eta_ratio[1] == pytest.approx(1 + 3 / 202, abs=1e-9)  # Chapman and Cowling, second approximation
    assert s3.kappa_ratio[1] == pytest.approx(1 + 1 / 44, abs=1e-9)
    assert s3.eta == pytest.approx(1.016, abs=2e-4) and s3.kappa == pytest.approx(1.025, abs=3e-4)
    s2 = elastic_sonine_series(2, 5, n_radial=40, n_angle=24)
    assert s2.eta == pytest.approx(1.022, abs=3e-4)
    assert s2.kappa == pytest.approx(1.0297, abs=2e-4)
    assert s2.kappa_ratio == sorted(s2.kappa_ratio)  # monotonic: the Galerkin values are variational


def _window_scan():
    from repo_files import load_module

    return load_module("scripts/heat_window_scan.py")


def test_window_scan_refits_a_stored_run_from_its_own_window_to_the_same_values(dim):
    """scripts/heat_window_scan.py re-analyses the averaged series that a record keeps: from the run's own
    window start it gives the run's full-sample flux estimates (the same regression on the same averages;
    the record's values are the bias-corrected jackknife ones, its ``loo`` keeps the full-sample ones) and,
    within the difference of the noise weights, its mode estimate; a later start gives other values."""
    scan = _window_scan()
    r = C.heat_point(0.8, dim, 0.3, replicas=8, kicks=2, seed=3)
    rec = json.loads(json.dumps(r.as_dict()))  # as a store record holds it
    f = scan.refit(rec, r.flux_window[0], r.z_T.mean)
    for q in ("kappa_bar_flux", "mu_bar_flux"):
        assert f[q + "_transient"] == pytest.approx(rec["loo"][q][0], rel=1e-6, abs=1e-9), q
    fp = scan.refit(rec, r.plain_window[0], r.z_T.mean)
    for q in ("kappa_bar_flux", "mu_bar_flux"):
        assert fp[q] == pytest.approx(rec["loo"][q + "_plain"][0], rel=1e-9, abs=1e-12), q
    f = scan.refit(rec, r.fit_window[0], r.z_T.mean)
    unit = 2.0 / dim * C._units(dim)[0] * r.k**2
    modes_full = -(rec["loo"]["L33"][0] + r.z_T.mean) / unit
    assert f["kappa_bar_modes"] == pytest.approx(modes_full, abs=0.3 * r.kappa_bar_modes.err)
    later = scan.refit(rec, r.fit_window[0] + 3.0, r.z_T.mean)
    assert later["kappa_bar_flux"] != pytest.approx(f["kappa_bar_flux"], rel=1e-6)


@pytest.mark.parametrize("dim", [2, 3])
def test_kinetic_model_fields_show_the_k_curvature_of_the_linear_extrapolation(dim):
    """Fields of the linear two-rate BGK model (deltagas.dsmc.kinetic_model; mu_bar = 0 and kappa_bar known exactly)
    through the package's estimators.  The model's heat mode carries kappa_bar_st = (d+2)/(4 c_kappa (nu_kappa - z_T));
    near k = 0 both methods return it and mu_bar = 0; on the star's k arm (k l = 0.15, 0.2, 0.3) the linear (k l)^2
    extrapolation of method (b) is biased low by > 0.5 % in kappa_bar, and in d = 2 (only) by < -0.005 in mu_bar --
    the curvature of kappa_bar(k), mu_bar(k) beyond (k l)^2; k l = 0.1 added with the quartic cuts both biases, and
    the campaign's arm k l = 0.1, 0.15, 0.2 (linear) cuts them by more than 2.5."""
    from deltagas import steady_state
    from deltagas.dsmc.kinetic_model import model_coefficients, model_operator, model_waves
    from deltagas.dsmc.observables import mean_free_path
    from deltagas.dsmc.inhomogeneous import fit_design
    from deltagas.theory import conductivity_unit

    alpha = 0.8  # a gapped heat mode: the windows stay short at small k
    st = steady_state(alpha, dim, theory="second-sonine")
    z_T = reference_state(alpha, dim).z_T
    exact = model_coefficients(dim, st.nu_kappa, st.nu_eta, z_T)
    ell = mean_free_path(1.0, 1.0, dim)
    # the derivation's check: the gap mode's flux ratio at small k
    k = 0.002
    M, mom, _ = model_operator(k, dim, st.nu_kappa, st.nu_eta, z_T)
    lam, V = np.linalg.eig(M)
    v = V[:, np.argmin(abs(lam + z_T))]
    assert lam[np.argmin(abs(lam + z_T))].real == pytest.approx(-z_T, abs=1e-5)
    ratio = (mom["q"] @ v) / (-1j * k * conductivity_unit(dim) * (mom["theta"] @ v))
    assert ratio.real == pytest.approx(exact["kappa_bar"], rel=1e-3)

    def at(kl):
        kk = kl / ell
        t = np.arange(1.0, math.floor(C.heat_window(alpha, dim, kk, 10.0, 2.5)[1] + 1e-9) + 1.0)
        return C.estimate_averaged(alpha, dim, kk, t, model_waves(kk, dim, t, st.nu_kappa, st.nu_eta, z_T), z_T=z_T)

    est = {kl: at(kl) for kl in (0.03, 0.1, 0.15, 0.2, 0.3)}
    for m in ("modes", "flux"):
        assert est[0.03][f"kappa_bar_{m}"] == pytest.approx(exact["kappa_bar"], rel=5e-3)
        assert abs(est[0.03][f"mu_bar_{m}"]) < 2e-3

    def bias(name, kls, quartic=False):
        pts = [(kl, 0.25, 0.25, 0.1, MeanErr(est[kl][name], 0.01, 64)) for kl in kls]
        return fit_design(pts, quartic)[0].mean - exact[name.split("_flux")[0]]

    # the first k arm (the campaign's where the gap crossover allows it: HEAT_STAR at its base cell and time
    # step) against the second, k l = 0.15-0.3 (the arm of the alpha = 0.8 stars, above their crossover)
    from deltagas.campaigns.validate import HEAT_STAR

    arm = tuple(sorted({p[0] for p in HEAT_STAR if p[1] == 0.25 and p[2] == 0.1}))
    assert arm == config.DSMC_HEAT_K_ARMS[0] == (0.1, 0.15, 0.2)
    star, extended = config.DSMC_HEAT_K_ARMS[1], (0.1, 0.15, 0.2, 0.3)
    assert star == (0.15, 0.2, 0.3)
    assert bias("kappa_bar_flux", star) < -0.005 * exact["kappa_bar"]
    assert abs(bias("kappa_bar_flux", extended, quartic=True)) < abs(bias("kappa_bar_flux", star)) / 3
    assert abs(bias("kappa_bar_flux", arm)) < abs(bias("kappa_bar_flux", star)) / 2.5
    if dim == 2:
        assert bias("mu_bar_flux", star) < -0.005
        assert abs(bias("mu_bar_flux", extended, quartic=True)) < abs(bias("mu_bar_flux", star)) / 3
        assert abs(bias("mu_bar_flux", arm)) < abs(bias("mu_bar_flux", star)) / 2.5
    else:
        assert abs(bias("mu_bar_flux", star)) < 0.003


@pytest.mark.parametrize("dim", [2, 3])
def test_heat_k_arm_starts_above_the_gap_crossover(dim):
    """k* = z_T / c_s (the adiabatic sound frequency equals the gap), times the mean free path: 0 for the elastic
    gas, growing with the inelasticity as the gap does; every heat star of the campaigns, and the default arm
    of ``conductivity``, starts at >= config.DSMC_HEAT_CROSSOVER k*; a gap too wide for every arm is refused."""
    from deltagas.campaigns.validate import CAMPAIGNS
    from deltagas.dsmc.observables import mean_free_path

    assert C.crossover_k_l(1.0, dim) == 0.0
    ref = reference_state(0.8, dim)
    ks = ref.z_T / math.sqrt((dim + 2) / (2 * dim))  # c_s / v0 of the ideal gas, (1 + 2/d) T/m over 2T/m
    assert C.crossover_k_l(0.8, dim) == pytest.approx(ks * mean_free_path(1.0, 1.0, dim), rel=1e-3)
    kc = [C.crossover_k_l(a, dim) for a in (0.95, 0.9, 0.8, 0.7)]
    assert all(a < b for a, b in zip(kc, kc[1:]))
    assert C.heat_k_arm(1.0, dim) == C.heat_k_arm(0.9, dim) == config.DSMC_HEAT_K_ARMS[0]
    assert C.heat_k_arm(0.8, dim) == config.DSMC_HEAT_K_ARMS[1]
    for campaign in CAMPAIGNS.values():
        for (alpha, d), pts in campaign["heat"]["points"].items():
            assert min(p[0] for p in pts) >= config.DSMC_HEAT_CROSSOVER * C.crossover_k_l(alpha, d) - 1e-12
    with pytest.raises(ValueError, match="gap crossover"):
        C.heat_k_arm(0.5, dim)


@pytest.mark.parametrize("dim", [2, 3])
def test_kinetic_model_with_a_density_driven_flux_gives_one_kappa_for_both_wave_kinds(dim):
    """The kinetic model with the diffusive conductivity of the particles (mu_bar = -0.085, relaxing at nu_kappa):
    the estimators return its kappa_bar_st and mu_bar near k = 0, and method (b) on the temperature waves alone
    and on the density waves alone agree below and above the gap crossover -- unlike the particles, whose density
    waves leave the constitutive relation below about 1.2 k* (docs/dsmc.md, "The gap crossover")."""
    from deltagas import steady_state
    from deltagas.dsmc.kinetic_model import model_coefficients, model_waves
    from deltagas.dsmc.observables import mean_free_path

    alpha, mu = 0.8, -0.085
    st = steady_state(alpha, dim, theory="second-sonine")
    z_T = reference_state(alpha, dim).z_T
    exact = model_coefficients(dim, st.nu_kappa, st.nu_eta, z_T, mu_bar=mu)
    assert exact["mu_bar"] == mu
    ell = mean_free_path(1.0, 1.0, dim)
    for kl in (0.03, 0.5 * C.crossover_k_l(alpha, dim), 2.0 * C.crossover_k_l(alpha, dim)):
        k = kl / ell
        t = np.arange(1.0, math.floor(C.heat_window(alpha, dim, k, 10.0, 2.5)[1] + 1e-9) + 1.0)
        waves = model_waves(k, dim, t, st.nu_kappa, st.nu_eta, z_T, mu_bar=mu)
        est = C.estimate_averaged(alpha, dim, k, t, waves, z_T=z_T)
        if kl == 0.03:
            assert est["kappa_bar_flux"] == pytest.approx(exact["kappa_bar"], rel=5e-3)
            assert est["mu_bar_flux"] == pytest.approx(mu, abs=3e-3)
        # method (b) on the temperature waves alone against the density waves alone
        assert est["kappa_bar_flux_temperature"] == pytest.approx(est["kappa_bar_flux_density"], rel=2e-3), kl
        assert est["mu_bar_flux_temperature"] == pytest.approx(est["mu_bar_flux_density"], abs=2e-3), kl
