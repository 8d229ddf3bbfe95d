"""The sketched shape model of MakeHuman bodies written to OBJ files (or,
with --generated, made again on every pass from their seed and index, posed
with --spread): one process (the partitioned fit driven in-process with one
partition, which is ShapeModel::fit of Samples::Files bit for bit) against
fit_on_dask on a LocalCluster, each timed end to end (files read or bodies
made on every pass), with the peak resident memory of this process and of
the largest worker, and the results compared (docs/scale.md reports the
numbers).

    python bench_dask.py [--bodies 200] [--components 10] [--workers 2] [--threads 1]
                         [--generated [--spread 0.5]] [--skip-one-process]

LIE_SHAPES_DATA names the MakeHuman assets.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import resource
import tempfile
import time

import numpy as np

import lie_shapes as ls
from lie_shapes import makehuman
from lie_shapes.dask import fit_on_dask


def one_process(template, population, options):
    """The partitioned fit with one partition, in this process."""
    fit = ls.PartitionedFit(template, population, **options)
    while True:
        if isinstance(population, makehuman.GeneratedBodies):
            part = ls._native.generated_partition_sums(
                template, fit.task(), population, 0, len(population), **options
            )
        else:
            part = ls._native.partition_sums(template, fit.task(), 0, population, **options)
        if fit.is_final_pass:
            return fit.finish([part])
        fit.end_pass([part])


def peak_mb():
    """The peak resident memory of the calling process, in MiB (run on each worker too):
    its VmHWM, which starts afresh in a new program (getrusage's ru_maxrss carries the
    parent's peak into a worker process)."""
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@contextlib.contextmanager
def population_of(args, assets):
    """The bodies: OBJ files in a temporary folder, or made on demand."""
    if args.generated:
        yield makehuman.GeneratedBodies(makehuman.data_folder(), args.bodies, seed=3, spread=args.spread)
        return
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        paths = []
        for k, body in enumerate(assets.population(args.bodies, seed=3)):
            path = os.path.join(folder, f"body{k:05}.obj")
            body.write(path)
            paths.append(path)
        print(f"{args.bodies} bodies written in {time.perf_counter() - start:.1f} s")
        yield paths


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bodies", type=int, default=200)
    parser.add_argument("--components", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--partitions", type=int, default=None)
    parser.add_argument("--generated", action="store_true")
    parser.add_argument("--spread", type=float, default=None)
    parser.add_argument("--skip-one-process", action="store_true")
    args = parser.parse_args()
    import distributed

    assets = makehuman.load_assets()
    with population_of(args, assets) as population:
        template = population.template if args.generated else assets.base
        options = {"encoding": "lie", "components": args.components, "sketch": None, "mean": None}
        whole = None
        if not args.skip_one_process:
            start = time.perf_counter()
            whole, whole_coefficients = one_process(template, population, options)
            single = time.perf_counter() - start
            print(f"one process: {single:.1f} s, peak {peak_mb():.0f} MiB")

        cluster = distributed.LocalCluster(
            n_workers=args.workers, threads_per_worker=args.threads, processes=True, dashboard_address=":0"
        )
        with distributed.Client(cluster) as client:
            passes = []
            start = time.perf_counter()
            with distributed.get_task_stream(client) as stream:
                model, coefficients = fit_on_dask(
                    client, template, population, partitions=args.partitions, components=args.components,
                    on_pass=passes.append,
                )
            dask_time = time.perf_counter() - start
            worker_peaks = client.run(peak_mb)
            busy = {}
            for record in stream.data:
                for part in record.get("startstops", []):
                    if part["action"] == "compute":
                        worker = record["worker"]
                        busy[worker] = busy.get(worker, 0.0) + part["stop"] - part["start"]
            for worker, seconds in sorted(busy.items()):
                print(f"  worker {worker}: {seconds:.1f} s computing")
        cluster.close()
        print(f"LocalCluster of {args.workers} x {args.threads}: {dask_time:.1f} s ({len(passes)} passes)")
        peaks = ", ".join(f"{v:.0f}" for v in worker_peaks.values())
        print(f"peak memory: this process {peak_mb():.0f} MiB (the client, and the one-process fit before it), the workers {peaks} MiB")
        if whole is None:
            return
        gap = np.max(np.abs(model.eigenvalues - whole.eigenvalues) / whole.eigenvalues)
        largest = np.abs(whole_coefficients).max(axis=0)
        coefficient_gap = np.max(np.abs(coefficients - whole_coefficients) / largest)
        print(f"eigenvalues within {gap:.1e} relative, coefficients within {coefficient_gap:.1e} of each component's largest")


if __name__ == "__main__":
    main()
