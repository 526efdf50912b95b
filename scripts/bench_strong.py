#!/usr/bin/env python3
"""drtk's strong stability (the Python package's `drtk.stability`) against tdcpy 0.0.1's
`spectral_abscissa_diff` (C_D) and `strong_spectral_abscissa`, side by side in one process: the
values each gives and the median wall time of each call, as a Markdown table. tdcpy has no
H-infinity norm or distance to instability, so these are the functions of issue 30 it shares.

Cases: TDS-CONTROL's example 2.6 (scalar neutral, x' - 3/4 x'(t-1) + 1/2 x'(t-2) = x/4 - x(t-1)/3;
C_D = 0.16160045806, stable only for exact delays) and data/systems/neutral2.json (a 2-state
neutral system, strongly stable). Needs drtk's package and tdcpy in the same environment
(scripts/bench-peers.sh builds one).

Usage: python scripts/bench_strong.py [--repeat N]
"""
import argparse
import json
import pathlib
import statistics
import time

import numpy as np

import drtk
import tdcpy

ROOT = pathlib.Path(__file__).resolve().parents[1]


def timed(f, repeat):
    out, times = None, []
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return out, statistics.median(times)


def cases():
    # example 2.6 in tdcpy's layout: x' = sum A x(t - hA) - sum H x'(t - hH)
    ex26 = dict(
        A=[np.array([[0.25]]), np.array([[-1.0 / 3.0]])],
        hA=[0.0, 1.0],
        H=[np.array([[-0.75]]), np.array([[0.5]])],
        hH=[1.0, 2.0],
    )
    sys2 = json.loads((ROOT / "data/systems/neutral2.json").read_text())
    neutral2 = dict(
        A=[np.array(a, dtype=float) for a in sys2["A"]],
        hA=[float(h) for h in sys2["hA"]],
        H=[np.array(h, dtype=float) for h in sys2["H"]],
        hH=[float(h) for h in sys2["hH"]],
    )
    # drtk takes the scalar example as a quasipolynomial (its exact strip and chains) and as
    # a 1 x 1 matrix system (rooted as its quasipolynomial: the exact strip)
    ex26_qp = dict(coefs=[[-0.25, 1.0], [1.0 / 3.0, -0.75], [0.0, 0.5]], delays=[0.0, 1.0, 2.0])
    return [
        ("example 2.6, quasipolynomial", ex26, lambda: drtk.stability(**ex26_qp)),
        ("example 2.6, 1 x 1 matrices", ex26, lambda: drtk.stability(**ex26)),
        ("neutral2.json (2 states)", neutral2, lambda: drtk.stability(**neutral2)),
    ]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    print("| case | drtk C_D | tdcpy C_D | drtk strong abscissa | tdcpy strong abscissa | drtk verdict | drtk s | tdcpy s (C_D + strong) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, c, call in cases():
        ours, t_ours = timed(call, args.repeat)
        tds = tdcpy.NDDE(A=c["A"], hA=c["hA"], H=c["H"], hH=c["hH"])

        def peer():
            return tdcpy.cd(tds), tdcpy.strong_spectral_abscissa(tds)

        (cd, strong), t_peer = timed(peer, args.repeat)
        theirs_cd = float(cd[0])  # (C_D, the maximising phases)
        sa = ours["spectral_abscissa"]
        ours_strong = f"{max(sa, ours['strong_abscissa']):.11f}" if sa is not None else "-"
        print(
            f"| {name} | {ours['strong_abscissa']:.11f} | {theirs_cd:.11f} | {ours_strong} | "
            f"{float(strong):.11f} | {ours['verdict']} | {t_ours:.4f} | {t_peer:.4f} |"
        )


if __name__ == "__main__":
    main()
