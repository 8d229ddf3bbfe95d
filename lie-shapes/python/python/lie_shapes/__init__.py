"""Lie Shapes: Lie groups, manifold statistics and shape models of 3D meshes.

Every group of the Rust crate ``lie-groups`` is a batched class over numpy
arrays: ``SE3.exp(x)`` with ``x`` of shape (N, 6) gives N elements,
``g.matrix()`` their (N, 4, 4) matrices, ``g.log()`` the (N, 6) tangents.
Conventions (coordinate order, right perturbations, the metric) are those of
the Rust crates; see ``docs/python.md``.
"""

from ._errors import NotConvergedError
from ._native import (
    GA,
    GS,
    GT,
    SE2,
    SE3,
    SE23,
    SO2,
    SO3,
    DEFAULT_PARALLEL_THRESHOLD,
    Deformations,
    FactoredModel,
    Mesh,
    PartLabels,
    PartitionedFit,
    Pga,
    ShapeModel,
    Sim3,
    __version__,
    distance_matrix,
    repose,
    repose_mesh,
    set_parallel_threshold,
    unpose,
)
from .meshes import from_trimesh, to_trimesh
from .stats import MeanReport, SpreadWarning, TangentSum, karcher_mean

GROUPS = (SO2, SE2, SO3, SE3, Sim3, SE23, GA, GS, GT)
"""Every group class, in the order of docs/python.md."""

__all__ = [
    "DEFAULT_PARALLEL_THRESHOLD",
    "GA",
    "GROUPS",
    "GS",
    "GT",
    "Deformations",
    "FactoredModel",
    "MeanReport",
    "Mesh",
    "NotConvergedError",
    "PartLabels",
    "PartitionedFit",
    "Pga",
    "SE2",
    "SE23",
    "SE3",
    "SO2",
    "SO3",
    "ShapeModel",
    "Sim3",
    "SpreadWarning",
    "TangentSum",
    "__version__",
    "distance_matrix",
    "from_trimesh",
    "karcher_mean",
    "repose",
    "repose_mesh",
    "set_parallel_threshold",
    "to_trimesh",
    "unpose",
]
