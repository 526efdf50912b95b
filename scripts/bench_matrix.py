"""Matrix systems at the sizes structures have: drtk's `roots --tds` against tdcpy 0.0.1.

Two series, the same regions for both tools, one run side by side on this machine:
- chains of n masses (m = 1 kg, springs 400 N/m and dampers 0.5 N s/m between neighbours, the
  first to the wall) with one delayed position and velocity feedback on the last mass
  (60 N/m, 8 N s/m, delay 0.1 s), region [-30, 5] x [-500, 500];
- random retarded systems x' = A0 x + A1 x(t - 1) + A2 x(t - 2) (entries N(0, 1/n), A0 shifted
  by -2 I, seeded), region [-2, 2] x [-8, 8].

For each case: drtk's wall time (the median of three processes, its JSON status and root count),
tdcpy's (the median of three calls), the roots
each returned, how many of drtk's roots tdcpy matched to 1e-10 relative (and the reverse), and
the growth exponent of drtk's time with the state dimension. With --structures, the
chains of 100 to 1,000 masses (drtk alone, `method: second-order-modal`). Systems are written to
out/bench-matrix/. Run through scripts/bench-peers.sh (which installs tdcpy), or directly with
a Python that has tdcpy and numpy: python scripts/bench_matrix.py [--max-chain N] [--no-tdcpy].
"""

import argparse
import json
import math
import os
import random
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "out", "bench-matrix")
DRTK = os.path.join(ROOT, "target", "release", "drtk")


def chain(n, m=1.0, k=400.0, c=0.5, tau=0.1, g1=60.0, g2=8.0):
    """The mechanical form of the chain (drtk's M, C, K with one [[feedback]] term)."""
    z = lambda: [[0.0] * n for _ in range(n)]
    mm, kk, cc, p, v = z(), z(), z(), z(), z()
    for i in range(n):
        mm[i][i] = m
        kk[i][i] += k
        cc[i][i] += c
        if i > 0:
            kk[i - 1][i - 1] += k
            cc[i - 1][i - 1] += c
            kk[i][i - 1] -= k
            kk[i - 1][i] -= k
            cc[i][i - 1] -= c
            cc[i - 1][i] -= c
    p[n - 1][n - 1] = g1
    v[n - 1][n - 1] = g2
    return {"M": mm, "C": cc, "K": kk, "feedback": [{"delay": tau, "position": p, "velocity": v}]}


def random_system(n, seed):
    r = random.Random(seed)
    a = [[[r.gauss(0.0, 1.0) / math.sqrt(n) - (2.0 if (i == j and t == 0) else 0.0)
           for j in range(n)] for i in range(n)] for t in range(3)]
    return {"A": a, "hA": [0.0, 1.0, 2.0]}


RUNS = 3


def run_drtk(path, region, timeout):
    """drtk's JSON and its median wall time over RUNS processes (after a pause each, so that
    the previous process's threads are gone)."""
    args = [DRTK, "roots", "--tds", path, "--region", ",".join(str(x) for x in region), "--json"]
    times, out = [], None
    for _ in range(RUNS):
        time.sleep(0.5)
        t = time.perf_counter()
        try:
            p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return None, timeout
        times.append(time.perf_counter() - t)
        out = json.loads(p.stdout)
        if times[-1] > 10.0:
            break
    return out, sorted(times)[len(times) // 2]


def run_tdcpy(spec, region):
    """tdcpy's roots and its median wall time over RUNS calls in this process."""
    import tdcpy
    from bench_peers import tdcpy_system

    system = tdcpy_system(spec)
    times = []
    for _ in range(RUNS):
        t = time.perf_counter()
        roots, _ = tdcpy.roots(system, list(region))
        times.append(time.perf_counter() - t)
        if times[-1] > 10.0:
            break
    return [complex(r) for r in roots], sorted(times)[len(times) // 2]


def matched(a, b, rel=1e-10):
    return sum(1 for x in a if b and min(abs(x - y) for y in b) <= rel * max(1.0, abs(x)))


def fmt(t):
    return f"{t * 1e3:.1f} ms" if t < 1 else f"{t:.2f} s"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--max-chain", type=int, default=16, help="largest chain (masses)")
    ap.add_argument("--no-tdcpy", action="store_true")
    ap.add_argument("--only-chains", help="comma-separated chain sizes (masses), no random series")
    ap.add_argument("--timeout", type=float, default=600.0)
    ap.add_argument("--structures", action="store_true",
                    help="chains of 100 to 1,000 masses in [-30, 5] x [-3000/n, 3000/n] (about "
                         "100 of the lowest modes' roots each), drtk alone")
    args = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    cases = []
    if args.structures:
        for n in (100, 200, 500, 1000):
            w = 3000.0 / n
            cases.append((f"structure chain, {n} masses", 2 * n, chain(n), (-30.0, 5.0, -w, w)))
        args.no_tdcpy = True
    chains = [] if args.structures else (
        [int(x) for x in args.only_chains.split(",")] if args.only_chains else [
            n for n in (2, 4, 8, 16, 32, 64) if n <= args.max_chain])
    for n in chains:
        cases.append((f"chain, {n} masses", 2 * n, chain(n), (-30.0, 5.0, -500.0, 500.0)))
    if not args.only_chains and not args.structures:
        for n in (4, 8, 16, 32):
            cases.append((f"random, seed {n}", n, random_system(n, n), (-2.0, 2.0, -8.0, 8.0)))
    print("| system | states | drtk status | drtk roots | drtk | tdcpy roots | drtk's found by tdcpy (1e-10) | tdcpy's found by drtk | tdcpy | tdcpy / drtk |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    # every drtk run first, then every tdcpy run: numpy's BLAS threads keep spinning after
    # tdcpy's calls and would take the cores from the next drtk process
    drtk_runs = []
    for name, states, spec, region in cases:
        path = os.path.join(OUT, name.replace(", ", "_").replace(" ", "") + ".json")
        with open(path, "w") as f:
            json.dump(spec, f)
        drtk_runs.append(run_drtk(path, region, args.timeout))
    series = {}
    for (name, states, spec, region), (out, t_drtk) in zip(cases, drtk_runs):
        if out is None:
            print(f"| {name} | {states} | timeout | - | > {fmt(t_drtk)} | | | | | |")
            continue
        ours = [complex(r["re"], r["im"]) for r in out["roots"] for _ in range(r["multiplicity"])]
        status = out["status"]["kind"] if isinstance(out["status"], dict) else out["status"]
        series.setdefault(name.split(",")[0], []).append((states, t_drtk))
        row = f"| {name} | {states} | {status} | {len(ours)} | {fmt(t_drtk)} |"
        if args.no_tdcpy:
            print(row + " - | - | - | - | - |")
            continue
        theirs, t_tdcpy = run_tdcpy(spec, region)
        print(row + f" {len(theirs)} | {matched(ours, theirs)}/{len(ours)} | "
              f"{matched(theirs, ours)}/{len(theirs)} | {fmt(t_tdcpy)} | {t_tdcpy / t_drtk:.1f}x |")
    print()
    for family, points in series.items():
        if len(points) >= 2:
            # the growth over the whole series (the measure: 100 to 1,000 masses)
            (n0, t0), (n1, t1) = points[0], points[-1]
            print(f"{family}: time grows like n^{math.log(t1 / t0) / math.log(n1 / n0):.2f} "
                  f"from {n0} to {n1} states")


if __name__ == "__main__":
    main()
