#!/usr/bin/env python3
"""Does stiffer damping in the tower's mounts calm the payload? A notebook in plain Python.

Loads the paper's platform with its tower of actuating devices (examples/tower.toml), makes a
copy with the four elastic mounts' dampers changed, and compares the two: natural frequencies
and damping ratios (analyses I and II), the ride at the tower's comfort point on an ISO 8608
class C road at 2 m/s, and the damping ratios over the tower's azimuth. Every number is
computed in memory by the roverdyn extension (no files, no text between Rust and Python).

    python examples/python/tower_damping.py                 # mounts' damping x 4
    python examples/python/tower_damping.py --factor 0.5 --plot tower_damping.png

With matplotlib installed, ``--plot FILE`` draws the ride's vertical acceleration spectrum and
the damping ratios over the azimuth for both designs; without it, the figure is skipped with a
message and the tables are printed all the same. Run each ``# %%`` cell in a notebook, or the
whole file as a script.
"""

# %% The model and its changed copy
import argparse
import os
import sys

import numpy as np

import roverdyn

HERE = os.path.dirname(os.path.abspath(__file__))
MODEL = os.path.join(HERE, "..", "tower.toml")


def designs(factor):
    """The model as written and the copy with every mount damper multiplied by ``factor``."""
    base = roverdyn.Model.from_toml(MODEL)
    mounts = base.params("tower.mount.*.damping")  # ["tower.mount.w1.damping", ...]
    changed = base.with_values({key: base.get(key) * factor for key in mounts})
    return base, changed, mounts


# %% Analyses I and II side by side
def mode_table(base, changed):
    """Rows (j, ω before, ω after [rad/s], ζ before, ζ after) of the two modal analyses."""
    before, after = base.modal(), changed.modal()
    rows = []
    for j, (b, a) in enumerate(zip(before["undamped"], after["undamped"]), 1):
        zb, za = before["damped"][j - 1]["zeta"], after["damped"][j - 1]["zeta"]
        rows.append((j, b["omega"], a["omega"], zb, za))
    return rows


# %% The ride at the payload
def ride(model, road_class="C", speed=2.0):
    """The comfort document at the tower's comfort point (weighted r.m.s. [m/s²], spectra)."""
    return model.comfort(road_class, speed)


def plot(path, base, changed, ride_before, ride_after, factor):
    """The vertical acceleration PSD of both rides and ζ over the azimuth, into ``path``."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure (pip install matplotlib)")
        return False
    fig, (psd, sweep) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name, doc in (("as written", ride_before), (f"mount damping x {factor:g}", ride_after)):
        spectrum = doc["spectrum"]
        psd.loglog(spectrum["frequency_hz"], spectrum["vertical_acceleration_psd"], label=name)
    psd.set_xlabel("frequency [Hz]")
    psd.set_ylabel("vertical acceleration PSD [(m/s²)²/Hz]")
    psd.set_title("ride at the comfort point, class C, 2 m/s")
    psd.legend()
    for model, style in ((base, "-"), (changed, "--")):
        grid = model.map(azimuth=(0, 180, 2))
        for j in range(1, len(model.dof) + 1):
            sweep.plot(grid["azimuth_deg"], grid[f"zeta_{j}"], style, color=f"C{j - 1}",
                       label=f"mode {j}" if style == "-" else None)
    sweep.set_xlabel("tower azimuth [deg]")
    sweep.set_ylabel("damping ratio ζ")
    sweep.set_title("analysis II over the azimuth (dashed: changed)")
    sweep.legend(fontsize="small", ncol=2, loc="center right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")
    return True


# %% Run it
def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--factor", type=float, default=4.0,
                        help="the mounts' damping multiplier (default 4)")
    parser.add_argument("--plot", metavar="FILE", help="write the figure here (needs matplotlib)")
    args = parser.parse_args(argv)
    base, changed, mounts = designs(args.factor)
    print(f"{len(mounts)} mount dampers, {base.get(mounts[0]):g} -> "
          f"{changed.get(mounts[0]):g} N s/m")
    print(f"\n{'mode':>4} {'omega before':>13} {'omega after':>12} {'zeta before':>12} "
          f"{'zeta after':>11}   [rad/s]")
    for j, wb, wa, zb, za in mode_table(base, changed):
        print(f"{j:>4} {wb:>13.4f} {wa:>12.4f} {zb:>12.4f} {za:>11.4f}")
    before, after = ride(base), ride(changed)
    print(f"\nride at the {before['point']['body']}'s comfort point, class C, 2 m/s "
          "(ISO 2631-1 weighted r.m.s. [m/s²])")
    for axis in ("vertical", "longitudinal", "lateral", "total"):
        b, a = before["weighted_rms"][axis], after["weighted_rms"][axis]
        print(f"  {axis:<13} {b:8.4f} -> {a:8.4f}  ({100 * (a - b) / b:+.1f} %)")
    print(f"  comfort: {before['comfort']} -> {after['comfort']}")
    if args.plot:
        plot(args.plot, base, changed, before, after, args.factor)
    return 0


if __name__ == "__main__":
    sys.exit(main())
