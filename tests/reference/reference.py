#!/usr/bin/env python3
"""Independent reference values for roverdyn's modal analysis, at 40 significant digits.

Reads every model file in examples/paper.toml and tests/data/*.toml (Python's tomllib),
builds M, C, K by the hand formulas of docs/conventions.md (g_i = [1, x_i, -z_i]) with mpmath,
solves K q = -[m g, 0, 0], the symmetric pencil (K, M) by mpmath.eigsy after Cholesky
reduction, and the damped problem by mpmath.eig of the state matrix, and writes
tests/reference/modal_reference.json (values as decimal strings, rounded to 17 digits).

Usage: python3 tests/reference/reference.py   (needs only mpmath: pip install mpmath)
"""
import json
import pathlib
import tomllib

from mpmath import mp, matrix, mpf, eigsy, eig, cholesky, inverse, sqrt, fabs

mp.dps = 40
ROOT = pathlib.Path(__file__).resolve().parents[2]


def num(v):
    # TOML floats come as Python floats; go through repr so 0.1 means the double 0.1,
    # exactly what roverdyn reads.
    return mpf(repr(float(v)))


def analyse(path):
    model = tomllib.loads(path.read_text())
    body = model["body"]
    m, ix, iz = num(body["mass"]), num(body["roll_inertia"]), num(body["pitch_inertia"])
    p = num(body.get("roll_pitch_product", 0.0))
    g = num(model.get("environment", {}).get("gravity", 9.81))
    M = matrix([[m, 0, 0], [0, iz, -p], [0, -p, ix]])
    K = matrix(3, 3)
    C = matrix(3, 3)
    for s in model["suspension"]:
        gv = [mpf(1), num(s["x"]), -num(s["z"])]
        for a in range(3):
            for b in range(3):
                K[a, b] += num(s["stiffness"]) * gv[a] * gv[b]
                C[a, b] += num(s["damping"]) * gv[a] * gv[b]
    q_st = inverse(K) * matrix([-m * g, 0, 0])

    L = cholesky(M)
    Li = inverse(L)
    E, Q = eigsy(Li * K * Li.T)
    order = sorted(range(3), key=lambda j: E[j])
    undamped = []
    for j in order:
        v = Li.T * Q[:, j]
        big = max(range(3), key=lambda i: fabs(v[i]))
        if fabs(v[0]) > mpf("1e-9") * fabs(v[big]):
            v, norm = v / v[0], "bounce"
        else:
            v, norm = v / v[big], "max"
        undamped.append({"omega": str(sqrt(E[j])), "shape": [str(x) for x in v],
                         "normalization": norm})

    A = matrix(6, 6)
    Minv = inverse(M)
    MK, MC = Minv * K, Minv * C
    for i in range(3):
        A[i, 3 + i] = 1
        for j in range(3):
            A[3 + i, j] = -MK[i, j]
            A[3 + i, 3 + j] = -MC[i, j]
    lam = eig(A, left=False, right=False)
    lam = sorted(lam, key=lambda s: (float(abs(s)), float(s.imag)))
    damped = [{"re": str(s.real), "im": str(s.imag)} for s in lam]
    return {"static_equilibrium": [str(x) for x in q_st], "undamped": undamped,
            "eigenvalues": damped}


def main():
    files = [ROOT / "examples/paper.toml"] + sorted((ROOT / "tests/data").glob("*.toml"))
    out = {}
    # The hand formulas here are the 3-DOF platform's: models with a tower, payloads or wheels
    # have their own references (tests/multibody.rs, tests/reference/payload_tree.py).
    files = [f for f in files if not any(k in tomllib.loads(f.read_text()) for k in ("tower", "payload"))
             and "unsprung_mass" not in f.read_text()]
    for f in files:
        name = str(f.relative_to(ROOT))
        out[name] = analyse(f)

    def shorten(o):
        if isinstance(o, dict):
            return {k: shorten(v) for k, v in o.items()}
        if isinstance(o, list):
            return [shorten(v) for v in o]
        if isinstance(o, str) and o not in ("bounce", "max"):
            return mp.nstr(mpf(o), 17, min_fixed=-3, max_fixed=3)
        return o
    target = ROOT / "tests/reference/modal_reference.json"
    target.write_text(json.dumps(shorten(out), indent=1) + "\n")
    print(f"wrote {target.relative_to(ROOT)} for {len(files)} models")


if __name__ == "__main__":
    main()
