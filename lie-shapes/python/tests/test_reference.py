"""Each group against independent references: scipy's Rotation for SO(3),
scipy.linalg.expm and logm of the algebra matrices for every group, and every
Jacobian against central differences computed in numpy and scipy alone.

Tolerances (float64; float32 results are compared with the float64
reference):
- exp: scipy's expm (scaling and squaring Pade) is accurate to about
  10 eps |hat x| e^|hat x| (Higham); with |x| <= 2.5 and the closed forms'
  few ulps, 1e-12 relative covers both; float32: the closed forms' ulps
  (eps = 1.2e-7) times a few operations, 2e-5 relative.
- log: logm's accuracy (Schur-Pade) is about 100 eps cond; 1e-9 relative.
- Jacobians: central differences of step h = 1e-5 err by the truncation
  h^2 |f'''|/6 (about 1e-10 here) plus rounding eps K/h (2e-11 K); the law
  suite's 100 eps^(2/3) = 3.7e-9 times the condition K of the elements is
  the bound (lie-groups/src/testing/laws.rs).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import lie_shapes as ls
from reference import SPECS, condition, expm, in_domain, logm

RNG = np.random.default_rng(20261223)
DTYPES = [np.float64, np.float32]


def tangents(spec, n, scale=1.0, rng=RNG):
    """n random tangents inside the injectivity domain of exp, |x|_inf <= 2.5 scale."""
    out = []
    while len(out) < n:
        x = rng.uniform(-1.0, 1.0, spec.dim) * 2.5 * scale
        if in_domain(spec, x, 0.2):
            out.append(x)
    return np.array(out)


def relative_error(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


# SO(3) against scipy's Rotation.


def hard_rotation_vectors():
    """Angles at the numerically hard places: near 0 (the series threshold
    1e-3 below and above), the log's branch 2 pi / 3, and near pi."""
    axis = np.array([0.36, -0.48, 0.8])
    angles = [0.0, 1e-12, 1e-8, 0.999e-3, 1.001e-3, 0.1, 2 * np.pi / 3 - 1e-9, 2 * np.pi / 3 + 1e-9,
              np.pi - 1e-3, np.pi - 1e-6, np.pi - 1e-9]
    return np.array([a * axis for a in angles])


@pytest.mark.parametrize("dtype", DTYPES)
def test_so3_exp_and_log_agree_with_scipy_rotation(dtype):
    w = np.concatenate([tangents(SPECS[2], 500), hard_rotation_vectors()]).astype(dtype)
    r = ls.SO3.exp(w)
    assert r.dtype == np.dtype(dtype).name
    reference = Rotation.from_rotvec(w.astype(np.float64))
    # Rodrigues' formula from one sincos of t/2: about six roundings per
    # entry, so 8 eps (and scipy's own in float64).
    tolerance = 1e-14 if dtype == np.float64 else 8 * np.finfo(np.float32).eps
    assert relative_error(r.matrix(), reference.as_matrix()) < tolerance
    # scipy's as_rotvec goes through quaternions: accurate to about eps in
    # the angle away from pi, and loses relative accuracy near pi only in
    # the axis (sqrt(eps) there); compare away from pi.
    away = np.linalg.norm(w.astype(np.float64), axis=1) < np.pi - 1e-2
    assert relative_error(r.log()[away], reference.as_rotvec()[away]) < (1e-13 if dtype == np.float64 else 2e-6)
    # Near pi, the rotation is compared instead (the log may flip sign at pi).
    back = Rotation.from_rotvec(r.log().astype(np.float64)).as_matrix()
    assert relative_error(back, reference.as_matrix()) < (1e-12 if dtype == np.float64 else 2e-6)


def test_so3_quaternions_agree_with_scipy():
    w = tangents(SPECS[2], 300)
    r = ls.SO3.exp(w)
    q = r.as_quaternion()
    reference = Rotation.from_rotvec(w).as_quat(canonical=False)
    reference *= np.sign(reference[:, 3:4])  # w >= 0, as the package returns
    assert relative_error(q, reference) < 1e-14
    assert np.all(q[:, 3] >= 0)
    first = r.as_quaternion(scalar_first=True)
    assert np.array_equal(first, q[:, [3, 0, 1, 2]])
    # And back, from scipy's quaternions of any norm and sign.
    back = ls.SO3.from_quaternion(-3.0 * reference)
    assert relative_error(back.matrix(), Rotation.from_quat(reference).as_matrix()) < 1e-14
    assert relative_error(ls.SO3.from_quaternion(first, scalar_first=True).matrix(), r.matrix()) < 1e-14


def test_so3_from_matrix_takes_scipy_matrices_and_refuses_reflections():
    m = Rotation.from_rotvec(tangents(SPECS[2], 50)).as_matrix()
    r = ls.SO3.from_matrix(m)
    assert relative_error(r.matrix(), m) < 1e-15
    bad = m.copy()
    bad[7] = bad[7] @ np.diag([1.0, 1.0, -1.0])
    with pytest.raises(ValueError, match=r"matrix 7: .*determinant"):
        ls.SO3.from_matrix(bad)


# Every group against expm and logm of its algebra matrices.


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
@pytest.mark.parametrize("dtype", DTYPES)
def test_exp_is_expm_of_the_algebra_matrix(spec, dtype):
    x = tangents(spec, 200)
    g = spec.group.exp(x.astype(dtype))
    reference = np.array([expm(spec, xi) for xi in x])
    tolerance = 1e-12 if dtype == np.float64 else 2e-5
    assert relative_error(g.matrix(), reference) < tolerance
    assert relative_error(spec.group.hat(x), np.array([spec.hat(xi) for xi in x])) == 0.0
    # vee reads entries (Sim(3)'s sigma as the trace over 3: one rounding).
    assert relative_error(spec.group.vee(np.array([spec.hat(xi) for xi in x])), x) <= 2 * np.finfo(np.float64).eps


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
@pytest.mark.parametrize("dtype", DTYPES)
def test_log_is_logm_of_the_matrix(spec, dtype):
    x = tangents(spec, 100)
    matrices = np.array([expm(spec, xi) for xi in x])
    g = spec.group.from_matrix(matrices.astype(dtype))
    reference = np.array([logm(spec, m) for m in matrices])
    tolerance = 1e-9 if dtype == np.float64 else 5e-5
    assert relative_error(g.log(), reference) < tolerance
    assert relative_error(reference, x) < 1e-9  # logm inverts expm here: the domain is right


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_products_adjoint_action_and_distance_are_the_matrices(spec):
    x, y = tangents(spec, 100), tangents(spec, 100)
    a, b = spec.group.exp(x), spec.group.exp(y)
    ma, mb = a.matrix(), b.matrix()
    assert relative_error(a.compose(b).matrix(), ma @ mb) < 1e-13
    assert relative_error((a @ b).matrix(), ma @ mb) < 1e-13
    assert relative_error(a.inverse().matrix(), np.linalg.inv(ma)) < 1e-12
    assert relative_error(a.between(b).matrix(), np.linalg.inv(ma) @ mb) < 1e-12
    z = tangents(spec, 100, scale=0.5)
    ad = a.adjoint()
    conjugated = np.array([spec.vee(m @ spec.hat(zi) @ np.linalg.inv(m)) for m, zi in zip(ma, z)])
    assert relative_error(np.einsum("nij,nj->ni", ad, z), conjugated) < 1e-12
    p = RNG.normal(size=(100, spec.point_dim))
    assert relative_error(a.act(p), np.array([spec.act(m, pi) for m, pi in zip(ma, p)])) < 1e-13
    # Distances: the Frobenius norm of the algebra matrix of log(a^-1 b).
    relative = [logm(spec, np.linalg.inv(m) @ n) for m, n in zip(ma, mb)]
    frobenius = [np.linalg.norm(spec.hat(r)) for r in relative]
    within = [in_domain(spec, r, 1e-3) for r in relative]
    assert relative_error(a.distance(b)[within], np.array(frobenius)[within]) < 1e-9
    weights = np.sqrt(np.array(spec.weights))
    assert relative_error(
        a.distance(b, metric="coordinate")[within], np.linalg.norm(np.array(relative), axis=1)[within]
    ) < 1e-9
    assert relative_error(a.distance(b, metric=np.ones(spec.dim)), a.distance(b, metric="coordinate")) == 0.0
    assert weights.shape == (spec.dim,)


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_interpolation_is_the_matrix_geodesic(spec):
    import scipy.linalg

    a, b = spec.group.exp(tangents(spec, 50)), spec.group.exp(tangents(spec, 50))
    for t in [0.0, 0.3, 1.0, 1.5, -0.5]:
        got = a.interpolate(b, t).matrix()
        reference = []
        for m, n in zip(a.matrix(), b.matrix()):
            step = np.real(scipy.linalg.logm(np.linalg.inv(m) @ n))
            reference.append(m @ scipy.linalg.expm(t * step))
        # Only where log(a^-1 b) is the principal one (angles below pi).
        within = np.array([in_domain(spec, spec.vee(np.real(scipy.linalg.logm(np.linalg.inv(m) @ n))), 1e-2)
                           for m, n in zip(a.matrix(), b.matrix())])
        assert relative_error(got[within], np.array(reference)[within]) < 1e-9
    ts = np.linspace(0, 1, 50)
    per_element = a.interpolate(b, ts).matrix()
    assert relative_error(per_element[-1], b.matrix()[-1]) < 1e-12


# Jacobians against central differences (numpy and scipy only).

H = 1e-5


def local(spec, m0, m1):
    """The right-perturbation tangent taking matrix m0 to m1: log(m0^-1 m1)."""
    return logm(spec, np.linalg.solve(m0, m1))


def numeric_jacobian(spec, value, perturb, dim_in, kind_out):
    """d/dt of value(perturb(t)) at t = 0 by central differences, with
    kind_out 'element' (right-perturbation differences of matrices) or
    'vector' (plain differences)."""
    columns = []
    for j in range(dim_in):
        e = np.zeros(dim_in)
        e[j] = H
        plus, minus = value(perturb(e)), value(perturb(-e))
        if kind_out == "element":
            base = value(perturb(np.zeros(dim_in)))
            columns.append((local(spec, base, plus) - local(spec, base, minus)) / (2 * H))
        else:
            columns.append((plus - minus) / (2 * H))
    return np.stack(columns, axis=1)


def assert_jacobian(got, reference, conditions):
    got, reference = np.asarray(got, np.float64), np.asarray(reference, np.float64)
    bound = 100 * np.finfo(np.float64).eps ** (2 / 3) * conditions
    error = np.max(np.abs(got - reference)) / max(1.0, np.max(np.abs(reference)))
    assert error < bound, f"Jacobian off by {error:.3e} (bound {bound:.3e})"


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_every_jacobian_against_central_differences(spec):
    group = spec.group
    rng = np.random.default_rng(7)
    for x, y, t in zip(tangents(spec, 6, 0.6, rng), tangents(spec, 6, 0.6, rng), tangents(spec, 6, 0.6, rng)):
        a, b = group.exp(x), group.exp(y)
        ma, mb = a.matrix(), b.matrix()
        k = 10 * condition(ma) * condition(mb)
        right = lambda m, e: m @ expm(spec, e)  # noqa: E731
        # exp: exp(x + t) = exp(x) exp(J_r t).
        _, j = group.exp(x, jacobian=True)
        assert_jacobian(j, numeric_jacobian(spec, lambda e: expm(spec, x + e), lambda e: e, spec.dim, "element"), k)
        assert_jacobian(group.right_jacobian(x), j, 1.0)
        # exp(x + t) = exp(J_l t) exp(x).
        inverse_exp = np.linalg.inv(expm(spec, x))
        left = numeric_jacobian(spec, lambda e: logm(spec, expm(spec, x + e) @ inverse_exp), lambda e: e,
                                spec.dim, "vector")
        assert_jacobian(group.left_jacobian(x), left, k)
        assert_jacobian(group.right_jacobian_inverse(x), np.linalg.inv(j), k)
        assert_jacobian(group.left_jacobian_inverse(x), np.linalg.inv(group.left_jacobian(x)), k)
        # log: log(a exp(t)) = log(a) + J t.
        _, j = a.log(jacobian=True)
        assert_jacobian(j, numeric_jacobian(spec, lambda m: logm(spec, m), lambda e: right(ma, e), spec.dim, "vector"), k)
        # compose: (a exp(t)) b and a (b exp(t)).
        _, ja, jb = a.compose(b, jacobians=True)
        assert_jacobian(ja, numeric_jacobian(spec, lambda m: m @ mb, lambda e: right(ma, e), spec.dim, "element"), k)
        assert_jacobian(jb, numeric_jacobian(spec, lambda m: ma @ m, lambda e: right(mb, e), spec.dim, "element"), k)
        # inverse, between.
        _, j = a.inverse(jacobian=True)
        assert_jacobian(j, numeric_jacobian(spec, np.linalg.inv, lambda e: right(ma, e), spec.dim, "element"), k)
        _, ja, jb = a.between(b, jacobians=True)
        assert_jacobian(ja, numeric_jacobian(spec, lambda m: np.linalg.solve(m, mb), lambda e: right(ma, e), spec.dim, "element"), k)
        assert_jacobian(jb, numeric_jacobian(spec, lambda m: np.linalg.solve(ma, m), lambda e: right(mb, e), spec.dim, "element"), k)
        # rplus: a exp(t) with respect to a and to t.
        _, ja, jt = a.rplus(t, jacobians=True)
        assert_jacobian(ja, numeric_jacobian(spec, lambda m: m @ expm(spec, t), lambda e: right(ma, e), spec.dim, "element"), k)
        assert_jacobian(jt, numeric_jacobian(spec, lambda m: m, lambda e: ma @ expm(spec, t + e), spec.dim, "element"), k)
        # rminus: log(b^-1 a) with respect to a and b.
        _, ja, jb = a.rminus(b, jacobians=True)
        assert_jacobian(ja, numeric_jacobian(spec, lambda m: logm(spec, np.linalg.solve(mb, m)), lambda e: right(ma, e), spec.dim, "vector"), k)
        assert_jacobian(jb, numeric_jacobian(spec, lambda m: logm(spec, np.linalg.solve(m, ma)), lambda e: right(mb, e), spec.dim, "vector"), k)
        # act: with respect to the element and the point.
        p = rng.normal(size=spec.point_dim)
        _, jg, jp = a.act(p, jacobians=True)
        assert jg.shape == (spec.point_dim, spec.dim) and jp.shape == (spec.point_dim, spec.point_dim)
        assert_jacobian(jg, numeric_jacobian(spec, lambda m: spec.act(m, p), lambda e: right(ma, e), spec.dim, "vector"), k)
        assert_jacobian(jp, numeric_jacobian(spec, lambda q: spec.act(ma, q), lambda e: p + e, spec.point_dim, "vector"), k)


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_float32_jacobians_are_computed_in_float32(spec):
    x = tangents(spec, 20, 0.6)
    g32, j32 = spec.group.exp(x.astype(np.float32), jacobian=True)
    _, j64 = spec.group.exp(x, jacobian=True)
    assert j32.dtype == np.float32 and g32.dtype == "float32"
    # A few float32 roundings of a closed form: within 100 eps_32 of float64's.
    assert relative_error(j32, j64) < 100 * np.finfo(np.float32).eps
