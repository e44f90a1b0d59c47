"""Structure of particle states through freud: the pair correlation g(r), its contact value g(sigma+), and the
static structure factor S(k).

Definitions
-----------
* g(r) counts ordered pairs at distance r: g_b = C_b / (N n V_b) with C_b the pairs (i, j != i) in bin b,
  n = N/V and V_b the volume (area) of the spherical shell of the bin -- the normalisation of freud's
  ``freud.density.RDF`` (``normalization_mode = 'exact'``; checked against it), so g -> (N - 1)/N at
  large r.  g(r) out to ``r_max`` comes from ``freud.density.RDF`` (at most :data:`RDF_MAX_BINS`
  bins: building one costs time growing as the cube of its bins); the fine contact bins from freud's
  neighbour search with the distances recomputed in double precision (:func:`pair_distances`).  This is the normalisation in
  which the collision frequency of an equilibrium fluid is exactly nu = chi nu_B with nu_B at the density
  n = N/V, so g(sigma+) and the MD's chi from the collision frequency estimate the same number.
* The contact value g(sigma+) by extrapolation: on fine bins of width ``contact_dr`` over
  [sigma, sigma + contact_window], the polynomial g(r) = sum_{j <= degree} c_j (r - sigma)^j is fitted by
  least squares to the bin averages (each model bin value is the exact average of the polynomial over the
  shell, weight r^(d-1)), and g(sigma+) = c_0.  Defaults (``ContactFit``): window 0.3 sigma, bins of
  0.005 sigma, degree 3 -- chosen on elastic disks at phi = 0.2 and 0.4 (N = 2000, 6000 configurations),
  where it agrees with chi from the collision frequency within 0.6 and 0.1 error bars, while degree 1 is
  biased low already over 0.1 sigma at phi = 0.4 and degree 2 over 0.3 sigma (docs/particles.md).  The error bar is the block error of the per-configuration fits (the fit is linear
  in the data, so the mean of the fits is the fit of the mean).
* S(k) = |sum_j exp(i k . r_j)|^2 / N averaged over the reciprocal-lattice vectors of the periodic box in
  bins of |k| (:class:`freud.diffraction.StaticStructureFactorDirect`, which samples ``k_points`` vectors
  with uniform radial density; freud draws them at random, unseeded, so S(k) is reproducible only within its
  error bars -- the one number of a resumed run that is not bit-identical).  freud's direct method is
  three-dimensional only; a disk configuration is
  placed in a box whose third side is shorter than 2 pi / k_max, so that only k_z = 0 vectors lie below
  k_max: the two-dimensional S(k) exactly.

:class:`StructureObserver` measures both during an MD run (``observers=[...]`` of
:func:`deltagas.md.run_steady`): g(r) at every ``every``-th sampling step, S(k) on ``sk_configurations``
configurations spread over the sampling; :meth:`StructureObserver.result` returns a
:class:`StructureResult` (``chi_contact``, the curves, CSV and figure).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._results import MeanErr, ResultMixin
from .._version import __version__
from ..stats import block_average
from . import require
from .observers import Observer

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


#: threads of freud's computations.  One: on a machine shared with other jobs, freud's thread pool was seen to
#: stall a 3 ms g(r) for 15 s, and one thread is as fast as two at the system sizes of the MD runs here.
FREUD_THREADS = 1


def _freud():
    require("freud", "freud-analysis", "g(r) and S(k)")
    import freud

    return freud


def ball_volume(r, dim):
    """Volume (area) of a d-ball of radius r."""
    return math.pi ** (dim / 2) / math.gamma(dim / 2 + 1) * np.asarray(r, dtype=float) ** dim


def _system(positions, box):
    """(freud box, points (N, 3) centred on the origin) of positions in [0, L)^d."""
    fr = _freud()
    pos = np.asarray(positions, dtype=float)
    L = np.asarray(box, dtype=float).reshape(-1)
    d = pos.shape[1]
    pts = np.zeros((pos.shape[0], 3))
    pts[:, :d] = pos - 0.5 * L
    fbox = fr.box.Box(L[0], L[1], L[2] if d == 3 else 0.0, is2D=(d == 2))
    return fbox, pts


def pair_distances(positions, box, r_max) -> np.ndarray:
    """Distances below ``r_max`` of all pairs i < j of positions (N, d) in the periodic box: the neighbour search
    by freud (``freud.locality.AABBQuery``), the distances recomputed in double precision (minimum image),
    so that binning them is exact."""
    fr = _freud()
    pos = np.asarray(positions, dtype=float)
    L = np.asarray(box, dtype=float)
    if r_max >= 0.5 * L.min():
        raise ValueError(f"r_max = {r_max:g} must be below half the shortest box side ({0.5 * L.min():g})")
    fbox, pts = _system(pos, L)
    with fr.parallel.NumThreads(FREUD_THREADS):
        nl = fr.locality.AABBQuery(fbox, pts).query(pts, {"r_max": float(r_max) * (1 + 1e-6),
                                                          "exclude_ii": True}).toNeighborList()
    i, j = np.asarray(nl.query_point_indices), np.asarray(nl.point_indices)
    keep = i < j
    i, j = i[keep], j[keep]
    dr = pos[i] - pos[j]
    dr -= L * np.round(dr / L)
    r = np.sqrt(np.sum(dr * dr, axis=1))
    return r[r < r_max]


#: freud's RDF costs time growing as the cube of its bins to build (0.01 s for 100, 5 s for 800) and refuses
#: more than about a thousand: the g(r) grid uses at most this many, and the objects are built once
RDF_MAX_BINS = 100


@functools.lru_cache(maxsize=32)
def _rdf(bins, r_min, r_max):
    return _freud().density.RDF(bins=bins, r_max=r_max, r_min=r_min)


def rdf_counts(positions, box, edges) -> np.ndarray:
    """Ordered pairs per bin of a uniform grid ``edges`` (at most :data:`RDF_MAX_BINS` bins) by
    ``freud.density.RDF`` (its ``bin_counts``; freud bins in single precision, so a pair within ~1e-7 of
    an edge may land in the neighbouring bin)."""
    fr = _freud()
    e = np.asarray(edges, dtype=float)
    nb = e.size - 1
    if nb < 1 or nb > RDF_MAX_BINS or not np.allclose(np.diff(e), e[1] - e[0], rtol=1e-9, atol=0):
        raise ValueError(f"edges must be a uniform grid of 1 to {RDF_MAX_BINS} bins, got {nb} bins")
    L = np.asarray(box, dtype=float)
    if e[-1] >= 0.5 * L.min():
        raise ValueError(f"r_max = {e[-1]:g} must be below half the shortest box side ({0.5 * L.min():g})")
    rdf = _rdf(nb, float(e[0]), float(e[-1]))
    with fr.parallel.NumThreads(FREUD_THREADS):
        rdf.compute(system=_system(positions, L), reset=True)
    return np.asarray(rdf.bin_counts, dtype=float)


def pair_counts(positions, box, edges, distances=None) -> np.ndarray:
    """Ordered pairs (i, j != i) per distance bin ``edges`` of positions (N, d) in the periodic box (twice the
    pairs i < j of :func:`pair_distances`, or of the given ``distances``)."""
    e = np.asarray(edges, dtype=float)
    if e.size < 2 or np.any(np.diff(e) <= 0):
        raise ValueError("edges must increase")
    if distances is None:
        distances = pair_distances(positions, box, float(e[-1]))
    return 2.0 * np.histogram(distances, e)[0]


def g_of_r(counts, edges, n, volume, dim) -> np.ndarray:
    """g_b = C_b / (N n V_b) with n = N / V (freud's 'exact' normalisation; module docstring)."""
    shell = np.diff(ball_volume(np.asarray(edges, dtype=float), dim))
    return np.asarray(counts, dtype=float) / (n * (n / volume) * shell)


def structure_factor(positions, box, k_max, bins, k_points=5000):
    """(k bin centres, S(k)) of one configuration by freud's direct method (2-d: the thin-box embedding of
    the module docstring); ``k_points``: number of k vectors sampled (0: all).  Bins below the smallest
    wave number of the box, 2 pi / L, are NaN."""
    fr = _freud()
    pos = np.asarray(positions, dtype=float)
    L = np.asarray(box, dtype=float)
    d = pos.shape[1]
    pts = np.zeros((pos.shape[0], 3))
    pts[:, :d] = pos - 0.5 * L
    lz = L[2] if d == 3 else 0.9 * 2 * math.pi / float(k_max)
    sf = fr.diffraction.StaticStructureFactorDirect(bins=int(bins), k_max=float(k_max), k_min=0.0,
                                                    num_sampled_k_points=int(k_points))
    with fr.parallel.NumThreads(FREUD_THREADS):
        sf.compute(system=(fr.box.Box(L[0], L[1], lz), pts), reset=True)
    k = np.asarray(sf.bin_centers, dtype=float)
    S = np.asarray(sf.S_k, dtype=float).copy()
    S[k < 2 * math.pi / float(np.min(L))] = np.nan  # below the smallest k of the box (k = 0 has S = N)
    return k, S


# ------------------------------------------------------------------------------------ contact value
@dataclass(frozen=True)
class ContactFit:
    """The extrapolation g(sigma+) = c_0 of a polynomial of ``degree`` in (r - sigma) fitted over
    [sigma, sigma + window] on bins of ``dr`` (units of sigma)."""

    window: float = 0.3
    dr: float = 0.005
    degree: int = 3

    def __post_init__(self):
        if not (self.window > 0 and self.dr > 0 and self.window / self.dr >= self.degree + 2):
            raise ValueError(f"contact fit needs window > 0, dr > 0 and at least degree + 2 bins, got "
                             f"window={self.window!r}, dr={self.dr!r}, degree={self.degree!r}")
        if not (isinstance(self.degree, int) and 0 <= self.degree <= 4):
            raise ValueError(f"contact fit degree must be an integer 0..4, got {self.degree!r}")

    def edges(self, sigma=1.0) -> np.ndarray:
        m = int(round(self.window / self.dr))
        return sigma * (1.0 + np.arange(m + 1) * self.dr)

    def design(self, edges, sigma, dim) -> np.ndarray:
        """A[b, j] = average of (r - sigma)^j over bin b with weight r^(d-1)."""
        e = np.asarray(edges, dtype=float)
        lo, hi = e[:-1, None], e[1:, None]
        r = 0.5 * (hi - lo) * _GL_X[None, :] + 0.5 * (hi + lo)
        w = _GL_W[None, :] * r ** (dim - 1)
        return np.stack([np.sum(w * (r - sigma) ** j, axis=1) / np.sum(w, axis=1) for j in range(self.degree + 1)],
                        axis=1)

    def coefficients(self, g_rows, edges, sigma, dim) -> np.ndarray:
        """Least-squares c_j for each row of bin values (K, B) -> (K, degree + 1)."""
        A = self.design(edges, sigma, dim)
        g = np.atleast_2d(np.asarray(g_rows, dtype=float))
        return np.linalg.lstsq(A, g.T, rcond=None)[0].T


# ------------------------------------------------------------------------------------ the observer
@dataclass(frozen=True)
class StructureBins:
    """g(r) on [0, r_max) in bins of ``dr`` (units of sigma; r_max is capped below half the box and at
    :data:`RDF_MAX_BINS` bins), the contact
    fit, and S(k) up to ``k_max`` (1/sigma) in ``k_bins`` bins from ``k_points`` sampled vectors on
    ``sk_configurations`` configurations."""

    r_max: float = 5.0
    dr: float = 0.05
    contact: ContactFit = ContactFit()
    k_max: float = 20.0
    k_bins: int = 200
    k_points: int = 5000
    sk_configurations: int = 16

    def parameters(self) -> dict:
        return {"r_max": self.r_max, "dr": self.dr, "contact_window": self.contact.window,
                "contact_dr": self.contact.dr, "contact_degree": self.contact.degree, "k_max": self.k_max,
                "k_bins": self.k_bins, "k_points": self.k_points, "sk_configurations": self.sk_configurations}


class StructureObserver(Observer):
    """g(r) (every ``every``-th sampling step), its contact value and S(k) of an MD run."""

    name = "structure"

    def __init__(self, bins: StructureBins | None = None, every: int = 1):
        _freud()
        self.bins = bins or StructureBins()
        if isinstance(every, bool) or int(every) != every or int(every) < 1:
            raise ValueError(f"structure every must be an integer >= 1 (sampling steps), got {every!r}")
        self.every = int(every)

    def bind(self, run, tau):
        super().bind(run, tau)
        p = self.run_parameters
        self.dim = int(p["dim"])
        self.sigma = float(p.get("sigma", 1.0))
        self.blocks = int(p.get("blocks", 16))
        self.n_rows = self.n_samples // self.every
        if self.n_rows < 2 * self.blocks:
            raise ValueError(f"structure: {self.n_rows} configurations (samples / every) are fewer than 2 blocks "
                             f"= {2 * self.blocks}; lower structure every")
        b = self.bins
        self.r_edges = None  # set with the box at the first configuration
        self.c_edges = b.contact.edges(self.sigma)
        n_sk = min(b.sk_configurations, self.n_rows)
        self.sk_at = set(int(x) for x in np.linspace(0, self.n_rows - 1, n_sk).round())
        self.g = None
        self.gc = np.zeros((self.n_rows, self.c_edges.size - 1))
        self.sk = np.zeros((len(self.sk_at), b.k_bins))
        self.k = np.zeros(b.k_bins)

    def parameters(self):
        return dict(self.bins.parameters(), every=self.every)

    def _grid(self, box):
        r_max = min(self.bins.r_max * self.sigma, 0.5 * float(np.min(box)) * (1 - 1e-9))
        m = min(RDF_MAX_BINS, int(math.floor(r_max / (self.bins.dr * self.sigma))))
        return np.linspace(0.0, m * self.bins.dr * self.sigma, m + 1)

    def observe(self, engine, step, sampling):
        if not sampling:
            return
        s = step - self.n_equil - 1
        if (s + 1) % self.every:
            return
        row = (s + 1) // self.every - 1
        if row >= self.n_rows:
            return
        pos, box = engine.positions, engine.box
        if self.g is None:
            self.r_edges = self._grid(box)
            self.g = np.zeros((self.n_rows, self.r_edges.size - 1))
        n, vol = engine.n, float(np.prod(box))
        self.g[row] = g_of_r(rdf_counts(pos, box, self.r_edges), self.r_edges, n, vol, self.dim)
        self.gc[row] = g_of_r(pair_counts(pos, box, self.c_edges), self.c_edges, n, vol, self.dim)
        if row in self.sk_at:
            j = sorted(self.sk_at).index(row)
            k_max = self.bins.k_max / self.sigma
            self.k, self.sk[j] = structure_factor(pos, box, k_max, self.bins.k_bins, self.bins.k_points)

    def arrays(self):
        out = {"gc": self.gc, "sk": self.sk, "k": self.k}  # written row by row: no copies (observers.py)
        if self.g is not None:
            out.update(g=self.g, r_edges=self.r_edges)
        return out

    def load_arrays(self, arrays):
        self.gc, self.sk, self.k = (np.array(arrays[k]) for k in ("gc", "sk", "k"))
        if "g" in arrays:
            self.g, self.r_edges = np.array(arrays["g"]), np.array(arrays["r_edges"])

    def result(self) -> "StructureResult":
        if self.g is None:
            raise ValueError("structure: no configuration was sampled")
        return analyse(self.g, self.r_edges, self.gc, self.c_edges, self.k, self.sk, self.bins.contact, self.dim,
                       self.sigma, self.blocks, meta={"kind": self.run_kind, **{k: self.run_parameters.get(k) for k in
                                                                               ("alpha", "phi", "n", "dim", "seed")}})


def _per_bin(rows, blocks):
    est = [block_average(rows[:, b], blocks) for b in range(rows.shape[1])]
    return [e.mean for e in est], [e.err for e in est]


def analyse(g, r_edges, gc, c_edges, k, sk, fit: ContactFit, dim, sigma, blocks, meta=None) -> "StructureResult":
    """Block averages of the g(r) rows, the contact fit per configuration, S(k) over its configurations."""
    g_m, g_e = _per_bin(g, blocks)
    gc_m, gc_e = _per_bin(gc, blocks)
    coef = fit.coefficients(gc, c_edges, sigma, dim)
    chi = block_average(coef[:, 0], blocks)
    slope = block_average(coef[:, 1], blocks) if fit.degree >= 1 else MeanErr(float("nan"), float("nan"))
    nsk = sk.shape[0]
    s_m = sk.mean(axis=0) if nsk else np.full(k.size, np.nan)
    s_e = sk.std(axis=0, ddof=1) / math.sqrt(nsk) if nsk > 1 else np.full(k.size, np.nan)
    return StructureResult(
        dim=int(dim), sigma=float(sigma), r_edges=np.asarray(r_edges).tolist(), g=g_m, g_err=g_e,
        contact_edges=np.asarray(c_edges).tolist(), g_contact_bins=gc_m, g_contact_bins_err=gc_e,
        chi_contact=chi, contact_slope=slope,
        contact_fit={"window": fit.window, "dr": fit.dr, "degree": fit.degree,
                     "coefficients": coef.mean(axis=0).tolist(),
                     "method": f"least-squares polynomial of degree {fit.degree} in (r - sigma) fitted to the "
                               f"shell averages over [sigma, sigma + {fit.window:g} sigma], g(sigma+) = c_0"},
        k=np.asarray(k).tolist(), S=np.asarray(s_m).tolist(), S_err=np.asarray(s_e).tolist(), configurations=int(g.shape[0]),
        sk_configurations=int(nsk), blocks=int(blocks), meta=dict(meta or {}))


@dataclass
class StructureResult(ResultMixin):
    """g(r) (``r_edges``, ``g``, ``g_err``), the fine contact bins and the extrapolated ``chi_contact`` =
    g(sigma+) (MeanErr), S(k) (``k``, ``S``, ``S_err``); ``references`` holds what it is compared with
    (filled by :meth:`compare`)."""

    dim: int
    sigma: float
    r_edges: list
    g: list
    g_err: list
    contact_edges: list
    g_contact_bins: list
    g_contact_bins_err: list
    chi_contact: MeanErr
    contact_slope: MeanErr
    contact_fit: dict
    k: list
    S: list
    S_err: list
    configurations: int
    sk_configurations: int
    blocks: int
    meta: dict = field(default_factory=dict)
    references: dict = field(default_factory=dict)
    version: str = __version__

    def compare(self, md_result=None, phi=None) -> dict:
        """chi_contact beside chi of the equation of state (Henderson d = 2, Carnahan-Starling d = 3:
        :func:`deltagas.theory.gas.chi_eos`) and, given an MD steady result, beside its chi from the collision
        frequency and from the virial.  Stores and returns ``references``."""
        from ..theory.gas import chi_eos

        phi = phi if phi is not None else (getattr(md_result, "phi", None) or self.meta.get("phi"))
        ref = {"chi_contact": {"mean": self.chi_contact.mean, "err": self.chi_contact.err}}
        if phi is not None:
            ref["chi_eos"] = float(chi_eos(phi, self.dim))
            ref["eos"] = "Henderson" if self.dim == 2 else "Carnahan-Starling"
        if md_result is not None:
            for name, attr in (("chi_collision_frequency", "chi"), ("chi_virial", "chi_virial")):
                v = getattr(md_result, attr)
                ref[name] = {"mean": v.mean, "err": v.err}
                diff = self.chi_contact.mean - v.mean
                ref[f"{name}_sigmas"] = diff / math.hypot(self.chi_contact.err, v.err) if v.err > 0 else None
        self.references = ref
        return ref

    def csv_rows(self):
        e = np.asarray(self.r_edges)
        return (["r_lo", "r_hi", "g", "err"],
                [[float(e[i]), float(e[i + 1]), self.g[i], self.g_err[i]] for i in range(len(self.g))])

    def write(self, stem, formats=("png", "pdf")) -> list[Path]:
        """``STEM_gr.csv``, ``STEM_contact.csv``, ``STEM_sk.csv`` and the figure ``STEM.<format>``."""
        from ..io import write_csv

        stem = Path(stem)
        files = [write_csv(stem.with_name(f"{stem.name}_gr.csv"), *self.csv_rows())]
        ce = np.asarray(self.contact_edges)
        files.append(write_csv(stem.with_name(f"{stem.name}_contact.csv"), ["r_lo", "r_hi", "g", "err"],
                               [[float(ce[i]), float(ce[i + 1]), self.g_contact_bins[i], self.g_contact_bins_err[i]]
                                for i in range(len(self.g_contact_bins))]))
        files.append(write_csv(stem.with_name(f"{stem.name}_sk.csv"), ["k", "S", "err"],
                               [[self.k[i], self.S[i], self.S_err[i]] for i in range(len(self.k))]))
        files += structure_figure(self, stem, formats)
        return files


def structure_figure(res: StructureResult, path, formats=("png", "pdf")):
    """g(r); the contact region with the fit, g(sigma+) and the chi it is compared with; S(k)."""
    from ..io import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    e = np.asarray(res.r_edges) / res.sigma
    mid = 0.5 * (e[1:] + e[:-1])
    ax[0].errorbar(mid, res.g, res.g_err, fmt="-", lw=1, color="k", ecolor="0.6")
    ax[0].axhline(1.0, color="0.7", lw=0.6)
    ax[0].set_xlabel("r / sigma")
    ax[0].set_ylabel("g(r)")
    ce = np.asarray(res.contact_edges)
    cm = 0.5 * (ce[1:] + ce[:-1])
    ax[1].errorbar((cm - res.sigma) / res.sigma, res.g_contact_bins, res.g_contact_bins_err, fmt="o", ms=2.5,
                   color="k", label="shell averages")
    coef = np.asarray(res.contact_fit["coefficients"])
    x = np.linspace(0, ce[-1] - res.sigma, 100)
    ax[1].plot(x / res.sigma, sum(c * x**j for j, c in enumerate(coef)), "C0-",
               label=f"degree-{res.contact_fit['degree']} fit")
    ax[1].errorbar([0], [res.chi_contact.mean], [res.chi_contact.err], fmt="s", color="C0", ms=5,
                   label=f"g(sigma+) = {res.chi_contact.mean:.5f} +- {res.chi_contact.err:.1g}")
    ref = res.references
    for key, colour, lab in (("chi_eos", "C3", ref.get("eos", "EOS")),
                             ("chi_collision_frequency", "C2", "chi from the collision frequency"),
                             ("chi_virial", "C1", "chi from the virial")):
        if key in ref:
            v = ref[key]["mean"] if isinstance(ref[key], dict) else ref[key]
            ax[1].axhline(v, color=colour, lw=0.9, ls="--", label=f"{lab}: {v:.5f}")
    ax[1].set_xlabel("(r - sigma) / sigma")
    ax[1].set_ylabel("g(r) near contact")
    ax[1].legend(fontsize=7)
    k = np.asarray(res.k) * res.sigma
    ok = np.isfinite(res.S)
    ax[2].plot(k[ok], np.asarray(res.S)[ok], "k-", lw=1)
    ax[2].axhline(1.0, color="0.7", lw=0.6)
    ax[2].set_xlabel("k sigma")
    ax[2].set_ylabel("S(k)")
    s_ok = np.asarray(res.S)[ok & (k > 0)]
    if s_ok.size:
        ax[2].set_ylim(0, max(2.5, float(np.nanpercentile(s_ok, 99.5)) * 1.1))
    m = res.meta
    fig.suptitle(f"structure, d = {res.dim}" + "".join(f", {k} = {m[k]:g}" for k in ("alpha", "phi") if m.get(k) is not None)
                 + f" ({res.configurations} configurations, S(k) from {res.sk_configurations})", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path, formats)
