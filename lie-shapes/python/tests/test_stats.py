"""The statistics: Karcher mean (closed forms, weights, options, the
per-factor report), PGA, distance matrices, and the mergeable tangent sums."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import lie_shapes as ls
from reference import SPECS

RNG = np.random.default_rng(11)


def test_gs_mean_is_the_weighted_geometric_mean():
    s = np.array([0.5, 1.0, 2.0, 8.0])
    w = np.array([1.0, 2.0, 3.0, 0.5])
    report = ls.karcher_mean(ls.GS.from_scale(s), weights=w, tolerance=1e-14)
    assert isinstance(report, ls.MeanReport)
    expected = np.exp(np.sum(w * np.log(s)) / np.sum(w))
    assert abs(report.mean.scale() - expected) < 1e-14 * expected
    assert report.worst_update[1] <= 1e-14 and report.factor_updates.shape == (1,)


def test_two_rotations_average_to_the_geodesic_midpoint():
    a, b = ls.SO3.exp([0.1, -0.4, 0.3]), ls.SO3.exp([-0.5, 0.2, 0.9])
    pair = ls.SO3.concatenate([a, b])
    report = ls.karcher_mean(pair, tolerance=1e-13)
    assert np.max(np.abs(report.mean.matrix() - a.interpolate(b, 0.5).matrix())) < 1e-12
    assert report.iterations >= 1 and report.spread_warnings == [] and report.spread_warning_count == 0


def test_the_mean_is_left_equivariant_and_the_gt_report_is_per_factor():
    x = RNG.uniform(-0.5, 0.5, (30, 6))
    samples = ls.GT.exp(x)
    g = ls.GT.exp([0.3, 0.2, -0.1, 0.5, 0.2, 0.3])
    mean = ls.karcher_mean(samples).mean
    moved = ls.karcher_mean(g.compose(samples)).mean
    assert np.max(np.abs(moved.matrix() - g.compose(mean).matrix())) < 1e-9
    report = ls.karcher_mean(samples, tolerance=1e-12)
    assert report.factor_updates.shape == (3,)  # SO(3), G_A, G_S
    # The exponential barycenter: the tangents at the mean sum to zero.
    assert np.max(np.abs(samples.rminus(report.mean).mean(axis=0))) < 1e-11


def test_factors_give_the_power_group_mean_per_factor():
    samples = ls.SE3.exp(RNG.uniform(-0.5, 0.5, (8 * 5, 6)))  # 8 samples of 5 factors
    report = ls.karcher_mean(samples, factors=5, tolerance=1e-12)
    assert len(report.mean) == 5 and report.factor_updates.shape == (5,)
    for f in range(5):
        alone = ls.karcher_mean(samples[np.arange(8) * 5 + f], tolerance=1e-12).mean
        assert np.max(np.abs(alone.matrix() - report.mean[f].matrix())) < 1e-10
    with pytest.raises(ValueError, match="not whole samples of 3 factors"):
        ls.karcher_mean(samples, factors=3)


def test_spread_warnings_report_far_samples():
    turns = ls.SO3.exp(np.array([[0, 0, t] for t in (0.0, 2.1, -2.1)]))
    report = ls.karcher_mean(turns, spread_margin=2.0)
    assert report.spread_warning_count >= 2
    assert all(isinstance(w, ls.SpreadWarning) for w in report.spread_warnings)


def test_newton_steps_find_the_same_mean_in_fewer_iterations():
    # Rotations up to 2.5 rad: the fixed step contracts slowly there.
    axes = RNG.normal(size=(60, 3))
    angles = RNG.uniform(0.0, 2.5, (60, 1))
    samples = ls.SO3.exp(axes / np.linalg.norm(axes, axis=1, keepdims=True) * angles)
    fixed = ls.karcher_mean(samples, tolerance=1e-12)
    newton = ls.karcher_mean(samples, tolerance=1e-12, step="newton")
    assert newton.iterations < fixed.iterations
    # Both within 1e-12 of the mean (the fixed step's rate is below 1/2).
    assert np.max(np.abs(newton.mean.matrix() - fixed.mean.matrix())) < 4e-12
    with pytest.raises(ValueError, match="step 'gauss'"):
        ls.karcher_mean(samples, step="gauss")


def test_start_options():
    samples = ls.SE3.exp(RNG.uniform(-0.3, 0.3, (20, 6)))
    base = ls.karcher_mean(samples, tolerance=1e-12).mean.matrix()
    for start in ["exp_of_mean_log", samples[5]]:
        other = ls.karcher_mean(samples, tolerance=1e-12, start=start).mean.matrix()
        assert np.max(np.abs(other - base)) < 1e-10
    with pytest.raises(ValueError, match="start 'middle'"):
        ls.karcher_mean(samples, start="middle")


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_pga_round_trips_and_its_variances_sum_to_the_total(spec):
    x = RNG.uniform(-0.4, 0.4, (40, spec.dim))
    samples = spec.group.exp(x)
    pga = ls.Pga.fit(samples)
    k = len(pga.eigenvalues)
    assert pga.components.shape == (k, spec.dim)
    assert abs(pga.eigenvalues.sum() - pga.total_variance) < 1e-12 * max(1.0, pga.total_variance)
    a = pga.project(samples)
    assert a.shape == (40, k)
    back = pga.synthesize(a)
    assert np.max(np.abs(back.matrix() - samples.matrix())) < 1e-9
    one = pga.synthesize(a[3])
    assert one.shape == [] and np.max(np.abs(one.matrix() - samples[3].matrix())) < 1e-9
    assert pga.project(samples[3]).shape == (k,)
    # Directions are orthonormal in the metric (Frobenius weights).
    weights = np.diag(np.array(spec.weights))
    assert np.max(np.abs(pga.components @ weights @ pga.components.T - np.eye(k))) < 1e-10


def test_pga_options():
    samples = ls.SE3.exp(RNG.uniform(-0.4, 0.4, (40, 6)) * np.array([1, 1, 1, 0.1, 0.1, 0.1]))
    assert len(ls.Pga.fit(samples, components=2).eigenvalues) == 2
    fraction = ls.Pga.fit(samples, components=0.9)
    assert fraction.eigenvalues.sum() >= 0.9 * fraction.total_variance
    single = ls.Pga.fit(samples, storage="float32")
    assert np.allclose(single.eigenvalues, ls.Pga.fit(samples).eigenvalues, rtol=1e-5)
    given = ls.Pga.fit(samples, mean=ls.SE3.identity())
    assert np.array_equal(given.mean.matrix(), np.eye(4))


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_distance_matrices(spec):
    a = spec.group.exp(RNG.uniform(-0.5, 0.5, (12, spec.dim)))
    b = spec.group.exp(RNG.uniform(-0.5, 0.5, (7, spec.dim)))
    d = ls.distance_matrix(a)
    assert d.shape == (12, 12) and np.array_equal(d, d.T) and np.all(np.diag(d) == 0)
    for i in range(12):
        assert np.allclose(d[i], a[i].distance(a), rtol=1e-12, atol=1e-15)
    cross = ls.distance_matrix(a, b)
    assert cross.shape == (12, 7)
    assert np.array_equal(cross[4], a[4].distance(b))
    assert np.array_equal(ls.distance_matrix(a, b, metric="coordinate")[2], a[2].distance(b, metric="coordinate"))


def test_tangent_sums_merge_to_one_karcher_step():
    samples = ls.SE3.exp(RNG.uniform(-0.5, 0.5, (300, 6)))
    w = RNG.uniform(0.5, 2.0, 300)
    mean = samples[0]
    whole = ls.TangentSum.of(mean, samples, w)
    parts = [ls.TangentSum.of(mean, samples[k : k + 100], w[k : k + 100]) for k in range(0, 300, 100)]
    merged = parts[2] + parts[0] + parts[1]
    assert abs(merged.weight - whole.weight) < 1e-12 and np.allclose(merged.sum, whole.sum, rtol=1e-13, atol=1e-13)
    # Iterating merged sums converges to the package's mean.
    for _ in range(30):
        total = sum((ls.TangentSum.of(mean, samples[k : k + 100], w[k : k + 100]) for k in range(0, 300, 100)),
                    ls.TangentSum(0.0, np.zeros(6)))
        mean = mean.rplus(total.mean())
    expected = ls.karcher_mean(samples, weights=w, tolerance=1e-13).mean
    assert np.max(np.abs(mean.matrix() - expected.matrix())) < 1e-11


def test_batches_pickle_exactly():
    for spec in SPECS:
        for dtype in [np.float64, np.float32]:
            g = spec.group.exp(RNG.uniform(-1, 1, (5, spec.dim)).astype(dtype))
            back = pickle.loads(pickle.dumps(g))
            assert type(back) is spec.group and back.dtype == g.dtype
            assert np.array_equal(back.parameters(), g.parameters())
            single = pickle.loads(pickle.dumps(g[2]))
            assert single.shape == [] and np.array_equal(single.parameters(), g[2].parameters())


def test_batches_are_immutable_and_their_outputs_are_fresh_copies():
    # The batch stores its numbers in a numpy array of its own; every output
    # must be a writable copy, and no input array may be kept by reference.
    for spec in SPECS:
        x = RNG.uniform(-1, 1, (4, spec.dim))
        g = spec.group.exp(x)
        before = g.parameters().copy()
        for out in [g.matrix(), g.parameters(), g.log()]:
            assert out.flags.writeable
            out[...] = 7.0
        parameters = g.parameters()
        rebuilt = spec.group.from_parameters(parameters)
        parameters[...] = 0.0
        x[...] = 0.0
        assert np.array_equal(g.parameters(), before)
        assert np.array_equal(rebuilt.parameters(), before)
