#!/usr/bin/env python3
"""NumPy/SciPy anchor for the paper platform's benchmarks (BENCHMARKS.md): the same jobs done
by the standard Python stack, timed on the same machine, so that roverdyn's figures can be read
as ratios to it.

The model is examples/paper.toml (3 DOF, q = (y, theta, phi), six Kelvin-Voigt suspensions),
built from the file as docs/conventions.md says: g_i = (1, x_i, -z_i), K = sum k_i g_i g_i^T,
C = sum c_i g_i g_i^T, M = [[m, 0, 0], [0, I_z, -p], [0, -p, I_x]].

Cases (and the roverdyn benchmark each one anchors):
  modal     scipy.linalg.eigh(K, M) + numpy.linalg.eig(A), A the 6 x 6 state matrix
            (cargo bench --bench modal: full_analysis)
  lsim      scipy.signal.lsim, free vibration from y = 0.02 m, 10 s at 1 kHz
            (cargo bench --bench response: exact)
  rk45      scipy.integrate.solve_ivp RK45, rtol 1e-9, atol 1e-12, the same run
            (cargo bench --bench response: dopri5, exact)
  frf       numpy batched complex solve of Z(w) X = (G^T k + i w G^T c), 10,000 log-spaced w
            over 0.1..1000 rad/s, the bounce pattern (cargo bench --bench response: frf_10000)
  sweep     100,000 variants, each stiffness scaled by U(0.5, 1.5): batched M^-1/2 K M^-1/2,
            numpy.linalg.eigh, sqrt; per variant (cargo bench --bench sweep and roverdyn sweep)

Setup: pip install numpy scipy   (threadpoolctl optional)
Usage: python3 benches/anchors/paper_anchor.py [--threads 1] [--quick] [--case NAME ...]
"""
import argparse
import os
import pathlib
import statistics
import sys
import timeit

ap = argparse.ArgumentParser(description="NumPy/SciPy anchor of the paper platform's benchmarks.")
ap.add_argument("--threads", type=int, default=1, help="BLAS threads (default 1)")
ap.add_argument("--quick", action="store_true", help="three repeats of each case (a smoke test)")
ap.add_argument("--case", action="append", choices=["modal", "lsim", "rk45", "frf", "sweep"],
                help="run only this case (repeatable)")
ap.add_argument("--model", default=None, help="model file (default examples/paper.toml)")
ARGS = ap.parse_args()

# The BLAS thread count is fixed before numpy loads its library.
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, str(ARGS.threads))

import numpy as np  # noqa: E402
import scipy.integrate  # noqa: E402
import scipy.linalg  # noqa: E402
import scipy.signal  # noqa: E402

try:
    import threadpoolctl  # noqa: E402

    threadpoolctl.threadpool_limits(ARGS.threads)
except ImportError:
    pass

ROOT = pathlib.Path(__file__).resolve().parents[2]


def load_model(path):
    """M, C, K and the suspensions' G (rows g_i), k, c of a platform file without a tower."""
    import tomllib  # Python 3.11+

    with open(path, "rb") as f:
        model = tomllib.load(f)
    if "tower" in model or any("unsprung_mass" in s for s in model["suspension"]):
        sys.exit(f"{path}: this anchor takes a bare platform (no tower, no wheels)")
    body = model["body"]
    p = body.get("roll_pitch_product", 0.0)
    m = np.array([[body["mass"], 0.0, 0.0],
                  [0.0, body["pitch_inertia"], -p],
                  [0.0, -p, body["roll_inertia"]]])
    g = np.array([[1.0, s["x"], -s["z"]] for s in model["suspension"]])
    k = np.array([s["stiffness"] for s in model["suspension"]])
    c = np.array([s["damping"] for s in model["suspension"]])
    return m, g.T @ (c[:, None] * g), g.T @ (k[:, None] * g), g, k, c


M, C, K, G, k, c = load_model(ARGS.model or ROOT / "examples" / "paper.toml")
N = M.shape[0]
MINV = np.linalg.inv(M)
A = np.block([[np.zeros((N, N)), np.eye(N)], [-MINV @ K, -MINV @ C]])

# Printed first, so that a run shows which model it timed (the paper's: 29.81, 34.23, 46.62).
OMEGA = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))


def measure(fn):
    """Median and minimum seconds per call of fn, timeit's way (one warm-up call first)."""
    fn()
    timer = timeit.Timer(fn)
    if ARGS.quick:
        number, repeats = 1, 3
    else:
        number, _ = timer.autorange()
        repeats = 15 if number > 1 else 7
    per_call = [t / number for t in timer.repeat(repeat=repeats, number=number)]
    return statistics.median(per_call), min(per_call)


def show(name, median, minimum, note):
    def fmt(s):
        return f"{s * 1e6:.1f} us" if s < 1e-3 else f"{s * 1e3:.2f} ms"
    print(f"{name:<34} median {fmt(median):>10}  min {fmt(minimum):>10}   {note}", flush=True)


def case_modal():
    a = measure(lambda: scipy.linalg.eigh(K, M))
    b = measure(lambda: np.linalg.eig(A))
    show("modal: scipy.linalg.eigh(K, M)", *a, "analysis I")
    show("modal: numpy.linalg.eig(A)", *b, "analysis II")
    show("modal: sum", a[0] + b[0], a[1] + b[1], "vs modal/full_analysis")


T = np.linspace(0.0, 10.0, 10_001)
X0 = np.zeros(2 * N)
X0[0] = 0.02


def case_lsim():
    system = scipy.signal.StateSpace(A, np.zeros((2 * N, 1)), np.eye(2 * N), np.zeros((2 * N, 1)))
    show("lsim: free vibration, 10 s, 1 kHz", *measure(lambda: scipy.signal.lsim(system, None, T, X0=X0)),
         "vs response/exact")


def case_rk45():
    def run():
        return scipy.integrate.solve_ivp(lambda _t, x: A @ x, (0.0, 10.0), X0, method="RK45",
                                         t_eval=T, rtol=1e-9, atol=1e-12)
    evaluations = run().nfev
    show("rk45: solve_ivp, rtol 1e-9", *measure(run), f"{evaluations} evaluations; vs response/dopri5")


def case_frf():
    w = np.logspace(-1.0, 3.0, 10_000)
    bk, bc = G.T @ k, G.T @ c

    def frf():
        z = K[None] - (w**2)[:, None, None] * M[None] + (1j * w)[:, None, None] * C[None]
        f = (bk[None, :] + (1j * w)[:, None] * bc[None, :])[..., None]
        return np.linalg.solve(z, f)[..., 0]

    show("frf: batched solve, 10,000 w", *measure(frf), "vs response/frf_10000")


def case_sweep():
    variants = 100_000
    scale = np.random.default_rng(1).uniform(0.5, 1.5, size=(variants, len(k)))
    outer = (G[:, :, None] * G[:, None, :]).reshape(len(k), N * N)
    l_inv = np.linalg.inv(np.linalg.cholesky(M))

    def sweep():
        kk = ((scale * k) @ outer).reshape(variants, N, N)
        values, vectors = np.linalg.eigh(l_inv @ kk @ l_inv.T)
        return np.sqrt(values), vectors

    median, minimum = measure(sweep)
    show(f"sweep: {variants:,} variants, per variant", median / variants, minimum / variants,
         "undamped only; vs sweep/variant")


CASES = {"modal": case_modal, "lsim": case_lsim, "rk45": case_rk45, "frf": case_frf,
         "sweep": case_sweep}

print(f"numpy {np.__version__}, scipy {scipy.__version__}, python {sys.version.split()[0]}, "
      f"{ARGS.threads} BLAS thread(s); natural frequencies {np.round(OMEGA, 6)} rad/s")
for name in ARGS.case or CASES:
    CASES[name]()
