//! DR designs on structures (`docs/theory.md` section 13) against independent references: the
//! paper's scalar design and coupled quasipolynomial for experiment 2 (collocated), a 40-digit
//! mpmath computation for a non-collocated three-cart chain, a direct solve of the closed-loop
//! response, and simulation.

mod common;

use analysis::Complex64;
use analysis::absorption::{
    Coordinates, LawChoice, MdofStructure, StructureFile, StructureSpec, TimeSetup,
    design_structure, realisations, required_feedback, response, time_response, transfers,
};
use analysis::design::{DesignInput, VirtualDamping, design};
use analysis::model::ClosedLoop;
use analysis::plant::Plant;
use analysis::roots::{Determinant, Region, RootSettings, Status, find_roots};
use common::{num, reference_json, repo_path};
use proptest::prelude::*;

fn structure_file(name: &str) -> StructureFile {
    let path = repo_path(&format!("data/structures/{name}"));
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn experiment_2_as_a_structure_is_the_paper_design_and_its_coupled_loop() {
    let file = structure_file("experiment2.toml");
    let st = file.structure.build().unwrap();
    let table1 = Plant::new(1.861, 2.495, 355.6).unwrap();
    let primary = Plant::new(2.793, 4.325, 763.8).unwrap();
    let kd = file.design.kd.unwrap();
    for wd in [13.823, 16.537] {
        let law = LawChoice::PositionVelocity { h: 0.012, kd };
        let d = design_structure(&st, wd, law, 4.0, &RootSettings::default()).unwrap();
        let paper = design(
            &table1,
            &DesignInput {
                h: 0.012,
                wd,
                virtual_damping: VirtualDamping::Given(kd),
                allow_outside_theorem: false,
            },
        )
        .unwrap();
        // the identity reduces to the absorber's own DR equation (docs/theory.md (33))
        assert!(
            rel(d.g1.unwrap(), paper.g1) < 1e-12,
            "{} vs {}",
            d.g1.unwrap(),
            paper.g1
        );
        assert!(
            rel(d.g2.unwrap(), paper.g2) < 1e-12,
            "{} vs {}",
            d.g2.unwrap(),
            paper.g2
        );
        assert_eq!(d.status, analysis::absorption::DesignStatus::Verified);
        // the primary stands still: zero to rounding against its passive amplitude
        assert!(d.residual_amplitudes[0] < 1e-13 * d.passive_amplitudes[0]);
        // the coupled quasipolynomial (12) of today's experiment 2, by the scalar finder
        let cl = ClosedLoop::absorber(primary, table1, paper.law()).unwrap();
        let q = cl.characteristic().unwrap();
        let sigma = d.branches[0].sigma;
        let region = Region::new(sigma, 10.0, 0.0, 3000.0).unwrap();
        let scalar = find_roots(&q, &region, &RootSettings::default()).unwrap();
        assert_eq!(scalar.status, Status::Verified);
        let upper: Vec<_> = scalar
            .roots
            .iter()
            .filter(|r| r.re >= sigma && r.im >= 0.0)
            .collect();
        assert_eq!(
            upper.len(),
            d.rightmost.len(),
            "roots above sigma = {sigma}"
        );
        for r in &d.rightmost {
            let near = upper
                .iter()
                .map(|u| (u.s() - r.s()).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(near < 1e-9 * r.s().norm().max(1.0), "{r:?}: {near}");
        }
        assert!((d.spectral_abscissa.unwrap() - upper[0].re).abs() < 1e-10);
    }
}

#[test]
fn three_carts_match_the_40_digit_reference() {
    let reference = reference_json("structure_design.json");
    let file = structure_file("three_carts.toml");
    let st = file.structure.build().unwrap();
    let w = file.design.w.unwrap();
    let g = required_feedback(&st, w).unwrap();
    let g_ref = &reference["required_feedback"];
    assert!(
        rel(g.re, num(&g_ref[0])) < 1e-12 && rel(g.im, num(&g_ref[1])) < 1e-12,
        "{g}"
    );
    let d = design_structure(
        &st,
        w,
        LawChoice::Position { branches: 2 },
        1.0,
        &RootSettings::default(),
    )
    .unwrap();
    let branches = reference["branches"].as_array().unwrap();
    assert_eq!(d.branches.len(), branches.len());
    let [re0, re1, _, im1] = [-2.0, 1.0, -60.0, 60.0];
    for (b, r) in d.branches.iter().zip(branches) {
        assert!(
            rel(b.g.unwrap(), num(&r["g"])) < 1e-12,
            "g {} vs {}",
            b.g.unwrap(),
            r["g"]
        );
        assert!(
            rel(b.tau, num(&r["tau"])) < 1e-12,
            "tau {} vs {}",
            b.tau,
            r["tau"]
        );
        // the branch's loop in the reference region: the same roots
        let tds = st.tds(b.terms(&st)).unwrap();
        let report = find_roots(
            &Determinant::new(&tds),
            &Region::new(re0, re1, 0.0, im1).unwrap(),
            &RootSettings::default(),
        )
        .unwrap();
        assert_eq!(report.status, Status::Verified);
        let expected = r["roots_upper"].as_array().unwrap();
        let upper: Vec<_> = report.roots.iter().filter(|r| r.im >= 0.0).collect();
        assert_eq!(upper.len(), expected.len(), "tau = {}", b.tau);
        for (got, want) in upper.iter().zip(expected) {
            let want = Complex64::new(num(&want[0]), num(&want[1]));
            assert!(
                (got.s() - want).norm() < 1e-10 * want.norm().max(1.0),
                "{got:?} vs {want}"
            );
        }
    }
    // the chosen design: the smallest delay whose loop is certified stable (branch 1 here: the
    // reference's branch 0 has a root at +0.0307 + 20.84 i)
    assert_eq!(d.chosen, 1);
    let chosen = &branches[1]["roots_upper"][0];
    assert!(d.spectral_abscissa.unwrap() < 0.0);
    assert!((d.spectral_abscissa.unwrap() - num(&chosen[0])).abs() < 1e-10);
    assert!((d.rightmost[0].im - num(&chosen[1])).abs() < 1e-9);
    assert!(d.residual_amplitudes[1] < 1e-13 * d.passive_amplitudes[1]);
}

#[test]
fn simulation_shows_the_target_at_rest_once_transients_decay() {
    let file = structure_file("three_carts.toml");
    let st = file.structure.build().unwrap();
    let w = file.design.w.unwrap();
    let d = design_structure(
        &st,
        w,
        LawChoice::Position { branches: 2 },
        1.0,
        &RootSettings::default(),
    )
    .unwrap();
    // transients decay as e^{-0.2936 t}: after 70 s by 1.2e-9
    let setup = TimeSetup {
        amplitude: 1.0,
        w,
        t_on: 5.0,
        t_end: 75.0,
        max_dt: 1e-4,
    };
    let r = time_response(&st, d.design(), &setup).unwrap();
    assert!(
        r.ratio < 1e-6,
        "target at {} of its passive amplitude",
        r.ratio
    );
    // before the switch-on the target moves at its passive amplitude (transient included)
    let t = &r.trajectory.t;
    let x = r.trajectory.component(st.target);
    let before = analysis::simulate::amplitude(t, &x, 3.0, 5.0);
    assert!(before > 0.5 * r.passive_target_amplitude, "{before}");
}

/// `X` from `(Z - G b c^T) X = d` by Gaussian elimination, written out here.
fn direct(st: &MdofStructure, s: Complex64, g: Complex64) -> Vec<Complex64> {
    let n = st.coordinates();
    let mut a: Vec<Vec<Complex64>> = (0..n)
        .map(|i| {
            let mut row: Vec<Complex64> = (0..n)
                .map(|j| {
                    st.mass[[i, j]] * s * s + st.damping[[i, j]] * s + st.stiffness[[i, j]]
                        - g * st.actuator[i] * st.sensor[j]
                })
                .collect();
            row.push(st.disturbance[i].into());
            row
        })
        .collect();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&x, &y| a[x][k].norm().total_cmp(&a[y][k].norm()))
            .unwrap();
        a.swap(p, k);
        let pivot = a[k].clone();
        for row in a.iter_mut().skip(k + 1) {
            let f = row[k] / pivot[k];
            for (x, p) in row.iter_mut().zip(&pivot).skip(k) {
                *x -= f * p;
            }
        }
    }
    let mut x = vec![Complex64::new(0.0, 0.0); n];
    for i in (0..n).rev() {
        let v = a[i][n] - (i + 1..n).map(|j| a[i][j] * x[j]).sum::<Complex64>();
        x[i] = v / a[i][i];
    }
    x
}

fn chain(
    masses: Vec<f64>,
    springs: Vec<f64>,
    dampers: Vec<f64>,
    host: usize,
    target: usize,
    ab: (f64, f64, f64),
) -> StructureSpec {
    StructureSpec {
        masses: Some(masses),
        springs: Some(springs),
        dampers: Some(dampers),
        absorber: Some(analysis::absorption::AbsorberSpec {
            m: ab.0,
            c: ab.1,
            k: ab.2,
            host,
        }),
        disturbance: Some(Coordinates::Index(0)),
        target: Some(target),
        ..StructureSpec::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// On random chains: every branch realises the required loop gain, the target's residual
    /// is zero to rounding, and the Sherman-Morrison response equals a direct solve.
    #[test]
    fn every_branch_holds_the_target_still(
        n in 2usize..5,
        seed_m in proptest::collection::vec(0.3f64..3.0, 5),
        seed_k in proptest::collection::vec(50.0f64..1500.0, 5),
        seed_c in proptest::collection::vec(0.0f64..3.0, 5),
        host_frac in 0.0f64..1.0,
        target_frac in 0.0f64..1.0,
        w in 3.0f64..60.0,
        ab in (0.1f64..1.0, 0.0f64..1.0, 20.0f64..400.0),
    ) {
        let host = ((host_frac * n as f64) as usize).min(n - 1);
        let target = ((target_frac * n as f64) as usize).min(n - 1);
        let spec = chain(seed_m[..n].to_vec(), seed_k[..n].to_vec(), seed_c[..n].to_vec(), host, target, ab);
        let st = spec.build().unwrap();
        let Some(g) = required_feedback(&st, w) else { return Ok(()); };
        let s = Complex64::new(0.0, w);
        let with_dr = response(&st, s, g).unwrap();
        // rounding in the closed loop's response is amplified by 1 / |1 - G P_sb| (the loop's
        // distance from a pole at i w): the residual is zero to that rounding
        let t = transfers(&st, s).unwrap();
        let amplification = 1.0 / (Complex64::new(1.0, 0.0) - g * t.sb).norm();
        let scale = t.td.norm() * amplification.max(1.0);
        prop_assert!(with_dr[target].norm() <= 1e-11 * scale, "{} of {}", with_dr[target].norm(), scale);
        let x = direct(&st, s, g);
        let size = with_dr.iter().map(|x| x.norm()).fold(0.0, f64::max);
        for (a, b) in with_dr.iter().zip(&x) {
            prop_assert!((a - b).norm() <= 1e-11 * size * amplification.max(1.0), "{a} vs {b}");
        }
        // branches: g e^{-i w tau} = G for both signs, spaced by 2 pi / w
        for law in [LawChoice::Position { branches: 3 }, LawChoice::PositionVelocity { h: 0.01, kd: 1.0 }] {
            for b in realisations(g, w, law) {
                let realised = b.feedback(s);
                prop_assert!((realised - g).norm() <= 1e-12 * g.norm(), "{realised} vs {g}");
                prop_assert!(b.tau >= 0.0);
            }
        }
        let taus: Vec<f64> = realisations(g, w, LawChoice::Position { branches: 3 }).iter().map(|b| b.tau).collect();
        prop_assert!(taus.windows(2).all(|p| p[1] - p[0] < 2.0 * std::f64::consts::PI / w * (1.0 + 1e-12)));
    }
}

#[test]
fn bad_structures_name_the_field() {
    let base = || {
        chain(
            vec![1.0, 1.0],
            vec![100.0, 100.0],
            vec![0.1, 0.1],
            1,
            0,
            (0.2, 0.1, 50.0),
        )
    };
    let e = StructureSpec {
        target: Some(7),
        ..base()
    }
    .build()
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "target = 7: the structure has coordinates 0 to 2"
    );
    let e = StructureSpec {
        masses: Some(vec![1.0, -1.0]),
        ..base()
    }
    .build()
    .unwrap_err();
    assert!(e.to_string().starts_with("masses[1] = -1"), "{e}");
    let e = StructureSpec {
        springs: Some(vec![1.0]),
        ..base()
    }
    .build()
    .unwrap_err();
    assert_eq!(e.to_string(), "springs: expected 2 entries, got 1");
    let e = StructureSpec {
        sensor: Some(Coordinates::Vector(vec![0.0, 0.0, 0.0])),
        ..base()
    }
    .build()
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("sensor = 0: must not be the zero vector"),
        "{e}"
    );
    let m = StructureSpec {
        m: Some(vec![vec![1.0, 2.0], vec![2.0, 1.0]]),
        c: Some(vec![vec![0.0, 0.0], vec![0.0, 0.0]]),
        k: Some(vec![vec![1.0, 0.0], vec![0.0, 1.0]]),
        actuator: Some(Coordinates::Index(0)),
        disturbance: Some(Coordinates::Index(1)),
        sensor: Some(Coordinates::Index(0)),
        target: Some(1),
        ..StructureSpec::default()
    };
    assert_eq!(
        m.build().unwrap_err().to_string(),
        "M is not symmetric positive definite"
    );
    let st = base().build().unwrap();
    let e = design_structure(
        &st,
        f64::NAN,
        LawChoice::Position { branches: 1 },
        1.0,
        &RootSettings::default(),
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("w = NaN"), "{e}");
}

#[test]
fn collocated_absorption_ignores_the_primary_and_errors_act_linearly() {
    use analysis::absorption::{residual_monte_carlo, residual_sensitivity};
    // experiment 2: G = the DR cart's own dynamic stiffness (docs/theory.md 13.2), so errors in
    // the primary's M[0][0], C[0][0], K[0][0] leave it at rest; the cart's own do not
    let file = structure_file("experiment2.toml");
    let st = file.structure.build().unwrap();
    let law = LawChoice::PositionVelocity {
        h: 0.012,
        kd: file.design.kd.unwrap(),
    };
    let d = design_structure(&st, 13.823, law, 4.0, &RootSettings::default()).unwrap();
    let effects = residual_sensitivity(&st, d.design(), d.w, 1.0);
    let get = |name: &str| {
        effects
            .iter()
            .find(|e| e.parameter == name)
            .unwrap()
            .target_ratio
    };
    for primary in ["M[0][0]", "C[0][0]", "K[0][0]"] {
        assert!(get(primary) < 1e-12, "{primary}: {}", get(primary));
    }
    for own in ["M[1][1]", "K[1][1]", "g1", "g2", "tau"] {
        assert!(get(own) > 1e-4, "{own}: {}", get(own));
    }
    // non-collocated: only the resonant substructure (the DR, its host cart 2 and the springs
    // between them) moves the target; cart 0, the target cart and the entries that couple them
    // do not (the target at rest makes their forces on the substructure vanish)
    let file = structure_file("three_carts.toml");
    let st = file.structure.build().unwrap();
    let w = file.design.w.unwrap();
    let d = design_structure(
        &st,
        w,
        LawChoice::Position { branches: 2 },
        1.0,
        &RootSettings::default(),
    )
    .unwrap();
    let small = residual_sensitivity(&st, d.design(), w, 1e-4);
    let smaller = residual_sensitivity(&st, d.design(), w, 1e-6);
    let substructure = [
        "M[2][2]", "M[3][3]", "C[2][2]", "C[2][3]", "C[3][3]", "K[2][2]", "K[2][3]", "K[3][3]",
        "g", "tau",
    ];
    for (a, b) in small.iter().zip(&smaller) {
        assert_eq!(a.parameter, b.parameter);
        if substructure.contains(&a.parameter.as_str()) {
            // zero at no error, so linear in a small one
            let ratio = a.target_ratio / b.target_ratio;
            assert!((ratio - 100.0).abs() < 0.1, "{}: {ratio}", a.parameter);
        } else {
            assert!(
                a.target_ratio < 1e-12,
                "{}: {}",
                a.parameter,
                a.target_ratio
            );
        }
    }
    // Monte Carlo: the same numbers twice (streams per sample), spread inside the extremes
    let one = residual_monte_carlo(&st, d.design(), w, 1.0, 200, 7);
    let two = residual_monte_carlo(&st, d.design(), w, 1.0, 200, 7);
    assert_eq!(one, two);
    let q = one.target_ratio.unwrap();
    assert!(q.min > 0.0 && q.p50 < q.p95 && q.p95 <= q.max);
}

/// The distributed-delay and the acceleration laws on the non-collocated three carts: every
/// branch realises the loop gain the identity asks for (`g K(i w) e^{-i w tau} = G`), the
/// chosen loop's certified abscissa is its rightmost root by an independent rectangle count
/// (the acceleration loop is neutral, `H = M^-1 A` on the velocities, and strongly stable), and
/// simulated (the window's delay interpolated; the neutral method of steps) the target comes to
/// rest once the transients (`e^{-0.161 t}`, `e^{-0.081 t}`) have decayed by 1e-7.
#[test]
fn the_other_laws_hold_the_non_collocated_target_still() {
    let file = structure_file("three_carts.toml");
    let st = file.structure.build().unwrap();
    let w = file.design.w.unwrap();
    let laws = [
        (
            LawChoice::Distributed {
                branches: 2,
                window: 0.05,
            },
            105.0,
        ),
        (LawChoice::Acceleration { branches: 2 }, 205.0),
    ];
    for (law, t_end) in laws {
        let d = design_structure(&st, w, law, 1.0, &RootSettings::default()).unwrap();
        assert_eq!(d.status.name(), "verified", "{law:?}");
        let g_req = required_feedback(&st, w).unwrap();
        let s = Complex64::new(0.0, w);
        for b in &d.branches {
            assert!(
                (b.feedback(s) - g_req).norm() < 1e-12 * g_req.norm(),
                "{b:?}"
            );
        }
        let target = d.residual_amplitudes[st.target] / d.passive_amplitudes[st.target];
        assert!(target < 1e-12, "{law:?}: {target}");
        let b = d.design();
        let tds = st.tds(b.terms(&st)).unwrap();
        let det = Determinant::new(&tds);
        if matches!(law, LawChoice::Acceleration { .. }) {
            assert!(b.acceleration);
            assert_eq!(tds.neutral.len(), 1);
            assert!(det.strong_abscissa_bound().unwrap() < 0.0);
        } else {
            assert_eq!(d.window, Some(0.05));
        }
        let region = Region::new(-1.0, 1.0, 0.0, 60.0).unwrap();
        let r = find_roots(&det, &region, &RootSettings::default()).unwrap();
        assert_eq!(r.status, Status::Verified);
        let right = r
            .roots
            .iter()
            .map(|x| x.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (right - b.spectral_abscissa.unwrap()).abs() < 1e-9,
            "{law:?}: {right}"
        );
        assert!(right < 0.0);
        let setup = TimeSetup {
            amplitude: 1.0,
            w,
            t_on: 5.0,
            t_end,
            max_dt: 1e-4,
        };
        let sim = time_response(&st, b, &setup).unwrap();
        assert!(
            sim.ratio < 1e-5,
            "{law:?}: target at {} of passive",
            sim.ratio
        );
    }
    // a window of whole periods of w cannot act there
    let whole = LawChoice::Distributed {
        branches: 1,
        window: 2.0 * std::f64::consts::PI / w,
    };
    let e = design_structure(&st, w, whole, 1.0, &RootSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("whole number of periods"), "{e}");
}

/// The worst-case receptances of the three-cart design (`design --structure`): each certified
/// peak is the maximum of the independent frequency response of the absorption identity (32)
/// (`frequency_response`, `|response| / amplitude`) on a fine grid around it, to 1e-7, and no
/// grid point exceeds the proved upper bound; the DR lowers the target's peak.
#[test]
fn structure_receptances_are_the_identity_responses_peaks() {
    use analysis::absorption::frequency_response;
    use analysis::hinf::{HinfSettings, HinfStatus, structure_receptances};
    let file = structure_file("three_carts.toml");
    let st = file.structure.build().unwrap();
    let d = design_structure(
        &st,
        28.0,
        LawChoice::Position { branches: 5 },
        1.0,
        &RootSettings::default(),
    )
    .unwrap();
    let settings = HinfSettings {
        rtol: 1e-8,
        ..HinfSettings::default()
    };
    let r = structure_receptances(&st, &d, &settings).unwrap();
    assert_eq!(
        r.iter().map(|x| x.mass.as_str()).collect::<Vec<_>>(),
        ["target", "host"]
    );
    for (e, k) in r.iter().zip([st.target, st.host.unwrap()]) {
        for (peak, on) in [(&e.law_on, true), (&e.law_off, false)] {
            assert_eq!(peak.status, HinfStatus::Verified);
            let w = peak.frequency.unwrap();
            let scan = frequency_response(&st, &d, (w - 0.05, w + 0.05), 20_001);
            let top = scan
                .iter()
                .map(|(_, passive, dr)| if on { dr[k] } else { passive[k] } / d.amplitude)
                .fold(0.0, f64::max);
            assert!(
                (top - peak.norm).abs() <= 1e-7 * peak.norm,
                "{} {on}: {top} vs {peak:?}",
                e.mass
            );
            assert!(top <= peak.upper * (1.0 + 1e-12));
        }
    }
    assert!(r[0].law_on.norm < r[0].law_off.norm);
}
