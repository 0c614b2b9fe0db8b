#!/usr/bin/env python3
"""SciPy/numpy anchor for `cargo bench --bench multibody`: the cost of a full modal analysis
(scipy.linalg.eigh(K, M) for analysis I plus numpy.linalg.eig of the 2n x 2n state matrix for
analysis II) at the tower model's 6 DOF and the tower-on-wheels 12 DOF.

The cost depends on the sizes, not on the values, so the matrices are seeded random symmetric
positive definite ones of the right size (light damping, like the examples).

Setup: pip install numpy scipy threadpoolctl
Usage: python3 benches/anchors/multibody_anchor.py [--threads 1]
"""
import argparse
import statistics
import timeit

import numpy as np
import scipy.linalg as sla
import threadpoolctl

ap = argparse.ArgumentParser()
ap.add_argument("--threads", type=int, default=1)
args = ap.parse_args()


def spd(rng, n, lo, hi):
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return q @ np.diag(np.exp(rng.uniform(np.log(lo), np.log(hi), n))) @ q.T


def full_analysis(m, c, k):
    sla.eigh(k, m)
    n = m.shape[0]
    minv = np.linalg.inv(m)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]])
    return np.linalg.eig(a)


with threadpoolctl.threadpool_limits(args.threads):
    rng = np.random.default_rng(1)
    for n in (6, 12):
        m, c, k = spd(rng, n, 1.0, 150.0), spd(rng, n, 1.0, 100.0), spd(rng, n, 1e4, 1e6)
        full_analysis(m, c, k)
        runs = timeit.repeat(lambda: full_analysis(m, c, k), number=200, repeat=15)
        per = [r / 200 * 1e6 for r in runs]
        print(f"{n:>2} DOF: eigh + eig median {statistics.median(per):.1f} us, min {min(per):.1f} us")
