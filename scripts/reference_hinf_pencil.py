#!/usr/bin/env python3
"""H-infinity norms of the input-output systems with E or H in data/systems/io_*.json, at 40
digits, from G(i w) = C (i w (E + H(i w)) - A(i w))^{-1} B evaluated on the matrices themselves
(mpmath's LU, not drtk's): a scan of |G(i w)| on [0, 60] (numpy, step 1e-3) for the local
maxima, each refined by Newton on d|G|^2/dw at 40 digits; w = 0 is always a critical point
(|G(i w)| is even). For io_descriptor_limit.json the supremum is not attained: G(i w)
approaches the algebraic part's G_a(i w) = 1 / (1 - 0.9 e^{-i w}), whose supremum is 10
(at e^{-i w} = 1); the script checks that the scan stays below it (to w = 2000).

Usage: out/dev-venv/bin/python scripts/reference_hinf_pencil.py > data/reference/hinf_pencil.json
(needs numpy and mpmath)
"""
import json

import mpmath as mp
import numpy as np

mp.mp.dps = 40
FILES = ["io_neutral", "io_descriptor_proper", "io_descriptor_peak", "io_descriptor_limit"]


def parts(spec):
    n = len(spec["A"][0])
    E = spec.get("E", np.eye(n).tolist())
    terms_h = list(zip(spec.get("H", []), spec.get("hH", [])))
    terms_a = list(zip(spec["A"], spec.get("hA", [0] * len(spec["A"]))))
    return n, E, terms_h, terms_a, spec["B"][0], spec["C"][0]


def gain_np(spec, w):
    n, E, th, ta, B, C = parts(spec)
    s = 1j * w
    M = s * np.array(E, float)
    for H, g in th:
        M = M + s * np.array(H, float) * np.exp(-s * g)
    for A, h in ta:
        M = M - np.array(A, float) * np.exp(-s * h)
    return abs((np.array(C, float) @ np.linalg.solve(M, np.array(B, float)))[0, 0])


def gain_mp(spec, w):
    n, E, th, ta, B, C = parts(spec)
    s = mp.mpc(0, w)
    M = s * mp.matrix(E)
    for H, g in th:
        M += s * mp.matrix(H) * mp.exp(-s * mp.mpf(g))
    for A, h in ta:
        M -= mp.matrix(A) * mp.exp(-s * mp.mpf(h))
    x = mp.lu_solve(M, mp.matrix(B))
    return abs((mp.matrix(C) * x)[0, 0])


out = {"what": "H-infinity norms of data/systems/io_*.json at 40 digits (scripts/reference_hinf_pencil.py)"}
for name in FILES:
    spec = json.load(open(f"data/systems/{name}.json"))
    ws = np.arange(0.0, 60.0, 1e-3)
    g = np.array([gain_np(spec, w) for w in ws])
    best = (gain_mp(spec, 0), mp.mpf(0))
    peaks = [i for i in range(1, len(g) - 1) if g[i] >= g[i - 1] and g[i] >= g[i + 1]]
    for i in peaks:
        f = lambda v: mp.diff(lambda u: gain_mp(spec, u) ** 2, v)
        try:
            w = mp.findroot(f, mp.mpf(ws[i]))
        except (ValueError, ZeroDivisionError):
            continue
        v = gain_mp(spec, w)
        if v > best[0]:
            best = (v, abs(w))
    entry = {"norm": mp.nstr(best[0], 40), "frequency": mp.nstr(best[1], 40)}
    if name == "io_descriptor_limit":
        far = max(gain_np(spec, w) for w in np.arange(0.0, 2000.0, 1e-2))
        assert far < 10 and best[0] < 10, (far, best)
        entry = {"norm": "10", "frequency": None, "scan_max_below": float(max(far, best[0]))}
    out[name] = entry
print(json.dumps(out, indent=1))
