"""Meshes from arrays and trimesh, OBJ and PLY files, deformations in GT^N,
reconstruction, geodesics between meshes, the shape model on small meshes,
and the factored pose/shape model."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import lie_shapes as ls
from meshes import grid

RNG = np.random.default_rng(17)



def warped(mesh, k, twist=0.0, bulge=0.0):
    """A smooth warp of the mesh: a stretch (k), a twist about x and a bulge."""
    v = mesh.vertices
    x, y, z = v[:, 0] * (1 + 0.1 * k), v[:, 1] + 0.05 * k * v[:, 0] ** 2, v[:, 2] * (1 + 0.2 * k)
    angle = twist * v[:, 0]
    y, z = np.cos(angle) * y - np.sin(angle) * z, np.sin(angle) * y + np.cos(angle) * z
    z = z + bulge * np.sin(np.pi * v[:, 0]) * np.sin(np.pi * v[:, 1])
    return mesh.with_vertices(np.stack([x, y, z], 1))


def centred(mesh):
    """The vertices about their centroid: reconstructions place each
    connected part at its template centroid, so meshes compare up to a
    translation."""
    return mesh.vertices - mesh.vertices.mean(axis=0)


def test_meshes_hold_their_arrays_and_compare_equal():
    mesh = grid()
    assert mesh.vertices.shape == (36, 3) and mesh.faces.shape == (50, 3) and mesh.faces.dtype == np.int64
    again = ls.Mesh(mesh.vertices.astype(np.float32).astype(np.float64), mesh.faces.astype(np.uint16))
    assert mesh.triangle_count == 50 and mesh.vertex_count == 36
    assert again == ls.Mesh(again.vertices, again.faces)
    assert pickle.loads(pickle.dumps(mesh)) == mesh


@pytest.mark.parametrize("suffix", [".obj", ".ply"])
def test_files_round_trip_every_bit(tmp_path, suffix):
    mesh = warped(grid(), 3)
    path = tmp_path / f"mesh{suffix}"
    mesh.write(path)
    assert ls.Mesh.read(path) == mesh
    assert np.array_equal(ls.Mesh.read(str(path)).vertices, mesh.vertices)


def test_trimesh_round_trip():
    trimesh = pytest.importorskip("trimesh")
    mesh = grid()
    t = ls.to_trimesh(mesh)
    assert isinstance(t, trimesh.Trimesh)
    assert ls.from_trimesh(t) == mesh


def test_deformations_encode_decode_and_reconstruct():
    template = grid()
    target = warped(template, 2)
    deformations = ls.Deformations(template)
    g = deformations.encode(target)
    assert isinstance(g, ls.GT) and len(g) == template.triangle_count
    q = deformations.decode(g)
    assert q.shape == (50, 3, 3)
    rebuilt = deformations.reconstruct(q)
    assert np.max(np.abs(centred(rebuilt) - centred(target))) < 1e-12
    assert np.allclose(rebuilt.vertices.mean(axis=0), template.vertices.mean(axis=0), atol=1e-14)
    assert np.max(np.abs(centred(deformations.mesh(g)) - centred(target))) < 1e-12
    # Every Q maps the template's edges onto the target's.
    v, f = template.vertices, template.faces
    w = target.vertices
    edges = v[f[:, 1]] - v[f[:, 0]]
    assert np.max(np.abs(np.einsum("tij,tj->ti", q, edges) - (w[f[:, 1]] - w[f[:, 0]]))) < 1e-13


def test_geodesics_between_meshes():
    template = grid()
    a, b = warped(template, 1), warped(template, 3)
    deformations = ls.Deformations(template)
    path = deformations.interpolate(a, b, [0.0, 0.5, 1.0])
    assert np.max(np.abs(centred(path[0]) - centred(a))) < 1e-12
    assert np.max(np.abs(centred(path[2]) - centred(b))) < 1e-12
    d = deformations.geodesic_distance(a, b)
    ga, gb = deformations.encode(a), deformations.encode(b)
    assert abs(d - np.sqrt(np.sum(ga.distance(gb) ** 2))) < 1e-12
    # The path's mesh at t is the geodesic of the deformations, a exp(t log(a^-1 b))
    # per triangle, decoded and reconstructed (at a's centroid).
    midpoint = deformations.reconstruct(deformations.decode(ga.interpolate(gb, 0.5)))
    assert np.max(np.abs(centred(path[1]) - centred(midpoint))) < 1e-12
    assert np.allclose(path[1].vertices.mean(axis=0), a.vertices.mean(axis=0), atol=1e-14)
    # The reconstruction is a least-squares projection (a field of triangle
    # deformations is rarely a mesh's), so the midpoint mesh is only near the
    # middle: here within 0.1 % of d of it.
    to_a, to_b = deformations.geodesic_distance(a, path[1]), deformations.geodesic_distance(path[1], b)
    assert to_a + to_b >= d * (1 - 1e-12)
    assert abs(to_a - d / 2) < 1e-3 * d and abs(to_b - d / 2) < 1e-3 * d


@pytest.mark.parametrize("encoding", ["lie", "sumner-popovic", "regularized", "lie-matrices"])
def test_shape_models(tmp_path, encoding):
    template = grid()
    meshes = [warped(template, *RNG.uniform(-1, 1, 3)) for _ in range(8)]
    model = ls.ShapeModel.fit(template, meshes, encoding=encoding, components=3)
    assert model.encoding == encoding and model.component_count == 3
    a = model.project(meshes)
    assert a.shape == (8, 3)
    # One mesh (the program's route) and a list (a batched product) agree to rounding.
    assert np.allclose(model.project(meshes[2]), a[2], rtol=1e-12, atol=1e-15)
    one = model.synthesize(a[2])
    many = model.synthesize(a)
    assert isinstance(one, ls.Mesh) and len(many) == 8
    # Three components of eight meshes: the mesh is only approximated.
    assert np.max(np.abs(centred(one) - centred(meshes[2]))) < 0.2
    assert np.array_equal(many[2].vertices, one.vertices) or np.allclose(many[2].vertices, one.vertices, atol=1e-12)
    assert model.reconstruct(meshes[2], 3).vertex_count == 36
    path = tmp_path / "model.lsm"
    model.save(path)
    loaded = ls.ShapeModel.load(path)
    assert loaded.to_bytes() == model.to_bytes() == path.read_bytes()
    assert np.array_equal(loaded.project(meshes), a)
    assert pickle.loads(pickle.dumps(model)).to_bytes() == model.to_bytes()
    assert model.mean_mesh().vertex_count == 36
    assert model.eigenvalues.shape == (3,) and np.allclose(model.standard_deviations ** 2, model.eigenvalues)
    again, coefficients = ls.ShapeModel.fit_and_project(template, meshes, encoding=encoding, components=3)
    assert again.to_bytes() == model.to_bytes()
    assert np.allclose(coefficients, a, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("encoding", ["lie", "sumner-popovic"])
def test_sketched_fits_equal_held_ones_on_a_low_rank_family(encoding):
    # 8 meshes span at most 7 directions about their mean, fewer than the
    # sketch's width min(3 + 30, 8): the sketch holds every sample, so the
    # sketched fit is the exact one up to rounding. The bound is the Rust
    # test's (tests/model_sketched.rs): 2 (d + n + l) eps lambda_1, plus the
    # Lie mean's 8 tau sqrt(lambda_1) (its two iterations stop within
    # tau = 1e-10 of one fixed point).
    template = grid()
    meshes = [warped(template, *RNG.uniform(-1, 1, 3)) for _ in range(8)]
    held, held_c = ls.ShapeModel.fit_and_project(template, meshes, encoding=encoding, components=3)
    sketched, sketched_c = ls.ShapeModel.fit_and_project(
        template, meshes, encoding=encoding, components=3, route="sketched", sketch={"power_iterations": 1}
    )
    lam = held.eigenvalues
    d = (6 if encoding == "lie" else 9) * template.triangle_count
    bound = 2 * (d + 8 + 8) * np.finfo(float).eps * lam[0] + (8e-10 * np.sqrt(lam[0]) if encoding == "lie" else 0)
    assert np.all(np.abs(sketched.eigenvalues - lam) <= bound)
    # Coefficients agree up to each direction's sign.
    signs = np.sign(np.sum(held_c * sketched_c, axis=0))
    assert np.allclose(sketched_c * signs, held_c, rtol=0, atol=1e-6 * np.abs(held_c).max())


def test_fit_routes_and_sketch_options_are_checked():
    template = grid()
    meshes = [warped(template, k) for k in (0.1, 0.4, 0.9)]
    with pytest.raises(ValueError, match="route 'streamed'"):
        ls.ShapeModel.fit(template, meshes, components=1, route="streamed")
    with pytest.raises(ValueError, match="for route='sketched'"):
        ls.ShapeModel.fit(template, meshes, components=1, sketch={"oversampling": 5})
    with pytest.raises(ValueError, match="unknown option 'width'"):
        ls.ShapeModel.fit(template, meshes, components=1, route="sketched", sketch={"width": 5})
    with pytest.raises(ValueError, match="needs a count"):
        ls.ShapeModel.fit(template, meshes, components=None, route="sketched")


def test_unpose_repose_and_kabsch():
    template = grid()
    labels = [0 if t < 25 else 1 for t in range(template.triangle_count)]
    parts = ls.PartLabels.from_labels(template, labels, 2)
    assert parts.part_count == 2 and parts.labels == labels
    turn = ls.SO3.exp(np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.5]]))
    # Turn part 1's vertices rigidly: only the vertices of part 1 alone.
    shape = warped(template, 1)
    deformations = ls.Deformations(template)
    rotations = parts.triangle_rotations(turn)
    assert len(rotations) == template.triangle_count
    g = deformations.encode(shape)
    posed = ls.repose(g, rotations)
    assert np.max(np.abs(ls.unpose(posed, rotations).parameters() - g.parameters())) < 1e-14
    assert np.max(np.abs(posed.rotation().matrix() - rotations.compose(g.rotation()).matrix())) < 1e-15
    mesh = ls.repose_mesh(template, g, ls.SO3.identity(template.triangle_count))
    assert np.max(np.abs(centred(mesh) - centred(shape))) < 1e-12
    # Kabsch: a rigid turn of the whole mesh is found in every part.
    r = ls.SO3.exp([0.2, 0.5, -0.3])
    rigid = template.with_vertices(r.act(template.vertices))
    estimated = parts.estimate_pose(template, rigid)
    assert len(estimated) == 2 and np.max(np.abs(estimated.matrix() - r.matrix())) < 1e-13
    blended = parts.triangle_rotations(turn, blend="skinning")
    assert len(blended) == template.triangle_count
    bodies = [warped(template, k, 0.3 * k, 0.1 * k * k) for k in (0.5, 1.0, 1.5, 2.0)]
    poses = [ls.SO3.identity(template.triangle_count)] * 4
    factored = ls.FactoredModel.fit(template, bodies, poses, components=2)
    c = factored.project(bodies[1], poses[1])
    assert c.shape == (2,)
    again = factored.synthesize(list(c), poses[1])
    assert np.max(np.abs(centred(again) - centred(bodies[1]))) < 0.05
    assert factored.shape_model.component_count == 2
