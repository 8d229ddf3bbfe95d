"""Meshes to and from trimesh (an optional dependency: ``pip install
lie-shapes[trimesh]``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._native import Mesh


def from_trimesh(mesh: Any) -> Mesh:
    """The :class:`Mesh` of a ``trimesh.Trimesh`` (its vertices and faces, as
    they are: trimesh's own processing, such as merging vertices, happens
    when the Trimesh is made)."""
    return Mesh(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces))


def to_trimesh(mesh: Mesh) -> Any:
    """The ``trimesh.Trimesh`` of a :class:`Mesh`, unprocessed (no vertex
    merging or reordering, so its vertices are this mesh's). Needs trimesh."""
    try:
        import trimesh
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("to_trimesh needs trimesh: pip install lie-shapes[trimesh]") from error
    return trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces, process=False)
