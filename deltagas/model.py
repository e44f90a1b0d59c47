"""The Delta-model: parameters and the binary collision rule.

Inelastic hard disks (d = 2) or spheres (d = 3) of diameter sigma and mass m.  In a collision with unit
vector ``sigma_hat`` joining the centres and relative velocity ``g = v1 - v2`` with ``g . sigma_hat < 0``
(the seed's convention, Theta(-g . sigma_hat) in (2.6)), the post-collisional velocities are (2.7)-(2.8)

    v1' = v1 - (1 + alpha)/2 (g . sigma_hat) sigma_hat + Delta sigma_hat,
    v2' = v2 + (1 + alpha)/2 (g . sigma_hat) sigma_hat - Delta sigma_hat,

so that the outgoing normal relative speed is ``g' . sigma_hat = alpha |g . sigma_hat| + 2 Delta``.  Momentum
is conserved; the kinetic energy changes by (2.9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._validation import check_alpha, check_delta, check_dim, check_positive


def _check_pair(v1, v2, sigma_hat):
    v1 = np.asarray(v1, dtype=float)
    v2 = np.asarray(v2, dtype=float)
    sigma_hat = np.asarray(sigma_hat, dtype=float)
    if v1.shape[-1:] != v2.shape[-1:] or v1.shape[-1:] != sigma_hat.shape[-1:]:
        raise ValueError(
            f"v1, v2 and sigma_hat must share their last (vector) axis, got shapes "
            f"{v1.shape}, {v2.shape}, {sigma_hat.shape}"
        )
    norm = np.linalg.norm(sigma_hat, axis=-1)
    if not np.allclose(norm, 1.0, rtol=0, atol=1e-9):
        raise ValueError("sigma_hat must be unit vectors")
    return v1, v2, sigma_hat


def collide(v1, v2, sigma_hat, alpha, delta):
    """Post-collisional velocities of the Delta-model, (2.7)-(2.8).

    Parameters
    ----------
    v1, v2 : array_like, shape (..., d)
        Pre-collisional velocities (any velocity unit).
    sigma_hat : array_like, shape (..., d)
        Unit vectors joining the centres.  The rule is meaningful for approaching pairs,
        ``(v1 - v2) . sigma_hat < 0``; it is applied as written to every pair given.
    alpha : float
        Coefficient of normal restitution, 0 < alpha <= 1.
    delta : float
        The speed Delta (same unit as the velocities), >= 0.

    Returns
    -------
    v1p, v2p : ndarray, shape (..., d)
    """
    alpha = check_alpha(alpha)
    delta = check_delta(delta)
    v1, v2, sigma_hat = _check_pair(v1, v2, sigma_hat)
    gn = np.sum((v1 - v2) * sigma_hat, axis=-1, keepdims=True)
    kick = (-0.5 * (1.0 + alpha) * gn + delta) * sigma_hat  # (2.7)
    return v1 + kick, v2 - kick  # (2.8)


def precollision(v1p, v2p, sigma_hat, alpha, delta):
    """Pre-collisional (restituting) velocities, the inverse rule (2.3)-(2.4).

    ``precollision(*collide(v1, v2, s, alpha, delta), s, alpha, delta)`` returns ``(v1, v2)``.
    """
    alpha = check_alpha(alpha)
    delta = check_delta(delta)
    v1p, v2p, sigma_hat = _check_pair(v1p, v2p, sigma_hat)
    gn = np.sum((v1p - v2p) * sigma_hat, axis=-1, keepdims=True)
    kick = (-(1.0 + alpha) / (2.0 * alpha) * gn + delta / alpha) * sigma_hat  # (2.3)
    return v1p + kick, v2p - kick  # (2.4)


def energy_change(v1, v2, sigma_hat, alpha, delta, mass=1.0):
    """Kinetic-energy change of a collision, (2.9):

    e' - e = m [Delta^2 - alpha Delta (g . sigma_hat) - (1 - alpha^2)/4 (g . sigma_hat)^2].
    """
    alpha = check_alpha(alpha)
    delta = check_delta(delta)
    mass = check_positive(mass, "mass")
    v1, v2, sigma_hat = _check_pair(v1, v2, sigma_hat)
    gn = np.sum((v1 - v2) * sigma_hat, axis=-1)
    return mass * (delta**2 - alpha * delta * gn - 0.25 * (1.0 - alpha**2) * gn**2)  # (2.9)


@dataclass(frozen=True)
class DeltaModel:
    """Validated parameters of the Delta-model.

    Parameters
    ----------
    alpha : float
        Coefficient of normal restitution, 0 < alpha <= 1.
    delta : float, default 0
        Speed Delta added to each particle along sigma_hat in a collision, >= 0 (velocity units).
    dim : int, default 2
        Dimension d (2: disks, 3: spheres).
    sigma : float, default 1
        Particle diameter.
    mass : float, default 1
        Particle mass.
    """

    alpha: float
    delta: float = 0.0
    dim: int = 2
    sigma: float = 1.0
    mass: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "alpha", check_alpha(self.alpha))
        object.__setattr__(self, "delta", check_delta(self.delta))
        object.__setattr__(self, "dim", check_dim(self.dim))
        object.__setattr__(self, "sigma", check_positive(self.sigma, "sigma"))
        object.__setattr__(self, "mass", check_positive(self.mass, "mass"))

    # --- reduced variables ---------------------------------------------------------------------------
    def v0(self, temperature):
        """Thermal velocity v0(T) = (2T/m)^(1/2), (ap1.6)."""
        temperature = np.asarray(temperature, dtype=float)
        if np.any(temperature <= 0):
            raise ValueError("temperature must be > 0")
        return np.sqrt(2.0 * temperature / self.mass)

    def delta_star(self, temperature):
        """Delta* = Delta (m / 2T)^(1/2) = Delta / v0(T), (ap1.9)."""
        return self.delta / self.v0(temperature)

    def temperature(self, delta_star):
        """Temperature at which the reduced speed equals ``delta_star`` (inverse of (ap1.9))."""
        delta_star = np.asarray(delta_star, dtype=float)
        if self.delta == 0.0:
            raise ValueError("delta = 0: Delta* is 0 at every temperature")
        if np.any(delta_star <= 0):
            raise ValueError("delta_star must be > 0")
        return 0.5 * self.mass * (self.delta / delta_star) ** 2

    def collision_frequency_unit(self, density, temperature):
        """The frequency unit of the seed's reduced rates, n sigma^(d-1) v0(T) (2.34)."""
        density = check_positive(density, "density") if np.ndim(density) == 0 else np.asarray(density)
        return density * self.sigma ** (self.dim - 1) * self.v0(temperature)

    # --- collision rule ------------------------------------------------------------------------------
    def collide(self, v1, v2, sigma_hat):
        """Post-collisional velocities (2.7)-(2.8); see :func:`deltagas.model.collide`."""
        return collide(v1, v2, sigma_hat, self.alpha, self.delta)

    def precollision(self, v1p, v2p, sigma_hat):
        """Pre-collisional velocities (2.3)-(2.4); see :func:`deltagas.model.precollision`."""
        return precollision(v1p, v2p, sigma_hat, self.alpha, self.delta)

    def energy_change(self, v1, v2, sigma_hat):
        """Energy change of a collision (2.9); see :func:`deltagas.model.energy_change`."""
        return energy_change(v1, v2, sigma_hat, self.alpha, self.delta, self.mass)

    def as_dict(self) -> dict:
        return {
            "alpha": self.alpha,
            "delta": self.delta,
            "dim": self.dim,
            "sigma": self.sigma,
            "mass": self.mass,
        }


def solid_angle(dim: int) -> float:
    """Area of the unit sphere in d dimensions, 2 pi^(d/2) / Gamma(d/2)."""
    return 2.0 * math.pi ** (dim / 2) / math.gamma(dim / 2)
