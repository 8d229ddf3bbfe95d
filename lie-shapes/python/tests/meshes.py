"""Small meshes shared by the tests."""

from __future__ import annotations

import numpy as np

import lie_shapes as ls


def grid(n=6):
    """A bumpy n x n grid of 2 (n - 1)^2 triangles."""
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    vertices = np.stack([u.ravel(), v.ravel(), 0.1 * np.sin(3 * u.ravel()) * np.cos(2 * v.ravel())], axis=1)
    faces = []
    for i in range(n - 1):
        for j in range(n - 1):
            a, b, c, d = i * n + j, i * n + j + 1, (i + 1) * n + j, (i + 1) * n + j + 1
            faces += [[a, b, d], [a, d, c]]
    return ls.Mesh(vertices, np.array(faces))
