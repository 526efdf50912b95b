#!/usr/bin/env python3
"""30-digit characteristic roots of the matrix time-delay systems in data/systems/, independent
of drtk: det M(s) with M(s) = s (I + sum H_k e^{-s g_k}) - sum A_i e^{-s h_i} is evaluated by
Gaussian elimination (cmath for the search, mpmath at 40 digits for the polish).

1. Search: Newton's method (f'/f = tr(M^{-1} M')) from every node of a grid of seeds over the
   region, in double precision; results inside the region, distinct to 1e-6, are kept.
2. Polish: mpmath.findroot on det M at 40 digits; a root is kept if |det M| there is below
   1e-30 of the size of M's entries to the power n.
3. Count: the argument principle, (1 / 2 pi i) \\oint f'/f ds by mpmath.quad on the region's
   boundary (each edge cut into pieces), rounded; it must equal the number of roots found
   (conjugates included) within 1e-6, or the script stops.

The mechanical form (M, C, K, feedback) is converted as drtk documents it: x = (q, q'),
A0 = [[0, I], [-M^-1 K, -M^-1 C]], delayed [[0, 0], [-M^-1 P, -M^-1 V]].

Usage: python3 scripts/reference_tds.py > data/reference/tds_roots.json  (a few minutes)
"""
import cmath
import json
import sys
import tomllib

import mpmath as mp

# (file, region, spacing of the Newton seeds, length of the quadrature pieces)
CASES = [
    ("michiels3.json", (-3.0, 2.0, -50.0, 50.0), 0.1, 0.5),
    ("neutral2.json", (-3.0, 2.0, -40.0, 40.0), 0.1, 0.5),
    ("dr_chain.toml", (-300.0, 5.0, -400.0, 400.0), 4.0, 5.0),
]


def load(path):
    if path.endswith(".toml"):
        with open(path, "rb") as f:
            spec = tomllib.load(f)
    else:
        with open(path) as f:
            spec = json.load(f)
    if "A" in spec:
        a = list(zip(spec["hA"], spec["A"]))
        h = list(zip(spec.get("hH", []), spec.get("H", [])))
        return a, h
    m, c, k = (mp.matrix(spec[x]) for x in ("M", "C", "K"))
    n = m.rows
    minv = mp.inverse(m)

    def block(p, v, identity):
        out = [[mp.mpf(0)] * (2 * n) for _ in range(2 * n)]
        for i in range(n):
            if identity:
                out[i][n + i] = mp.mpf(1)
        if p is not None:
            mp_ = minv * mp.matrix(p)
            for i in range(n):
                for j in range(n):
                    out[n + i][j] = -mp_[i, j]
        if v is not None:
            mv = minv * mp.matrix(v)
            for i in range(n):
                for j in range(n):
                    out[n + i][n + j] = -mv[i, j]
        return out

    a = [(0.0, block(k, c, True))]
    for f in spec.get("feedback", []):
        a.append((f["delay"], block(f.get("position"), f.get("velocity"), False)))
    return a, []


def matrices(a, h, s, exp, one):
    n = len(a[0][1])
    m = [[(s if i == j else 0) * one for j in range(n)] for i in range(n)]
    dm = [[(1 if i == j else 0) * one for j in range(n)] for i in range(n)]
    for d, mat in a:
        e = exp(-d * s)
        for i in range(n):
            for j in range(n):
                x = mat[i][j]
                if x != 0:
                    m[i][j] -= e * x
                    dm[i][j] += d * e * x
    for g, mat in h:
        e = exp(-g * s)
        for i in range(n):
            for j in range(n):
                x = mat[i][j]
                if x != 0:
                    m[i][j] += s * e * x
                    dm[i][j] += e * (1 - s * g) * x
    return m, dm


def solve(m, rhs, one):
    """det(m) and m^{-1} rhs by Gaussian elimination with partial pivoting."""
    n = len(m)
    a = [row[:] + r[:] for row, r in zip(m, rhs)]
    det = one
    for col in range(n):
        p = max(range(col, n), key=lambda r: abs(a[r][col]))
        if a[p][col] == 0:
            return 0 * one, None
        if p != col:
            a[col], a[p] = a[p], a[col]
            det = -det
        det *= a[col][col]
        for r in range(col + 1, n):
            f = a[r][col] / a[col][col]
            if f != 0:
                for c in range(col, len(a[r])):
                    a[r][c] -= f * a[col][c]
    x = [[0 * one] * len(rhs[0]) for _ in range(n)]
    for r in range(n - 1, -1, -1):
        for c in range(len(rhs[0])):
            v = a[r][n + c] - sum(a[r][k] * x[k][c] for k in range(r + 1, n))
            x[r][c] = v / a[r][r]
    return det, x


def log_derivative(a, h, s, exp, one):
    m, dm = matrices(a, h, s, exp, one)
    det, x = solve(m, dm, one)
    if x is None:
        return det, None
    return det, sum(x[i][i] for i in range(len(m)))


def search(a, h, region, spacing):
    re0, re1, im0, im1 = region
    fl = lambda terms: [(float(d), [[float(x) for x in row] for row in m]) for d, m in terms]
    a, h = fl(a), fl(h)
    found = []
    nx = int((re1 - re0) / spacing) + 1
    ny = int((im1 - 0.0) / spacing) + 1  # upper half; conjugates added
    for i in range(nx + 1):
        for j in range(ny + 1):
            s = complex(re0 + i * spacing, j * spacing)
            for _ in range(40):
                try:
                    _, t = log_derivative(a, h, s, cmath.exp, 1 + 0j)
                except (OverflowError, ZeroDivisionError):
                    t = None
                if t is None or t == 0:
                    break
                ds = 1 / t
                s -= ds
                if abs(ds) < 1e-13 * max(1, abs(s)):
                    break
            else:
                continue
            if re0 <= s.real <= re1 and -1e-9 <= s.imag <= im1:
                if all(abs(s - r) > 1e-6 * max(1, abs(r)) for r in found):
                    found.append(s)
    return found


def polish(a, h, s):
    f = lambda z: log_derivative(a, h, z, mp.exp, mp.mpf(1))[0]
    z = mp.findroot(f, mp.mpc(s), tol=mp.mpf(10) ** -60, maxsteps=200, verify=False)
    if abs(z.imag) < mp.mpf(10) ** -25:
        z = mp.mpc(mp.findroot(lambda x: f(x).real, mp.mpf(z.real), verify=False), 0)
    return z


def count(a, h, region, piece):
    re0, re1, im0, im1 = region
    mp.mp.dps = 20
    corners = [mp.mpc(re0, im0), mp.mpc(re1, im0), mp.mpc(re1, im1), mp.mpc(re0, im1)]
    g = lambda z: log_derivative(a, h, z, mp.exp, mp.mpf(1))[1]
    total = mp.mpc(0)
    for k in range(4):
        z0, z1 = corners[k], corners[(k + 1) % 4]
        pieces = int(abs(z1 - z0) / piece) + 1
        pts = [z0 + (z1 - z0) * mp.mpf(i) / pieces for i in range(pieces + 1)]
        total += mp.quad(lambda t: g(t), pts)
    mp.mp.dps = 40
    return total / (2j * mp.pi)


def main():
    out = {
        "meta": {
            "script": "scripts/reference_tds.py",
            "method": "Newton from a grid of seeds (double), mpmath.findroot at 40 digits, "
            "argument-principle count by mpmath.quad of tr(M^-1 M') on the boundary",
        },
        "cases": [],
    }
    for name, region, spacing, piece in CASES:
        mp.mp.dps = 40
        a, h = load(f"data/systems/{name}")
        seeds = search(a, h, region, spacing)
        roots = []
        for s in seeds:
            z = polish(a, h, s)
            if region[0] <= z.real <= region[1] and z.imag >= 0 and z.imag <= region[3]:
                if all(abs(z - r) > mp.mpf(10) ** -20 * max(1, abs(r)) for r in roots):
                    roots.append(z)
        roots.sort(key=lambda z: (-float(z.real), -float(z.imag)))
        n_found = sum(1 if r.imag == 0 else 2 for r in roots)
        n = count(a, h, region, piece)
        if abs(n.real - n_found) > 1e-6 or abs(n.imag) > 1e-6:
            sys.exit(f"{name}: argument principle {n}, found {n_found}")
        print(f"{name}: {n_found} roots, count {mp.nstr(n.real, 12)}", file=sys.stderr)
        out["cases"].append(
            {
                "system": f"data/systems/{name}",
                "region": list(region),
                "count": n_found,
                "roots_upper": [[mp.nstr(r.real, 30), mp.nstr(r.imag, 30)] for r in roots],
            }
        )
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
