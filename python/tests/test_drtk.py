"""drtk's Python package against the references the Rust tests use (data/reference/) and, where
the command line is built, against `drtk roots --json` bit for bit.

Run: pytest python/tests (from the repository root, after `pip install ./python`).
"""

import json
import os
import pathlib
import subprocess
import tempfile

import numpy as np
import pytest

import drtk

ROOT = pathlib.Path(__file__).resolve().parents[2]
REF = ROOT / "data" / "reference"


def cli():
    """The drtk binary, if built (CARGO_TARGET_DIR or target/release)."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target / "release" / "drtk"
    return exe if exe.exists() else None


def reference_cases():
    return json.loads((REF / "roots.json").read_text())["cases"]


@pytest.mark.parametrize("case", reference_cases(), ids=lambda c: c["name"])
def test_every_scalar_reference_case(case):
    coefs = case["coefs_ascending_float64"]
    r = drtk.roots(coefs, case["delays_float64"], region=case["region"])
    assert r.status == "verified"
    expected = [complex(float(a), float(b)) for a, b in case["roots"]]
    mult = case.get("multiplicities", [1] * len(expected))
    # the reference lists the upper half-plane roots; a cluster is one entry
    assert sum(r.multiplicity) == sum(mult)
    for z, m in zip(expected, mult):
        d = np.abs(r.roots - z)
        i = int(np.argmin(d))
        tol = 1e-9 * max(1.0, abs(z)) if m == 1 else r.radius[i]
        assert d[i] <= tol, (case["name"], z, r.roots[i])
        assert r.multiplicity[i] == m
        if m == 1:
            # the certified enclosure holds the 30-digit root
            assert d[i] <= r.radius[i] + 1e-15 * abs(z)


@pytest.mark.skipif(cli() is None, reason="the drtk binary is not built")
@pytest.mark.parametrize("case", reference_cases(), ids=lambda c: c["name"])
def test_same_roots_as_the_command_line_to_the_last_bit(case):
    with tempfile.TemporaryDirectory() as d:
        path = pathlib.Path(d) / "q.json"
        path.write_text(
            json.dumps({"delays": case["delays_float64"], "coefs": case["coefs_ascending_float64"]})
        )
        region = ",".join(repr(float(x)) for x in case["region"])
        out = subprocess.run(
            [str(cli()), "roots", "--qp", str(path), f"--region={region}", "--json"],
            capture_output=True, text=True, check=False,
        )
    expected = json.loads(out.stdout)
    r = drtk.roots(case["coefs_ascending_float64"], case["delays_float64"], region=case["region"])
    assert r.status == expected["status"]
    assert r.count == expected["count"]
    assert r.raw["roots"] == expected["roots"]  # every field, every bit
    ours = r.all_roots()
    theirs = np.array([complex(x["re"], x["im"]) for x in expected["roots"]])
    assert np.array_equal(ours, theirs)


def test_the_papers_design_table():
    ref = json.loads((REF / "design_reference.json").read_text())["values"]
    num = lambda key: float(ref[key])  # noqa: E731
    for wd, tag in [(13.823, "wd1"), (16.537, "wd2")]:
        d = drtk.design(1.861, 2.495, 355.6, 0.012, wd)
        for field in ["b1", "b2", "g1", "g2"]:
            want = num(f"{tag}_{field}")
            assert abs(getattr(d, field) - want) <= 1e-12 * abs(want), (tag, field)
        assert abs(d.kd - num("kd")) <= 1e-13 * num("kd")
        assert abs(d.w_hat - num("w_hat")) <= 1e-12 * num("w_hat")
        assert d.theorem_applies is True
    # the designed pair is on the axis: the rightmost roots of its quasipolynomial
    d = drtk.design(1.861, 2.495, 355.6, 0.012, 13.823)
    r = drtk.roots([[d.a**2, d.d * d.a, 1.0], [d.b1, d.b2, 0.0]], [0.0, d.h])
    assert r.status == "verified"
    assert abs(r.roots[0] - 13.823j) < 1e-9


def test_the_other_laws_match_the_40_digit_reference_and_the_command_line():
    cases = json.loads((REF / "laws.json").read_text())["cases"]
    for case in cases:
        wd = float(case["wd"])
        window = float(case["window"]) if case["window"] else None
        d = drtk.design_law(1.861, 2.495, 355.6, wd, case["law"], window)
        assert d["status"] == "verified"
        g, tau = float(case["g"]), float(case["tau"])
        assert abs(d["law"]["g"] - g) <= 1e-12 * g
        assert abs(d["law"]["tau"] - tau) <= 1e-12 * tau
        exe = cli()
        if exe is not None:
            args = [str(exe), "design", "--m", "1.861", "--c", "2.495", "--k", "355.6"]
            args += ["--wd", case["wd"], "--law", case["law"], "--json"]
            if window is not None:
                args += ["--window", case["window"]]
            out = subprocess.run(args, capture_output=True, text=True, check=True)
            assert json.loads(out.stdout) == d
    # below the minimum frequency the acceleration law is not strongly stable
    d = drtk.design_law(1.861, 2.495, 355.6, 5.0, "acceleration")
    assert d["status"] == "not_strongly_stable"
    with pytest.raises(ValueError, match="window"):
        drtk.design_law(1.861, 2.495, 355.6, 13.823, "distributed")
    with pytest.raises(ValueError, match="law"):
        drtk.design_law(1.861, 2.495, 355.6, 13.823, "position")


def test_matrix_system_in_tdcpys_layout():
    ref = json.loads((REF / "tds_roots.json").read_text())["cases"][0]
    spec = json.loads((ROOT / ref["system"]).read_text())
    re0, re1, _, im1 = ref["region"]
    r = drtk.roots_tds(
        [np.array(a) for a in spec["A"]], spec["hA"], spec.get("H"), spec.get("hH"),
        region=(re0, re1, 0.0, im1),
    )
    assert r.status == "verified"
    expected = [complex(float(a), float(b)) for a, b in ref["roots_upper"]]
    assert len(r.roots) == len(expected)
    for z in expected:
        assert np.min(np.abs(r.roots - z)) <= 1e-9 * max(1.0, abs(z))


def test_results_are_re_proved_and_tampered_ones_are_not():
    spec = json.loads((ROOT / "data/systems/michiels3.json").read_text())
    r = drtk.roots_tds(spec["A"], spec["hA"], region=(-3.0, 2.0, 0.0, 50.0))
    proof = drtk.check(r, A=spec["A"], hA=spec["hA"])
    assert proof["status"] == "proved" and proof["counted"] == proof["claimed"] == 40
    # a root moved far from its enclosure, and a multiplicity raised
    raw = json.loads(json.dumps(r.raw))
    raw["roots"][0]["re"] += 1e-3
    assert drtk.check(raw, A=spec["A"], hA=spec["hA"])["status"] == "not_proved"
    raw = json.loads(json.dumps(r.raw))
    raw["roots"][0]["multiplicity"] = 2
    assert drtk.check(raw, A=spec["A"], hA=spec["hA"])["status"] == "not_proved"
    # a scalar result against its own input, and against another
    q = drtk.roots([[1.0, 1.0], [0.5, 0.0]], [0.0, 1.0], region=(-10.0, 2.0, 0.0, 30.0))
    assert drtk.check(q, coefs=[[1.0, 1.0], [0.5, 0.0]], delays=[0.0, 1.0])["status"] == "proved"
    other = drtk.check(q, coefs=[[1.0, 1.0], [0.6, 0.0]], delays=[0.0, 1.0])
    assert other["status"] == "not_proved" and other["failures"]


def test_a_structure_through_its_modes_matches_the_command_line():
    spec = json.loads((ROOT / "data" / "systems" / "chain16.json").read_text())
    region = (-30.0, 5.0, 0.0, 500.0)
    r = drtk.roots_structure(
        np.array(spec["M"]), spec["C"], spec["K"], spec["feedback"], region=region
    )
    assert r.status == "verified"
    assert r.raw["method"] == "second-order-modal"
    assert r.raw["dimension"] == 32
    out = subprocess.run(
        [cli(), "roots", "--tds", str(ROOT / "data" / "systems" / "chain16.json"),
         "--region", ",".join(str(x) for x in region), "--json"],
        capture_output=True, text=True, check=True,
    )
    assert json.loads(out.stdout)["roots"] == r.raw["roots"]
    # a damper off the modes: the determinant, the same count
    c = np.array(spec["C"])
    c[0, 0] += 5.0
    with pytest.raises(ValueError, match="M"):
        drtk.roots_structure(np.eye(3)[:2], c, spec["K"])
    d = drtk.roots_structure(spec["M"], c, spec["K"], spec["feedback"], region=region)
    assert d.status == "verified"
    assert d.raw["method"].startswith("determinant")


def test_map_simulation_sensitivity_monte_carlo():
    m = drtk.admissible_map(1.861, 2.495, 355.6, [0.008, 0.012], 0.5, [10.0, 13.823], as_frame=False)
    assert len(m["h"]) == 4
    assert set(m["status"]) == {"verified"}
    assert m["is_dr"].dtype == bool and m["is_dr"].all()
    d = drtk.design(1.861, 2.495, 355.6, 0.012, 13.823)
    sim = drtk.simulate(d, "sdof", t_end=6.0)
    # after the switch-on at 3 s the DR oscillates at wd: zero crossings 2 pi / wd apart
    t, x = sim["t"], sim["x"]
    late = t > 4.0
    crossings = t[late][1:][np.diff(np.sign(x[late])) != 0]
    period = 2 * np.mean(np.diff(crossings))
    assert abs(period - 2 * np.pi / 13.823) < 1e-3
    # the control column is the law on the stored samples h = 120 steps earlier
    on = np.flatnonzero(t >= 3.0)
    i = on[on >= 120]
    u = -d.g1 * x[i - 120] - d.g2 * sim["v"][i - 120] - d.kd * sim["v"][i]
    assert np.max(np.abs(sim["u"][i] - u)) <= 1e-12 * np.max(np.abs(u))
    assert np.all(sim["u"][t < 3.0] == 0.0) and np.all(sim["f"][t < 3.0] == 5.0)
    s = drtk.sensitivity(d)
    assert list(s["parameter"]) == ["m", "c", "k", "h", "g1", "g2", "kd"]
    a = drtk.monte_carlo(d, {"m": 1.0, "k": 1.0}, n=40, seed=5)
    b = drtk.monte_carlo(d, {"m": 1.0, "k": 1.0}, n=40, seed=5)
    assert a["errors"].shape == (40, 2)
    assert np.array_equal(a["errors"], b["errors"])
    assert 0.0 <= a["probability_of_growth"] <= 1.0


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: drtk.roots([[np.nan, 1.0], [1.0, 0.0]], [0.0, 1.0]), "NaN"),
        (lambda: drtk.roots([[0.0, 1.0, 2.0], [1.0]], [0.0, 1.0]), "ragged"),
        (lambda: drtk.roots([[0.0, 1.0], [1.0, 0.0]], [0.0, 1.0], region=(2, -10, 0, 30)), "re_min = 2"),
        (lambda: drtk.roots([[0.0, 1.0], [1.0, 0.0]], [0.0]), "delays"),
        (lambda: drtk.roots([[0.0, 1.0], [1.0, 0.0]], [0.0, -1.0]), "delay"),
        (lambda: drtk.roots_tds([[[1.0, 0.0]]], [0.0]), "A[0]"),
        (lambda: drtk.design(-1.0, 2.495, 355.6, 0.012, 13.823), "m"),
        (lambda: drtk.design(1.861, 2.495, 355.6, 0.5, 13.823), "h"),
        (lambda: drtk.monte_carlo(drtk.design(1.861, 2.495, 355.6, 0.012, 13.823), {"q": 1.0}), "q"),
        (lambda: drtk.simulate(drtk.design(1.861, 2.495, 355.6, 0.012, 13.823), "nope"), "scenario"),
        # the library's limits, before any allocation: the same messages as the command line
        (
            lambda: drtk.monte_carlo(drtk.design(1.861, 2.495, 355.6, 0.012, 13.823), {"m": 1.0}, n=10**9),
            "samples = 1000000000: must be <= 1000000",
        ),
        (
            lambda: drtk.admissible_map(1.861, 2.495, 355.6, np.full(1000, 0.012), np.full(100, 0.5), np.full(1000, 13.823)),
            "map points held in memory = 100000000",
        ),
        (lambda: drtk.admissible_map(1.861, 2.495, 355.6, [0.012, np.nan], 0.5, 13.823), "h = NaN"),
        (
            lambda: drtk.simulate(drtk.design(1.861, 2.495, 355.6, 0.012, 13.823), "sdof", force=np.inf),
            "force = inf",
        ),
        (
            lambda: drtk.simulate(drtk.design(1.861, 2.495, 355.6, 0.012, 13.823), "absorber", force=np.nan),
            "force = NaN",
        ),
        (
            lambda: drtk.monte_carlo(drtk.design(1.861, 2.495, 355.6, 0.012, 13.823), {"m": np.inf}, n=10),
            "percent = inf",
        ),
    ],
)
def test_bad_inputs_raise_value_error(call, message):
    with pytest.raises(ValueError) as e:
        call()
    text = str(e.value)
    assert message in text, text
    assert "\n" not in text


LONG_CALLS = {
    # each takes tens of seconds to minutes when left alone
    "admissible_map": "drtk.admissible_map(1.861, 2.495, 355.6, np.linspace(0.004, 0.012, 1000), 0.5,"
    " np.linspace(5.0, 30.0, 1000))",
    "monte_carlo": "drtk.monte_carlo(d, {'m': 1.0, 'k': 1.0}, n=1000000)",
    "simulate": "drtk.simulate(d, 'sdof', t_end=9000.0, dt=1e-3)",
    # the benchmark's 3 x 3 two-delay system over [0, 4]^2: dozens of curves, system by system
    # through the Python function
    "chart": "import json; A = json.load(open("
    + repr(str(ROOT / "data" / "systems" / "two_delay3.json"))
    + "))['A']; drtk.chart(lambda a, b: {'A': A, 'hA': [0.0, a, b]}, ('a', 0, 4), ('b', 0, 4))",
    # 64 states, two dense delays: about 5 s to verify 304 roots
    "roots_tds": "r = np.random.default_rng(1); r.normal(size=(48, 48)); r.normal(size=(48, 48)); "
    "n = 64; drtk.roots_tds([r.normal(size=(n, n)) / 8 - 2 * np.eye(n), r.normal(size=(n, n)) / 8],"
    " [0.0, 1.0], region=(-3, 1, -20, 20))",
}


@pytest.mark.parametrize("name", sorted(LONG_CALLS))
def test_every_long_call_stops_on_ctrl_c_within_a_second(name):
    import signal
    import sys
    import time

    code = (
        "import numpy as np, drtk\n"
        "d = drtk.design(1.861, 2.495, 355.6, 0.012, 13.823)\n"
        "print('start', flush=True)\n"
        f"{LONG_CALLS[name]}\n"
        "print('finished', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(1.0)
    t = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    # the library stops at its next check (milliseconds apart) and the result is discarded
    assert time.perf_counter() - t < 1.0, f"{name}: {time.perf_counter() - t} s"
    assert p.returncode != 0 and "finished" not in out
    assert "KeyboardInterrupt" in err, err


def charts_reference():
    return json.loads((REF / "charts.json").read_text())


def test_delay_margin_of_a_scalar_and_a_matrix_family():
    ref = charts_reference()
    case = ref["scalar"][0]
    a, b = case["a"], case["b"]
    # x' = a x + b x(t - tau): s - a - b e^{-tau s}
    m = drtk.delay_margin(lambda t: ([[-a, 1.0], [-b, 0.0]], [0.0, t]), up_to=10.0)
    assert m["status"] == "verified"
    margin = float(case["margin"])
    assert abs(m["margin"] - margin) <= 1e-12 * margin
    expected = [c for c in case["crossings"] if float(c["delay"]) <= 10.0]
    assert [c["direction"] for c in m["crossings"]] == ["destabilising"] * len(expected)
    for c, e in zip(m["crossings"], expected):
        assert abs(c["delay"] - float(e["delay"])) <= 1e-12 * float(e["delay"])
    # the matrix reference: michiels3.json along its second delay
    mat = ref["matrix"]
    spec = json.loads((ROOT / mat["file"]).read_text())
    m = drtk.delay_margin(lambda t: {"A": spec["A"], "hA": [0.0, t]}, up_to=1.0)
    assert m["status"] == "verified"
    first = [float(c["delay"]) for c in mat["crossings"] if float(c["delay"]) <= 1.0]
    assert len(m["crossings"]) == len(first)
    for c, e in zip(m["crossings"], first):
        assert abs(c["delay"] - e) <= 1e-10 * e
    assert abs(m["margin"] - first[0]) <= 1e-10 * first[0]


def test_chart_of_two_delays_matches_the_command_line():
    case = charts_reference()["two_delay"]
    p, a1, a2 = case["p"], case["a1"], case["a2"]
    c = drtk.chart(
        lambda t1, t2: ([[p, 1.0], [a1, 0.0], [a2, 0.0]], [0.0, t1, t2]), ("t1", 0.0, 6.0), ("t2", 0.0, 6.0)
    )
    assert c["status"] == "verified"
    assert c["cells"].shape == (240, 240)
    # the lower corner's region is stable; every count is even (pairs)
    assert c["regions"][c["cells"][0, 0]]["rhp_count"] == 0
    assert all(r["rhp_count"] % 2 == 0 for r in c["regions"])
    # reference crossing points lie on the curves
    pts = np.array([[q["x"], q["y"]] for k in c["curves"] for q in k["points"]])
    for e in case["points"]:
        d = np.min(np.hypot(pts[:, 0] - float(e["tau1"]), pts[:, 1] - float(e["tau2"])))
        assert d < 0.05
    exe = cli()
    if exe is not None:
        with tempfile.TemporaryDirectory() as tmp:
            f = pathlib.Path(tmp) / "two.json"
            f.write_text(json.dumps({"delays": [0, "{t1}", "{t2}"], "coefs": [[p, 1], [a1], [a2]]}))
            out = subprocess.run(
                [exe, "chart", "--qp", f, "--x", "t1=0:6", "--y", "t2=0:6", "--json"],
                capture_output=True, text=True, check=True,
            )
        v = json.loads(out.stdout)
        assert [r["rhp_count"] for r in v["regions"]] == [r["rhp_count"] for r in c["regions"]]
        assert len(v["curves"]) == len(c["curves"])


def test_a_failing_system_function_is_a_value_error():
    with pytest.raises(ValueError) as e:
        drtk.delay_margin(lambda t: ([[1.0, 1.0], [2.0, 0.0]], [0.0, t - 1.0]), up_to=5.0)
    assert "\n" not in str(e.value)
    assert "delay" in str(e.value)


def test_hinf_of_a_delayed_feedthrough_and_a_delayed_decay():
    # G(s) = 1 + e^{-s} - e^{-2s}: sqrt 5 at pi/2, strong norm 3
    r = drtk.hinf(D=[[[1.0]], [[1.0]], [[-1.0]]], hD=[0, 1, 2])
    assert r["status"] == "verified"
    assert abs(r["norm"] - 5 ** 0.5) <= 1e-10 and abs(r["strong"] - 3.0) <= 1e-10
    assert r["lower"] <= r["norm"] <= r["upper"]
    # x' = -x(t - 1): the distance to instability with unit weights on A = {0, -1}
    d = drtk.distance_to_instability(A=[np.zeros((1, 1)), -np.eye(1)], hA=[0.0, 1.0])
    assert d["status"] == "verified"
    assert abs(d["distance"] - 0.214868910259) <= 1e-10
    # its 0.1-pseudospectral abscissa (40 digits: scripts/reference_pseudospectrum.py)
    p = drtk.pseudospectral_abscissa(A=[np.zeros((1, 1)), -np.eye(1)], hA=[0.0, 1.0], epsilon=0.1)
    assert p["status"] == "verified"
    assert p["abscissa"] <= -0.1651682050225718 <= p["upper"]
    assert abs(p["abscissa"] + 0.1651682050225718) <= 1e-8
    # an unstable state equation: an infinite norm
    u = drtk.hinf(A=[[[1.0]]], B=[[[1.0]]], C=[[[1.0]]])
    assert u["status"] == "unstable" and u["norm"] == float("inf")
    with pytest.raises(ValueError, match="C\\[0\\]"):
        drtk.hinf(A=[[[-1.0]]], B=[[[1.0]]], C=[[[1.0, 2.0]]])


def test_hinf_of_a_descriptor_and_a_neutral_system():
    # the 40-digit references of scripts/reference_hinf_pencil.py, from the same files
    root = pathlib.Path(__file__).resolve().parents[2] / "data"
    ref = json.loads((root / "reference" / "hinf_pencil.json").read_text())
    for name in ["io_neutral", "io_descriptor_peak"]:
        spec = json.loads((root / "systems" / f"{name}.json").read_text())
        r = drtk.hinf(**spec)
        want = float(ref[name]["norm"])
        assert r["status"] == "verified"
        assert abs(r["norm"] - want) <= 1e-9 * want
        assert r["lower"] <= want * (1 + 1e-15) and r["upper"] >= want * (1 - 1e-15)
    with pytest.raises(ValueError, match="singular E"):
        drtk.hinf(A=[-np.eye(2)], B=[[[1.0], [0.0]]], C=[[[1.0, 0.0]]], E=np.ones((2, 2)))


def test_stability_verdicts():
    # TDS-CONTROL's example 2.6 at tau2 = 2: stable only for the exact delays
    s = drtk.stability([[-0.25, 1.0], [1.0 / 3.0, -0.75], [0.0, 0.5]], [0.0, 1.0, 2.0])
    assert s["verdict"] == "stable_only_for_exact_delays"
    assert abs(s["strong_abscissa"] - 0.16160045806) <= 1e-10
    assert abs(s["gamma_0"] - 1.25) <= 1e-15
    assert abs(s["spectral_abscissa"] + 0.1701180462) <= 1e-10
    # x' = -x(t - 1): stable (retarded)
    t = drtk.stability(A=[-np.eye(1)], hA=[1.0])
    assert t["verdict"] == "stable" and t["strong_abscissa"] is None
    with pytest.raises(ValueError, match="coefs and delays"):
        drtk.stability()


def test_optimise_reaches_the_double_root_of_a_first_order_loop():
    # s + b e^{-s}: min over b of the spectral abscissa is -1, at the double root b = 1/e
    o = drtk.optimise(lambda b: ([[0, 1], [b, 0]], [0, 1]), {"b": (-3, 1)})
    assert o["status"] == "converged"
    assert abs(o["value"] + 1.0) <= 1e-9
    assert abs(o["parameters"][0] - np.exp(-1.0)) <= 1e-6
    assert o["evaluation"]["floor"] <= o["value"]
    with pytest.raises(ValueError, match="range"):
        drtk.optimise(lambda b: ([[0, 1], [b, 0]], [0, 1]), {"b": (1, -3)})


def test_optimise_controller_beats_tdcpy_on_its_docstring_example():
    # tdcpy's minimize_spectral_abscissa example (x' = A0 x + A1 x(t-1) + B u(t-0.5), y = x):
    # tdcpy 0.0.1 stops at K = (21.5675, -2.0323), spectral abscissa -0.769111
    # (scripts/bench_optimise.py); drtk's optimum must be lower, and its value the rightmost root
    # of the closed loop as the root finder computes it without the optimiser
    A = [[[-1.0, 0.0], [0.0, -2.0]], np.eye(2)]
    B = [[[-0.1], [-0.2]]]
    c = drtk.optimise_controller(
        A, [0, 1], B, [0.5], [np.eye(2)], [0], gain_range=(-100, 100), tolerance=1e-4
    )
    assert c["status"] == "converged" and c["order"] == 0
    assert c["value"] < -0.7691
    k = np.array(c["K"])
    bkc = np.array(B[0]) @ k
    closed = drtk.roots_tds([A[0], A[1], bkc], [0.0, 1.0, 0.5], above=-1.0)
    assert closed.status == "verified"
    assert abs(max(r.real for r in closed.roots) - c["value"]) <= 1e-9
    assert [a["re"] for a in c["active"]] and all(
        abs(a["re"] - c["value"]) <= 1e-5 for a in c["active"]
    )
    with pytest.raises(ValueError, match="must contain 0"):
        drtk.optimise_controller(A, [0, 1], B, [0.5], [np.eye(2)], [0], gain_range=(1, 2))


def test_absorber_scenarios_default_to_table_ii_of_the_paper_file():
    import tomllib

    paper = tomllib.loads((ROOT / "data" / "paper.toml").read_text())
    assert drtk.TABLE_II == (paper["primary"]["m"], paper["primary"]["c"], paper["primary"]["k"])
    d = drtk.design(1.861, 2.495, 355.6, 0.012, 13.823)
    given = drtk.simulate(d, "passive", t_end=2.0, primary=drtk.TABLE_II)
    default = drtk.simulate(d, "passive", t_end=2.0)
    assert list(default) == ["t", "xp", "vp", "xa", "va", "f", "u"]
    for name in default:
        assert np.array_equal(default[name], given[name])
    assert np.all(default["u"] == 0.0)
    # the forcing column is 4 sin(wd t) and the primary alone has no control column
    assert np.max(np.abs(default["f"] - 4.0 * np.sin(13.823 * default["t"]))) <= 1e-12
    assert "u" not in drtk.simulate(d, "primary", t_end=1.0)
