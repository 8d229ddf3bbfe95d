"""Bad input: wrong shapes and dtypes, NaN and inf, non-contiguous and
zero-length arrays, mismatched batch sizes, corrupted model files. Each is
a clear exception (naming the first bad element and what is wrong), never a
crash, and nothing is written."""

from __future__ import annotations

import numpy as np
import pytest

import lie_shapes as ls
from reference import SPECS


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_wrong_shapes_name_the_shape(spec):
    with pytest.raises(ValueError, match=rf"tangent: expected shape \({spec.dim},\) or \(N, {spec.dim}\), found \(4, {spec.dim + 1}\)"):
        spec.group.exp(np.zeros((4, spec.dim + 1)))
    with pytest.raises(ValueError, match="expected shape"):
        spec.group.exp(np.zeros((2, 3, spec.dim)))
    with pytest.raises(ValueError, match="matrix: expected shape"):
        spec.group.from_matrix(np.zeros((3, spec.size + 1, spec.size)))
    g = spec.group.identity(3)
    with pytest.raises(ValueError, match="point: expected shape"):
        g.act(np.zeros((3, spec.point_dim + 1)))


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_wrong_dtypes_are_type_errors(spec):
    for bad in [np.zeros((2, spec.dim), dtype=np.complex128), np.zeros((2, spec.dim), dtype=np.float16),
                np.array([["a"] * spec.dim]), np.zeros((2, spec.dim), dtype=object)]:
        with pytest.raises(TypeError, match="dtype"):
            spec.group.exp(bad)
    with pytest.raises(TypeError, match="not an array of numbers"):
        spec.group.exp([[1.0] * spec.dim, [1.0] * (spec.dim + 1)])  # ragged
    # Integers and lists are converted (to float64, or to the elements' type).
    assert spec.group.exp(np.zeros((2, spec.dim), dtype=np.int32)).dtype == "float64"
    assert spec.group.exp([0] * spec.dim).dtype == "float64"
    g32 = spec.group.identity(2, dtype="float32")
    assert g32.rplus([[0] * spec.dim] * 2).dtype == "float32"
    # The other float type is refused, not silently converted.
    with pytest.raises(TypeError, match="float64 given, these elements compute in float32"):
        g32.rplus(np.zeros((2, spec.dim)))
    with pytest.raises(TypeError, match="float32 and float64 elements mixed"):
        g32.compose(spec.group.identity(2))
    other = SPECS[(SPECS.index(spec) + 1) % len(SPECS)].group
    with pytest.raises(TypeError, match=f"expected {spec.name} elements, found {other.__name__}"):
        spec.group.identity(2).compose(other.identity(2))


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_names_the_first_bad_element(spec, bad):
    x = np.zeros((5, spec.dim))
    x[3, spec.dim - 1] = bad
    x[4, 0] = bad
    with pytest.raises(ValueError, match=rf"tangent 3: coordinate {spec.dim - 1} is not finite"):
        spec.group.exp(x)
    g = spec.group.identity(5)
    with pytest.raises(ValueError, match="tangent 3"):
        g.rplus(x)
    with pytest.raises(ValueError, match="point 3"):
        g.act(np.where(np.arange(5)[:, None] == 3, bad, np.zeros((5, spec.point_dim))))
    m = g.matrix()
    m[2, 0, 0] = bad
    with pytest.raises(ValueError, match="matrix 2: .*not finite"):
        spec.group.from_matrix(m)
    with pytest.raises(ValueError, match="t: coordinate 0 is not finite"):
        g.interpolate(g, bad)


def test_overflow_is_named_not_a_silent_nan():
    with pytest.raises(ValueError, match=r"GA.exp: tangent 1: .*"):
        ls.GA.exp(np.array([[0.0, 1.0], [0.0, 1000.0]]))
    big = ls.SE3.exp(np.array([[1e308, 0, 0, 0, 0, 0], [0.0] * 6]))
    with pytest.raises(ValueError, match="SE3.compose: element 0"):
        big.compose(big)


def test_structure_of_matrices_is_checked():
    m = ls.SE3.identity(3).matrix()
    m[1, 3, 0] = 0.5
    with pytest.raises(ValueError, match=r"SE3.from_matrix: matrix 1: entry \(3, 0\) must be 0"):
        ls.SE3.from_matrix(m)
    with pytest.raises(ValueError, match="matrix 0: .*orthonormal"):
        ls.SO3.from_matrix(2 * np.eye(3)[None])
    with pytest.raises(ValueError, match="matrix: .*must be > 0"):
        ls.GA.from_matrix(np.array([[1.0, 0.0], [0.0, -1.0]]))
    with pytest.raises(ValueError, match="quaternion norm is 0"):
        ls.SO3.from_quaternion(np.zeros(4))
    with pytest.raises(ValueError, match="element 0: .*orthonormal"):
        ls.SO3.from_parameters(np.full((1, 9), 1.0))


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_non_contiguous_input_gives_the_contiguous_results(spec):
    rng = np.random.default_rng(5)
    x = rng.uniform(-1, 1, (40, spec.dim))
    expected = spec.group.exp(x).parameters()
    fortran = np.asfortranarray(x)
    strided = np.repeat(x, 3, axis=0)[::3]
    transposed = np.ascontiguousarray(x.T).T
    big = np.zeros((40, spec.dim + 3))
    big[:, 1 : spec.dim + 1] = x
    assert not strided.flags.c_contiguous and not big[:, 1 : spec.dim + 1].flags.c_contiguous
    assert spec.dim == 1 or not (fortran.flags.c_contiguous or transposed.flags.c_contiguous)
    for variant in [fortran, strided, transposed, big[:, 1 : spec.dim + 1], x[::-1][::-1]]:
        assert np.array_equal(spec.group.exp(variant).parameters(), expected)
    m = spec.group.exp(x).matrix()
    assert np.array_equal(spec.group.from_matrix(np.asfortranarray(m)).matrix(), spec.group.from_matrix(m).matrix())
    big_endian = x.astype(">f8")
    assert np.array_equal(spec.group.exp(big_endian).parameters(), expected)


def unaligned(x):
    """A C-contiguous copy of x whose numbers start at an odd byte (as
    Dask's deserialization gives arrays)."""
    buffer = np.zeros(x.nbytes + 1, np.uint8)
    view = buffer[1:].view(x.dtype).reshape(x.shape)
    view[...] = x
    assert view.flags.c_contiguous and not view.flags.aligned
    return view


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_unaligned_input_gives_the_aligned_results(spec):
    """An unaligned array was read as no numbers (a zero-length batch, a
    mesh of no vertices): it is read from an aligned copy."""
    x = np.random.default_rng(6).uniform(-1, 1, (40, spec.dim))
    assert np.array_equal(spec.group.exp(unaligned(x)).parameters(), spec.group.exp(x).parameters())
    template = ls.Mesh(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]), np.array([[0, 1, 2], [0, 3, 1]]))
    assert ls.Mesh(unaligned(template.vertices), template.faces) == template


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_zero_length_batches(spec):
    g = spec.group.exp(np.zeros((0, spec.dim)))
    assert len(g) == 0 and g.shape == [0]
    assert g.log().shape == (0, spec.dim)
    assert g.matrix().shape == (0, spec.size, spec.size)
    assert g.compose(g).shape == [0]
    assert g.act(np.zeros((0, spec.point_dim))).shape == (0, spec.point_dim)
    _, j = spec.group.exp(np.zeros((0, spec.dim)), jacobian=True)
    assert j.shape == (0, spec.dim, spec.dim)
    assert ls.distance_matrix(g).shape == (0, 0)
    with pytest.raises(ValueError, match="no samples"):
        ls.karcher_mean(g)


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_mismatched_batch_sizes(spec):
    a, b = spec.group.identity(3), spec.group.identity(4)
    for f in [a.compose, a.between, a.rminus, a.lminus, a.distance]:
        with pytest.raises(ValueError, match="batch sizes 3 and 4 differ"):
            f(b)
    with pytest.raises(ValueError, match="batch sizes 3 and 4 differ"):
        a.rplus(np.zeros((4, spec.dim)))
    with pytest.raises(ValueError, match="batch sizes 3 and 4 differ"):
        a.act(np.zeros((4, spec.point_dim)))
    with pytest.raises(ValueError, match="batch sizes 3 and 2 differ"):
        a.interpolate(a, np.zeros(2))
    # A single element and a batch of one broadcast.
    assert len(a.compose(spec.group.identity())) == 3
    assert len(a.compose(spec.group.identity(1))) == 3
    assert spec.group.identity().compose(spec.group.identity()).shape == []


def test_indexing_errors():
    g = ls.SO3.identity(3)
    with pytest.raises(IndexError, match="index 3 is out of range for 3 elements"):
        g[3]
    with pytest.raises(IndexError):
        g[np.array([0, 5])]
    with pytest.raises(TypeError, match="len\\(\\) of a single SO3 element"):
        len(g[0])
    with pytest.raises(TypeError, match="cannot be indexed"):
        g[0][0]
    assert g[-1].shape == [] and len(g[1:]) == 2 and len(g[np.array([True, False, True])]) == 2


def small_model():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]])
    template = ls.Mesh(vertices, faces)
    rng = np.random.default_rng(0)
    meshes = [template.with_vertices(vertices + 0.1 * rng.normal(size=vertices.shape)) for _ in range(5)]
    return template, ls.ShapeModel.fit(template, meshes, components=2)


@pytest.mark.parametrize("t", [np.nan, np.inf, -np.inf])
def test_paths_between_meshes_name_the_first_non_finite_t(t):
    template, model = small_model()
    moved = template.with_vertices(template.vertices * 1.5)
    for path in [model.interpolate, ls.Deformations(template).interpolate]:
        with pytest.raises(ValueError, match="ts: t 1 is not finite"):
            path(template, moved, [0.5, t, 0.25])


def test_corrupted_model_files_are_value_errors_and_nothing_is_written(tmp_path):
    _, model = small_model()
    good = model.to_bytes()
    path = tmp_path / "model.lsm"
    model.save(path)
    assert path.read_bytes() == good
    for corrupt in [good[: len(good) // 2], good[:10], b"", b"not a model", good + b"\0",
                    good[:20] + bytes([good[20] ^ 0xFF]) + good[21:]]:
        bad = tmp_path / "bad.lsm"
        bad.write_bytes(corrupt)
        with pytest.raises(ValueError):
            ls.ShapeModel.load(bad)
        with pytest.raises(ValueError):
            ls.ShapeModel.from_bytes(corrupt)
    with pytest.raises(FileNotFoundError):
        ls.ShapeModel.load(tmp_path / "missing.lsm")
    with pytest.raises(OSError):
        model.save(tmp_path / "no" / "such" / "folder" / "model.lsm")
    assert not (tmp_path / "no").exists()
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(OSError):
        model.save(tmp_path)  # a folder: refused, the folder untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_bad_meshes_and_mesh_files(tmp_path):
    vertices = np.zeros((3, 3))
    with pytest.raises(ValueError, match="triangle 0 has vertex index 3"):
        ls.Mesh(vertices, np.array([[0, 1, 3]]))
    with pytest.raises(ValueError, match="triangle 0 has vertex index -1"):
        ls.Mesh(vertices, np.array([[0, 1, -1]]))
    with pytest.raises(TypeError, match="vertex indices must be integers"):
        ls.Mesh(vertices, np.array([[0.0, 1.0, 2.0]]))
    with pytest.raises(ValueError, match="vertex 1 coordinate 2 is not finite"):
        ls.Mesh(np.array([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], dtype=float), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match="vertices: expected shape"):
        ls.Mesh(np.zeros((3, 2)), np.array([[0, 1, 2]]))
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(ValueError, match="bad.obj, line 4"):
        ls.Mesh.read(bad)
    with pytest.raises(FileNotFoundError):
        ls.Mesh.read(tmp_path / "missing.obj")
    with pytest.raises(ValueError, match="unknown mesh format"):
        ls.Mesh(np.eye(3), np.array([[0, 1, 2]])).write(tmp_path / "mesh.stl")
    assert not (tmp_path / "mesh.stl").exists()


def test_statistics_errors_name_what_is_wrong():
    g = ls.SO3.exp(np.random.default_rng(0).normal(size=(5, 3)) * 0.1)
    with pytest.raises(ValueError, match="weight 2 is -1"):
        ls.karcher_mean(g, weights=[1, 1, -1, 1, 1])
    with pytest.raises(ValueError, match="weights: one per sample needed"):
        ls.karcher_mean(g, weights=[1, 1])
    with pytest.raises(ValueError, match="the weights sum to zero"):
        ls.karcher_mean(g, weights=np.zeros(5))
    with pytest.raises(ls.NotConvergedError) as raised:
        ls.karcher_mean(g, max_iterations=1, tolerance=1e-300)
    assert raised.value.iterations == 1 and raised.value.estimate.shape == []
    with pytest.raises(ValueError, match="components requested"):
        ls.Pga.fit(g, components=10)
    with pytest.raises(ValueError, match="metric weights: 3 needed"):
        ls.karcher_mean(g, metric=[1.0, 2.0])
    with pytest.raises(ValueError, match="metric 'nope'"):
        g.distance(g, metric="nope")
