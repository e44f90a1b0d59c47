"""g(r), its contact value and S(k) through freud: against brute force, an ideal gas, lattices, a synthetic
contact fit, and the MD's chi from the collision frequency."""

import math

import numpy as np
import pytest

freud = pytest.importorskip("freud")

from deltagas.md import lattice_positions, run_steady  # noqa: E402
from deltagas.particles.structure import (ContactFit, StructureBins, StructureObserver, _system,  # noqa: E402
                                          analyse, ball_volume, g_of_r, pair_counts, rdf_counts,
                                          structure_factor)
from deltagas.stats import block_average  # noqa: E402


def _brute_distances(pos, L):
    d = pos[:, None, :] - pos[None, :, :]
    d -= L * np.round(d / L)
    return np.sqrt((d**2).sum(-1))[~np.eye(len(pos), dtype=bool)]


def _brute_counts(pos, L, edges):
    return np.histogram(_brute_distances(pos, L), edges)[0]


def test_pair_counts_match_brute_force(dim):
    rng = np.random.default_rng(dim)
    L = 9.0 if dim == 3 else 22.0
    pos = rng.uniform(0, L, (350, dim))
    for edges in (np.linspace(0.0, 4.0, 41), 1.0 + 0.0025 * np.arange(41)):
        assert np.array_equal(pair_counts(pos, np.full(dim, L), edges), _brute_counts(pos, L, edges))
    with pytest.raises(ValueError, match="half the shortest box side"):
        pair_counts(pos, np.full(dim, L), np.linspace(0, 0.6 * L, 5))
    # freud's RDF bins in single precision: the same counts up to pairs at an edge
    edges = np.linspace(0.0, 4.0, 81)
    d = np.sort(_brute_distances(pos, L))
    at_edge = np.sum(np.min(np.abs(d[:, None] - edges[None, :]), axis=1) < 1e-5)
    assert np.abs(rdf_counts(pos, np.full(dim, L), edges) - _brute_counts(pos, L, edges)).sum() <= 2 * at_edge
    with pytest.raises(ValueError, match="uniform grid"):
        rdf_counts(pos, np.full(dim, L), np.linspace(0, 4, 300))
    # the normalisation is freud's RDF ('exact')
    edges = np.linspace(0.5, 3.5, 31)
    rdf = freud.density.RDF(bins=30, r_max=3.5, r_min=0.5)
    rdf.compute(system=_system(pos, np.full(dim, L)))
    g = g_of_r(pair_counts(pos, np.full(dim, L), edges), edges, len(pos), L**dim, dim)
    assert np.allclose(g, rdf.rdf, rtol=1e-5)


def test_g_of_an_ideal_gas_is_one_within_errors(dim):
    rng = np.random.default_rng(10 + dim)
    n, L, K = 400, (12.0 if dim == 3 else 30.0), 64
    edges = np.linspace(0.2, 4.0, 39)
    rows = np.array([g_of_r(pair_counts(rng.uniform(0, L, (n, dim)), np.full(dim, L), edges), edges, n, L**dim, dim)
                     for _ in range(K)])
    est = [block_average(rows[:, b], 16) for b in range(rows.shape[1])]
    z = np.array([(e.mean - (n - 1) / n) / e.err for e in est])  # 'exact' normalisation: (N - 1)/N
    assert np.all(np.abs(z) < 4) and np.mean(z**2) < 2.0
    assert abs(np.mean([e.mean for e in est]) - (n - 1) / n) < 3 * np.sqrt(np.mean([e.err**2 for e in est]) / len(est))


def test_lattice_peaks_where_they_must_be(dim):
    n = 400 if dim == 2 else 500  # full square (20^2) and fcc (4 x 5^3) lattices
    pos, L = lattice_positions(n, 0.3, dim)
    box = np.full(dim, L)
    a = L / (20 if dim == 2 else 5)
    shells = [a, math.sqrt(2) * a, 2 * a] if dim == 2 else [a / math.sqrt(2), a, math.sqrt(1.5) * a]
    coord = [4, 4, 4] if dim == 2 else [12, 6, 24]
    edges = np.linspace(0.0, 0.45 * L, 2000)
    c = pair_counts(pos, box, edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    first = mid[np.nonzero(c)[0][0]]
    assert first == pytest.approx(shells[0], abs=edges[1])
    for r, z in zip(shells, coord):
        near = np.abs(mid - r) < 1.5 * edges[1]
        assert c[near].sum() == n * z  # every neighbour of every site in its shell
    # S(k): Bragg peaks, S = N at the reciprocal lattice vector of the first peak, ~0 between
    kb = 2 * math.pi / a * (1.0 if dim == 2 else math.sqrt(3))  # square (10); fcc (111)
    k, S = structure_factor(pos, box, 1.3 * kb, 260, k_points=0)
    valid = (k > 1.2 * 2 * math.pi / L) & np.isfinite(S)
    peaks = S[valid] > 0.05 * n  # a bin holding Bragg vectors: N times their share of the bin's vectors
    assert k[valid][np.argmax(peaks)] == pytest.approx(kb, abs=k[1] - k[0])  # the first peak is where it must be
    assert np.nanmax(S[valid & (k < 0.8 * kb)]) < 1e-3  # no scattering below it


def test_structure_factor_of_an_ideal_gas_is_one(dim):
    rng = np.random.default_rng(20 + dim)
    L = 12.0 if dim == 3 else 40.0
    rows = [structure_factor(rng.uniform(0, L, (400, dim)), np.full(dim, L), 8.0, 8, k_points=1500)[1]
            for _ in range(16)]
    S = np.array(rows)[:, 2:]  # skip the k ~ 0 bins
    m, e = S.mean(axis=0), S.std(axis=0, ddof=1) / math.sqrt(len(rows))
    assert np.all(np.abs(m - 1) < 4 * e)


def test_contact_fit_recovers_a_polynomial_exactly(dim):
    fit = ContactFit(window=0.1, dr=0.0025, degree=2)
    edges = fit.edges(1.0)
    coef = np.array([2.3, -4.1, 7.0])
    A = fit.design(edges, 1.0, dim)
    # model bin averages by brute-force quadrature of the shell integral
    fine = [np.linspace(lo, hi, 2001) for lo, hi in zip(edges[:-1], edges[1:])]
    g_bins = np.array([np.trapezoid(np.polyval(coef[::-1], r - 1.0) * r ** (dim - 1), r)
                       / np.trapezoid(r ** (dim - 1), r) for r in fine])
    assert np.allclose(A @ coef, g_bins, rtol=1e-9)
    assert np.allclose(fit.coefficients(g_bins[None, :], edges, 1.0, dim)[0], coef, rtol=1e-6)
    with pytest.raises(ValueError, match="degree"):
        ContactFit(window=0.01, dr=0.005, degree=2)


def test_shell_volumes():
    assert ball_volume(2.0, 2) == pytest.approx(4 * math.pi)
    assert ball_volume(2.0, 3) == pytest.approx(32 * math.pi / 3)


def _chi_run(alpha, phi, n, dim, samples, seed=1):
    ob = StructureObserver(StructureBins(sk_configurations=2, k_points=500, k_max=10.0, k_bins=50))
    r = run_steady(alpha, phi, n, dim, seed=seed, samples=samples, observers=[ob])
    s = ob.result()
    return r, s, s.compare(r)


def test_chi_contact_agrees_with_the_collision_frequency_for_elastic_disks():
    r, s, ref = _chi_run(1.0, 0.3, 800, 2, 640)
    assert abs(ref["chi_collision_frequency_sigmas"]) < 3
    assert s.chi_contact.err < 0.015 and abs(s.chi_contact.mean / ref["chi_eos"] - 1) < 0.03
    assert s.configurations == 640 and len(s.k) == 50 and np.all(np.isfinite(s.g))


@pytest.mark.slow
@pytest.mark.parametrize("phi", [0.1, 0.2, 0.3, 0.4])
def test_chi_contact_agrees_with_the_collision_frequency_for_elastic_disks_precisely(phi):
    r, s, ref = _chi_run(1.0, phi, 2000, 2, 2000)
    assert abs(ref["chi_collision_frequency_sigmas"]) < 2.5, ref
    assert s.chi_contact.err < 0.003 * s.chi_contact.mean


def test_structure_observer_resumes_from_a_checkpoint(tmp_path):
    kw = dict(alpha=0.9, phi=0.2, n=200, dim=2, seed=3, equilibration=4, samples=48, sample_every=0.5, blocks=8)
    bins = StructureBins(sk_configurations=3, k_points=0, k_max=8.0, k_bins=20)  # all k vectors: reproducible
    a = StructureObserver(bins, every=2)
    run_steady(**kw, observers=[a])
    ck = tmp_path / "ck.npz"
    assert run_steady(**kw, checkpoint=ck, checkpoint_every=7, _stop_after=30,
                      observers=[StructureObserver(bins, every=2)]) is None
    b = StructureObserver(bins, every=2)
    run_steady(**kw, checkpoint=ck, checkpoint_every=7, resume=True, observers=[b])
    ra, rb = a.result().as_dict(), b.result().as_dict()
    assert ra == rb  # bit for bit (S(k) too: every k vector is used, none drawn at random)
    with pytest.raises(ValueError, match="observers"):  # other structure settings: the checkpoint is refused
        run_steady(**kw, checkpoint=ck, resume=True, observers=[StructureObserver(bins, every=3)])


def test_analyse_uses_the_run_blocks():
    rng = np.random.default_rng(0)
    fit = ContactFit()
    ce = fit.edges()
    gc = 2.0 + 0.01 * rng.normal(size=(64, ce.size - 1))
    g = np.ones((64, 10))
    res = analyse(g, np.linspace(0, 1, 11), gc, ce, np.zeros(3), np.zeros((0, 3)), fit, 2, 1.0, 8)
    assert res.chi_contact.n == 8 and res.chi_contact.mean == pytest.approx(2.0, abs=0.01)


def test_cli_md_steady_structure_distribution_trajectory(tmp_path, capsys, monkeypatch):
    import json

    from deltagas.cli import main

    monkeypatch.chdir(tmp_path)
    rc = main(["md", "steady", "--alpha", "0.9", "--phi", "0.2", "--n", "300", "--samples", "48", "--equil", "4",
               "--every", "0.5", "--blocks", "8", "--quiet", "--json", "--structure", "st", "--distribution",
               "--trajectory", "t.gsd", "--figure-formats", "png"])
    out = capsys.readouterr().out
    assert rc == 0
    d = json.loads(out)
    assert set(d["chi_contact"]) == {"mean", "err"} and d["chi_contact"]["err"] > 0
    assert d["structure"]["references"]["chi_collision_frequency"]["mean"] == d["chi"]["mean"]
    assert d["trajectory"]["frames"] == 8 + 48  # default: 100 frames at most, one per step here
    for f in ("st_gr.csv", "st_contact.csv", "st_sk.csv", "st.png", "md_distribution_speed.csv",
              "md_distribution.png", "t.gsd"):
        assert (tmp_path / f).exists(), f
    assert "speed" in d["distribution"]["verdict"]
    assert main(["md", "steady", "--alpha", "0.9", "--phi", "0.2", "--n", "300", "--trajectory-every", "2"]) == 2


def test_cli_dsmc_steady_distribution(tmp_path, capsys):
    import json

    from deltagas.cli import main

    rc = main(["dsmc", "steady", "--alpha", "0.8", "--n", "2000", "--replicas", "2", "--t-equil", "5", "--t-run",
               "40", "--blocks", "4", "--quiet", "--json", "--distribution", str(tmp_path / "dd"),
               "--figure-formats", "png"])
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["distribution"]["samples"] > 0 and "curves" in d["distribution"]["verdict"]["speed"]
    assert (tmp_path / "dd.png").exists() and (tmp_path / "dd_component.csv").exists()
