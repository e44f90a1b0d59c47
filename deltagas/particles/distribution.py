"""The velocity distribution of the particle simulations beside the Maxwellian and the Sonine forms.

What is measured
----------------
The reduced velocity c = V / v0 (ap1.8), V = v - u the peculiar velocity (u the mean velocity of the
system or replica) and v0 = (2T/m)^(1/2) (ap1.6) at the instantaneous temperature T = m <V^2>/d (2.16), so
<c^2> = d/2 exactly.  Each *record* (one system or replica at one time) gives a histogram of the reduced
speed |c| on [0, c_max) and one of the velocity components c_i on [-c_max, c_max) (all d components
pooled: by isotropy each has the same marginal distribution, and pooling gives d times the samples), in
bins of width dc, plus <c^4> and <c^6>.  Densities are normalised so that they integrate to 1 over all c
(counts / (samples dc)); the fraction beyond c_max is reported, not dropped silently.

Error bars: the records of every replica are cut into ``blocks`` contiguous blocks (a remainder at the
start is dropped); the R x blocks block means are pooled, and each bin's error is their scatter over
sqrt(R blocks) (:func:`deltagas.stats.block_average`, one bin at a time) -- honest for time-correlated
records as long as blocks are longer than the correlation time -- but at least the Poisson error
sqrt(counts) of the bin's total count: in the far tail a block holds a few counts or none, and the scatter
of so few is no estimate of the error (it is zero when no block holds any).

What it is compared with
------------------------
The second Sonine approximation of the seed (ap1.11) with S^(2) of (ap1.12) and, one order further, S^(3):

    f(c) = pi^(-d/2) exp(-c^2) [1 + a2 S2(c^2) + a3 S3(c^2)],   S_p = L_p^(d/2 - 1)  (Laguerre)

so that the reduced speed has the density P(c) = 2 c^(d-1) exp(-c^2) [1 + a2 S2 + a3 S3] / Gamma(d/2), and
one component the marginal

    p(c_x) = pi^(-1/2) exp(-c_x^2) [1 + a2 L_2^(-1/2)(c_x^2) + a3 L_3^(-1/2)(c_x^2)]

(integrate the other d - 1 components with the addition theorem
L_p^(a+b+1)(x + y) = sum_i L_i^(a)(x) L_(p-i)^(b)(y) and the orthogonality of L^(b) on y^b e^-y, a = -1/2,
b = (d - 3)/2; checked by quadrature in the tests).  The curves are f_M (a2 = a3 = 0); for each theory
object the (a2, a3) of ``theory.steady_state(alpha, d)`` (first Sonine: its a2,st and a3 = 0; any theory
that carries a3 -- a second-Sonine one -- draws f_M (1 + a2 S2 + a3 S3)); and the *measured-moment form*
with the a2, a3 of the same records (a_p = <S_p(c^2)> / <S_p^2>_M,
:func:`deltagas.dsmc.observables.sonine_coefficients`).  Every curve is compared bin by bin with its
average over the bin (Gauss-Legendre), not its value at the centre (the tail changes by a factor ~2 across
one bin at c = 3.5).

Verdict (:meth:`VelocityDistribution.verdict`): for each curve, the first c from which the measured density
lies more than 3 error bars off in two consecutive bins (``c_3sigma``), the first c where in addition it is
more than 10 % off (``c_10pct``), and the relative deviations at c = 2, 3, 3.5; and the tail reach: the
largest c up to which every bin has a relative error below 20 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._results import MeanErr, ResultMixin
from .._version import __version__
from ..stats import block_average
from ..theory.gas import sonine_polynomial
from .observers import Observer

#: c at which the verdict quotes relative deviations
VERDICT_C = (2.0, 3.0, 3.5)
#: relative error below which a tail bin counts as measured
TAIL_REL_ERR = 0.2
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


# ------------------------------------------------------------------------------------ theory curves
def speed_density(c, dim, a2=0.0, a3=0.0):
    """Density of the reduced speed c for f = f_M (1 + a2 S2 + a3 S3) (ap1.11)-(ap1.12):
    2 c^(d-1) exp(-c^2) [1 + a2 S2(c^2) + a3 S3(c^2)] / Gamma(d/2)."""
    c = np.asarray(c, dtype=float)
    x = c * c
    shape = 1.0 + a2 * sonine_polynomial(2, x, dim) + a3 * sonine_polynomial(3, x, dim)
    return 2.0 / math.gamma(dim / 2) * c ** (dim - 1) * np.exp(-x) * shape


def component_density(c, a2=0.0, a3=0.0):
    """Marginal density of one component c_x of f = f_M (1 + a2 S2 + a3 S3) in any d:
    pi^(-1/2) exp(-c_x^2) [1 + a2 L_2^(-1/2)(c_x^2) + a3 L_3^(-1/2)(c_x^2)] (module docstring)."""
    c = np.asarray(c, dtype=float)
    x = c * c
    # sonine_polynomial(p, x, dim=1) is L_p^(1/2 - 1) = L_p^(-1/2)
    shape = 1.0 + a2 * sonine_polynomial(2, x, 1) + a3 * sonine_polynomial(3, x, 1)
    return math.pi ** -0.5 * np.exp(-x) * shape


def bin_average(fn, edges):
    """Average of fn over each bin [edges[i], edges[i+1]] (8-point Gauss-Legendre per bin)."""
    e = np.asarray(edges, dtype=float)
    lo, hi = e[:-1, None], e[1:, None]
    x = 0.5 * (hi - lo) * _GL_X[None, :] + 0.5 * (hi + lo)
    return 0.5 * np.sum(_GL_W[None, :] * fn(x), axis=1)


# ------------------------------------------------------------------------------------ the binning
@dataclass(frozen=True)
class VelocityHistogram:
    """Bins of the reduced velocity: width ``dc``, speeds on [0, c_max), components on [-c_max, c_max);
    ``every``: time between records of the DSMC sampler (mean free times, rounded to whole steps)."""

    dc: float = 0.1
    c_max: float = 5.0
    every: float = 0.5

    def __post_init__(self):
        for name in ("dc", "c_max", "every"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"distribution {name} must be a positive number, got {v!r}")
        n = self.c_max / self.dc
        if abs(n - round(n)) > 1e-9 or round(n) < 2:
            raise ValueError(f"distribution c_max = {self.c_max:g} must be a whole number (>= 2) of bins "
                             f"dc = {self.dc:g}")

    @property
    def n_speed(self) -> int:
        return int(round(self.c_max / self.dc))

    @property
    def speed_edges(self) -> np.ndarray:
        return np.arange(self.n_speed + 1) * self.dc

    @property
    def component_edges(self) -> np.ndarray:
        return np.arange(-self.n_speed, self.n_speed + 1) * self.dc

    @property
    def width(self) -> int:
        """Columns of a record: speed counts, component counts, samples, sum c^4, sum c^6."""
        return 3 * self.n_speed + 3

    def parameters(self) -> dict:
        return {"dc": self.dc, "c_max": self.c_max, "every": self.every}

    def rows(self, velocities) -> np.ndarray:
        """Records of velocities (N, d) or replicas (R, N, d): array (R, width) (compiled:
        the compiled ``velocity_records`` of ``deltagas.particles._kernels``)."""
        from ._kernels import velocity_records

        v = np.asarray(velocities, dtype=float)
        if v.ndim == 2:
            v = v[None]
        out = np.zeros((v.shape[0], self.width))
        velocity_records(np.ascontiguousarray(v), self.n_speed, float(self.dc), out)
        return out

    def analyse(self, records, dim, blocks, *, alpha=None, source="", meta=None) -> "VelocityDistribution":
        """The distribution from records (R, K, width) or (K, width) (time order along K)."""
        rec = np.asarray(records, dtype=float)
        if rec.ndim == 2:
            rec = rec[None]
        R, K, W = rec.shape
        if W != self.width:
            raise ValueError(f"records have {W} columns, the histogram {self.width}")
        blocks = int(blocks)
        if K < blocks or blocks < 2:
            raise ValueError(f"the distribution needs at least blocks = {blocks} >= 2 records, got {K}")
        rec = rec[:, K - (K // blocks) * blocks:]  # as block_average: drop a remainder at the start
        ns = self.n_speed
        N = rec[:, :, 3 * ns]
        speed = rec[:, :, :ns] / (N[..., None] * self.dc)
        comp = rec[:, :, ns:3 * ns] / (dim * N[..., None] * self.dc)
        m4 = rec[:, :, 3 * ns + 1] / N
        m6 = rec[:, :, 3 * ns + 2] / N
        from ..dsmc.observables import sonine_coefficients

        a2, a3 = sonine_coefficients(np.full_like(m4, dim / 2), m4, m6, dim)

        def pooled(x):  # (R, K') -> MeanErr over R * blocks pooled block means
            return block_average(x.reshape(-1), R * blocks)

        def per_bin(x, counts, norm):
            est = [pooled(x[:, :, b]) for b in range(x.shape[2])]
            poisson = np.sqrt(counts.sum(axis=(0, 1))) / norm
            return [e.mean for e in est], [max(e.err, float(p)) for e, p in zip(est, poisson)]

        sp, sp_err = per_bin(speed, rec[:, :, :ns], N.sum() * self.dc)
        cp, cp_err = per_bin(comp, rec[:, :, ns:3 * ns], dim * N.sum() * self.dc)
        outside = 1.0 - float(rec[:, :, :ns].sum() / N.sum())
        return VelocityDistribution(
            dim=int(dim), alpha=alpha, source=source, dc=self.dc, c_max=self.c_max,
            speed_edges=self.speed_edges.tolist(), speed=sp, speed_err=sp_err,
            component_edges=self.component_edges.tolist(), component=cp, component_err=cp_err,
            a2=pooled(a2), a3=pooled(a3), records=int(R * rec.shape[1]), samples=int(N.sum()), blocks=R * blocks,
            outside=outside, meta=dict(meta or {}))


def default_theories() -> list:
    """The theories the distribution is drawn beside by default: every registered theory whose homogeneous
    steady state can be computed (first Sonine, and a second-Sonine theory once registered)."""
    from ..theory import THEORIES, make_theory

    out = []
    for name in THEORIES:
        try:
            th = make_theory(name)
            th.steady_state(0.9, 2)
        except (ValueError, TypeError, NotImplementedError):
            continue
        out.append(th)
    return out


def as_histogram(distribution) -> VelocityHistogram | None:
    """``distribution`` argument of the runs: False/None (off), True (default bins), a dict of
    :class:`VelocityHistogram` fields, or a VelocityHistogram."""
    if distribution is None or distribution is False:
        return None
    if distribution is True:
        return VelocityHistogram()
    if isinstance(distribution, VelocityHistogram):
        return distribution
    if isinstance(distribution, dict):
        return VelocityHistogram(**distribution)
    raise ValueError(f"distribution must be True/False, a dict of bins or a VelocityHistogram, got {distribution!r}")


# ------------------------------------------------------------------------------------ the DSMC sampler
class DSMCSampler:
    """Records of a homogeneous DSMC run every ``stride`` steps (``histogram.every`` mean free times of
    ``dtau`` each), kept like the run's other records: an array indexed by the global record number,
    rewritten beyond the snapshot on resume, so the result does not depend on chunking or interruptions."""

    def __init__(self, histogram: VelocityHistogram, dtau, n_steps):
        self.histogram = histogram
        self.stride = max(1, int(round(histogram.every / dtau)))
        self.n_records = int(n_steps) // self.stride

    def empty(self, replicas) -> np.ndarray:
        return np.zeros((replicas, self.n_records, self.histogram.width))

    def segments(self, step0, n):
        """(start, length) pieces of the steps [step0, step0 + n), cut after every multiple of the stride."""
        out, s, end = [], int(step0), int(step0) + int(n)
        while s < end:
            nxt = min(end, (s // self.stride + 1) * self.stride)
            out.append((s, nxt - s))
            s = nxt
        return out

    def record(self, velocities, step, out):
        """After step ``step`` (steps done): store the record if it is a multiple of the stride."""
        if step % self.stride == 0 and 0 < step // self.stride <= self.n_records:
            out[:, step // self.stride - 1] = self.histogram.rows(velocities)

    def analyse(self, records, steps_done, n_equil, dim, blocks, **kw) -> "VelocityDistribution":
        """Records after the equilibration (state after step >= n_equil) up to the steps done."""
        # record j holds the state after step (j + 1) stride: keep those from step n_equil on
        first = max(0, -(-int(n_equil) // self.stride) - 1)
        last = min(self.n_records, int(steps_done) // self.stride)
        return self.histogram.analyse(records[:, first:last], dim, blocks, **kw)


# ------------------------------------------------------------------------------------ the MD observer
class MDDistribution(Observer):
    """The velocity distribution of an MD run: one record per sampling step (``observers=[...]`` of
    :func:`deltagas.md.run_steady`); :meth:`result` analyses them with the run's blocks."""

    name = "distribution"

    def __init__(self, histogram: VelocityHistogram | None = None):
        self.histogram = histogram or VelocityHistogram()

    def bind(self, run, tau):
        super().bind(run, tau)
        self.blocks = int(self.run_parameters.get("blocks", 16))
        self.rows = np.zeros((self.n_samples, self.histogram.width))

    def parameters(self):
        h = self.histogram.parameters()
        h.pop("every")
        return h

    def observe(self, engine, step, sampling):
        if sampling:
            self.rows[step - self.n_equil - 1] = self.histogram.rows(engine.velocities)[0]

    def arrays(self):
        return {"rows": self.rows}  # written row by row: no copy (observers.py)

    def load_arrays(self, arrays):
        self.rows = np.array(arrays["rows"])

    def result(self) -> "VelocityDistribution":
        """The measured distribution of the sampled frames, with block errors, as a :class:`VelocityDistribution`."""
        p = self.run_parameters
        return self.histogram.analyse(self.rows, p["dim"], self.blocks, alpha=p.get("alpha"), source="MD",
                                      meta={"kind": self.run_kind, "n": p.get("n"), "phi": p.get("phi")})


# ------------------------------------------------------------------------------------ the result
@dataclass
class VelocityDistribution(ResultMixin):
    """Measured densities of the reduced speed (``speed`` on ``speed_edges``) and of one component
    (``component`` on ``component_edges``) with their errors, and the a2, a3 of the same records."""

    dim: int
    alpha: float | None
    source: str
    dc: float
    c_max: float
    speed_edges: list
    speed: list
    speed_err: list
    component_edges: list
    component: list
    component_err: list
    a2: MeanErr
    a3: MeanErr
    records: int
    samples: int
    blocks: int
    outside: float
    meta: dict = field(default_factory=dict)
    version: str = __version__

    # ---------------------------------------------------------------- curves
    def curves(self, theories=()) -> dict:
        """label -> (a2, a3): f_M, each theory's steady state (``theory.steady_state(alpha, dim)``) and the
        measured-moment form."""
        from ..theory import resolve_theory

        out = {"f_M": (0.0, 0.0)}
        for th in theories:
            th = resolve_theory(th) if th is None or isinstance(th, str) else th  # any object with steady_state
            if self.alpha is None:
                raise ValueError("a theory curve needs the run's alpha")
            st = th.steady_state(self.alpha, self.dim)
            name = th.describe().get("name", type(th).__name__)
            out[name] = (float(st.a2), float(getattr(st, "a3", 0.0) or 0.0))
        out["measured a2, a3"] = (self.a2.mean, self.a3.mean)
        return out

    def expected(self, a2, a3, which="speed") -> np.ndarray:
        """Bin averages of the Sonine form with (a2, a3) on the bins of ``which`` (speed or component)."""
        if which == "speed":
            return bin_average(lambda c: speed_density(c, self.dim, a2, a3), self.speed_edges)
        return bin_average(lambda c: component_density(c, a2, a3), self.component_edges)

    def _arrays(self, which):
        if which == "speed":
            return np.asarray(self.speed_edges), np.asarray(self.speed), np.asarray(self.speed_err)
        return np.asarray(self.component_edges), np.asarray(self.component), np.asarray(self.component_err)

    def tail_reach(self, which="speed", rel_err=TAIL_REL_ERR) -> float:
        """Largest c such that every bin lying (in |c|) below it has a measured density with a relative error
        below ``rel_err``."""
        e, m, s = self._arrays(which)
        inner = np.minimum(np.abs(e[:-1]), np.abs(e[1:]))
        outer = np.maximum(np.abs(e[:-1]), np.abs(e[1:]))
        good = (m > 0) & (s < rel_err * m)
        return float(inner[~good].min()) if (~good).any() else float(outer.max())

    def verdict(self, theories=(), which="speed") -> dict:
        """Per curve: ``c_3sigma``, ``c_10pct`` (None if never), the relative deviations at
        :data:`VERDICT_C` (measured / curve - 1 with its error), and ``chi2_per_bin``; plus ``tail_reach``."""
        e, m, s = self._arrays(which)
        lo = e[:-1]
        if which != "speed":  # the positive half: c_x >= 0
            keep = lo >= 0
            e_lo, m_, s_ = lo[keep], m[keep], s[keep]
        else:
            e_lo, m_, s_ = lo, m, s
        out = {"which": which, "tail_reach": self.tail_reach(which), "curves": {}}
        for label, (a2, a3) in self.curves(theories).items():
            th = self.expected(a2, a3, which)
            th_ = th[keep] if which != "speed" else th
            with np.errstate(divide="ignore", invalid="ignore"):
                z = np.where(s_ > 0, (m_ - th_) / s_, 0.0)
                rel = m_ / th_ - 1.0
            off3 = np.abs(z) > 3
            two = off3[:-1] & off3[1:]
            c3 = float(e_lo[np.argmax(two)]) if two.any() else None
            ten = two & (np.abs(rel[:-1]) > 0.1)
            c10 = float(e_lo[np.argmax(ten)]) if ten.any() else None
            at = {}
            for c in VERDICT_C:
                i = int(np.searchsorted(e_lo, c, side="right") - 1)
                if 0 <= i < m_.size and m_[i] > 0:
                    at[f"{c:g}"] = {"rel": float(rel[i]), "err": float(s_[i] / th_[i])}
            ok = s_ > 0
            out["curves"][label] = {"a2": a2, "a3": a3, "c_3sigma": c3, "c_10pct": c10, "rel_at": at,
                                    "chi2_per_bin": float(np.mean(z[ok] ** 2)) if ok.any() else None}
        return out

    # ---------------------------------------------------------------- output
    def csv_rows(self, theories=(), which="speed"):
        e, m, s = self._arrays(which)
        curves = self.curves(theories)
        cols = [self.expected(a2, a3, which) for a2, a3 in curves.values()]
        header = ["c_lo", "c_hi", "density", "err"] + [f"expected[{k}]" for k in curves]
        rows = [[float(e[i]), float(e[i + 1]), float(m[i]), float(s[i])] + [float(c[i]) for c in cols]
                for i in range(m.size)]
        return header, rows

    def write(self, stem, theories=(), formats=("png", "pdf")) -> list[Path]:
        """``STEM_speed.csv``, ``STEM_component.csv`` and the figure ``STEM.<format>``."""
        from ..io import write_csv

        stem = Path(stem)
        files = []
        for which in ("speed", "component"):
            header, rows = self.csv_rows(theories, which)
            files.append(write_csv(stem.with_name(f"{stem.name}_{which}.csv"), header, rows))
        files += distribution_figure(self, stem, theories, formats)
        return files


_COLOURS = {"f_M": "0.45"}
_STYLES = ["C0", "C3", "C2", "C4", "C5"]


def distribution_figure(dist: VelocityDistribution, path, theories=(), formats=("png", "pdf"), title=None):
    """Speed (top) and one component (bottom): the density on linear and logarithmic axes, and its ratio
    to f_M, with every curve of :meth:`VelocityDistribution.curves` (bin averages)."""
    from ..io import pyplot, save_figure

    plt = pyplot()
    curves = dist.curves(theories)
    fig, axes = plt.subplots(2, 3, figsize=(13.5, 7.6))
    for row, which in enumerate(("speed", "component")):
        e, m, s = dist._arrays(which)
        mid = 0.5 * (e[1:] + e[:-1])
        fm = dist.expected(0.0, 0.0, which)
        good = m > 0
        for col, ax in enumerate(axes[row]):
            for q, (label, (a2, a3)) in enumerate(curves.items()):
                y = dist.expected(a2, a3, which)
                colour = _COLOURS.get(label, _STYLES[q % len(_STYLES)])
                ls = "--" if label.startswith("measured") else "-"
                lab = label if label == "f_M" else f"{label} (a2={a2:.4f}, a3={a3:.4f})"
                ax.plot(mid, y / fm if col == 2 else y, ls, color=colour, lw=1.2, label=lab)
            yy = m / fm if col == 2 else m
            ee = s / fm if col == 2 else s
            ax.errorbar(mid[good], yy[good], ee[good], fmt="o", ms=2.2, color="k", elinewidth=0.8,
                        label=f"{dist.source or 'simulation'} (1 s.e.)")
            xl = "|c|" if which == "speed" else "c_x"
            ax.set_xlabel(f"{xl} = {'|V|' if which == 'speed' else 'V_x'} / v0")
            if col == 1:
                ax.set_yscale("log")
                ax.set_ylim(max(1e-12, 0.3 * np.min(m[good & (s < m)]) if np.any(good & (s < m)) else 1e-12), None)
            if col == 2:
                ax.axhline(1.0, color="0.7", lw=0.6)
                reach = dist.tail_reach(which)
                ax.set_ylim(0.0, 2.0)
                ax.set_xlim(0 if which == "speed" else -reach - 0.2, reach + 0.2)
                ax.set_ylabel("density / f_M")
            else:
                ax.set_ylabel("P(|c|)" if which == "speed" else "p(c_x)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=min(len(labels), 3), fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 0.955))
    ttl = title or (f"{dist.source} velocity distribution, d = {dist.dim}"
                    + (f", alpha = {dist.alpha:g}" if dist.alpha is not None else "")
                    + f": {dist.samples:.3g} velocities in {dist.records} records")
    fig.suptitle(ttl, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    return save_figure(fig, path, formats)


def validation_figures(records, fig_dir, formats=("png", "pdf"), theories=()) -> list[Path]:
    """The figures ``velocity_distribution_d<d>`` (and their CSVs) of ``deltagas validate``: one per DSMC
    steady-state job record that measured the distribution (``distribution=True``)."""
    files = []
    for rec in records:
        d = (rec.get("results") or {}).get("distribution")
        if not d:
            continue
        dist = VelocityDistribution.from_dict(d)
        files += dist.write(Path(fig_dir) / f"velocity_distribution_d{dist.dim}", theories, formats)
    return files
