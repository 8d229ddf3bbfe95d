"""Independent references for the groups, in numpy and scipy alone: the hat
and vee maps of docs/math.md written out again (not read from the package),
matrices by scipy.linalg.expm, logs by scipy.linalg.logm, and the points
each group acts on by its matrix."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Tuple

import numpy as np
import scipy.linalg

import lie_shapes as ls


def skew(w: np.ndarray) -> np.ndarray:
    """[w]x, so that skew(w) @ p = w x p."""
    x, y, z = w
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def unskew(m: np.ndarray) -> np.ndarray:
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


@dataclass(frozen=True)
class Spec:
    """What the tests know of a group, independently of the package."""

    group: type
    dim: int
    size: int
    point_dim: int
    hat: Callable[[np.ndarray], np.ndarray]
    vee: Callable[[np.ndarray], np.ndarray]
    # The Frobenius metric's weights |hat(e_i)|_F^2 (docs/math.md).
    weights: Tuple[float, ...]
    # Index ranges of the rotation-angle coordinates (for the injectivity
    # domain of log: angles below pi).
    angles: Tuple[slice, ...]
    act: Callable[[np.ndarray, np.ndarray], np.ndarray]

    @property
    def name(self) -> str:
        return self.group.__name__


def _hat_so2(x):
    return np.array([[0.0, -x[0]], [x[0], 0.0]])


def _hat_se2(x):
    return np.array([[0.0, -x[2], x[0]], [x[2], 0.0, x[1]], [0.0, 0.0, 0.0]])


def _hat_se3(x):
    m = np.zeros((4, 4))
    m[:3, :3] = skew(x[3:6])
    m[:3, 3] = x[:3]
    return m


def _hat_sim3(x):
    m = _hat_se3(x[:6])
    m[:3, :3] += x[6] * np.eye(3)
    return m


def _hat_se23(x):
    m = np.zeros((5, 5))
    m[:3, :3] = skew(x[3:6])
    m[:3, 3] = x[:3]
    m[:3, 4] = x[6:9]
    return m


def _hat_gt(x):
    m = np.zeros((6, 6))
    m[:3, :3] = skew(x[:3])
    m[3, 4] = x[3]
    m[4, 4] = x[4]
    m[5, 5] = x[5]
    return m


def _homogeneous(m, p):
    return m[: len(p), : len(p)] @ p + m[: len(p), len(p)]


SPECS = [
    Spec(ls.SO2, 1, 2, 2, _hat_so2, lambda m: np.array([m[1, 0]]), (2.0,), (slice(0, 1),), lambda m, p: m @ p),
    Spec(
        ls.SE2, 3, 3, 2, _hat_se2, lambda m: np.array([m[0, 2], m[1, 2], m[1, 0]]), (1.0, 1.0, 2.0),
        (slice(2, 3),), _homogeneous,
    ),
    Spec(ls.SO3, 3, 3, 3, skew, unskew, (2.0,) * 3, (slice(0, 3),), lambda m, p: m @ p),
    Spec(
        ls.SE3, 6, 4, 3, _hat_se3, lambda m: np.concatenate([m[:3, 3], unskew(m[:3, :3])]),
        (1.0,) * 3 + (2.0,) * 3, (slice(3, 6),), _homogeneous,
    ),
    Spec(
        ls.Sim3, 7, 4, 3, _hat_sim3,
        lambda m: np.concatenate([m[:3, 3], unskew(m[:3, :3]), [np.trace(m[:3, :3]) / 3.0]]),
        (1.0,) * 3 + (2.0,) * 3 + (3.0,), (slice(3, 6),), _homogeneous,
    ),
    Spec(
        ls.SE23, 9, 5, 3, _hat_se23, lambda m: np.concatenate([m[:3, 3], unskew(m[:3, :3]), m[:3, 4]]),
        (1.0,) * 3 + (2.0,) * 3 + (1.0,) * 3, (slice(3, 6),), lambda m, p: m[:3, :3] @ p + m[:3, 3],
    ),
    Spec(
        ls.GA, 2, 2, 2, lambda x: np.array([[0.0, x[0]], [0.0, x[1]]]), lambda m: np.array([m[0, 1], m[1, 1]]),
        (1.0, 1.0), (), lambda m, p: m @ p,
    ),
    Spec(ls.GS, 1, 1, 1, lambda x: np.array([[x[0]]]), lambda m: np.array([m[0, 0]]), (1.0,), (), lambda m, p: m @ p),
    Spec(
        ls.GT, 6, 6, 6, _hat_gt, lambda m: np.concatenate([unskew(m[:3, :3]), [m[3, 4], m[4, 4], m[5, 5]]]),
        (2.0,) * 3 + (1.0,) * 3, (slice(0, 3),), lambda m, p: m @ p,
    ),
]

SPEC = {spec.name: spec for spec in SPECS}


def expm(spec: Spec, x: np.ndarray) -> np.ndarray:
    """The matrix of exp(x), by scipy's Pade expm of the algebra matrix."""
    return scipy.linalg.expm(spec.hat(np.asarray(x, dtype=np.float64)))


def logm(spec: Spec, m: np.ndarray) -> np.ndarray:
    """The tangent of a matrix, by scipy's logm (the principal logarithm)."""
    log = scipy.linalg.logm(np.asarray(m, dtype=np.float64))
    return spec.vee(np.real(log))


def condition(m: np.ndarray) -> float:
    """The normalized condition number |A|_F |A^-1|_F / n of the Rust law
    suite (1 for the identity and every rotation)."""
    m = np.asarray(m, dtype=np.float64)
    return float(np.linalg.norm(m) * np.linalg.norm(np.linalg.inv(m)) / m.shape[0])


def in_domain(spec: Spec, x: np.ndarray, margin: float) -> bool:
    """Whether x is inside the injectivity domain of exp with a margin: every
    rotation angle below pi - margin."""
    return all(np.linalg.norm(x[s]) < np.pi - margin for s in spec.angles)
