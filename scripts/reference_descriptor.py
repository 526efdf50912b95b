#!/usr/bin/env python3
"""The descriptor loop of data/systems/descriptor_loop.json at 40 digits: a plant
x' = -x/2 + u(t - 1) with the controller u = -x + u(t - 1)/2 written as the algebraic row
0 = -x - u + u(t - 1)/2, i.e. E x' = A0 x + A1 x(t - 1) with E = diag(1, 0).

Its roots are the zeros of det(s E - A0 - A1 e^{-s}), evaluated here from the matrices
themselves (not from drtk's expansion): Newton from drtk's estimates, to 40 digits.

Usage: python3 scripts/reference_descriptor.py > data/reference/descriptor.json
"""
import json
import mpmath as mp

mp.mp.dps = 40
spec = json.load(open("data/systems/descriptor_loop.json"))
E = mp.matrix(spec["E"])
A0, A1 = (mp.matrix(a) for a in spec["A"])
h = mp.mpf(spec["hA"][1])


def det(s):
    return mp.det(s * E - A0 - A1 * mp.exp(-s * h))


roots = [mp.findroot(det, mp.mpc(*g)) for g in [(-0.1848, 1.2055), (-0.6429, 6.5765)]]
print(json.dumps({
    "what": "data/systems/descriptor_loop.json, 40 digits (scripts/reference_descriptor.py)",
    "spectral_abscissa": mp.nstr(roots[0].real, 40),
    "roots": [[mp.nstr(r.real, 40), mp.nstr(r.imag, 40)] for r in roots],
    "chains": mp.nstr(mp.log(mp.mpf(1) / 2), 40),
}, indent=2))
