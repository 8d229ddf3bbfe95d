"""The group laws of lie-groups' LieGroup trait (lie-groups/src/group.rs),
checked on batches through the Python package, with the Rust law suite's
tolerances (lie-groups/src/testing/laws.rs):

- exact laws hold to ``relative * K * max(1, |lhs|, |rhs|)`` per element,
  with ``relative`` 1e-9 in float64 and 1e-4 in float32 (Tolerance::for_scalar)
  and ``K`` the product of the normalized condition numbers
  ``|A|_F |A^-1|_F / n`` of the elements involved (1 for rotations);
- Jacobians against central differences of the package's own maps, step
  ``h = eps^(1/3)`` (truncation h^2 against rounding eps/h), to
  ``100 eps^(2/3) K`` (3.7e-9 in float64, 2.4e-3 in float32).

The operations are reached through an ``Ops`` object so that a deliberately
broken binding (a mutant, test_laws_detect.py) can stand in for one of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from reference import Spec, in_domain


@dataclass
class Ops:
    """The package's operations on one group (overridable by mutants)."""

    group: Any

    def exp(self, x, jacobian=False):
        return self.group.exp(x, jacobian=jacobian)

    def log(self, a):
        return a.log()

    def compose(self, a, b):
        return a.compose(b)

    def inverse(self, a):
        return a.inverse()

    def matrix(self, a):
        return a.matrix()

    def act(self, a, p):
        return a.act(p)

    def adjoint(self, a):
        return a.adjoint()

    def rplus(self, a, x):
        return a.rplus(x)

    def rminus(self, a, b):
        return a.rminus(b)

    def lplus(self, a, x):
        return a.lplus(x)

    def lminus(self, a, b):
        return a.lminus(b)

    def between(self, a, b):
        return a.between(b)

    def distance(self, a, b):
        return a.distance(b)

    def identity(self, n, dtype):
        return self.group.identity(n, dtype=dtype)


def tolerances(dtype):
    """(relative, jacobian, step) of Tolerance::for_scalar."""
    eps = float(np.finfo(dtype).eps)
    return (1e-9 if eps < 1e-10 else 1e-4), 100 * eps ** (2 / 3), eps ** (1 / 3)


def conditions(matrices):
    m = np.asarray(matrices, dtype=np.float64)
    return np.linalg.norm(m, axis=(-2, -1)) * np.linalg.norm(np.linalg.inv(m), axis=(-2, -1)) / m.shape[-1]


def close(law, lhs, rhs, tolerance, k):
    """Per element: |lhs - rhs| <= tolerance k max(1, |lhs|, |rhs|)."""
    lhs, rhs = np.asarray(lhs, np.float64), np.asarray(rhs, np.float64)
    n = lhs.shape[0]
    axes = tuple(range(1, lhs.ndim))
    error = np.max(np.abs(lhs - rhs), axis=axes) if axes else np.abs(lhs - rhs)
    size = np.maximum(1.0, np.maximum(np.max(np.abs(lhs), axis=axes) if axes else np.abs(lhs),
                                      np.max(np.abs(rhs), axis=axes) if axes else np.abs(rhs)))
    bound = tolerance * np.broadcast_to(k, (n,)) * size
    bad = np.flatnonzero(~(error <= bound))
    if bad.size:
        i = bad[0]
        raise AssertionError(f"law `{law}` violated at element {i}: error {error[i]:.3e} > {bound[i]:.3e}")


def check_laws(spec: Spec, ops: Ops, x, y, z, points, dtype):
    """Every law on batches of tangents x, y, z (n, d) and points (n, k)."""
    relative, jacobian_tolerance, step = tolerances(dtype)
    x, y, z, points = (np.asarray(v, dtype=dtype) for v in (x, y, z, points))
    n = len(x)
    a, b, c = ops.exp(x), ops.exp(y), ops.exp(z)
    assert a.dtype == np.dtype(dtype).name and len(a) == n
    ma, mb, mc = (np.asarray(ops.matrix(g), np.float64) for g in (a, b, c))
    ka, kb, kc = conditions(ma), conditions(mb), conditions(mc)
    e = ops.identity(n, dtype)
    # 1, 2, 3: associativity, identity, inverse.
    close("associativity", ops.matrix(ops.compose(ops.compose(a, b), c)),
          ops.matrix(ops.compose(a, ops.compose(b, c))), relative, ka * kb * kc)
    close("left identity", ops.matrix(ops.compose(e, a)), ma, relative, ka)
    close("right identity", ops.matrix(ops.compose(a, e)), ma, relative, ka)
    close("inverse", ops.matrix(ops.compose(a, ops.inverse(a))), np.eye(spec.size)[None].repeat(n, 0), relative, ka * ka)
    close("inverse (left)", ops.matrix(ops.compose(ops.inverse(a), a)), np.eye(spec.size)[None].repeat(n, 0), relative, ka * ka)
    # 4, 5: exp(log a) = a; log(exp x) = x inside the injectivity domain.
    close("exp(log a) = a", ops.matrix(ops.exp(ops.log(a))), ma, relative, ka)
    inside = np.array([in_domain(spec, v, 1e-3) for v in x.astype(np.float64)])
    if inside.any():
        close("log(exp x) = x", np.asarray(ops.log(a))[inside], x[inside], relative, ka[inside])
    # 7: the matrix is a homomorphism.
    close("matrix(a b) = matrix(a) matrix(b)", ops.matrix(ops.compose(a, b)), ma @ mb, relative, ka * kb)
    # 8: adjoint: a exp(z) a^-1 = exp(Ad_a z).
    ad = np.asarray(ops.adjoint(a), np.float64)
    moved = np.einsum("nij,nj->ni", ad, z.astype(np.float64)).astype(dtype)
    close("adjoint", ops.matrix(ops.compose(ops.compose(a, c), ops.inverse(a))), ops.matrix(ops.exp(moved)),
          relative, ka * ka * kc)
    # 10: action.
    close("act(a b, p) = act(a, act(b, p))", ops.act(ops.compose(a, b), points), ops.act(a, ops.act(b, points)),
          relative, ka * kb)
    close("act(e, p) = p", ops.act(e, points), points, relative, 1.0)
    # 12: distances.
    dab, dba = np.asarray(ops.distance(a, b)), np.asarray(ops.distance(b, a))
    relative_ab = np.asarray(ops.rminus(b, a), np.float64)
    domain = np.array([in_domain(spec, v, 1e-2) for v in relative_ab])
    if domain.any():
        close("d(a, b) = d(b, a)", dab[domain], dba[domain], relative, (ka * kb)[domain])
        gc = ops.compose(c, a), ops.compose(c, b)
        close("d(g a, g b) = d(a, b)", np.asarray(ops.distance(*gc))[domain], dab[domain], relative,
              (ka * kb * kc * kc)[domain])
    close("d(a, a) = 0", ops.distance(a, a), np.zeros(n), relative, ka)
    # 13: manif's vocabulary.
    close("a (+) x = a exp(x)", ops.matrix(ops.rplus(a, y)), ma @ mb, relative, ka * kb)
    close("x (+) a = exp(x) a", ops.matrix(ops.lplus(a, y)), mb @ ma, relative, ka * kb)
    close("between", ops.matrix(ops.compose(a, ops.between(a, b))), mb, relative, ka * ka * kb)
    small = np.array([in_domain(spec, v, 1e-3) for v in y.astype(np.float64)])
    if small.any():
        sub = lambda g: g[np.flatnonzero(small)]  # noqa: E731
        close("a.rplus(y).rminus(a) = y", ops.rminus(ops.rplus(sub(a), y[small]), sub(a)), y[small], relative,
              (ka * ka * kb)[small])
        close("a.lplus(y).lminus(a) = y", ops.lminus(ops.lplus(sub(a), y[small]), sub(a)), y[small], relative,
              (ka * ka * kb)[small])
    # 9, 14: the right Jacobian of exp against central differences of the
    # package's own exp and rminus: exp(x + h e_j) (-) exp(x) = h J_r e_j.
    _, jr = ops.exp(x, jacobian=True)
    columns = []
    for j in range(spec.dim):
        h = step * np.maximum(1.0, np.max(np.abs(x.astype(np.float64)), axis=1))
        d = np.zeros_like(x, dtype=np.float64)
        d[:, j] = h
        plus = ops.rminus(ops.exp((x + d).astype(dtype)), a)
        minus = ops.rminus(ops.exp((x - d).astype(dtype)), a)
        columns.append((np.asarray(plus, np.float64) - np.asarray(minus, np.float64)) / (2 * h[:, None]))
    numeric = np.stack(columns, axis=2)
    close("J_r against central differences", jr, numeric, jacobian_tolerance, ka * ka)
