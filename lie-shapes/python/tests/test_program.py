"""The shape model from Python is the lie-bodies program's, to the bit, on
the same meshes: the model file's bytes, the coefficients (as the program
prints them, and bit for bit between the two models), and the synthesized
vertices. Needs the MakeHuman data (for the meshes) and the program."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import lie_shapes as ls
from lie_shapes import makehuman


@pytest.fixture(scope="module")
def bodies(tmp_path_factory, data):
    assets = makehuman.load_assets(str(data))
    meshes = assets.population(12, seed=4)
    folder = tmp_path_factory.mktemp("bodies")
    for i, mesh in enumerate(meshes):
        mesh.write(folder / f"body{i:04}.obj")
    return folder


def run(program, *args):
    result = subprocess.run([program, *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return result.stdout


@pytest.mark.parametrize("encoding", ["lie", "sumner-popovic"])
def test_fit_project_synthesize_equal_the_program(bodies, lie_bodies, tmp_path, encoding):
    program_model = tmp_path / "program.lsm"
    run(lie_bodies, "fit", bodies, "--components", 5, "--encoding", encoding, "-o", program_model)
    paths = sorted(bodies.glob("*.obj"))
    meshes = [ls.Mesh.read(p) for p in paths]
    model = ls.ShapeModel.fit(meshes[0], meshes, encoding=encoding, components=5)
    python_model = tmp_path / "python.lsm"
    model.save(python_model)
    assert python_model.read_bytes() == program_model.read_bytes()

    # The program projects and synthesizes with the model it loads; so does
    # Python here, from its own file (loading projects the mean's rotations
    # onto SO(3) again, so a loaded model and the fitted one differ by that
    # rounding: checked below too).
    loaded = ls.ShapeModel.load(python_model)
    from_program = ls.ShapeModel.load(program_model)

    # Coefficients: as the program prints them (six decimals, of the same
    # one-mesh projection), and bit for bit between the two files' models.
    printed = run(lie_bodies, "project", "--model", program_model, paths[3], paths[7])
    ours = np.array([loaded.project(meshes[k]) for k in (3, 7)])
    assert np.array_equal(ours, np.array([from_program.project(meshes[k]) for k in (3, 7)]))
    expected = [f"{paths[k]}: " + ",".join(f"{c:.6f}" for c in ours[i]) for i, k in enumerate([3, 7])]
    assert printed.splitlines() == expected
    assert np.allclose(model.project([meshes[3], meshes[7]]), ours, rtol=1e-10, atol=1e-13)

    # Synthesized vertices, through the program's OBJ file (shortest
    # round-trip decimals, so reading it back gives the same bits).
    synthesized = tmp_path / "synthesized.obj"
    coefficients = np.array([1.5, -0.25, 0.125])
    run(lie_bodies, "synthesize", "--model", program_model, "--coefficients", "1.5,-0.25,0.125", "-o", synthesized)
    mesh = loaded.synthesize(coefficients)
    assert np.array_equal(ls.Mesh.read(synthesized).vertices, mesh.vertices)
    # The fitted model itself: within the mean's renormalization (1e-16 per
    # rotation entry, through a solve of condition about 1e2 here).
    size = np.max(np.abs(mesh.vertices))
    assert np.max(np.abs(model.synthesize(coefficients).vertices - mesh.vertices)) < 1e-12 * size
