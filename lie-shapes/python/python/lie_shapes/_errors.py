"""The package's own exception types."""

from typing import Any


class NotConvergedError(ValueError):
    """The Karcher mean did not converge within ``max_iterations``.

    Attributes:
        estimate: the last estimate (a single element, or one per factor).
        iterations: the iterations run.
        worst_update: the largest last update norm over the factors.
        worst_factor: the factor with that update.
    """

    def __init__(self, message: str, estimate: Any, iterations: int, worst_update: float, worst_factor: int):
        super().__init__(message)
        self.estimate = estimate
        self.iterations = iterations
        self.worst_update = worst_update
        self.worst_factor = worst_factor
