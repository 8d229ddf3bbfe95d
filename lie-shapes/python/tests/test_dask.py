"""The shape model fitted on a Dask cluster (lie_shapes.dask.fit_on_dask)
against the one-process sketched fit on the same files, on a LocalCluster of
two worker processes: equal within the rounding of the merge (bit for bit
with one partition, and from run to run with the same partitions); a bad
file named; partitions that miss or repeat files refused; a mean out of
passes an error; a worker killed mid-task retried to the same result; and
generated MakeHuman bodies in index ranges (with the data)."""

from __future__ import annotations

import os
import pickle
import sys

import numpy as np
import pytest

import lie_shapes as ls
from meshes import grid

distributed = pytest.importorskip("distributed")

from lie_shapes.dask import even_partitions, fit_on_dask  # noqa: E402

COUNT = 40
COMPONENTS = 4



@pytest.fixture(scope="module")
def population(tmp_path_factory):
    """The template and COUNT files of it with every vertex moved by up to
    0.03 (a population of full rank), and the meshes read back."""
    folder = tmp_path_factory.mktemp("population")
    template = grid(5)
    rng = np.random.default_rng(29)
    paths = []
    for k in range(COUNT):
        moved = template.vertices + rng.uniform(-0.03, 0.03, template.vertices.shape)
        path = folder / f"body{k:03}.obj"
        template.with_vertices(moved).write(path)
        paths.append(str(path))
    return template, paths, [ls.Mesh.read(p) for p in paths]


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    with distributed.Client(cluster) as client:
        yield client
    cluster.close()


@pytest.fixture(scope="module")
def one_process(population):
    template, _, meshes = population
    return ls.ShapeModel.fit_and_project(template, meshes, components=COMPONENTS, route="sketched")


def assert_within_merge_rounding(model, coefficients, whole, whole_coefficients):
    """Eigenvalues and total variance within 1e-12 relative, each
    component's coefficients within 1e-12 of the component's largest: the
    merge rounds sums of 40 terms of unit size by a few eps (1e-15), which
    the fit's well-separated spectrum passes on undamped."""
    np.testing.assert_allclose(model.eigenvalues, whole.eigenvalues, rtol=1e-12, atol=0)
    assert abs(model.total_variance - whole.total_variance) <= 1e-12 * whole.total_variance
    largest = np.abs(whole_coefficients).max(axis=0)
    assert np.all(np.abs(coefficients - whole_coefficients) <= 1e-12 * largest)


def test_even_partitions_cover_every_mesh_once():
    assert even_partitions(10, 3) == [(0, 4), (4, 7), (7, 10)]
    assert even_partitions(2, 4) == [(0, 1), (1, 2)]
    with pytest.raises(ValueError):
        even_partitions(5, 0)


def test_the_dask_fit_is_the_one_process_fit(client, population, one_process):
    template, paths, _ = population
    whole, whole_coefficients = one_process
    one, one_coefficients = fit_on_dask(client, template, paths, partitions=1, components=COMPONENTS)
    assert one.to_bytes() == whole.to_bytes()
    assert np.array_equal(one_coefficients, whole_coefficients)
    passes = []
    model, coefficients = fit_on_dask(
        client, template, paths, partitions=3, components=COMPONENTS, on_pass=passes.append
    )
    assert_within_merge_rounding(model, coefficients, whole, whole_coefficients)
    assert passes[-4:] == [f"sketch pass {k} of 4" for k in range(1, 5)]
    assert passes[0] == "mean iteration 1"
    # The same partitions merged in the same order: the same bits.
    again, again_coefficients = fit_on_dask(client, template, paths, partitions=3, components=COMPONENTS)
    assert again.to_bytes() == model.to_bytes()
    assert np.array_equal(again_coefficients, coefficients)
    # Uneven ranges, merged by a tree of two-way merges on the workers.
    ranges = [(0, 3), (3, 17), (17, 18), (18, 33), (33, 40)]
    tree, tree_coefficients = fit_on_dask(
        client, template, paths, partitions=ranges, components=COMPONENTS, fan_in=2
    )
    assert_within_merge_rounding(tree, tree_coefficients, whole, whole_coefficients)


def test_the_mean_steps_newton_by_default_and_fixed_on_request(client, population, one_process):
    # Newton's mean (the default) in no more passes than the fixed step's,
    # the same mean to the tolerance 1e-10 (a model differing by that,
    # relative to the population's spread of 0.03: eigenvalues within 1e-7).
    template, paths, _ = population
    whole, _ = one_process
    newton_passes, fixed_passes = [], []
    fit_on_dask(client, template, paths, partitions=2, components=COMPONENTS, on_pass=newton_passes.append)
    fixed, _ = fit_on_dask(
        client, template, paths, partitions=2, components=COMPONENTS,
        mean={"step": "fixed"}, on_pass=fixed_passes.append,
    )
    def mean_passes(names):
        return sum(name.startswith("mean iteration") for name in names)
    assert 1 <= mean_passes(newton_passes) <= mean_passes(fixed_passes)
    np.testing.assert_allclose(fixed.eigenvalues, whole.eigenvalues, rtol=1e-7, atol=0)
    with pytest.raises(ValueError, match="step 'gauss'"):
        fit_on_dask(client, template, paths, partitions=2, components=COMPONENTS, mean={"step": "gauss"})


def test_a_bad_file_is_named(client, population, tmp_path):
    template, paths, _ = population
    malformed = tmp_path / "malformed.obj"
    malformed.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(ValueError, match="malformed.obj"):
        fit_on_dask(client, template, paths[:25] + [str(malformed)] + paths[26:], partitions=3, components=COMPONENTS)
    missing = str(tmp_path / "nowhere.obj")
    with pytest.raises(OSError, match="nowhere.obj"):
        fit_on_dask(client, template, paths[:9] + [missing] + paths[10:], partitions=3, components=COMPONENTS)
    other = tmp_path / "other-topology.obj"
    grid(4).write(other)
    with pytest.raises(ValueError, match="other-topology.obj"):
        fit_on_dask(client, template, paths[:30] + [str(other)] + paths[31:], partitions=2, components=COMPONENTS)


@pytest.mark.parametrize("ranges", [[(0, 10), (20, 40)], [(0, 25), (20, 40)], [(0, 20), (0, 20), (20, 40)]])
def test_partitions_that_miss_or_repeat_meshes_are_refused(client, population, ranges):
    template, paths, _ = population
    with pytest.raises(ValueError, match="miss or repeat"):
        fit_on_dask(client, template, paths, partitions=ranges, components=COMPONENTS)


def test_a_mean_out_of_passes_says_so(client, population):
    template, paths, _ = population
    with pytest.raises(ls.NotConvergedError) as raised:
        fit_on_dask(client, template, paths, partitions=2, components=COMPONENTS, mean={"max_iterations": 1})
    assert raised.value.iterations == 1
    assert len(raised.value.estimate) == template.triangle_count


class KillOnce(distributed.WorkerPlugin):
    """Kills its worker's process when the first partition task starts
    executing anywhere (a marker file records that it did): the scheduler
    then reschedules the task on a worker that lives."""

    def __init__(self, marker):
        self.marker = marker

    def transition(self, key, start, finish, **kwargs):
        name = key if isinstance(key, str) else str(key)
        if finish == "executing" and "lie-shapes-sums" in name and "merge" not in name:
            try:
                fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                return
            os.close(fd)
            os._exit(1)


def test_a_worker_killed_mid_task_is_retried_to_the_same_fit(population, tmp_path):
    import cloudpickle

    template, paths, _ = population
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    try:
        with distributed.Client(cluster) as client:
            expected = fit_on_dask(client, template, paths, partitions=3, components=COMPONENTS)
            marker = tmp_path / "killed"
            client.register_plugin(KillOnce(str(marker)), name="kill-once")
            model, coefficients = fit_on_dask(client, template, paths, partitions=3, components=COMPONENTS)
            assert marker.exists(), "no worker was killed"
            assert model.to_bytes() == expected[0].to_bytes()
            assert np.array_equal(coefficients, expected[1])
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
        cluster.close()


def test_generated_bodies_in_index_ranges(client, data):
    """Posed MakeHuman bodies made on the workers (each loads the assets
    once, from the scattered GeneratedBodies' arguments): the one-process
    fit of the same bodies made and held, bit for bit with one partition,
    within the merge's rounding with two."""
    from lie_shapes import makehuman

    bodies = makehuman.GeneratedBodies(str(data), 6, seed=2, spread=0.5)
    assert len(bodies) == 6 and pickle.loads(pickle.dumps(bodies)).body(4) == bodies.body(4)
    template = bodies.template
    whole, whole_coefficients = ls.ShapeModel.fit_and_project(
        template, bodies.bodies(0, 6), components=3, route="sketched"
    )
    one, one_coefficients = fit_on_dask(client, template, bodies, partitions=1, components=3)
    assert one.to_bytes() == whole.to_bytes()
    assert np.array_equal(one_coefficients, whole_coefficients)
    model, coefficients = fit_on_dask(client, template, bodies, partitions=[(0, 2), (2, 6)], components=3)
    assert_within_merge_rounding(model, coefficients, whole, whole_coefficients)
    with pytest.raises(ValueError, match="miss or repeat"):
        fit_on_dask(client, template, bodies, partitions=[(0, 2), (3, 6)], components=3)
