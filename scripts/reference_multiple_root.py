#!/usr/bin/env python3
"""A quasipolynomial with a root of multiplicity 6 (the maximal one, 2n for degree n = 3 with one
delay), in the spirit of Mazanti, Boussaada and Niculescu (2021), "Multiplicity-induced-dominancy
for delay-differential equations of retarded type".

q(s) = s^3 + a2 s^2 + a1 s + a0 + (b2 s^2 + b1 s + b0) e^{-tau s} with q^(k)(s0) = 0 for
k = 0..5 is a linear system for (a0, a1, a2, b0, b1, b2); it is solved here at 50 digits with
mpmath, and the multiplicity is checked (q^(6)(s0) != 0).

Usage: python3 scripts/reference_multiple_root.py > data/reference/multiple_root.json
"""
import json
import mpmath as mp

mp.mp.dps = 50
tau = mp.mpf(1)
s0 = mp.mpf(-3)


def q_derivs(coefs, s, kmax):
    a0, a1, a2, b0, b1, b2 = coefs
    P = [a0, a1, a2, 1]
    Q = [b0, b1, b2]
    out = []
    for k in range(kmax + 1):
        dP = mp.diff(lambda x: sum(c * x**i for i, c in enumerate(P)), s, k)
        dE = mp.diff(lambda x: sum(c * x**i for i, c in enumerate(Q)) * mp.exp(-tau * x), s, k)
        out.append(dP + dE)
    return out


# q^(k)(s0) is affine in the unknowns: build the matrix column by column
def residual(coefs):
    return q_derivs(coefs, s0, 5)


zero = [mp.mpf(0)] * 6
base = residual(zero)
cols = []
for j in range(6):
    e = [mp.mpf(0)] * 6
    e[j] = mp.mpf(1)
    r = residual(e)
    cols.append([r[i] - base[i] for i in range(6)])
A = mp.matrix(6, 6)
for i in range(6):
    for j in range(6):
        A[i, j] = cols[j][i]
x = mp.lu_solve(A, mp.matrix([-b for b in base]))
coefs = [mp.chop(x[i], tol=mp.mpf(10) ** -40) for i in range(6)]
d = q_derivs(coefs, s0, 6)
assert all(abs(v) < mp.mpf(10) ** -35 for v in d[:6]), d
assert abs(d[6]) > mp.mpf(10) ** -3
a0, a1, a2, b0, b1, b2 = coefs
print(json.dumps({
    "what": "q(s) = s^3 + a2 s^2 + a1 s + a0 + (b2 s^2 + b1 s + b0) e^{-s} with a root of multiplicity 6 at s0 = -3, from scripts/reference_multiple_root.py (mpmath, 50 digits)",
    "delays": ["0", "1"],
    "coefs_ascending": [[mp.nstr(a0, 30), mp.nstr(a1, 30), mp.nstr(a2, 30), "1"], [mp.nstr(b0, 30), mp.nstr(b1, 30), mp.nstr(b2, 30)]],
    "root": ["-3", "0"],
    "multiplicity": 6,
    "q6_at_root": mp.nstr(d[6], 20),
}, indent=1))
