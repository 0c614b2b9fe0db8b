"""Wall-clock time of a whole process, median and minimum over N runs (stdout discarded).

Usage: python3 benches/wall.py N COMMAND [ARGS...]
e.g.   python3 benches/wall.py 40 target/release/roverdyn simulate examples/paper.toml \
           --road iso8608 --class C --speed 2 --duration 10
"""
import statistics
import subprocess
import sys
import time


def main() -> None:
    runs, command = int(sys.argv[1]), sys.argv[2:]
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, stdout=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - start)
    print(f"median {statistics.median(times) * 1e3:.1f} ms, "
          f"min {min(times) * 1e3:.1f} ms over {runs} runs")


if __name__ == "__main__":
    main()
