"""Fitting a shape model on a Dask cluster (``dask.distributed``): the
streamed, sketched fit of ``ShapeModel.fit(..., route="sketched")`` with
the population (mesh files, or generated MakeHuman bodies,
``makehuman.GeneratedBodies``) split into index ranges that the workers
read or make, and encode.

Each pass (the Lie mean's Karcher iterations, then the sketch's
``power_iterations + 2``), the client scatters the pass's task (the mean,
and after the sketch's first pass the basis Q, ``8 d (k + p)`` bytes) to
every worker, each partition's task reads and encodes its files in Rust
with the GIL released and returns its partial sums, and the client merges
them in partition order (or a tree of merges on the workers, ``fan_in`` at a
time) and ends the pass. The result is the one-process fit's to within the
rounding of the merge (bit for bit with one partition). See docs/scale.md.

Faults: a partition whose file cannot be read or encoded raises (from
``fit_on_dask``) the error naming the file; a worker lost mid-task has its
task rescheduled by the scheduler (``distributed.scheduler.allowed-failures``
times, 3 by default), and ``retries`` retries tasks that raise. Sums that
miss or repeat a mesh are refused (a ``ValueError``), never a smaller
population; a mean that does not converge in its pass budget raises
``lie_shapes.NotConvergedError``. Dask is not a dependency of the package:
install ``dask[distributed]`` (the ``dask`` extra) to use this module.
"""

from __future__ import annotations

import os
import uuid
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._native import (
    GeneratedBodies,
    Mesh,
    PartitionedFit,
    ShapeModel,
    generated_partition_sums,
    merge_sums,
    partition_sums,
)

Range = Tuple[int, int]
"""A partition: the meshes ``start:stop`` of the population."""


def even_partitions(count: int, partitions: int) -> List[Range]:
    """``partitions`` contiguous ranges covering ``0:count``, their sizes
    differing by at most one (empty ones left out)."""
    if partitions < 1:
        raise ValueError(f"partitions: {partitions} (at least 1)")
    size, extra = divmod(count, partitions)
    ranges = []
    start = 0
    for k in range(partitions):
        stop = start + size + (1 if k < extra else 0)
        if stop > start:
            ranges.append((start, stop))
        start = stop
    return ranges


def _ranges(partitions: Union[None, int, Sequence[Range]], count: int, client: Any) -> List[Range]:
    """The partitions as ranges: given, ``partitions`` even ones, or two per
    worker (None)."""
    if partitions is None:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        return even_partitions(count, 2 * workers)
    if isinstance(partitions, int):
        return even_partitions(count, partitions)
    ranges = []
    for k, partition in enumerate(partitions):
        start, stop = (int(i) for i in partition)
        if not 0 <= start <= stop:
            raise ValueError(f"partition {k}: {start}:{stop} is not a range of meshes")
        ranges.append((start, stop))
    return ranges


def _sums(template: Mesh, task: bytes, first: int, files: List[str], options: Dict[str, Any]) -> bytes:
    """A worker's task: the partition's sums (the native function, GIL
    released)."""
    return partition_sums(template, task, first, files, **options)


def _generated_sums(
    template: Mesh, task: bytes, bodies: GeneratedBodies, start: int, stop: int, options: Dict[str, Any]
) -> bytes:
    """A worker's task over generated bodies ``start:stop`` (each made and
    encoded, GIL released)."""
    return generated_partition_sums(template, task, bodies, start, stop, **options)


def _merge(*sums: bytes) -> bytes:
    """A worker's merge of consecutive partitions' sums, in order."""
    return merge_sums(list(sums))


def _gathered(client: Any, futures: List[Any], fan_in: int, key: str) -> List[bytes]:
    """The partitions' sums, merged on the workers in a tree of
    ``fan_in``-way merges of consecutive sums (the order fixed) until at
    most ``fan_in`` are left, then gathered in order."""
    level = 0
    while len(futures) > fan_in:
        futures = [
            client.submit(_merge, *futures[i : i + fan_in], key=f"{key}-merge{level}-{i}", pure=False)
            for i in range(0, len(futures), fan_in)
        ]
        level += 1
    return client.gather(futures)


def fit_on_dask(
    client: Any,
    template: Mesh,
    population: Union[GeneratedBodies, Sequence[Union[str, "os.PathLike[str]"]]],
    partitions: Union[None, int, Sequence[Range]] = None,
    encoding: str = "lie",
    components: Optional[int] = None,
    sketch: Optional[Dict[str, int]] = None,
    mean: Optional[Dict[str, Union[int, float]]] = None,
    retries: int = 0,
    fan_in: int = 8,
    on_pass: Optional[Callable[[str], None]] = None,
) -> Tuple[ShapeModel, np.ndarray]:
    """The sketched shape model of ``population`` and its meshes'
    coefficients (M, k), fitted on the workers of ``client`` (a
    ``distributed.Client``). population: mesh files (in this order; every
    worker must see them at these paths), or a ``makehuman.GeneratedBodies``
    (scattered to the workers as its arguments: each loads the assets once,
    from the same folder; template its ``template``).

    partitions: None (two per worker), a count of even partitions, or
    ``(start, stop)`` ranges of the population, which must cover every mesh
    once (otherwise a ``ValueError`` at the end of the first pass). encoding
    "lie"; components a count; sketch as in ``ShapeModel.fit``; mean:
    ``{"max_iterations": 100, "tolerance": 1e-10, "step": "newton"}``, each
    optional (step "newton", the default, or "fixed": see ``karcher_mean``).
    retries: the Dask retries of a partition's task that raises. fan_in:
    partial sums merged per merge task on the workers (the client merges
    at most this many). on_pass: called with each pass's name as it starts.
    """
    if fan_in < 2:
        raise ValueError(f"fan_in: {fan_in} (at least 2)")
    options = {"encoding": encoding, "components": components, "sketch": sketch, "mean": mean}
    generated = isinstance(population, GeneratedBodies)
    if generated:
        fit = PartitionedFit(template, population, **options)
        [shared_population] = client.scatter([population], broadcast=True, hash=False)
    else:
        paths = [os.fspath(f) for f in population]
        fit = PartitionedFit(template, paths, **options)
    ranges = _ranges(partitions, fit.count, client)
    token = uuid.uuid4().hex[:12]
    [shared_template] = client.scatter([template], broadcast=True, hash=False)

    def submit(k: int, start: int, stop: int, task: Any, key: str) -> Any:
        """Partition k's task of the pass."""
        if generated:
            function, arguments = _generated_sums, (task, shared_population, start, stop)
        else:
            function, arguments = _sums, (task, start, paths[start:stop])
        return client.submit(
            function, shared_template, *arguments, options, key=f"{key}-{k}", retries=retries, pure=False
        )

    passes = 0
    while True:
        if on_pass is not None:
            on_pass(fit.pass_name)
        [task] = client.scatter([fit.task()], broadcast=True, hash=False)
        key = f"lie-shapes-sums-{token}-{passes}"
        futures = [submit(k, start, stop, task, key) for k, (start, stop) in enumerate(ranges)]
        try:
            sums = _gathered(client, futures, fan_in, key)
        finally:
            client.cancel(futures + [task])
        if fit.is_final_pass:
            return fit.finish(sums)
        fit.end_pass(sums)
        passes += 1
