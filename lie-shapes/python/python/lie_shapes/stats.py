"""Statistics on batches of group elements: the Karcher mean with its
per-factor convergence report, and the mergeable partial sums that a
streamed or distributed mean is built from."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native


@dataclass(frozen=True)
class SpreadWarning:
    """A sample far from the mean: its relative element is within the spread
    margin of the cut locus of log (for rotations: turned by pi - margin or
    more from the mean).

    Attributes:
        sample: the sample's index.
        factor: the factor concerned (0 for a group of one factor).
        margin: its distance to the cut locus (for SO(3), pi minus the angle).
    """

    sample: int
    factor: int
    margin: float


@dataclass(frozen=True)
class MeanReport:
    """A converged Karcher mean and how it converged.

    Attributes:
        mean: the mean (a single element; with ``factors``, a batch of one
            element per factor).
        iterations: the iterations run.
        factor_updates: each factor's last update norm, in the metric (a
            float64 array; one entry per factor of the group: SO3 x GA x GS
            for GT, and each element for ``factors``).
        worst_update: ``(factor, norm)`` of the largest of them.
        spread_warnings: the first 100 samples far from the mean.
        spread_warning_count: how many samples were far from the mean.
    """

    mean: Any
    iterations: int
    factor_updates: np.ndarray
    worst_update: Tuple[int, float]
    spread_warnings: List[SpreadWarning] = field(default_factory=list)
    spread_warning_count: int = 0


Metric = Union[None, str, Sequence[float], np.ndarray]


def karcher_mean(
    samples: Any,
    weights: Optional[Any] = None,
    *,
    tolerance: Optional[float] = None,
    max_iterations: Optional[int] = None,
    start: Union[None, str, Any] = None,
    metric: Metric = None,
    spread_margin: Optional[float] = None,
    factors: Optional[int] = None,
    step: Optional[str] = None,
) -> MeanReport:
    """The Karcher (interior) mean ``mu <- mu exp(sum_i w_i log(mu^-1 p_i))``.

    Args:
        samples: a batch of elements of any group.
        weights: one nonnegative weight per sample (normalized here); None:
            uniform.
        tolerance: converged when every factor's update norm is at most this
            (default 1e-10).
        max_iterations: at most this many iterations (default 100).
        start: "first" (the first sample, the default: the mean of g p_i is
            then exactly g times the mean of p_i), "exp_of_mean_log" (the
            paper's exp(sum_i w_i log p_i)) or a single element.
        metric: the metric of the update norms: "frobenius" (default),
            "coordinate" or d weights.
        spread_margin: report samples within this of the cut locus of log
            (default pi/2).
        factors: the samples are ``S * factors`` elements, sample after
            sample, of the power group G^factors; the mean is converged per
            factor (as for the triangles of a mesh).
        step: "fixed" (the default: ``mu exp(sum_i w_i x_i)``, linear
            convergence) or "newton" (``H delta = sum_i w_i x_i`` with
            ``H = sum_i w_i J_l^-1(x_i)``, per factor: quadratic
            convergence, fewer iterations on spread samples; docs/math.md
            section 14c).

    Returns:
        A :class:`MeanReport`.

    Raises:
        NotConvergedError: not converged in ``max_iterations`` (with the
            last estimate).
        ValueError: no samples, a bad weight (named by index), an invalid
            option.
    """
    options = {
        "tolerance": tolerance,
        "max_iterations": max_iterations,
        "start": start,
        "metric": metric,
        "spread_margin": spread_margin,
        "step": step,
    }
    raw = _native._karcher_mean(samples, weights, options, factors)
    warnings = [SpreadWarning(*w) for w in raw.pop("spread_warnings")]
    return MeanReport(spread_warnings=warnings, **raw)


@dataclass(frozen=True)
class TangentSum:
    """The weighted sum ``sum_i w_i (p_i (-) mu)`` of samples' tangents at a
    point ``mu``, and the weights' sum: the part of one Karcher iteration that
    a chunk of samples contributes. Sums of chunks at the same ``mu`` merge by
    ``+`` (in any order, up to rounding), and ``mu.rplus(total.mean())`` is
    the iteration's next estimate, so a mean of samples too many to hold
    together (or spread over workers) is an iteration of merged sums.

    Attributes:
        weight: the sum of the weights.
        sum: the weighted tangent sum, shape (d,) (or (factors, d)).
    """

    weight: float
    sum: np.ndarray

    @staticmethod
    def of(mean: Any, samples: Any, weights: Optional[Any] = None) -> "TangentSum":
        """The sum of ``samples`` (a batch) at ``mean`` (a single element),
        weighted by ``weights`` (None: each 1)."""
        tangents = np.asarray(samples.rminus(mean))
        if weights is None:
            w = np.ones(len(tangents), dtype=tangents.dtype)
        else:
            w = np.asarray(weights, dtype=tangents.dtype)
            if w.shape != (len(tangents),):
                raise ValueError(f"weights: one per sample needed ({len(tangents)}), shape {w.shape} given")
        return TangentSum(float(w.sum()), (w[:, None] * tangents).sum(axis=0))

    def __add__(self, other: "TangentSum") -> "TangentSum":
        return TangentSum(self.weight + other.weight, self.sum + other.sum)

    def mean(self) -> np.ndarray:
        """The weighted mean tangent ``sum / weight`` (the Karcher update)."""
        if not self.weight > 0:
            raise ValueError("the weights sum to zero")
        return self.sum / self.weight
