#!/usr/bin/env python3
"""SymPy derivation of the equations of a platform carrying a tree of payloads.

Reads tests/data/payload_chain.toml (Python's tomllib) and derives, from the energies of
docs/conventions.md ("Payload bodies: a tree of bodies on mounts") written here from scratch,
the mass matrix M = d2T/dq'2, the stiffness K = d2V/dq2, the damping C = d2D/dq'2 and the
gravity load f_g = -dV/dq at q = 0, in exact rational arithmetic (every number of the file is
taken as the double it parses to). Writes tests/reference/payload_reference.json (17 digits),
which tests/cross_crate.rs compares with roverdyn's derived equations.

The displacement rule, applied recursively: a point r = (x, y, z) of body b with base B_b moves
  dx(r) = dx(B_b) - theta_b (y - y_B),  dz(r) = dz(B_b) + phi_b (y - y_B),
  dy(r) = y_b + (x - x_B) theta_b - (z - z_B) phi_b,
dx(B_b), dz(B_b) being those of B_b as a point of b's carrier; the platform's base is S, which
does not move horizontally. Velocities are the time derivatives (all linear in q').

Usage: python3 tests/reference/payload_tree.py   (needs sympy)
"""
import json
import pathlib
import tomllib

import sympy as sp

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "tests/data/payload_chain.toml"
OUT = ROOT / "tests/reference/payload_reference.json"


def num(v):
    return sp.Rational(float(v))


def main():
    model = tomllib.loads(MODEL.read_text())
    body = model["body"]
    g = num(model.get("environment", {}).get("gravity", 9.81))
    payloads = model.get("payload", [])
    names = ["platform"] + [p["name"] for p in payloads]
    q = {n: sp.symbols(f"y_{n} theta_{n} phi_{n}") for n in names}
    v = {n: sp.symbols(f"vy_{n} vtheta_{n} vphi_{n}") for n in names}
    coords = [c for n in names for c in q[n]]
    rates = [c for n in names for c in v[n]]
    base = {"platform": (0, 0, 0)}
    carrier = {}
    for p in payloads:
        base[p["name"]] = tuple(num(p["base"][k]) for k in "xyz")
        carrier[p["name"]] = p.get("on", "platform")

    def moved(n, r, s):
        """Displacement (dx, dy, dz) of point r of body n, coordinates from s (q or v)."""
        y_b, th, ph = s[n]
        xb, yb, zb = base[n]
        x, y, z = r
        if n == "platform":
            hx, hz = 0, 0
        else:
            hx, _, hz = moved(carrier[n], base[n], s)
        return (hx - th * (y - yb), y_b + (x - xb) * th - (z - zb) * ph, hz + ph * (y - yb))

    T = sp.Rational(1, 2) * (num(body["mass"]) * v["platform"][0] ** 2)
    ix, iz = num(body["roll_inertia"]), num(body["pitch_inertia"])
    p_xz = num(body.get("roll_pitch_product", 0.0))
    _, vth, vph = v["platform"]
    # Platform rotation: J_xx = I_x, J_zz = I_z, J_xz = -p, omega = (phi', 0, theta').
    T += sp.Rational(1, 2) * (ix * vph**2 + iz * vth**2 + 2 * (-p_xz) * vph * vth)
    V = num(body["mass"]) * g * q["platform"][0]
    D = 0
    for s in model["suspension"]:
        d = moved("platform", (num(s["x"]), 0, num(s["z"])), q)[1]
        dd = moved("platform", (num(s["x"]), 0, num(s["z"])), v)[1]
        V += sp.Rational(1, 2) * num(s["stiffness"]) * d**2
        D += sp.Rational(1, 2) * num(s["damping"]) * dd**2
    for p in payloads:
        n = p["name"]
        m = num(p["mass"])
        G = tuple(num(p["centre_of_mass"][k]) for k in "xyz")
        J = [[num(x) for x in row] for row in p["inertia"]]
        vg = moved(n, G, v)
        T += sp.Rational(1, 2) * m * sum(c**2 for c in vg)
        _, vth, vph = v[n]
        T += sp.Rational(1, 2) * (J[0][0] * vph**2 + J[2][2] * vth**2 + 2 * J[0][2] * vph * vth)
        V += m * g * moved(n, G, q)[1]
        for mt in p["mount"]:
            r = (num(mt["x"]), base[n][1], num(mt["z"]))
            d = moved(n, r, q)[1] - moved(carrier[n], r, q)[1]
            dd = moved(n, r, v)[1] - moved(carrier[n], r, v)[1]
            V += sp.Rational(1, 2) * num(mt["stiffness"]) * d**2
            D += sp.Rational(1, 2) * num(mt["damping"]) * dd**2
    zero = {c: 0 for c in coords}
    M = sp.hessian(T, rates)
    K = sp.hessian(V, coords)
    C = sp.hessian(D, rates)
    f = [-sp.diff(V, c).subs(zero) for c in coords]
    text = lambda a: "%.17e" % float(sp.N(a, 40))
    out = {
        "model": str(MODEL.relative_to(ROOT)),
        "dof": [str(c) for c in coords],
        "mass": [[text(x) for x in M.row(i)] for i in range(M.rows)],
        "stiffness": [[text(x) for x in K.row(i)] for i in range(K.rows)],
        "damping": [[text(x) for x in C.row(i)] for i in range(C.rows)],
        "gravity_load": [text(x) for x in f],
    }
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)} ({len(coords)} coordinates)")


if __name__ == "__main__":
    main()
