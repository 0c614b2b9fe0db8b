#!/usr/bin/env python3
"""Reference modes of the paper's platform with one inertial parameter far from its value.

The frequencies of such a model lie decades apart (a light body or a small inertia on stiff
supports), where a double-precision eigensolver's absolute error, about eps * lambda_max, can
cost the small modes their digits. This script solves the same problems in 50-digit
arithmetic (mpmath) so that the tests in crates/modal/tests/graded.rs can hold the analyses
to 1e-12. The model is examples/paper.toml: M = diag(m, I_pitch, I_roll) in (y, theta, phi),
K = sum k_i g_i g_i^T and C = sum c_i g_i g_i^T with g_i = (1, x_i, z_i) (a coordinate's
sign does not change the eigenvalues).

Usage: python3 scripts/graded_modes.py   (needs mpmath: pip install mpmath)
Prints, per case (one parameter, then PAIRED, HEAVY and STIFF: several at once; as the nearest doubles, shortest digits), omega_1..3 [rad/s] of analysis I and zeta_1..3 as roverdyn's sweep reports
them (a complex pair: -Re s / |s|; two real roots a <= b paired: (a + b) / (2 sqrt(a b))).
"""
import mpmath as mp

mp.mp.dps = 50
SUSPENSIONS = [(0.75, 0.5, 40000), (0.75, -0.3, 40000), (-0.10, 0.5, 50000),
               (-0.10, -0.3, 50000), (-0.75, 0.5, 50000), (-0.75, -0.3, 50000)]
DAMPING = 80
CASES = [("body.mass", 6.4e-7), ("body.roll_inertia", 1e-8),
         ("body.roll_inertia", 3.5e-8), ("body.pitch_inertia", 1e-9), ("body.mass", 1e9)]
# Two parameters at once: a light body under a huge roll inertia, frequencies five decades
# apart and the roll mode's damping ratio 1.8e-5 (the Schur route once lost 4e-9 of it).
PAIRED = [(("body.mass", 2e-2), ("body.roll_inertia", 1e8))]
# Overdamped far beyond the paper (every damping 1e9 N s/m; with suspension 2's stiffness
# 4 N/m too): six real roots from 4e-5 (or 2e-9) to 5e7 1/s (the Schur route once lost 5e-8 of
# zeta_1, or refused the model).
HEAVY = [(("suspension.*.damping", 1e9),),
         (("suspension.*.damping", 1e9), ("suspension.2.stiffness", 4.0))]
# Every damping 1e7 N s/m under a stiff suspension 2 (2e9, 4e9 N/m): real roots from 4.5e-3
# to 4.6e5 1/s; the sweep's 3-DOF fast route (Newton) once lost 1.8e-9 of zeta_1 there.
STIFF = [(("suspension.*.damping", 1e7), ("suspension.2.stiffness", 2e9)),
         (("suspension.*.damping", 1e7), ("suspension.2.stiffness", 4e9))]


def matrices(mass=144.0, roll=35.0, pitch=110.0, damping=DAMPING, stiffness2=None):
    """M, C, K; `damping` of every suspension, `stiffness2` that of suspension 2 if given."""
    m = mp.diag([mp.mpf(mass), mp.mpf(pitch), mp.mpf(roll)])
    k, c = mp.zeros(3), mp.zeros(3)
    for i, (x, z, stiffness) in enumerate(SUSPENSIONS):
        if i == 1 and stiffness2 is not None:
            stiffness = stiffness2
        g = mp.matrix([1, mp.mpf(x), mp.mpf(z)])
        k += mp.mpf(stiffness) * g * g.T
        c += mp.mpf(damping) * g * g.T
    return m, c, k


def modes(m, c, k):
    minv = mp.inverse(m)
    omega = sorted(mp.sqrt(mp.re(e)) for e in mp.eig(minv * k, left=False, right=False))
    a = mp.zeros(6)
    for i in range(3):
        a[i, 3 + i] = 1
    a[3:6, 0:3] = -minv * k
    a[3:6, 3:6] = -minv * c
    s = mp.eig(a, left=False, right=False)
    pairs, real = [], []
    for v in s:
        if abs(mp.im(v)) > mp.mpf(10) ** -30 * abs(v):
            if mp.im(v) > 0:
                pairs.append((abs(v), -mp.re(v) / abs(v)))
        else:
            real.append(abs(mp.re(v)))
    real.sort()
    for a_, b_ in zip(real[0::2], real[1::2]):
        w = mp.sqrt(a_ * b_)
        pairs.append((w, (a_ + b_) / (2 * w)))
    pairs.sort()
    return omega, [z for _, z in pairs]


if __name__ == "__main__":
    keys = {"body.mass": "mass", "body.roll_inertia": "roll", "body.pitch_inertia": "pitch",
            "suspension.*.damping": "damping", "suspension.2.stiffness": "stiffness2"}
    for key, value in CASES:
        omega, zeta = modes(*matrices(**{keys[key]: value}))
        print(f'("{key}", {value!r}, [{", ".join(repr(float(w)) for w in omega)}], '
              f'[{", ".join(repr(float(z)) for z in zeta)}]),')
    for pairs in PAIRED + HEAVY + STIFF:
        omega, zeta = modes(*matrices(**{keys[key]: value for key, value in pairs}))
        named = ", ".join(f'("{key}", {value!r})' for key, value in pairs)
        print(f'([{named}], [{", ".join(repr(float(w)) for w in omega)}], '
              f'[{", ".join(repr(float(z)) for z in zeta)}]),')
