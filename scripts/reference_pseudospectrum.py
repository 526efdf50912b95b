#!/usr/bin/env python3
"""The epsilon-pseudospectral abscissa of x' = -x(t - 1) with unit weights on A0 = 0 and
A1 = -1 (the weighted pseudospectrum of Michiels, Green and Wagenknecht), at 40 digits.

The pseudospectrum is |s + e^{-s}| <= eps (1 + e^{-Re s}) (for a scalar, sigma_min is the
modulus). Its rightmost point (x, w) solves F = 0 and dF/dw = 0 with
F(x, w) = |s + e^{-s}|^2 - eps^2 (1 + e^{-x})^2, s = x + i w: the tangency of a vertical line.
Newton from a scan of the level curve.

Usage: python3 scripts/reference_pseudospectrum.py (prints eps, abscissa, frequency)
"""
import mpmath as mp

mp.mp.dps = 40


def F(x, w, eps):
    s = mp.mpc(x, w)
    return abs(s + mp.exp(-s)) ** 2 - eps ** 2 * (1 + mp.exp(-x)) ** 2


def dFdw(x, w, eps):
    return mp.diff(lambda v: F(x, v, eps), w)


for eps, guess in [("0.01", (-0.3024, 1.3372)), ("0.1", (-0.16, 1.3)), ("0.2", (-0.03, 1.2))]:
    e = mp.mpf(eps)
    x, w = mp.findroot(lambda x, w: [F(x, w, e), dFdw(x, w, e)], guess)
    print(eps, mp.nstr(x, 30), mp.nstr(w, 30))
