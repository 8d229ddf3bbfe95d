"""The law checks fail on deliberately broken bindings (mutants): each
mutant below breaks one operation, as a wrong binding would, and the laws
of laws.py must find it."""

from __future__ import annotations

import numpy as np
import pytest

from laws import Ops, check_laws
from reference import SPEC


class SwappedCompose(Ops):
    """compose(a, b) bound to b a."""

    def compose(self, a, b):
        return b.compose(a)


class LogOffByAPart(Ops):
    """log scaled by 1 + 1e-6 (a subtly wrong closed form)."""

    def log(self, a):
        return np.asarray(a.log()) * (1 + 1e-6)


class LeftForRightJacobian(Ops):
    """exp's Jacobian bound to J_l instead of J_r."""

    def exp(self, x, jacobian=False):
        g = self.group.exp(x)
        return (g, self.group.left_jacobian(x)) if jacobian else g


class TransposedAdjoint(Ops):
    """The adjoint matrix transposed (a row-major/column-major mix-up)."""

    def adjoint(self, a):
        return np.swapaxes(a.adjoint(), 1, 2)


class RminusAsLminus(Ops):
    """rminus bound to lminus (global frame for local)."""

    def rminus(self, a, b):
        return a.lminus(b)


class ActByInverse(Ops):
    """The action through the transposed rotation."""

    def act(self, a, p):
        return a.inverse().act(p)


class SinglePrecisionLog(Ops):
    """float64 logs computed in float32 (a dtype slip)."""

    def log(self, a):
        if a.dtype == "float64":
            return np.asarray(a.astype("float32").log(), dtype=np.float64)
        return a.log()


MUTANTS = [SwappedCompose, LogOffByAPart, LeftForRightJacobian, TransposedAdjoint, RminusAsLminus, ActByInverse,
           SinglePrecisionLog]


@pytest.mark.parametrize("mutant", MUTANTS, ids=lambda m: m.__name__)
@pytest.mark.parametrize("name", ["SE3", "GT", "Sim3"])
def test_laws_fail_on_a_mutant(mutant, name):
    spec = SPEC[name]
    rng = np.random.default_rng(3)
    x, y, z = (rng.uniform(-1.0, 1.0, (8, spec.dim)) for _ in range(3))
    points = rng.normal(size=(8, spec.point_dim))
    check_laws(spec, Ops(spec.group), x, y, z, points, np.float64)  # the real binding passes
    with pytest.raises(AssertionError, match="law `"):
        check_laws(spec, mutant(spec.group), x, y, z, points, np.float64)
