"""Initial states of the event-driven MD: non-overlapping configurations at a packing fraction phi (lattice,
then melted by elastic dynamics), Maxwellian velocities at T0 with zero total momentum, and saving/loading
configurations.

Every random number is keyed by (seed, stream, particle, component) through ``deltagas._rng``, so a
configuration depends only on its arguments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .. import config
from .._rng import normal_pair, uniform
from .._validation import check_dim, check_positive
from ..checkpoint import load_checkpoint, save_checkpoint
from ..theory.gas import particle_volume  # noqa: F401  (re-exported: the MD's geometry)

_STREAM_VELOCITY, _STREAM_MELT_VELOCITY, _STREAM_SITES = 1, 2, 3
CONFIGURATION_KIND = "md.configuration"


def box_side(n: int, phi: float, dim: int, sigma: float = 1.0) -> float:
    """Side of the cubic (square) box holding n particles at packing fraction phi."""
    return (n * particle_volume(dim, sigma) / phi) ** (1.0 / dim)


def _check_phi(phi):
    phi = check_positive(phi, "phi")
    if phi >= 1.0:
        raise ValueError(f"phi (packing fraction) must be < 1, got {phi:g}")
    return phi


def _check_n(n):
    if isinstance(n, bool) or int(n) != n or int(n) < 2:
        raise ValueError(f"n (number of particles) must be an integer >= 2, got {n!r}")
    return int(n)


@njit(cache=True)
def _gaussians(seed, stream, n, d):
    out = np.empty((n, d))
    for i in range(n):
        for k in range((d + 1) // 2):
            z1, z2 = normal_pair(seed, stream, i, k)
            out[i, 2 * k] = z1
            if 2 * k + 1 < d:
                out[i, 2 * k + 1] = z2
    return out


@njit(cache=True)
def _site_keys(seed, stream, m):
    out = np.empty(m)
    for i in range(m):
        out[i] = uniform(seed, stream, i, 0)
    return out


def maxwellian_velocities(n, dim=2, temperature=1.0, mass=1.0, seed=0, stream=_STREAM_VELOCITY):
    """n Maxwellian velocities at exactly ``temperature`` (T = m <V^2>/d, (2.16)) with zero total momentum."""
    n = _check_n(n)
    dim = check_dim(dim)
    temperature = check_positive(temperature, "temperature")
    mass = check_positive(mass, "mass")
    v = _gaussians(int(seed), int(stream), n, dim)
    v -= v.mean(axis=0)
    t = mass * np.sum(v * v) / (dim * n)
    return v * math.sqrt(temperature / t)


def lattice_positions(n, phi, dim=2, sigma=1.0, seed=0):
    """n sites of a lattice filling the periodic cube at packing fraction phi: square in d = 2, fcc in
    d = 3; when the lattice has more sites than particles, the vacancies are chosen at random (keyed by
    ``seed``).  Returns (positions, box side)."""
    n = _check_n(n)
    phi = _check_phi(phi)
    dim = check_dim(dim)
    sigma = check_positive(sigma, "sigma")
    L = box_side(n, phi, dim, sigma)
    if dim == 2:
        m = math.ceil(math.sqrt(n))
        a = L / m
        sites = (np.indices((m, m)).reshape(2, -1).T + 0.5) * a
        nn = a
    else:
        m = math.ceil((n / 4) ** (1 / 3))
        a = L / m
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
        cells = np.indices((m, m, m)).reshape(3, -1).T
        sites = ((cells[:, None, :] + basis[None, :, :]).reshape(-1, 3) + 0.25) * a
        nn = a / math.sqrt(2)
    if nn <= sigma * (1 + 1e-9):
        lat = "square" if dim == 2 else "fcc"
        raise ValueError(f"phi = {phi:g} is too dense for a {lat} lattice start of n = {n} particles "
                         f"(nearest-neighbour distance {nn / sigma:.4g} sigma); choose n closer to a full lattice "
                         f"or a lower phi")
    if sites.shape[0] > n:
        keep = np.sort(np.argsort(_site_keys(int(seed), _STREAM_SITES, sites.shape[0]), kind="stable")[:n])
        sites = sites[keep]
    return sites, L


@dataclass
class Configuration:
    """Positions, velocities and box of an MD state (a starting point, or a snapshot to continue from)."""

    positions: np.ndarray
    velocities: np.ndarray
    box: np.ndarray
    sigma: float = 1.0
    mass: float = 1.0
    time: float = 0.0
    images: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return int(self.positions.shape[0])

    @property
    def dim(self) -> int:
        return int(self.positions.shape[1])

    @property
    def packing_fraction(self) -> float:
        return self.n * particle_volume(self.dim, self.sigma) / float(np.prod(self.box))

    def temperature(self) -> float:
        v = self.velocities - self.velocities.mean(axis=0)
        return self.mass * float(np.sum(v * v)) / (self.dim * self.n)

    @classmethod
    def from_engine(cls, engine, **meta):
        return cls(engine.positions, engine.velocities, engine.box.copy(), engine.sigma, engine.mass, engine.time,
                   engine.images, dict(meta))

    def save(self, path):
        return save_configuration(path, self)


def random_configuration(n, phi, dim=2, temperature=1.0, sigma=1.0, mass=1.0, seed=0, melt=None) -> Configuration:
    """A random non-overlapping configuration at packing fraction phi with Maxwellian velocities at T0.

    The particles start on a lattice (:func:`lattice_positions`) with Maxwellian velocities and are melted
    by elastic hard-sphere dynamics for ``melt`` collisions per particle (default ``config.MD_MELT_COLLISIONS``);
    then fresh Maxwellian velocities at exactly ``temperature`` with zero total momentum are drawn.
    """
    from .engine import EventDrivenMD

    melt = config.MD_MELT_COLLISIONS if melt is None else float(melt)
    if melt < 0:
        raise ValueError(f"melt must be >= 0, got {melt:g}")
    pos, L = lattice_positions(n, phi, dim, sigma, seed)
    n = pos.shape[0]
    v = maxwellian_velocities(n, dim, 1.0, 1.0, seed, _STREAM_MELT_VELOCITY)
    eng = EventDrivenMD(pos, v, L, sigma=sigma, mass=1.0)
    target = int(math.ceil(melt * n / 2))
    while eng.n_collisions < target:
        eng.run(events=max(n, 2 * (target - eng.n_collisions)))
    vel = maxwellian_velocities(n, dim, temperature, mass, seed, _STREAM_VELOCITY)
    return Configuration(eng.positions, vel, eng.box.copy(), float(sigma), float(mass), 0.0, None,
                         {"phi": float(phi), "seed": int(seed), "melt_collisions_per_particle": melt,
                          "temperature": float(temperature)})


def save_configuration(path, conf: Configuration):
    """Write a configuration (atomic, checksummed; :mod:`deltagas.checkpoint`)."""
    state = {"positions": conf.positions, "velocities": conf.velocities, "box": np.asarray(conf.box, float),
             "images": conf.images if conf.images is not None else np.zeros(conf.positions.shape, np.int64)}
    return save_checkpoint(path, CONFIGURATION_KIND, {"n": conf.n, "dim": conf.dim},
                           state, {"sigma": conf.sigma, "mass": conf.mass, "time": conf.time, "meta": conf.meta})


def load_configuration(path) -> Configuration:
    """Read a configuration written by :func:`save_configuration` (verified; CheckpointError if not)."""
    state, header = load_checkpoint(path, CONFIGURATION_KIND)
    ex = header.get("extra", {})
    return Configuration(state["positions"], state["velocities"], state["box"], float(ex.get("sigma", 1.0)),
                         float(ex.get("mass", 1.0)), float(ex.get("time", 0.0)), state["images"],
                         dict(ex.get("meta", {})))
