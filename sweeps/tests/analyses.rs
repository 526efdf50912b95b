//! Each sweep analysis at a point against the library computation it stands for (or a closed
//! form), every example spec's first point as a full row of finite cells, and the refusals of
//! a spec whose analysis cannot run.

use analysis::design::{DesignInput, design};
use analysis::parameter::Parameter;
use analysis::plant::Plant;
use sweeps::analyses::{Analysis, Cell, Outcome, State};
use sweeps::plan::Plan;
use sweeps::point::Point;
use sweeps::spec::Spec;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// The analysis `name` with `[settings]` `settings`, over the paper's plant at `h`, `wd`.
fn paper(name: &str, settings: &str) -> Result<Analysis, String> {
    let text = format!(
        "analysis = \"{name}\"\n[fixed]\nm = 1.861\nc = 2.495\nk = 355.6\nh = 0.012\n\
         [[axis]]\nname = \"wd\"\nvalues = [13.823]\n[settings]\n{settings}\n\
         [output]\ndir = \"out/x\"\n"
    );
    let spec = Spec::parse(&text, "test.toml").map_err(|e| e.to_string())?;
    Analysis::new(&spec).map_err(|e| e.to_string())
}

fn point() -> Point {
    Point::from_values(&[
        (Parameter::M, 1.861),
        (Parameter::C, 2.495),
        (Parameter::K, 355.6),
        (Parameter::H, 0.012),
        (Parameter::Wd, 13.823),
    ])
}

fn number(o: &Outcome, columns: &[String], name: &str) -> f64 {
    let i = columns.iter().position(|c| c == name).expect(name);
    match o.values[i] {
        Cell::Number(x) | Cell::Maybe(Some(x)) => x,
        ref other => panic!("{name}: {other:?}"),
    }
}

fn evaluate(a: &Analysis, p: &Point) -> Outcome {
    let out = a.evaluate(p, &mut State::default()).unwrap();
    assert_eq!(out.values.len(), a.columns().len());
    out
}

#[test]
fn design_analyses_report_the_library_design_and_its_certified_roots() {
    let d = design(
        &Plant::new(1.861, 2.495, 355.6).unwrap(),
        &DesignInput::new(0.012, 13.823),
    )
    .unwrap();
    // roots: the design's gains and its decay margin, the pair on the axis
    let roots = paper("roots", "").unwrap();
    let out = evaluate(&roots, &point());
    let cols = roots.columns();
    assert_eq!(out.status, "verified");
    for (name, x) in [("g1", d.g1), ("g2", d.g2), ("kd", d.kd)] {
        assert_eq!(number(&out, &cols, name).to_bits(), x.to_bits(), "{name}");
    }
    let dm = analysis::roots::decay_margin(
        &d.quasipolynomial(),
        d.wd,
        -5.0 / d.h,
        &analysis::roots::RootSettings::default(),
    )
    .unwrap();
    assert!((number(&out, &cols, "decay_margin") - dm.margin.unwrap()).abs() < 1e-10);
    assert!(number(&out, &cols, "pair_re").abs() < 1e-12);
    // sensitivity: the library's per-percent derivatives, in Parameter::LOOP order
    let sens = paper("sensitivity", "").unwrap();
    let out = evaluate(&sens, &point());
    let s = analysis::sensitivity::root_sensitivities(&d);
    for (r, p) in s.iter().zip(Parameter::LOOP) {
        let got = number(&out, &sens.columns(), &format!("growth_per_percent_{p}"));
        assert_eq!(got.to_bits(), r.d_re_per_percent.to_bits());
    }
    // simulation: the designed pair sustains, at wd
    let sim = paper("simulation", "").unwrap();
    let out = evaluate(&sim, &point());
    assert!(number(&out, &sim.columns(), "growth_rate").abs() < 1e-3);
    assert!((number(&out, &sim.columns(), "frequency") - 13.823).abs() < 1e-3);
}

#[test]
fn the_acceleration_law_has_its_closed_form_gain_and_delay() {
    let law = paper("law", "law = \"acceleration\"").unwrap();
    let out = evaluate(&law, &point());
    let (m, c, k, w) = (1.861f64, 2.495f64, 355.6f64, 13.823f64);
    // g = |m w^2 - k - i c w| / w^2, tau = (-arg(m w^2 - k - i c w) mod 2 pi) / w (section 14)
    let z = analysis::Complex64::new(m * w * w - k, -c * w);
    let g = z.norm() / (w * w);
    let tau = (-z.arg()).rem_euclid(2.0 * std::f64::consts::PI) / w;
    assert!((number(&out, &law.columns(), "g") - g).abs() < 1e-12 * g);
    let t = number(&out, &law.columns(), "tau");
    let branch = (t - tau) / (2.0 * std::f64::consts::PI / w);
    assert!((branch - branch.round()).abs() < 1e-9, "tau {t} vs {tau}");
}

#[test]
fn every_example_spec_gives_a_full_row_of_finite_cells_at_its_first_point() {
    let dir = format!("{ROOT}/sweeps");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if !name.ends_with(".toml") || name == "Cargo.toml" {
            continue;
        }
        // the specs name their files from the repository root
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace("\"data/", &format!("\"{ROOT}/data/"));
        let spec = Spec::parse(&text, &name).unwrap_or_else(|e| panic!("{name}: {e}"));
        let analysis = Analysis::new(&spec).unwrap_or_else(|e| panic!("{name}: {e}"));
        let plan = Plan::new(&spec);
        let out = analysis
            .evaluate(&plan.params(0), &mut State::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(out.values.len(), analysis.columns().len(), "{name}");
        assert!(out.values.iter().all(Cell::is_finite), "{name}: {out:?}");
        assert!(out.status != "failed", "{name}");
        seen += 1;
    }
    assert_eq!(seen, 12, "one example per analysis");
}

#[test]
fn a_spec_whose_analysis_cannot_run_is_refused_naming_why() {
    let err = |name: &str, settings: &str| paper(name, settings).unwrap_err();
    assert!(err("roots", "floor_factor = -1.0").contains("floor_factor must be > 0"));
    assert!(err("roots", "flor_factor = 5.0").contains("flor_factor"));
    assert!(err("law", "law = \"magnetic\"").contains("law = \"magnetic\""));
    assert!(err("law", "law = \"distributed\"").contains("needs window"));
    assert!(err("monte_carlo", "samples = 0\nerrors = []").contains("samples must be >= 1"));
    assert!(err("simulation", "t_on = 5.0\nt_end = 4.0").contains("0 <= t_on < t_end"));
    assert!(err("optimise", "free = [\"q\"]").contains("free = \"q\": the choices are"));
    // the admissible map needs zeta_bar, which the paper point does not set
    assert!(err("admissible", "").contains("the admissible analysis needs parameter 'zeta_bar'"));
    assert!(err("structure", "system = \"/nonexistent.json\"").contains("/nonexistent.json"));
}
