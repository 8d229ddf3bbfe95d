"""The speed targets of the Python package, measured in one run (ratios, so
that the machine's load and speed cancel as far as they can):

1. SO(3): exp of 1,000,000 rotation vectors to matrices, and log back,
   against scipy's Rotation.from_rotvec(w).as_matrix() and
   Rotation.from_matrix(R).as_rotvec() (target: at least 2x faster).
2. SE(3): exp, log and compose of 1,000,000 elements from numpy against the
   plain Rust loop over the same numbers (target: within 1.5x per element),
   on one thread (the parallel threshold raised) and with the default
   threshold (two threads here); one call on a single element (target: under
   2 us).
3. The Karcher mean of 10,000 SE(3) poses against geomstats (numpy
   backend): its ExponentialBarycenter (the same mean, the same stopping
   rule; the two must agree) and, once, its FrechetMean on
   SpecialEuclidean(3) (target: at least 20x faster).
4. ShapeModel.fit on the 493 training bodies of the main job (needs the
   MakeHuman data; compare with the fit stage of lie-bodies reproduce's
   timing report).

Each comparison runs its contenders alternately, ``--rounds`` times, and
reports the best time of each and the ratio of the bests.

    python bench.py [--rounds 5] [--skip-geomstats] [--skip-model]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import time
import timeit

import numpy as np

import lie_shapes as ls


def best_of(rounds, *contenders):
    """Runs the contenders alternately; returns each one's best seconds."""
    times = [float("inf")] * len(contenders)
    for _ in range(rounds):
        for k, f in enumerate(contenders):
            start = time.perf_counter()
            f()
            times[k] = min(times[k], time.perf_counter() - start)
    return times


def machine():
    try:
        text = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        model = next(line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("Model name"))
    except (OSError, subprocess.CalledProcessError, StopIteration):
        model = platform.processor() or "unknown"
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}"


def so3_against_scipy(rounds, n=1_000_000):
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(1)
    w = rng.normal(size=(n, 3))
    matrices = Rotation.from_rotvec(w).as_matrix()
    ours_exp, scipy_exp = best_of(
        rounds, lambda: ls.SO3.exp(w).matrix(), lambda: Rotation.from_rotvec(w).as_matrix()
    )
    ours_log, scipy_log = best_of(
        rounds, lambda: ls.SO3.from_matrix(matrices).log(), lambda: Rotation.from_matrix(matrices).as_rotvec()
    )
    print(f"SO(3) exp -> matrix, {n:,}: lie_shapes {ours_exp * 1e3:.1f} ms, scipy {scipy_exp * 1e3:.1f} ms, "
          f"{scipy_exp / ours_exp:.2f}x faster (target >= 2x)")
    print(f"SO(3) matrix -> log, {n:,}: lie_shapes {ours_log * 1e3:.1f} ms, scipy {scipy_log * 1e3:.1f} ms, "
          f"{scipy_log / ours_log:.2f}x faster (target >= 2x)")


def se3_against_rust(rounds, n=1_000_000):
    rng = np.random.default_rng(2)
    x, y = rng.normal(size=(n, 6)), rng.normal(size=(n, 6))
    a, b = ls.SE3.exp(x), ls.SE3.exp(y)
    for label, threshold in [("one thread", 2**62), ("default threshold", ls.DEFAULT_PARALLEL_THRESHOLD)]:
        ls.set_parallel_threshold(threshold)
        times = {"exp": [], "log": [], "compose": []}
        rust = [float("inf")] * 6
        for _ in range(rounds):
            # Alternated: the Rust loops, then each binding.
            rust = [min(r, t) for r, t in zip(rust, ls._native._rust_se3_loop_seconds(x, y, 1))]
            for name, f in [("exp", lambda: ls.SE3.exp(x)), ("log", lambda: a.log()), ("compose", lambda: a.compose(b))]:
                start = time.perf_counter()
                f()
                times[name].append(time.perf_counter() - start)
        for k, (name, values) in enumerate(times.items()):
            ours, in_place, collected = min(values), rust[k], rust[k + 3]
            print(f"SE(3) {name}, {n:,}, {label}: lie_shapes {ours * 1e9 / n:.1f} ns/element; Rust loop "
                  f"into a reused buffer {in_place * 1e9 / n:.1f} ns (ratio {ours / in_place:.2f}), collecting "
                  f"{collected * 1e9 / n:.1f} ns (ratio {ours / collected:.2f}) (target <= 1.5)")
    ls.set_parallel_threshold(ls.DEFAULT_PARALLEL_THRESHOLD)
    x1, y1 = x[0].copy(), y[0].copy()
    g, h = ls.SE3.exp(x1), ls.SE3.exp(y1)
    for label, statement in [("SE3.exp(x)", lambda: ls.SE3.exp(x1)), ("g.compose(h)", lambda: g.compose(h)),
                             ("g.log()", lambda: g.log()), ("g.act(p)", lambda: g.act(y1[:3]))]:
        per_call = min(timeit.repeat(statement, number=20_000, repeat=rounds)) / 20_000
        print(f"single element {label}: {per_call * 1e6:.2f} us per call (target < 2 us)")


def karcher_against_geomstats(rounds, n=10_000, tolerance=1e-8):
    """Two geomstats estimators on the same poses. ExponentialBarycenter is
    the same mean as ours (the group's exponential barycenter: the fixed point
    of mean log(mu^-1 g) = 0), so with the same stopping rule the two must
    agree to rounding. FrechetMean, the estimator the issue names, minimises
    distances in geomstats' canonical left-invariant metric on SE(3), whose
    geodesics are SO(3)'s times straight lines: its rotation is the same
    Karcher mean as ours, its translation the arithmetic mean of the
    translations. It takes minutes, so it runs once."""
    os.environ.setdefault("GEOMSTATS_BACKEND", "numpy")
    import logging

    logging.disable(logging.WARNING)
    from geomstats.geometry.special_euclidean import SpecialEuclidean
    from geomstats.learning.exponential_barycenter import ExponentialBarycenter
    from geomstats.learning.frechet_mean import FrechetMean

    rng = np.random.default_rng(3)
    poses = ls.SE3.exp(rng.normal(scale=[0.5, 0.5, 0.5, 0.3, 0.3, 0.3], size=(n, 6)))
    matrices = poses.matrix()
    space = SpecialEuclidean(n=3)
    barycenter = ExponentialBarycenter(space)
    # Both stop when the mean's update is below the tolerance.
    barycenter.set(epsilon=tolerance, max_iter=200)

    def ours():
        return ls.karcher_mean(poses, tolerance=tolerance, metric="coordinate")

    ours_time, theirs_time = best_of(rounds, ours, lambda: barycenter.fit(matrices))
    ours_mean = ours().mean.matrix()
    difference = np.abs(ours_mean - barycenter.fit(matrices).estimate_).max()
    print(f"Karcher mean of {n:,} SE(3) poses (tolerance {tolerance:g}): lie_shapes {ours_time * 1e3:.1f} ms, "
          f"geomstats ExponentialBarycenter {theirs_time * 1e3:.1f} ms, {theirs_time / ours_time:.0f}x faster "
          f"(target >= 20x); the means differ by {difference:.1e} (largest matrix entry)")

    frechet = FrechetMean(space)
    frechet.set(epsilon=tolerance**2 / space.dim, max_iter=200)
    start = time.perf_counter()
    frechet_mean = frechet.fit(matrices).estimate_
    frechet_time = time.perf_counter() - start
    ours_time = best_of(rounds, ours)[0]
    rotations = ls.karcher_mean(poses.rotation(), tolerance=tolerance, metric="coordinate").mean.matrix()
    rotation = np.abs(rotations - frechet_mean[:3, :3]).max()
    translation = np.abs(poses.translation().mean(axis=0) - frechet_mean[:3, 3]).max()
    print(f"  geomstats FrechetMean (its left-invariant metric; once): {frechet_time:.1f} s, "
          f"{frechet_time / ours_time:.0f}x our SE(3) mean's time; its rotation differs from our SO(3) mean "
          f"of the rotations by {rotation:.1e}, its translation from the mean translation by {translation:.1e}")


def model_fit(rounds):
    from lie_shapes import makehuman

    try:
        assets = makehuman.load_assets()
    except FileNotFoundError as missing:
        print(f"ShapeModel.fit: skipped ({missing})")
        return
    bodies = assets.population(986, seed=1)[:493]
    template = assets.base
    models = {}

    def fit(route):
        models[route] = ls.ShapeModel.fit(template, bodies, encoding="lie", components=100, route=route)

    held, sketched = best_of(rounds, lambda: fit("held"), lambda: fit("sketched"))
    print(f"ShapeModel.fit, Lie, 100 components, 493 bodies: {held:.2f} s (compare with the fit stage "
          "of lie-bodies reproduce's timing report)")
    exact, approximate = models["held"].eigenvalues[:50], models["sketched"].eigenvalues[:50]
    worst = np.max(np.abs(approximate - exact) / exact)
    print(f"  the sketched route (mean by passes, p = 30, q = 2): {sketched:.2f} s, {sketched / held:.2f}x the "
          f"held fit (target <= 1.5x); variances 1 to 50 within {worst:.1e} relative of the held fit's")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--skip-geomstats", action="store_true")
    parser.add_argument("--skip-model", action="store_true")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    so3_against_scipy(args.rounds)
    se3_against_rust(args.rounds)
    if not args.skip_geomstats:
        karcher_against_geomstats(args.rounds)
    if not args.skip_model:
        model_fit(max(1, args.rounds // 2))


if __name__ == "__main__":
    main()
