"""The group laws as hypothesis property tests, on every group and both
float types (the laws and their tolerances: laws.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from laws import Ops, check_laws
from reference import SPECS

# |x|_inf <= 2 keeps every condition number below e^4 (G_A's V = e^v and
# Sim(3)'s scale); the scale factor reaches the small-angle and small-v
# series (thresholds 1e-3 and 1e-8 in float64, 1e-2 and 1e-4 in float32).
SCALES = st.sampled_from([1.0, 1.0, 1.0, 0.1, 1e-3, 1e-5, 1e-9])


def batches(spec, n):
    coordinate = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
    return arrays(np.float64, (n, spec.dim), elements=coordinate)


@st.composite
def cases(draw, spec):
    n = draw(st.integers(1, 6))
    x, y, z = (draw(batches(spec, n)) * draw(SCALES) for _ in range(3))
    points = draw(arrays(np.float64, (n, spec.point_dim), elements=st.floats(-3.0, 3.0)))
    return x, y, z, points


@pytest.mark.parametrize("dtype", [np.float64, np.float32], ids=["float64", "float32"])
@pytest.mark.parametrize("spec", SPECS, ids=lambda s: s.name)
def test_group_laws(spec, dtype):
    @settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(cases(spec))
    def laws(case):
        x, y, z, points = case
        # Rotations of angle near pi make log ill-posed (the law suite keeps
        # 4h from the cut locus); keep every angle below 3.
        for s in spec.angles:
            assume(np.all(np.linalg.norm(x[:, s], axis=1) < 3.0))
            assume(np.all(np.linalg.norm(y[:, s], axis=1) < 3.0))
        check_laws(spec, Ops(spec.group), x, y, z, points, dtype)

    laws()
