#!/usr/bin/env python3
"""Independent 40-digit reference for the acceleration and distributed-delay resonators
(docs/theory.md section 14) on the paper's Table I plant.

For each law and frequency: the tuned gain and smallest delay from the closed form at 40 digits,
the acceleration law's neutral chain ln(g/m)/tau and its minimum frequency k/sqrt(2mk - c^2),
and every root of the closed loop in a rectangle: seeds from the local minima of |q| on a
grid (plain Python complex arithmetic), polished by mpmath.findroot at 40 digits, and their
number checked against the argument-principle count by mpmath.quad of q'/q on the rectangle's
boundary. It shares no code with drtk (another language, another root method).

Usage: python3 scripts/reference_laws.py > data/reference/laws.json  (about a minute)
"""
import cmath
import json

import mpmath as mp

mp.mp.dps = 40
M, C, K = mp.mpf("1.861"), mp.mpf("2.495"), mp.mpf("355.6")


def kernel(s, window):
    """K(s): s^2 (acceleration) or s (1 - e^{-sT}) / T (distributed)."""
    if window is None:
        return s * s
    return s * (1 - mp.exp(-s * window)) / window


def tune(wd, window):
    """g > 0 and the smallest tau >= 0 with g K(i wd) e^{-i wd tau} = m (i wd)^2 + c i wd + k."""
    s = mp.mpc(0, wd)
    z = (M * s * s + C * s + K) / kernel(s, window)
    g = abs(z)
    phase = -mp.arg(z)
    if phase < 0:
        phase += 2 * mp.pi
    return g, phase / wd


def q(s, g, tau, window):
    """(m s^2 + c s + k - g K(s) e^{-s tau}) / m."""
    return (M * s * s + C * s + K - g * kernel(s, window) * mp.exp(-s * tau)) / M


def q_float(s, g, tau, window):
    k_s = s * s if window is None else s * (1 - cmath.exp(-s * window)) / window
    return (float(M) * s * s + float(C) * s + float(K) - g * k_s * cmath.exp(-s * tau)) / float(M)


def roots_in(region, g, tau, window, step):
    re0, re1, im0, im1 = region
    gf, tf = float(g), float(tau)
    wf = None if window is None else float(window)
    nx, ny = int((re1 - re0) / step) + 1, int((im1 - im0) / step) + 1
    grid = [[abs(q_float(complex(re0 + i * step, im0 + j * step), gf, tf, wf)) for j in range(ny)]
            for i in range(nx)]
    seeds = []
    for i in range(1, nx - 1):
        for j in range(0, ny - 1):
            v = grid[i][j]
            around = [grid[a][b] for a in (i - 1, i, i + 1) for b in (j - 1, j, j + 1)
                      if 0 <= b < ny and (a, b) != (i, j)]
            if all(v <= w for w in around):
                seeds.append(mp.mpc(re0 + i * step, im0 + j * step))
    found = []
    for z0 in seeds:
        try:
            z = mp.findroot(lambda s: q(s, g, tau, window), z0, tol=mp.mpf(10) ** -35, maxsteps=200)
        except (ValueError, ZeroDivisionError):
            continue
        if not (re0 < z.real < re1 and im0 <= z.imag < im1):
            continue
        if abs(z.imag) < mp.mpf(10) ** -30:
            z = mp.mpc(z.real, 0)
        if all(abs(z - w) > mp.mpf(10) ** -20 for w in found):
            found.append(z)
    found.sort(key=lambda z: (-z.real, z.imag))
    return found


def count(region, g, tau, window):
    """Roots in the rectangle (real ones on im = 0 counted half: the region is symmetric about
    the real axis in the count below, so count the full mirrored box and halve)."""
    re0, re1, _, im1 = region
    corners = [mp.mpc(re0, -im1), mp.mpc(re1, -im1), mp.mpc(re1, im1), mp.mpc(re0, im1)]
    f = lambda s: q(s, g, tau, window)
    total = 0
    for a, b in zip(corners, corners[1:] + corners[:1]):
        total += mp.quad(lambda t: mp.diff(f, a + t * (b - a)) / f(a + t * (b - a)) * (b - a), [0, 0.5, 1])
    return total / (2j * mp.pi)


CASES = [
    ("acceleration", "13.823", None, [-30, 1, 0, 120], 0.25),
    ("acceleration", "16.537", None, [-90, 1, 0, 450], 0.5),
    ("distributed", "13.823", "0.05", [-30, 1, 0, 120], 0.25),
    ("distributed", "16.537", "0.05", [-30, 1, 0, 120], 0.25),
]

out = {
    "what": "the acceleration and distributed-delay resonators on Table I's plant (docs/theory.md section 14), from scripts/reference_laws.py (mpmath at 40 digits, independent of drtk)",
    "plant": {"m": "1.861", "c": "2.495", "k": "355.6"},
    "min_frequency": mp.nstr(K / mp.sqrt(2 * M * K - C * C), 30),
    "cases": [],
}
for law, wd, window, region, step in CASES:
    wdm = mp.mpf(wd)
    win = None if window is None else mp.mpf(window)
    g, tau = tune(wdm, win)
    roots = roots_in(region, g, tau, win, step)
    # roots with im > 0 and real roots; the mirrored count has 2 per complex pair, 1 per real
    n = count(region, g, tau, win)
    expected = sum(2 if z.imag > 0 else 1 for z in roots)
    assert abs(n - expected) < 1e-6, (law, wd, n, expected, roots)
    case = {
        "law": law,
        "wd": wd,
        "window": window,
        "g": mp.nstr(g, 30),
        "tau": mp.nstr(tau, 30),
        "region": region,
        "count_mirrored": int(mp.nint(n.real)),
        "roots": [[mp.nstr(z.real, 30), mp.nstr(z.imag, 30)] for z in roots],
    }
    if window is None:
        case["chain_abscissa"] = mp.nstr(mp.log(g / M) / tau, 30)
    out["cases"].append(case)
print(json.dumps(out, indent=1))
