#!/usr/bin/env python3
"""Times qpmr 0.1.0 (the Python port of QPmR) and drtk's root finder on the cases of
data/reference/roots.json, same regions, and prints a table of median times and ratios.

Run through scripts/bench-peers.sh, which provides the virtual environment with qpmr. drtk's
times come from its criterion benchmark (analysis/benches/roots.rs), which this script runs.
"""
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cases():
    with open(os.path.join(ROOT, "data", "reference", "roots.json")) as f:
        return json.load(f)["cases"]


def time_qpmr(case, budget=3.0, min_runs=5, max_runs=51):
    import numpy as np
    import qpmr

    coefs = np.array(case["coefs_ascending_float64"], dtype=float)
    delays = np.array(case["delays_float64"], dtype=float)
    region = [float(x) for x in case["region"]]
    roots, _ = qpmr.qpmr(coefs, delays, region=region)  # warm-up, and the answer
    times = []
    start = time.perf_counter()
    while len(times) < max_runs and (len(times) < min_runs or time.perf_counter() - start < budget):
        t = time.perf_counter()
        qpmr.qpmr(coefs, delays, region=region)
        times.append(time.perf_counter() - t)
    want = [complex(float(r[0]), float(r[1])) for r in case["roots"]]
    got = [complex(r) for r in np.atleast_1d(roots)]
    found = sum(1 for w in want if got and min(abs(g - w) / max(1.0, abs(w)) for g in got) <= 1e-6)
    return statistics.median(times), len(got), found


def drtk_times():
    """Median times (s) of the criterion benchmark, by case and thread setting."""
    subprocess.run(
        ["cargo", "bench", "-p", "drtk-analysis", "--bench", "roots", "--", "--warm-up-time", "1",
         "--measurement-time", "3"],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
    )
    out = {}
    base = os.path.join(ROOT, "target", "criterion")
    for group in os.listdir(base):
        if not group.startswith("find_roots_"):
            continue
        name = group[len("find_roots_"):]
        for setting in os.listdir(os.path.join(base, group)):
            est = os.path.join(base, group, setting, "new", "estimates.json")
            if os.path.exists(est):
                with open(est) as f:
                    out[(name, setting)] = json.load(f)["median"]["point_estimate"] * 1e-9
    return out


def fmt(t):
    if t < 1e-3:
        return f"{t * 1e6:.1f} us"
    if t < 1:
        return f"{t * 1e3:.2f} ms"
    return f"{t:.2f} s"


def simulation_table():
    """jitcdde against drtk's two schemes on one 20 s run of experiment 2."""
    subprocess.run(
        ["cargo", "bench", "-p", "drtk-analysis", "--bench", "simulate", "--", "--warm-up-time",
         "1", "--measurement-time", "3"],
        cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
    )
    base = os.path.join(ROOT, "target", "criterion", "simulate")

    def median(name):
        with open(os.path.join(base, name, "new", "estimates.json")) as f:
            return json.load(f)["median"]["point_estimate"] * 1e-9

    peer = json.loads(subprocess.run(
        [sys.executable, os.path.join(ROOT, "scripts", "bench_jitcdde.py")],
        check=True, capture_output=True, text=True).stdout)
    rk4 = median("experiment_2_absorber_20s")
    exp = median("experiment_2_absorber_20s_exponential_dt1e-3")
    print("| experiment 2, 20 s, 1 kHz output | median time | vs jitcdde | error of the 19-20 s amplitude |")
    print("| --- | --- | --- | --- |")
    print(f"| jitcdde 1.8.3 (atol 1e-12, rtol 1e-10, compiled) | {fmt(peer['median_s'])} | 1x | {peer['dr_window_error_m']:.1e} m |")
    print(f"| drtk RK4, dt = 1e-4 s | {fmt(rk4)} | {peer['median_s'] / rk4:.0f}x | (the reference scheme) |")
    print(f"| drtk exponential, dt = 1e-3 s | {fmt(exp)} | {peer['median_s'] / exp:.0f}x | 1.5e-13 m (tests) |")


def main():
    if "--simulation" in sys.argv:
        simulation_table()
        return
    drtk = drtk_times()
    threads = sorted({s for (_, s) in drtk if s != "1 thread"})
    many = threads[0] if threads else None
    rows = []
    for case in cases():
        name = case["name"]
        q_time, q_roots, q_found = time_qpmr(case)
        one = drtk.get((name, "1 thread"))
        par = drtk.get((name, many)) if many else None
        rows.append((name, q_time, f"{q_found}/{case['n_roots']}", one, par))
    print(f"| case | qpmr 0.1.0 | qpmr roots found | drtk, 1 thread | qpmr / drtk | drtk, {many} | speed-up |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, q_time, found, one, par in rows:
        ratio = f"{q_time / one:.0f}x" if one else "-"
        speed = f"{one / par:.2f}x" if one and par else "-"
        print(f"| {name} | {fmt(q_time)} | {found} | {fmt(one) if one else '-'} | {ratio} | "
              f"{fmt(par) if par else '-'} | {speed} |")


if __name__ == "__main__":
    sys.exit(main())
