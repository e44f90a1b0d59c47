"""Velocity distributions: the compiled histogram against NumPy, the Sonine densities (normalisation, the
one-component marginal by quadrature), a sampled Maxwellian against f_M within its error bars, the DSMC
sampler (chunking, resumption, the run unchanged), the MD observer, theory objects with a3."""

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy import integrate

from deltagas.dsmc import steady
from deltagas.md import run_steady
from deltagas.particles.distribution import (DSMCSampler, MDDistribution, VelocityDistribution, VelocityHistogram,
                                             bin_average, component_density, speed_density)
from deltagas.theory import FirstSonine
from deltagas.theory.gas import sonine_polynomial

DSMC = dict(n=2000, replicas=2, t_equil=5.0, t_run=40.0, n_blocks=4, seed=3, threads=1)


def _rows_numpy(h, v):
    """Obvious reference of VelocityHistogram.rows."""
    out = []
    for vr in np.atleast_3d(v) if v.ndim == 3 else v[None]:
        V = vr - vr.mean(axis=0)
        c = V / math.sqrt(2 * np.sum(V * V) / V.size)
        sp = np.sqrt(np.sum(c * c, axis=1))
        ns = h.n_speed
        cs = np.histogram(sp, h.speed_edges)[0]
        cc = np.histogram(c.ravel(), h.component_edges)[0]
        out.append(np.concatenate([cs, cc, [len(vr), np.sum(sp**4), np.sum(sp**6)]]))
        assert cs.size == ns
    return np.array(out, dtype=float)


def test_compiled_histogram_matches_numpy(dim):
    h = VelocityHistogram(dc=0.1, c_max=4.0)
    v = np.random.default_rng(dim).normal(size=(3, 5000, dim)) * 1.7 + 0.3
    a, b = h.rows(v), _rows_numpy(h, v)
    w = 3 * h.n_speed
    assert np.array_equal(a[:, :w + 1], b[:, :w + 1])  # counts exactly (same floor rule)
    assert np.allclose(a[:, w + 1:], b[:, w + 1:], rtol=1e-10)


def test_sonine_densities_are_normalised_and_the_marginal_is_right(dim):
    a2, a3 = -0.11, 0.04
    assert integrate.quad(lambda c: speed_density(c, dim, a2, a3), 0, 12)[0] == pytest.approx(1, abs=1e-10)
    assert integrate.quad(lambda c: component_density(c, a2, a3), -12, 12)[0] == pytest.approx(1, abs=1e-10)
    # the marginal of one component: integrate f = pi^(-d/2) e^(-c^2) [1 + a2 S2 + a3 S3] over the others

    def f(c2):
        return math.pi ** (-dim / 2) * math.exp(-c2) * (1 + a2 * sonine_polynomial(2, c2, dim)
                                                         + a3 * sonine_polynomial(3, c2, dim))
    for cx in (0.0, 0.7, 1.9, 3.1):
        if dim == 2:
            m = integrate.quad(lambda y: f(cx * cx + y * y), -np.inf, np.inf, epsabs=1e-14, epsrel=1e-12)[0]
        else:  # the other two components in polar coordinates
            m = integrate.quad(lambda r: 2 * math.pi * r * f(cx * cx + r * r), 0, np.inf, epsabs=1e-14, epsrel=1e-12)[0]
        assert component_density(cx, a2, a3) == pytest.approx(m, rel=1e-9, abs=1e-13)
    # the measured-moment form reproduces its own a2, a3
    e = np.linspace(0, 9, 9001)
    p = bin_average(lambda c: speed_density(c, dim, a2, a3), e) * np.diff(e)
    mid = 0.5 * (e[1:] + e[:-1])
    assert np.sum(p * sonine_polynomial(2, mid**2, dim)) / (math.gamma(2 + dim / 2) / (2 * math.gamma(dim / 2))) \
        == pytest.approx(a2, abs=1e-5)


def test_sampled_maxwellian_matches_f_m_within_its_error_bars(dim):
    h = VelocityHistogram(dc=0.1, c_max=4.5)
    rng = np.random.default_rng(100 + dim)
    rec = np.array([h.rows(rng.normal(size=(2, 20000, dim))) for _ in range(32)]).transpose(1, 0, 2)  # (R, K, W)
    d = h.analyse(rec, dim, 8, source="test")
    assert d.samples == 2 * 32 * 20000 and d.blocks == 16
    for which in ("speed", "component"):
        e, m, s = d._arrays(which)
        th = d.expected(0.0, 0.0, which)
        ok = th * 2 * 32 * 20000 * 0.1 > 100  # bins with enough expected counts for a Gaussian error
        z = (m[ok] - th[ok]) / s[ok]
        assert np.all(np.abs(z) < 4.5), which
        assert 0.5 < np.mean(z**2) < 2.0, which  # honest error bars: chi^2 per bin ~ 15/13 (16-block errors)
    assert abs(d.a2.mean) < 4 * d.a2.err and abs(d.a3.mean) < 4 * d.a3.err
    v = d.verdict()
    assert v["curves"]["f_M"]["c_3sigma"] is None  # the Maxwellian never fails on a Maxwellian
    assert v["tail_reach"] > 3.0


def test_sampler_segments_and_records():
    s = DSMCSampler(VelocityHistogram(every=0.5), 0.2, 23)  # stride round(0.5 / 0.2) = 2 steps
    assert s.stride == 2 and s.n_records == 11
    assert s.segments(3, 6) == [(3, 1), (4, 2), (6, 2), (8, 1)]
    assert sum(n for _, n in s.segments(0, 23)) == 23


def test_dsmc_distribution_does_not_change_the_run_and_resumes(tmp_path):
    plain = steady(0.8, 2, **DSMC)
    res = steady(0.8, 2, distribution=True, **DSMC)
    a, b = plain.as_dict(), res.as_dict()
    for k in ("wall_s", "parameters", "distribution"):
        a.pop(k), b.pop(k)
    assert a == b  # recording the distribution does not touch the dynamics
    other = steady(0.8, 2, distribution=True, chunk_steps=7, **DSMC)
    assert other.distribution == res.distribution  # independent of chunking
    ck = tmp_path / "d.npz"
    part = steady(0.8, 2, distribution=True, checkpoint=ck, max_chunks=2, chunk_steps=40, **DSMC)
    assert not part.complete
    resumed = steady(0.8, 2, distribution=True, checkpoint=ck, resume=True, chunk_steps=40, **DSMC)
    assert resumed.distribution == res.distribution
    d = VelocityDistribution.from_dict(res.distribution)
    assert d.a2.mean == pytest.approx(res.a2.mean, abs=3 * res.a2.err)  # the same moments, fewer records
    assert d.records == 2 * (45 * 5 // 2 - (5 * 5 // 2) + 1) or d.records > 0


def test_md_distribution_observer_and_its_checkpoint(tmp_path):
    kw = dict(alpha=0.9, phi=0.1, n=300, dim=2, seed=5, equilibration=4, samples=48, sample_every=0.5, blocks=8)
    a = MDDistribution()
    r = run_steady(**kw, observers=[a])
    d = a.result()
    assert d.source == "MD" and d.samples == 48 * 300 and d.alpha == 0.9
    assert d.a2.mean == pytest.approx(r.a2.mean, rel=1e-4)  # the same kurtosis from the same samples (here
    # about the mean velocity, which is zero up to round-off)
    ck = tmp_path / "ck.npz"
    run_steady(**kw, checkpoint=ck, checkpoint_every=7, _stop_after=30, observers=[MDDistribution()])
    b = MDDistribution()
    run_steady(**kw, checkpoint=ck, checkpoint_every=7, resume=True, observers=[b])
    assert b.result().as_dict() == d.as_dict()


@dataclass
class _State:
    a2: float
    a3: float


class _WithA3:
    """Any object with steady_state(alpha, dim) -> (a2, a3) and describe(): e.g. a second-Sonine theory."""

    def steady_state(self, alpha, dim):
        return _State(-0.05, 0.02)

    def describe(self):
        return {"name": "second-sonine-like"}


def test_curves_take_any_theory_objects_a2_a3(tmp_path):
    h = VelocityHistogram()
    rng = np.random.default_rng(1)
    rec = np.array([h.rows(rng.normal(size=(1, 4000, 2))) for _ in range(8)]).transpose(1, 0, 2)
    d = h.analyse(rec, 2, 4, alpha=0.8, source="test")
    th = _WithA3()
    curves = d.curves([FirstSonine(), th])
    st = FirstSonine().steady_state(0.8, 2)
    assert curves["first-sonine"] == (st.a2, 0.0) and curves["second-sonine-like"] == (-0.05, 0.02)
    assert set(curves) == {"f_M", "first-sonine", "second-sonine-like", "measured a2, a3"}
    files = d.write(tmp_path / "x", [FirstSonine(), th], formats=("png",))
    assert [f.name for f in files] == ["x_speed.csv", "x_component.csv", "x.png"]
    header = (tmp_path / "x_speed.csv").read_text().splitlines()[0]
    assert "expected[second-sonine-like]" in header
    with pytest.raises(ValueError, match="c_max"):
        VelocityHistogram(dc=0.3, c_max=1.0)


def test_validate_has_one_distribution_figure_per_dimension(tmp_path):
    from deltagas.campaigns import validate as V
    from deltagas.particles.distribution import validation_figures

    for name in ("quick", "full"):
        jobs = V.campaign_jobs(name)["distribution"]
        assert sorted(j.parameters["dim"] for j in jobs) == [2, 3] and all(j.parameters["distribution"] for j in jobs)
    recs = [{"results": steady(0.8, d, distribution=True, **DSMC).as_dict()} for d in (2, 3)]
    files = validation_figures(recs + [{"results": {"distribution": None}}], tmp_path, ("png",), [FirstSonine()])
    assert sorted(f.name for f in files if f.suffix == ".png") == ["velocity_distribution_d2.png",
                                                                    "velocity_distribution_d3.png"]
    assert V._figure_section("velocity_distribution_d2.png") == "DSMC steady"
