#!/usr/bin/env python3
"""A design sweep on Dask: a Latin hypercube over the six dampers' and six stiffnesses' common
values of the paper's platform, split into shards (``roverdyn.sweep(..., shard=(k, n))``, the
variants v with v mod n = k - 1), each shard a task on a ``dask.distributed`` worker, the
results merged into one table (checked complete: every variant exactly once) and summarised.

    python examples/python/dask_sweep.py --variants 1000000 --workers 2
    python examples/python/dask_sweep.py --scheduler tcp://scheduler:8786   # a real cluster

Without ``--scheduler`` it starts a ``LocalCluster`` of ``--workers`` processes. Needs
``pip install ./python "dask[distributed]"``.
"""

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
MODEL = os.path.join(HERE, "..", "paper.toml")
VARY = {
    "suspension.*.damping": (50.0, 800.0, 1.0),
    "suspension.*.stiffness": (20000.0, 80000.0, 1.0),
}


def run_shard(model, variants, seed, k, n):
    """One shard of the design, computed on a worker (one thread: the cluster parallelises)."""
    import roverdyn

    return roverdyn.sweep(model, VARY, design="lhs", samples=variants, seed=seed,
                          shard=(k, n), jobs=1)


def merge(parts, variants):
    """The shards' columns in variant order; every variant exactly once."""
    keys = parts[0].keys()
    merged = {key: np.concatenate([p[key] for p in parts]) for key in keys}
    order = np.argsort(merged["variant"], kind="stable")
    merged = {key: column[order] for key, column in merged.items()}
    if not np.array_equal(merged["variant"], np.arange(variants)):
        raise RuntimeError("the shards do not make the whole design")
    return merged


def summary(table, bins=5):
    """The fraction of designs whose every mode has ζ >= 0.2, by band of damping."""
    zeta = np.vstack([table[k] for k in table if k.startswith("zeta_")])
    passing = np.all(zeta >= 0.2, axis=0)
    damping = table["suspension.*.damping"]
    edges = np.linspace(VARY["suspension.*.damping"][0], VARY["suspension.*.damping"][1], bins + 1)
    lines = ["damping [N s/m]      designs  all zeta >= 0.2"]
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (damping >= lo) & (damping < hi if hi < edges[-1] else damping <= hi)
        share = passing[inside].mean() if inside.any() else float("nan")
        lines.append(f"{lo:7.1f} .. {hi:7.1f}  {inside.sum():9d}  {share:14.3f}")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=1_000_000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", help="address of a running dask scheduler")
    parser.add_argument("--shards", type=int, help="tasks (default: 4 per worker)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--model", default=MODEL)
    args = parser.parse_args(argv)
    from dask.distributed import Client, LocalCluster

    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        shards = args.shards or 4 * max(1, len(client.scheduler_info()["workers"]))
        start = time.perf_counter()
        model = os.path.abspath(args.model)
        futures = [client.submit(run_shard, model, args.variants, args.seed, k, shards, pure=False)
                   for k in range(1, shards + 1)]
        table = merge(client.gather(futures), args.variants)
        elapsed = time.perf_counter() - start
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    invalid = int(np.sum(table["error"] != ""))
    print(f"{args.variants} variants in {shards} shards: {elapsed:.2f} s "
          f"({args.variants / elapsed:,.0f} variants/s), {invalid} invalid")
    print(summary(table))
    return table


if __name__ == "__main__":
    main(sys.argv[1:])
