"""Normal solutions of singular linear first-order ODEs in Delta*.

Every coefficient of the theory obeys an equation of the form

    eps(x) * x dy/dx = p(x) + q(x) * y,        x = Delta* >= 0,                          (*)

(the a2 equation (ap1.14) multiplied by A0 Delta*, the transport equations (2.28)-(2.30) and the b2
equation (ap3.3); see :mod:`deltagas.theory.first_sonine`).  In s = ln x it reads eps dy/ds = p + q y: the
deviation between two solutions evolves as d(dev)/ds = lambda dev with the rate lambda = q / eps.  The
leading coefficient eps vanishes at isolated points (*nodes*: A0 = 0 for a2, zeta0_bar = 0 at the steady
state for the others), where every solution takes the value -p/q; near a node lambda ~ kappa / (s - s_c)
with kappa = q / (d eps / ds).

* kappa > 0 (an *attracting* node, the Delta-model's case): deviations decay towards the node from both
  sides, every solution passes through it, and the node itself selects nothing.
* kappa < 0 (a *repelling* node): only one solution stays bounded; it is integrated away from the node.

At x -> 0 the equation has a regular singular point.  When lambda(0) < 0 (the cooling branch) the
solution bounded at x = 0 is unique: it starts at y(0) = -p(0)/q(0), the homogeneous-cooling value, and
forward integration is stable.  A branch that no regularity condition fixes (right of the steady state)
is started on the slow manifold y = -p/q at ``x_max`` and integrated towards the node; its
*identification uncertainty* is the change caused by perturbing the start value (by
``config.START_PERTURBATION * max(1, |y|)``) and by halving the start point.  It shrinks where the normal
solution is well defined (near the node) and grows where it is not.

Numerics: the equation is marched on a grid in s, graded towards nodes, by an exponential integrator
(``deltagas.theory._ode_kernels.exp_linear_march``, L-stable, second order) on two nested grids combined by
Richardson extrapolation; the difference of the two is kept as the numerical part of the uncertainty.
Across a node (a window of half width ``config.NODE_HALF_WIDTH`` in s) the solution is bridged by the
quadratic through the two one-sided values and the common node value -p/q, so values are defined (no
NaN) on all of [0, x_max].

Two identification methods use this machinery (:mod:`deltagas.theory.first_sonine`): ``"robust"`` (above, via
:func:`solve_normal`) and ``"paper"``, the seed's procedure (Sec. 3): trajectories from several initial
values at Delta*_0 = 0.005 and 10 (:func:`trajectory`), the normal solution being their common part
(:func:`common_part`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import brentq

from .. import config
from ._ode_kernels import exp_linear_march, exp_linear_march_system

Array = np.ndarray


@dataclass(frozen=True)
class SingularLinearODE:
    """The equation (*) ``eps(x) x dy/dx = p(x) + q(x) y`` with vectorised coefficient callables."""

    name: str
    eps: Callable[[Array], Array]
    p: Callable[[Array], Array]
    q: Callable[[Array], Array]

    def coefficients(self, x):
        x = np.asarray(x, dtype=float)
        return self.eps(x), self.p(x), self.q(x)

    def slow_manifold(self, x):
        """y = -p/q: the solution of (*) with the derivative term dropped (exact at nodes)."""
        _, p, q = self.coefficients(x)
        with np.errstate(divide="ignore", invalid="ignore"):
            return -p / q

    def rate(self, x):
        """lambda = q/eps: d(deviation)/ds = lambda * deviation."""
        e, _, q = self.coefficients(x)
        with np.errstate(divide="ignore", invalid="ignore"):
            return q / e

    def rhs_s(self, x, y):
        """dy/ds = (p + q y)/eps."""
        e, p, q = self.coefficients(x)
        with np.errstate(divide="ignore", invalid="ignore"):
            return (p + q * y) / e


@dataclass(frozen=True)
class Node:
    """A zero of eps: every solution of (*) takes the value ``-p/q`` there.

    Attributes
    ----------
    delta_star : float
        Location x_c of the node.
    value : float
        The common value -p/q at x_c.
    exponent : float
        kappa = q / (d eps/ds) at x_c; deviations behave like |s - s_c|^kappa nearby.
    kind : str
        ``"attracting"`` (kappa > 0) or ``"repelling"`` (kappa < 0).
    """

    delta_star: float
    value: float
    exponent: float
    kind: str


# ----------------------------------------------------------------------------------- nodes
def find_nodes(ode: SingularLinearODE, x_lo: float, x_hi: float, n_grid: int = 4000) -> list[Node]:
    """Zeros of eps on (x_lo, x_hi), located by sign changes on a log grid and refined by Brent."""
    xs = np.geomspace(x_lo, x_hi, n_grid)
    e = ode.eps(xs)
    nodes = []
    for i in np.nonzero(np.sign(e[:-1]) * np.sign(e[1:]) < 0)[0]:
        xc = brentq(lambda t: float(ode.eps(np.asarray(t))), xs[i], xs[i + 1], xtol=1e-16, rtol=1e-15)
        nodes.append(classify_node(ode, xc))
    return nodes


def classify_node(ode: SingularLinearODE, xc: float) -> Node:
    h = 1e-6
    de_ds = float(ode.eps(np.asarray(xc * math.exp(h))) - ode.eps(np.asarray(xc * math.exp(-h)))) / (2 * h)
    _, p, q = ode.coefficients(np.asarray(xc))
    kappa = float(q) / de_ds if de_ds != 0 else math.inf
    return Node(float(xc), float(-p / q), kappa, "attracting" if kappa > 0 else "repelling")


# -------------------------------------------------------------------------- grid and march
def _graded(length: float, h: float, d0: float, growth: float = 1.05) -> Array:
    """Distances 0, d0, d0 + d0 g, ... (spacing growing by ``growth`` up to ``h``) reaching ``length``.

    The spacings are a running product capped at ``h`` and the distances their running sum, so the points
    are those of the obvious loop (``out.append(out[-1] + step); step = min(step * growth, h)``) to the
    last bit; the last point is moved onto ``length``.
    """
    step0 = min(d0, h)
    if not length > 0.0:
        return np.array([length], dtype=float)
    n_geo = 1 if step0 >= h else int(math.ceil(math.log(h / step0) / math.log(growth))) + 2
    geo = np.minimum(np.cumprod(np.concatenate([[step0], np.full(n_geo - 1, growth)])), h)
    n_flat = max(0, int(math.ceil((length - float(np.sum(geo))) / h))) + 2
    pos = np.cumsum(np.concatenate([[0.0], geo, np.full(n_flat, h)]))
    d = pos[: int(np.searchsorted(pos, length, side="left")) + 1].copy()  # up to the first point >= length
    d[-1] = length
    return d


def segment_grid(a: float, b: float, h: float, grade_a: bool, grade_b: bool, d0: float) -> Array:
    """Points from a to b (a < b) with spacing <= h, graded towards the ends flagged as nodes."""
    mid = 0.5 * (a + b)
    left = a + _graded(mid - a, h, d0 if grade_a else h)
    right = b - _graded(b - mid, h, d0 if grade_b else h)
    pts = np.unique(np.concatenate([left, right]))
    # drop points closer than a tiny fraction of the local spacing (the two halves meet at mid)
    keep = np.concatenate([[True], np.diff(pts) > 1e-9 * h])
    return pts[keep]


def _refine(s: Array) -> Array:
    out = np.empty(2 * s.size - 1)
    out[0::2] = s
    out[1::2] = 0.5 * (s[:-1] + s[1:])
    return out


def march(ode: SingularLinearODE, s_pts: Array, y0: float):
    """Integrate (*) along the monotone grid ``s_pts`` (start at ``s_pts[0]`` with y = ``y0``).

    The march is done on ``s_pts`` and on its two successive halvings; Richardson extrapolation of each
    consecutive pair gives two fourth-order values.  Returns (y, err): the finer of them at ``s_pts``
    and their difference, a conservative estimate of its numerical error.
    """
    grids = [np.asarray(s_pts, dtype=float)]
    for _ in range(3):
        grids.append(_refine(grids[-1]))
    s_fine = grids[-1]  # level-3 grid: cell midpoints of level 2
    e8, p8, q8 = ode.coefficients(np.exp(s_fine))
    with np.errstate(divide="ignore", invalid="ignore"):
        ysm8 = -p8 / q8
    finite = np.isfinite(ysm8)
    # the stiff form is chosen per coarse cell and inherited by its sub-cells, so that all grids use the
    # same method and Richardson extrapolation is consistent
    h0 = np.diff(grids[0])
    with np.errstate(divide="ignore", invalid="ignore"):
        z0 = q8[4::8] * h0 / e8[4::8]
    stiff0 = (np.abs(z0) > 1.0) & finite[:-1:8] & finite[8::8]
    ys = []
    for level in range(3):
        step = 8 >> level  # stride of this level's points in the level-3 grid
        mid = step // 2
        stiff = np.repeat(stiff0, 1 << level) & finite[:-1:step] & finite[step::step]
        y = exp_linear_march(np.diff(grids[level]), e8[mid::step], p8[mid::step], q8[mid::step],
                             ysm8[::step], stiff, float(y0))
        ys.append(y[:: 1 << level])
    r12 = ys[1] + (ys[1] - ys[0]) / 3.0
    r23 = ys[2] + (ys[2] - ys[1]) / 3.0
    return r23, np.abs(r23 - r12)


# --------------------------------------------------------------------------- grid functions
class GridFunction:
    """A function of Delta* tabulated on a grid in s = ln Delta* (cubic Hermite in s).

    Calling it gives y; :meth:`derivative_s` gives Delta* dy/dDelta*; :meth:`uncertainty` the
    identification uncertainty.  Below the first grid point it is continued linearly in Delta* to the
    value ``y0`` at Delta* = 0.
    """

    def __init__(self, name, s, y, ys, unc, x_max, y0, nodes=(), method="robust", info=None):
        order = np.argsort(s)
        s, y, ys, unc = (np.asarray(a, dtype=float)[order] for a in (s, y, ys, unc))
        keep = np.concatenate([[True], np.diff(s) > 0])
        self.name, self.method = name, method
        self.s, self.y, self.ys, self.unc = s[keep], y[keep], ys[keep], unc[keep]
        self.x_max, self.y0 = float(x_max), float(y0)
        self.nodes: list[Node] = list(nodes)
        self.info = dict(info or {})
        self._spline = CubicHermiteSpline(self.s, self.y, self.ys)
        self._dspline = self._spline.derivative()

    def __repr__(self):
        nodes = ", ".join(f"{n.kind} node at {n.delta_star:.6g} (value {n.value:.6g})" for n in self.nodes)
        return f"<GridFunction {self.name} [{self.method}] on [0, {self.x_max:g}]; {nodes or 'no node'}>"

    @property
    def delta_star(self) -> Array:
        return np.exp(self.s)

    def _check(self, x):
        x = np.asarray(x, dtype=float)
        if not np.all(np.isfinite(x)) or np.any(x < 0):
            raise ValueError("delta_star must be finite and >= 0")
        if np.any(x > self.x_max * (1 + 1e-9)):
            raise ValueError(
                f"delta_star = {np.max(x):g} lies beyond the range of {self.name} "
                f"(delta_star_max = {self.x_max:g}); pass a larger delta_star_max"
            )
        return x

    def _split(self, x):
        x = np.atleast_1d(x)
        x_first = math.exp(self.s[0])
        small = x < x_first
        return x, small, np.log(np.clip(x, x_first, math.exp(self.s[-1])))

    def __call__(self, delta_star):
        x = self._check(delta_star)
        scalar = x.ndim == 0
        x, small, s = self._split(x)
        y = self._spline(s)
        if np.any(small):
            y[small] = self.y0 + (self.y[0] - self.y0) * x[small] / math.exp(self.s[0])
        return float(y[0]) if scalar else y

    def derivative_s(self, delta_star):
        """Delta* dy/dDelta* (= dy/ds)."""
        x = self._check(delta_star)
        scalar = x.ndim == 0
        x, small, s = self._split(x)
        d = self._dspline(s)
        if np.any(small):
            d[small] = (self.y[0] - self.y0) * x[small] / math.exp(self.s[0])
        return float(d[0]) if scalar else d

    def derivative(self, delta_star):
        """dy/dDelta* (for Delta* > 0)."""
        x = np.asarray(delta_star, dtype=float)
        return self.derivative_s(x) / x

    def uncertainty(self, delta_star):
        """Identification uncertainty (plus the numerical error estimate) at Delta*."""
        x = self._check(delta_star)
        scalar = x.ndim == 0
        x, small, s = self._split(x)
        u = np.interp(s, self.s, self.unc)
        return float(u[0]) if scalar else u


def _bridge(s_c, h, y_c, yl, yr):
    """Quadratic through (s_c - h, yl), (s_c, y_c), (s_c + h, yr): points, values and slopes inside."""
    b = (yr - yl) / (2 * h)
    c = (yr + yl - 2 * y_c) / (2 * h * h)
    t = np.array([-0.5, 0.0, 0.5]) * h
    return s_c + t, y_c + b * t + c * t * t, b + 2 * c * t


def _slow_manifold_lag(ode: SingularLinearODE, x0: float) -> float:
    """How far a solution started on the slow manifold y_sm = -p/q at x0 can be from one that has
    forgotten its start: twice the first two terms of the slow-manifold expansion
    y = y_sm + c1 + c2 + ..., c1 = (dy_sm/ds)/lambda, c2 = (dc1/ds)/lambda."""
    h = 1e-3
    xs = x0 * np.exp(h * np.arange(-6, 1))  # one-sided: x0 may be the end of the range
    ysm = ode.slow_manifold(xs)
    lam = ode.rate(xs)
    c1 = np.gradient(ysm, h, edge_order=2) / lam
    c2 = np.gradient(c1, h, edge_order=2) / lam
    lag = 2.0 * (abs(float(c1[-1])) + abs(float(c2[-1])))
    return lag if math.isfinite(lag) else 0.0


def _weak_branch(ode: SingularLinearODE, grid: Array, top_is_end: bool, pert: float):
    """Solution on a branch that no regularity condition fixes (grid increasing, node at its bottom).

    The *hydrodynamic window* W is the stretch above the node on which lambda > 0, i.e. where deviations
    decay as the gas heats towards the steady state; it ends at x_l where the kinetic rate stops
    outrunning the heating (lambda = 0).  On W the solutions are y_p + C y_h; the normal solution is the
    smoothest member, C minimising the integral of (d^2 y / ds^2)^2 over W (a homogeneous component varies
    on the kinetic scale 1/lambda).  If W reaches the top of the range the solution is instead started on
    the slow manifold at the top (the seed's Delta*_0 = 10), which deviations forget at the rate lambda.
    Above x_l the values are a continuation (integrated in the stable direction) with an uncertainty of
    at least ``pert * max(1, |y|)``.

    Returns (y, uncertainty, (Delta*_bottom, x_l)).
    """
    x = np.exp(grid)
    lam = ode.rate(x)
    neg = np.nonzero(lam <= 0)[0]
    il = int(neg[0]) if neg.size else grid.size - 1
    y = np.empty_like(grid)
    unc = np.zeros_like(grid)
    # the seed's construction: start on the slow manifold at the top and integrate down
    top = grid.size - 1 if top_is_end else il
    y_sm = float(ode.slow_manifold(np.asarray(x[top])))
    if not math.isfinite(y_sm):
        y_sm = 0.0
    y_r1, err_r1 = march(ode, grid[top::-1], y_sm)
    y_r1, err_r1 = y_r1[::-1], err_r1[::-1]
    if il == grid.size - 1:
        # lambda > 0 all the way up: the downward integration is stable
        y[:], unc[:] = y_r1, err_r1
        scale = pert * max(1.0, abs(y_sm), _slow_manifold_lag(ode, x[top]))
        y_p, _ = march(ode, grid[::-1], y_sm + scale)
        unc = np.maximum(unc, np.abs(y_p[::-1] - y))
        j = int(np.searchsorted(grid, grid[-1] - math.log(2.0)))
        if 0 < j < grid.size - 1:
            y_alt0 = float(ode.slow_manifold(np.asarray(x[j])))
            if math.isfinite(y_alt0):
                ya, _ = march(ode, grid[j::-1], y_alt0)
                unc[: j + 1] = np.maximum(unc[: j + 1], np.abs(ya[::-1] - y[: j + 1]))
        return y, unc, (float(x[0]), float(x[-1]))
    # hydrodynamic window [0, il]: smoothest member of y_p + C y_h
    W = grid[il::-1]
    y_p, err_p = march(ode, W, 0.0)
    hom = SingularLinearODE(ode.name + "_h", ode.eps, lambda t: np.zeros_like(np.asarray(t, dtype=float)), ode.q)
    y_h, _ = march(hom, W, 1.0)
    ds = np.abs(np.gradient(W))
    d2p = np.gradient(np.gradient(y_p, W), W)
    d2h = np.gradient(np.gradient(y_h, W), W)
    C = -float(np.sum(d2p * d2h * ds) / np.sum(d2h * d2h * ds))
    yw = y_p + C * y_h
    scale = pert * max(1.0, float(np.max(np.abs(yw))))
    y[: il + 1] = yw[::-1]
    unc[: il + 1] = (err_p + scale * np.abs(y_h))[::-1]
    # above the window: continue upward while that is stable (lambda <= 0), then the seed's start
    pos = np.nonzero(lam[il:] > 0)[0]
    iu = il + int(pos[0]) if pos.size else grid.size
    if iu > il + 1:
        yu, _ = march(ode, grid[il:iu], float(y[il]))
        y[il:iu] = yu
    if iu < grid.size:  # lambda > 0 again near the top: the seed's start there, integrated down
        y_end = float(ode.slow_manifold(np.asarray(x[-1])))
        y_top, _ = march(ode, grid[::-1][: grid.size - iu], y_end if math.isfinite(y_end) else 0.0)
        y[iu:] = y_top[::-1]
    floor = pert * np.maximum(1.0, np.abs(y[il:]))
    unc[il:] = np.maximum(unc[il:], floor)
    # the seed's construction as an admissible alternative everywhere it is finite
    finite = np.isfinite(y_r1)
    unc[finite] = np.maximum(unc[finite], np.abs(y_r1[finite] - y[finite]))
    return y, unc, (float(x[0]), float(x[il]))


# ---------------------------------------------------------------------------- robust method
def solve_normal(
    ode: SingularLinearODE,
    x_max: float | None = None,
    *,
    x_min: float | None = None,
    step: float | None = None,
    node_half_width: float | None = None,
    perturbation: float | None = None,
) -> GridFunction:
    """Normal solution of (*) on [0, x_max] by the robust method (module docstring).

    Parameters
    ----------
    ode : SingularLinearODE
    x_max : float, default :data:`deltagas.config.DELTA_STAR_MAX`
        Upper end of the Delta* range; a branch not fixed by regularity starts there.
    x_min, step, node_half_width, perturbation
        Numerical tunables (first grid point, grid spacing in s, node window, start perturbation);
        defaults in :mod:`deltagas.config`.
    """
    x_max = float(config.DELTA_STAR_MAX if x_max is None else x_max)
    x_min = float(config.DELTA_STAR_MIN if x_min is None else x_min)
    H = float(config.GRID_STEP if step is None else step)
    w = float(config.NODE_HALF_WIDTH if node_half_width is None else node_half_width)
    pert = config.START_PERTURBATION if perturbation is None else perturbation
    if not x_max > 10 * x_min:
        raise ValueError(f"delta_star_max must be > {10 * x_min:g}, got {x_max:g}")

    s_min, s_max = math.log(x_min), math.log(x_max)
    e0 = float(ode.eps(np.asarray(0.0)))
    y0 = float(ode.slow_manifold(np.asarray(0.0)))
    nodes = find_nodes(ode, x_min, x_max)
    zero_is_node = abs(e0) <= 1e-14
    bounds = [s_min] + [math.log(n.delta_star) for n in nodes] + [s_max]
    kinds = ["zero-node" if zero_is_node else "zero"] + [n.kind for n in nodes] + ["end"]
    is_node = lambda k: k in ("attracting", "repelling")

    S, Y, U = [], [], []
    segments = []
    for k in range(len(bounds) - 1):
        ka, kb = kinds[k], kinds[k + 1]
        sa = bounds[k] + (w if is_node(ka) else 0.0)
        sb = bounds[k + 1] - (w if is_node(kb) else 0.0)
        if sb <= sa + 4 * w:
            raise RuntimeError(
                f"{ode.name}: singular points closer than the node window near Delta*={math.exp(sa):.6g}"
            )
        grid = segment_grid(sa, sb, H, is_node(ka), is_node(kb), 0.25 * w)
        lam_a = float(ode.rate(np.asarray(math.exp(sa))))
        regular_left = (ka == "zero" and lam_a < 0) or ka == "repelling"
        regular_right = kb == "repelling"
        unc = np.zeros_like(grid)
        if regular_left:
            ystart = y0 if ka == "zero" else nodes[k - 1].value
            y, err = march(ode, grid, ystart)
            unc = np.maximum(unc, err)
            if ka == "zero":  # the same regular value, started a decade later
                j = np.searchsorted(grid, sa + math.log(10.0))
                ya, _ = march(ode, grid[j:], ystart)
                unc[j:] = np.maximum(unc[j:], np.abs(ya - y[j:]))
            if regular_right:  # overdetermined: both ends regular; report the mismatch
                yb, _ = march(ode, grid[::-1], nodes[k].value)
                unc = np.maximum(unc, np.abs(yb[::-1] - y))
            branch = "regular"
        elif regular_right:
            yb, err = march(ode, grid[::-1], nodes[k].value)
            y, unc = yb[::-1], err[::-1]
            branch = "regular"
        else:
            y, unc, window = _weak_branch(ode, grid, kb == "end", pert)
            branch = "weak"
        S.append(grid), Y.append(y), U.append(unc)
        seg = {"from": math.exp(sa), "to": math.exp(sb), "branch": branch}
        if branch == "weak":
            seg["hydrodynamic_window"] = window
        segments.append(seg)

    s = np.concatenate(S)
    y = np.concatenate(Y)
    unc = np.concatenate(U)
    ys = ode.rhs_s(np.exp(s), y)
    # bridges across the nodes
    for n in nodes:
        s_c = math.log(n.delta_star)
        il = int(np.argmin(np.abs(s - (s_c - w))))
        ir = int(np.argmin(np.abs(s - (s_c + w))))
        sb_, yb_, dyb = _bridge(s_c, w, n.value, y[il], y[ir])
        ub = np.full(3, max(unc[il], unc[ir]))
        s, y, ys, unc = (np.concatenate([a, b]) for a, b in ((s, sb_), (y, yb_), (ys, dyb), (unc, ub)))
    if zero_is_node and not math.isfinite(y0):
        y0 = float(y[np.argmin(s)])
    return GridFunction(ode.name, s, y, ys, unc, x_max, y0, nodes, "robust", {"segments": segments})


# ------------------------------------------------------------------------------ paper method
def trajectory(ode: SingularLinearODE, x0: float, y0: float, x_target: float, *,
               step: float | None = None, node_half_width: float | None = None) -> GridFunction:
    """One numerical solution of (*) from y(x0) = y0 towards ``x_target``, stopped (a node window short)
    at the first singular point met: the seed's procedure for one initial condition."""
    H = float(config.GRID_STEP if step is None else step)
    w = float(config.NODE_HALF_WIDTH if node_half_width is None else node_half_width)
    lo, hi = sorted((x0, x_target))
    nodes = find_nodes(ode, lo, hi)
    s0, s1 = math.log(x0), math.log(x_target)
    up = s1 > s0
    if nodes:
        xs = [n.delta_star for n in nodes]
        s_node = math.log(min(xs) if up else max(xs))
        s1 = s_node - w if up else s_node + w
    a, b = sorted((s0, s1))
    grid = segment_grid(a, b, H, not up and bool(nodes), up and bool(nodes), 0.25 * w)
    if not up:
        grid = grid[::-1]
    y, err = march(ode, grid, y0)
    ys = ode.rhs_s(np.exp(grid), y)
    stopped = math.exp(grid[-1])
    return GridFunction(ode.name, grid, y, ys, err, max(x0, stopped), y0, nodes, "trajectory",
                        {"start": x0, "initial": y0, "stopped_at": stopped})


def common_part(trajectories: Sequence[GridFunction], delta_star: Array):
    """The seed's identification of the normal solution: at each Delta*, the median of the
    trajectories that reach it (centre) and half their spread (uncertainty).

    Returns (centre, half_spread, count); where no trajectory reaches a point, centre is NaN.
    """
    x = np.asarray(delta_star, dtype=float)
    vals = np.full((len(trajectories), x.size), np.nan)
    for i, tr in enumerate(trajectories):
        lo, hi = math.exp(tr.s[0]), math.exp(tr.s[-1])
        m = (x >= lo) & (x <= hi)
        if np.any(m):
            vals[i, m] = tr(x[m])
    count = np.sum(np.isfinite(vals), axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        centre = np.nanmedian(vals, axis=0)
        spread = 0.5 * (np.nanmax(vals, axis=0) - np.nanmin(vals, axis=0))
    return centre, spread, count


# ------------------------------------------------------------------------- systems of equations
@dataclass(frozen=True)
class SingularLinearSystem:
    """The vector form of (*): ``eps(x) x dy/dx = p(x) + Q(x) y`` with y in R^n and a *scalar* leading
    coefficient (the second-Sonine moment and transport equations, docs/second-sonine.md).  ``p`` returns
    (..., n), ``Q`` (..., n, n); ``names`` names the components."""

    name: str
    eps: Callable[[Array], Array]
    p: Callable[[Array], Array]
    Q: Callable[[Array], Array]
    names: tuple

    @property
    def n(self) -> int:
        return len(self.names)

    def coefficients(self, x):
        x = np.asarray(x, dtype=float)
        return self.eps(x), np.asarray(self.p(x), dtype=float), np.asarray(self.Q(x), dtype=float)

    def slow_manifold(self, x):
        """y = -Q^(-1) p (exact at nodes)."""
        _, p, Q = self.coefficients(x)
        with np.errstate(all="ignore"):
            try:
                return -np.linalg.solve(Q, p[..., None])[..., 0]
            except np.linalg.LinAlgError:
                return np.full(p.shape, np.nan)

    def rates(self, x):
        """Eigenvalues of Q/eps (deviations evolve as exp(lambda s))."""
        e, _, Q = self.coefficients(x)
        with np.errstate(all="ignore"):
            return np.linalg.eigvals(Q / np.asarray(e)[..., None, None])

    def rhs_s(self, x, y):
        e, p, Q = self.coefficients(x)
        with np.errstate(all="ignore"):
            return (p + np.einsum("...ij,...j->...i", Q, y)) / np.asarray(e)[..., None]


def march_system(ode: SingularLinearSystem, s_pts: Array, y0) -> tuple[Array, Array]:
    """:func:`march` for a system: three nested grids, Richardson extrapolation; returns (y, err) with
    shapes (points, n)."""
    grids = [np.asarray(s_pts, dtype=float)]
    for _ in range(3):
        grids.append(_refine(grids[-1]))
    s_fine = grids[-1]
    e8, p8, q8 = ode.coefficients(np.exp(s_fine))
    ysm8 = ode.slow_manifold(np.exp(s_fine))
    finite = np.all(np.isfinite(ysm8), axis=-1)
    h0 = np.diff(grids[0])
    with np.errstate(all="ignore"):
        lam = np.max(np.abs(np.linalg.eigvals(q8[4::8] / e8[4::8, None, None])), axis=-1)
    stiff0 = (lam * np.abs(h0) > 1.0) & finite[:-1:8] & finite[8::8]
    ysm8 = np.where(finite[:, None], ysm8, 0.0)
    ys = []
    for level in range(3):
        step = 8 >> level
        mid = step // 2
        stiff = np.repeat(stiff0, 1 << level) & finite[:-1:step] & finite[step::step]
        y = exp_linear_march_system(np.diff(grids[level]), e8[mid::step], np.ascontiguousarray(p8[mid::step]),
                                    np.ascontiguousarray(q8[mid::step]), np.ascontiguousarray(ysm8[::step]),
                                    stiff, np.asarray(y0, dtype=float))
        ys.append(y[:: 1 << level])
    with np.errstate(all="ignore"):  # a march that leaves the floating-point range is caught by the caller
        r12 = ys[1] + (ys[1] - ys[0]) / 3.0
        r23 = ys[2] + (ys[2] - ys[1]) / 3.0
        return r23, np.abs(r23 - r12)


def _system_node(ode: SingularLinearSystem, xc: float) -> Node:
    h = 1e-6
    de_ds = float(ode.eps(np.asarray(xc * math.exp(h))) - ode.eps(np.asarray(xc * math.exp(-h)))) / (2 * h)
    _, _, Q = ode.coefficients(np.asarray(xc))
    kappa = float(np.min(np.linalg.eigvals(Q / de_ds).real)) if de_ds != 0 else math.inf
    value = ode.slow_manifold(np.asarray(xc))
    return Node(float(xc), value, kappa, "attracting" if kappa > 0 else "repelling")


def solve_normal_system(ode: SingularLinearSystem, x_max: float | None = None, *, x_min: float | None = None,
                        step: float | None = None, node_half_width: float | None = None,
                        perturbation: float | None = None, weak_start: float | None = None
                        ) -> tuple[GridFunction, ...]:
    """Normal solution of a :class:`SingularLinearSystem` on [0, x_max], one :class:`GridFunction` per
    component.

    The branches as in :func:`solve_normal`: from Delta* -> 0 the regular start y(0) = -Q^(-1) p (every
    rate negative there) integrated forward; a branch that no regularity fixes is started on the slow
    manifold at its top (the seed's Delta*_0) and integrated down, its identification uncertainty the change
    caused by perturbing the start (by ``perturbation * max(1, |y|)`` per component) and by starting at
    half the top; a branch ending at a repelling node is integrated from the node.  Nodes (zeros of the
    scalar eps, where every attracting solution takes -Q^(-1) p) are bridged by the quadratic through the
    one-sided values and the node value.  (The smoothest-member construction of the scalar weak branch is
    not generalised: the start-at-the-top construction and its uncertainty serve instead.)

    ``weak_start`` (a factor, default :data:`deltagas.config.SYSTEM_WEAK_START`): a weak branch above a node
    at x_c is started at most at ``weak_start * x_c`` (deviations decay like (x/x_start)^lambda, lambda ~ 10-100
    near the steady state); above the start, and wherever a march leaves the floating-point range, the
    values are the slow manifold with an uncertainty of ``perturbation * max(1, |y|)``: the normal solution
    is not identified there.
    """
    x_max = float(config.DELTA_STAR_MAX if x_max is None else x_max)
    x_min = float(config.DELTA_STAR_MIN if x_min is None else x_min)
    H = float(config.GRID_STEP if step is None else step)
    w = float(config.NODE_HALF_WIDTH if node_half_width is None else node_half_width)
    pert = config.START_PERTURBATION if perturbation is None else perturbation
    ws = float(config.SYSTEM_WEAK_START if weak_start is None else weak_start)
    if not x_max > 10 * x_min:
        raise ValueError(f"delta_star_max must be > {10 * x_min:g}, got {x_max:g}")
    s_min, s_max = math.log(x_min), math.log(x_max)
    y0 = ode.slow_manifold(np.asarray(0.0))
    xs = np.geomspace(x_min, x_max, 4000)
    e = ode.eps(xs)
    nodes = []
    for i in np.nonzero(np.sign(e[:-1]) * np.sign(e[1:]) < 0)[0]:
        xc = brentq(lambda t: float(ode.eps(np.asarray(t))), xs[i], xs[i + 1], xtol=1e-16, rtol=1e-15)
        nodes.append(_system_node(ode, xc))
    bounds = [s_min] + [math.log(nd.delta_star) for nd in nodes] + [s_max]
    kinds = ["zero"] + [nd.kind for nd in nodes] + ["end"]
    is_node = lambda k: k in ("attracting", "repelling")
    S, Y, U, segments = [], [], [], []
    for k in range(len(bounds) - 1):
        ka, kb = kinds[k], kinds[k + 1]
        sa = bounds[k] + (w if is_node(ka) else 0.0)
        sb = bounds[k + 1] - (w if is_node(kb) else 0.0)
        if sb <= sa + 4 * w:
            if k == 0:
                raise RuntimeError(f"{ode.name}: singular points closer than the node window near "
                                   f"Delta*={math.exp(sa):.6g}")
            # two singular points closer than the node window (far up a branch): not identified there
            grid = np.linspace(bounds[k] + 0.25 * w, bounds[k + 1] - 0.25 * w, 3)
            sm = ode.slow_manifold(np.exp(grid))
            y = np.where(np.isfinite(sm), sm, 0.0)
            S.append(grid), Y.append(y), U.append(pert * np.maximum(1.0, np.abs(y)))
            segments.append({"from": math.exp(grid[0]), "to": math.exp(grid[-1]), "branch": "unidentified"})
            continue
        grid = segment_grid(sa, sb, H, is_node(ka), is_node(kb), 0.25 * w)
        lam_a = ode.rates(np.asarray(math.exp(sa)))
        if (ka == "zero" and np.all(lam_a.real < 0) and np.all(np.isfinite(y0))) or ka == "repelling":
            start = y0 if ka == "zero" else nodes[k - 1].value
            y, unc = march_system(ode, grid, start)
            if ka == "zero":
                j = int(np.searchsorted(grid, sa + math.log(10.0)))
                ya, _ = march_system(ode, grid[j:], start)
                unc[j:] = np.maximum(unc[j:], np.abs(ya - y[j:]))
            branch = "regular"
        elif kb == "repelling" and (ka == "zero" or bounds[k + 1] - bounds[k] <= math.log(ws)):
            yb, err = march_system(ode, grid[::-1], nodes[k].value)
            y, unc, branch = yb[::-1], err[::-1], "regular"
        else:
            # the hydrodynamic window: above the node, every deviation decays downwards (Re lambda > 0)
            lam = ode.rates(np.exp(grid))
            bad = np.nonzero(~np.all(np.isfinite(lam) & (lam.real > 0), axis=-1))[0]
            il = int(bad[0]) if bad.size and bad[0] > 8 else grid.size - 1
            if ka in ("attracting", "repelling"):
                cap = int(np.searchsorted(grid, bounds[k] + math.log(ws)))
                il = max(min(il, cap), min(8, grid.size - 1))
            sub = grid[: il + 1]
            top = ode.slow_manifold(np.asarray(math.exp(sub[-1])))
            top = np.where(np.isfinite(top), top, 0.0)
            yd, unc_w = march_system(ode, sub[::-1], top)
            yw, unc_w = yd[::-1], unc_w[::-1]
            yp, _ = march_system(ode, sub[::-1], top + pert * np.maximum(1.0, np.abs(top)))
            unc_w = np.maximum(unc_w, np.abs(yp[::-1] - yw))
            jh = int(np.searchsorted(sub, sub[-1] - math.log(2.0)))
            if 0 < jh < sub.size - 1:
                top2 = ode.slow_manifold(np.asarray(math.exp(sub[jh])))
                if np.all(np.isfinite(top2)):
                    ya, _ = march_system(ode, sub[jh::-1], top2)
                    unc_w[: jh + 1] = np.maximum(unc_w[: jh + 1], np.abs(ya[::-1] - yw[: jh + 1]))
            y = np.empty((grid.size, ode.n))
            unc = np.empty((grid.size, ode.n))
            y[: il + 1], unc[: il + 1] = yw, unc_w
            if il < grid.size - 1:  # above the window the normal solution does not exist: the slow manifold
                sm = ode.slow_manifold(np.exp(grid[il + 1:]))
                sm = np.where(np.isfinite(sm), sm, yw[-1])
                y[il + 1:] = sm
                unc[il + 1:] = pert * np.maximum(1.0, np.abs(sm))
            branch = "weak"
        S.append(grid), Y.append(y), U.append(unc)
        bad = ~np.all(np.isfinite(y), axis=-1)
        if np.any(bad):  # a march that left the floating-point range: not identified there
            sm = ode.slow_manifold(np.exp(grid[bad]))
            y[bad] = np.where(np.isfinite(sm), sm, 0.0)
            unc[bad] = pert * np.maximum(1.0, np.abs(y[bad]))
        seg = {"from": math.exp(sa), "to": math.exp(sb), "branch": branch}
        if branch == "weak":
            seg["hydrodynamic_window"] = (math.exp(sa), math.exp(grid[il]))
        segments.append(seg)
    s = np.concatenate(S)
    y = np.concatenate(Y)
    unc = np.concatenate(U)
    ys = ode.rhs_s(np.exp(s), y)
    if not np.all(np.isfinite(ys)):
        order = np.argsort(s)
        fd = np.empty_like(y)
        fd[order] = np.gradient(y[order], s[order], axis=0)
        ys = np.where(np.isfinite(ys), ys, fd)
    for nd in nodes:
        s_c = math.log(nd.delta_star)
        il = int(np.argmin(np.abs(s - (s_c - w))))
        ir = int(np.argmin(np.abs(s - (s_c + w))))
        parts = [_bridge(s_c, w, nd.value[i], y[il, i], y[ir, i]) for i in range(ode.n)]
        sb_ = parts[0][0]
        yb_ = np.stack([p[1] for p in parts], axis=-1)
        dyb = np.stack([p[2] for p in parts], axis=-1)
        ub = np.tile(np.maximum(unc[il], unc[ir]), (3, 1))
        s = np.concatenate([s, sb_])
        y, ys, unc = (np.concatenate([a, b]) for a, b in ((y, yb_), (ys, dyb), (unc, ub)))
    out = []
    for i, nm in enumerate(ode.names):
        comp_nodes = [Node(nd.delta_star, float(nd.value[i]), nd.exponent, nd.kind) for nd in nodes]
        out.append(GridFunction(nm, s, y[:, i], ys[:, i], unc[:, i], x_max, float(y0[i]) if np.all(np.isfinite(y0))
                                else float(y[np.argmin(s), i]), comp_nodes, "robust", {"segments": segments}))
    return tuple(out)
