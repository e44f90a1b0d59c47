"""Result type and argument checks shared by the quadrature and Monte Carlo evaluations."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from numbers import Integral

import numpy as np

from .._results import ResultMixin
from .._validation import check_alpha, check_delta_star, check_dim
from .integrals import PARTS, get_quantity


@dataclass
class IntegralResult(ResultMixin):
    """An independent value of one quantity at one (alpha, Delta*, d).

    Attributes
    ----------
    quantity : str
        Registry name (see :data:`deltagas.verify.integrals.QUANTITIES`).
    method : str
        ``"quadrature"`` or ``"montecarlo"``.
    dim, alpha, delta_star :
        The point.
    parts : tuple of str
        Labels of the reported a2-coefficient parts (``"a2^0"``, ``"a2^1"``).
    values, errors : tuple of float
        Independent value and error bar of each part.  Quadrature: |Q(n) - Q(2n)| plus a round-off
        floor; Monte Carlo: the standard error of the mean.
    settings : dict
        ``{"order": n}`` or ``{"samples": N, "seed": s}``.

    The object unpacks as ``q0, q1, err0, err1`` (NaN for a part the quantity does not have, e.g. the
    a2^1 part of A0).
    """

    quantity: str
    method: str
    dim: int
    alpha: float
    delta_star: float
    parts: tuple
    values: tuple
    errors: tuple
    settings: dict = field(default_factory=dict)

    def _part(self, label, seq):
        return float(seq[self.parts.index(label)]) if label in self.parts else math.nan

    @property
    def q0(self) -> float:
        return self._part(PARTS[0], self.values)

    @property
    def q1(self) -> float:
        return self._part(PARTS[1], self.values)

    @property
    def err0(self) -> float:
        return self._part(PARTS[0], self.errors)

    @property
    def err1(self) -> float:
        return self._part(PARTS[1], self.errors)

    def __iter__(self):
        return iter((self.q0, self.q1, self.err0, self.err1))

    def table(self) -> str:
        head = (f"{self.quantity} ({self.method}), d = {self.dim}, alpha = {self.alpha:g}, "
                f"Delta* = {self.delta_star:g}")
        lines = [head] + [f"  {p:<5} {v: .15g}  +- {e:.2g}" for p, v, e in zip(self.parts, self.values, self.errors)]
        return "\n".join(lines)


def check_point(quantity, alpha, delta_star, dim):
    """Validate one evaluation point; returns (Quantity, alpha, delta_star, dim)."""
    q = get_quantity(quantity)
    alpha = check_alpha(alpha)
    delta_star = check_delta_star(delta_star)
    if np.ndim(delta_star):
        raise ValueError("delta_star must be a scalar here")
    return q, alpha, float(delta_star), check_dim(dim)


def check_count(value, name: str, minimum: int = 1) -> int:
    """An integer >= minimum (samples, order, batch size)."""
    if isinstance(value, bool) or not isinstance(value, (Integral, np.integer, float, np.floating)):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if isinstance(value, (float, np.floating)):
        if not (math.isfinite(value) and float(value).is_integer()):
            raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    value = int(value)
    if value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value}")
    return value


def result_from_integral(q, values, errors, alpha, delta_star, dim, method, settings):
    """Build the :class:`IntegralResult` of quantity ``q`` from the two parts of its integral."""
    k = abs(q.factor(dim))
    return IntegralResult(
        quantity=q.name, method=method, dim=dim, alpha=alpha, delta_star=delta_star,
        parts=q.part_labels,
        values=q.from_integral(values, dim),
        errors=tuple(k * float(errors[p]) for p in q.parts),
        settings=dict(settings),
    )
