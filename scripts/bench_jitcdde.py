#!/usr/bin/env python3
"""Times jitcdde (compiled, atol 1e-12, rtol 1e-10, compilation excluded) on one 20 s run of the
paper's experiment 2 (the DR absorber switched on at 5 s), output at 1 kHz, and reports its
accuracy against data/reference/simulation.json. Run through scripts/bench-peers.sh.

The switch is handled as in drtk: a first integrator without the law up to 5 s, then a second
one with the law whose past is the first one's state (its Hermite anchors)."""
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np
import symengine
from jitcdde import jitcdde, t, y

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    design = json.loads(subprocess.run(
        [os.path.join(ROOT, "target", "release", "drtk"), "design", "--config",
         os.path.join(ROOT, "data", "paper.toml"), "--wd", "13.823", "--json"],
        check=True, capture_output=True, text=True).stdout)
    g1, g2, kd, h = design["g1"], design["g2"], design["kd"], design["h"]
    mp, cp, kp = 2.793, 4.325, 763.8
    ma, ca, ka = 1.861, 2.495, 355.6
    w, f0, t_on, t_end = 13.823, 4.0, 5.0, 20.0

    def rhs(with_dr):
        force = f0 * symengine.sin(w * t)
        u = -g1 * y(2, t - h) - g2 * y(3, t - h) - kd * y(3) if with_dr else 0
        return [
            y(1),
            (force - cp * y(1) - (kp + ka) * y(0) + ka * y(2)) / mp,
            y(3),
            (ka * y(0) - ka * y(2) - ca * y(3) + u) / ma,
        ]

    first = jitcdde(rhs(False), max_delay=h, verbose=False)
    second = jitcdde(rhs(True), max_delay=h, verbose=False)
    first.compile_C(verbose=False)
    second.compile_C(verbose=False)
    times = np.arange(1, int(round(t_end * 1000)) + 1) * 1e-3

    def run():
        first.purge_past()
        first.constant_past([0.0, 0.0, 0.0, 0.0])
        first.set_integration_parameters(atol=1e-12, rtol=1e-10)
        first.initial_discontinuities_handled = True
        out = [first.integrate(tt) for tt in times[times <= t_on + 1e-12]]
        second.purge_past()
        second.add_past_points(first.get_state())
        second.set_integration_parameters(atol=1e-12, rtol=1e-10)
        second.adjust_diff()
        out += [second.integrate(tt) for tt in times[times > t_on + 1e-12]]
        return np.array(out)

    traj = run()
    runs = []
    for _ in range(5):
        start = time.perf_counter()
        run()
        runs.append(time.perf_counter() - start)
    xp = traj[:, 0]
    window = (times >= 19.0) & (times <= 20.0)
    amp = 0.5 * (xp[window].max() - xp[window].min())
    with open(os.path.join(ROOT, "data", "reference", "simulation.json")) as f:
        ref = json.load(f)["experiment_2_absorber"]["w_13.823"]["primary_amplitude_with_dr_window_19_to_20_s_m"]
    print(json.dumps({"median_s": statistics.median(runs), "dr_window_error_m": abs(amp - ref)}))


if __name__ == "__main__":
    sys.exit(main())
