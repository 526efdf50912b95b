#!/usr/bin/env python3
"""Independent 40-digit references for stability charts and delay margins
(docs/theory.md section 15).

Each case is solved from its own closed form or elimination, in mpmath at 40 digits, sharing no
code and no method with drtk (which finds crossings on grids and follows them by continuation):

- scalar: x' = a x + b x(t - tau), q = s - a - b e^{-tau s}: w = sqrt(b^2 - a^2) and
  tau_k = (acos(a/b) ... ) + 2 pi k / w, the margin acos(-a/b) / sqrt(b^2 - a^2);
- neutral: q = s + a + (b + c s) e^{-tau s}: |i w + a| = |b + i c w| gives w, the phase tau;
- two_delay: q = s + p + a1 e^{-tau1 s} + a2 e^{-tau2 s}: Gu, Niculescu and Chen's triangle
  at each w of the crossing set, every (tau1, tau2) in the box;
- matrix: x' = A0 x + A1 x(t - tau) (data/systems/michiels3.json): the zeros of
  det(i w I - A0 - A1 e^{-i theta}) in (w, theta) from a scan, polished by findroot, then
  tau = (theta + 2 pi k) / w;
- dr_h_g1 and dr_h_kd: the paper's plant under the DR law, m s^2 + (c + kd) s + k +
  (g1 + g2 s) e^{-h s}: at fixed h the frequencies where the g2-equation holds (g1 follows);
  at fixed kd the frequencies from the quartic |P(i w)| = |g1 + i g2 w| (h follows).

Directions are the sign of Re ds/dt, ds/dt = -q_t / q_s by mpmath differentiation.

Usage: python3 scripts/reference_charts.py > data/reference/charts.json  (a few seconds)
"""
import json

import mpmath as mp

mp.mp.dps = 40
TAU = 2 * mp.pi


def s40(x):
    return mp.nstr(x, 40, strip_zeros=False)


def direction(q, s, t):
    """The sign of Re ds/dt at the root s of q(s, t)."""
    qs = mp.diff(lambda z: q(z, t), s)
    qt = mp.diff(lambda u: q(s, u), t)
    return int(mp.sign(mp.re(-qt / qs)))


def delays_of(phase, w, up_to):
    """tau = (phase + 2 pi k) / w in [0, up_to], phase taken in [0, 2 pi)."""
    phase = phase % TAU
    out, k = [], 0
    while (phase + TAU * k) / w <= up_to:
        out.append((phase + TAU * k) / w)
        k += 1
    return out


def scalar(a, b, up_to):
    a, b = mp.mpf(a), mp.mpf(b)
    w = mp.sqrt(b * b - a * a)
    # i w - a - b e^{-i w tau} = 0: e^{-i w tau} = (i w - a) / b
    phase = -mp.arg((mp.mpc(0, w) - a) / b)
    q = lambda s, t: s - a - b * mp.exp(-t * s)
    crossings = [
        {"delay": s40(t), "w": s40(w), "direction": direction(q, mp.mpc(0, w), t)}
        for t in delays_of(phase, w, up_to)
    ]
    return {
        "a": float(a), "b": float(b), "up_to": up_to,
        "margin": s40(mp.acos(-a / b) / w),
        "crossings": crossings,
    }


def neutral(a, b, c, up_to):
    a, b, c = mp.mpf(a), mp.mpf(b), mp.mpf(c)
    w = mp.sqrt((b * b - a * a) / (1 - c * c))
    s = mp.mpc(0, w)
    phase = -mp.arg(-(s + a) / (b + c * s))
    q = lambda z, t: z + a + (b + c * z) * mp.exp(-t * z)
    crossings = [
        {"delay": s40(t), "w": s40(w), "direction": direction(q, s, t)}
        for t in delays_of(phase, w, up_to)
    ]
    return {"a": float(a), "b": float(b), "c": float(c), "up_to": up_to, "crossings": crossings}


def two_delay(p, a1, a2, box, frequencies):
    p, a1, a2 = mp.mpf(p), mp.mpf(a1), mp.mpf(a2)
    points = []
    for w in frequencies:
        w = mp.mpf(w)
        s = mp.mpc(0, w)
        x, y = a1 / (s + p), a2 / (s + p)  # 1 + x e^{-i w t1} + y e^{-i w t2} = 0
        rx, ry = abs(x), abs(y)
        if not (abs(rx - ry) <= 1 <= rx + ry):
            continue
        # the triangle 1, rx, ry: the angles of x e^{-i w t1} and y e^{-i w t2}
        g1 = mp.acos((1 + rx * rx - ry * ry) / (2 * rx))
        g2 = mp.acos((1 + ry * ry - rx * rx) / (2 * ry))
        for sign in (1, -1):
            th1 = mp.pi - sign * g1  # arg of x e^{-i w t1}
            th2 = mp.pi + sign * g2
            resid = 1 + rx * mp.expj(th1) + ry * mp.expj(th2)
            assert abs(resid) < mp.mpf(10) ** -35, resid
            for t1 in delays_of(mp.arg(x) - th1, w, box):
                for t2 in delays_of(mp.arg(y) - th2, w, box):
                    q = s + p + a1 * mp.exp(-t1 * s) + a2 * mp.exp(-t2 * s)
                    assert abs(q) < mp.mpf(10) ** -30
                    points.append({"w": s40(w), "tau1": s40(t1), "tau2": s40(t2)})
    return {"p": float(p), "a1": float(a1), "a2": float(a2), "box": box, "points": points}


def matrix(path, up_to):
    sysm = json.load(open(path))
    a0 = mp.matrix(sysm["A"][0])
    a1 = mp.matrix(sysm["A"][1])
    n = a0.rows
    eye = mp.eye(n)
    det = lambda w, th: mp.det(mp.mpc(0, w) * eye - a0 - a1 * mp.expj(-th))
    # a bound on |w| for a root on the axis: |w| <= ||A0|| + ||A1|| (infinity norms)
    bound = float(mp.mnorm(a0, "inf") + mp.mnorm(a1, "inf"))
    # scan (w, theta) in plain floats, seeds where both parts change sign in a cell
    import cmath
    f0 = [[complex(x) for x in row] for row in sysm["A"][0]]
    f1 = [[complex(x) for x in row] for row in sysm["A"][1]]

    def fdet(w, th):
        z = cmath.exp(-1j * th)
        m = [[(1j * w if i == j else 0) - f0[i][j] - f1[i][j] * z for j in range(n)] for i in range(n)]
        return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))

    nw, nt = 1200, 1200
    ws = [bound * (i + 1) / nw for i in range(nw)]
    ths = [float(TAU) * j / nt for j in range(nt + 1)]
    grid = [[fdet(w, th) for th in ths] for w in ws]
    seeds = []
    for i in range(nw - 1):
        for j in range(nt):
            c = [grid[i][j], grid[i + 1][j], grid[i][j + 1], grid[i + 1][j + 1]]
            if min(v.real for v in c) <= 0 <= max(v.real for v in c) and \
                    min(v.imag for v in c) <= 0 <= max(v.imag for v in c):
                seeds.append((0.5 * (ws[i] + ws[i + 1]), 0.5 * (ths[j] + ths[j + 1])))
    found = []
    for w0, t0 in seeds:
        try:
            w, th = mp.findroot(
                [lambda w, th: mp.re(det(w, th)), lambda w, th: mp.im(det(w, th))],
                (mp.mpf(w0), mp.mpf(t0)))
        except (ZeroDivisionError, ValueError):
            continue
        th = th % TAU
        if w > 0 and abs(det(w, th)) < mp.mpf(10) ** -30 and all(
                abs(w - u) > 1e-20 or abs(th - v) > 1e-20 for u, v in found):
            found.append((w, th))
    crossings = []
    for w, th in found:
        for t in delays_of(th, w, up_to):
            q = lambda s, tt: mp.det(s * eye - a0 - a1 * mp.exp(-tt * s))
            crossings.append({"delay": s40(t), "w": s40(w),
                              "direction": direction(q, mp.mpc(0, w), t)})
    crossings.sort(key=lambda c: mp.mpf(c["delay"]))
    return {"file": path, "delay": "tau[1]", "up_to": up_to, "crossings": crossings}


M, C, K = mp.mpf("1.861"), mp.mpf("2.495"), mp.mpf("355.6")


def dr_h_g1(g2, kd, hs, w_max):
    """At each h: the w in (0, w_max] with Im(-P e^{i w h}) = g2 w, and g1 = Re(-P e^{i w h})."""
    g2, kd = mp.mpf(g2), mp.mpf(kd)
    out = []
    for h in hs:
        h = mp.mpf(h)
        P = lambda w: K - M * w * w + mp.mpc(0, 1) * (C + kd) * w
        F = lambda w: mp.im(-P(w) * mp.expj(w * h)) - g2 * w
        n = 20000
        prev = None
        for i in range(1, n + 1):
            w = mp.mpf(w_max) * i / n
            v = F(w)
            if prev is not None and prev[1] * v < 0:
                r = mp.findroot(F, (prev[0], w), solver="anderson")
                g1 = mp.re(-P(r) * mp.expj(r * h))
                out.append({"h": s40(h), "w": s40(r), "g1": s40(g1)})
            prev = (w, v)
    return {"g2": float(g2), "kd": float(kd), "points": out}


def dr_h_kd(g1, g2, kds, up_to):
    """At each kd: the w with |P(i w)| = |g1 + i g2 w| (a quadratic in w^2), every h <= up_to."""
    g1, g2 = mp.mpf(g1), mp.mpf(g2)
    out = []
    for kd in kds:
        kd = mp.mpf(kd)
        # (K - M w^2)^2 + (C + kd)^2 w^2 = g1^2 + g2^2 w^2: M^2 u^2 + (..) u + K^2 - g1^2 = 0
        qa = M * M
        qb = (C + kd) ** 2 - 2 * K * M - g2 * g2
        qc = K * K - g1 * g1
        disc = qb * qb - 4 * qa * qc
        if disc < 0:
            continue
        for u in ((-qb + mp.sqrt(disc)) / (2 * qa), (-qb - mp.sqrt(disc)) / (2 * qa)):
            if u <= 0:
                continue
            w = mp.sqrt(u)
            s = mp.mpc(0, w)
            P = K - M * w * w + s * (C + kd)
            B = g1 + g2 * s
            phase = -mp.arg(-P / B)
            q = lambda z, t: M * z * z + (C + kd) * z + K + (g1 + g2 * z) * mp.exp(-t * z)
            for h in delays_of(phase, w, up_to):
                out.append({"kd": s40(kd), "w": s40(w), "h": s40(h),
                            "direction": direction(q, s, h)})
    return {"g1": float(g1), "g2": float(g2), "up_to": up_to, "points": out}


print(json.dumps({
    "what": "40-digit references for drtk chart and drtk margin (scripts/reference_charts.py)",
    "scalar": [scalar(-1, -2, 20.0), scalar(0.5, -2, 20.0)],
    "neutral": neutral(1, 2, 0.5, 20.0),
    "two_delay": two_delay(0.5, 1.0, 0.8, 6.0,
                           ["0.6", "0.8", "1.0", "1.2", "1.3", "1.4", "1.5", "1.6", "1.7"]),
    "matrix": matrix("data/systems/michiels3.json", 10.0),
    "dr_h_g1": dr_h_g1("-25.37", "0", ["0.012", "0.05", "0.1", "0.2"], 60),
    "dr_h_kd": dr_h_kd("58.70", "-25.37", ["0", "2", "5", "20"], 0.5),
}, indent=1))
