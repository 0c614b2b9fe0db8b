"""The Python package's speed targets (issue 19), each beside the CLI doing the same job on the
same machine in the same run: modal() per call, a 10⁶-sample simulate against the CLI writing
that run's CSV, a 10⁵-variant sweep against the CLI's sweep to a file.

Usage: python3 benches/python.py [--rounds R] [--binary target/release/roverdyn]
(after ``pip install ./python`` and ``cargo build --release -p roverdyn-cli``). Prints one
line per job: the best of R rounds for each side and the ratio against its target.
"""
import argparse
import os
import pathlib
import subprocess
import tempfile
import time
import timeit

import roverdyn

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAPER = str(ROOT / "examples" / "paper.toml")


def best(rounds, job):
    """The shortest of ``rounds`` runs of ``job`` [s]."""
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        job()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--binary", default=str(ROOT / "target" / "release" / "roverdyn"))
    args = parser.parse_args()
    cli = args.binary
    model = roverdyn.Model.from_toml(PAPER)
    folder = tempfile.TemporaryDirectory(prefix="roverdyn-bench-")
    csv = os.path.join(folder.name, "run.csv")

    # modal(): per call, the best of R repeats of 2000 calls.
    calls = 2000
    per_call = min(timeit.repeat(model.modal, number=calls, repeat=args.rounds)) / calls
    cli_modal = best(args.rounds, lambda: subprocess.run(
        [cli, "modal", PAPER, "--format", "json"], stdout=subprocess.DEVNULL, check=True))
    print(f"modal() on the paper platform: {per_call * 1e6:.1f} µs per call "
          f"(target ≤ 40 µs: {'met' if per_call <= 40e-6 else 'NOT met'}); "
          f"the CLI's `modal --format json` process: {cli_modal * 1e3:.1f} ms")

    # simulate(duration=1000, dt=0.001): 10⁶ samples into one array, against the CLI's CSV.
    python_sim = best(args.rounds, lambda: model.simulate(1000.0, 0.001))
    cli_sim = best(args.rounds, lambda: subprocess.run(
        [cli, "simulate", PAPER, "--duration", "1000", "--dt", "0.001", "--output", csv],
        stdout=subprocess.DEVNULL, check=True))
    ratio = python_sim / cli_sim
    print(f"simulate(1000, 0.001), 10⁶ samples: {python_sim:.3f} s; the CLI writing its CSV: "
          f"{cli_sim:.3f} s; ratio {ratio:.2f} (target ≤ 0.5: {'met' if ratio <= 0.5 else 'NOT met'})")

    # sweep of 10⁵ variants, columns as numpy arrays, against the CLI's sweep to a file.
    vary = {"suspension.*.damping": (1, 100000, 1)}
    python_sweep = best(args.rounds, lambda: roverdyn.sweep(PAPER, vary))
    cli_sweep = best(args.rounds, lambda: subprocess.run(
        [cli, "sweep", PAPER, "--vary", "suspension.*.damping=1:100000:1", "--output", csv],
        stdout=subprocess.DEVNULL, check=True))
    ratio = python_sweep / cli_sweep
    print(f"sweep of 10⁵ variants: {python_sweep:.3f} s; the CLI's sweep to a file: "
          f"{cli_sweep:.3f} s; ratio {ratio:.2f} (target ≤ 1.3: {'met' if ratio <= 1.3 else 'NOT met'})")


if __name__ == "__main__":
    main()
