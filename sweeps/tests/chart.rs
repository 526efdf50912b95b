//! The `chart` sweep analysis: each point's chart is the library's chart of the same system,
//! its stable share obeys the closed-form bounds of the delayed oscillator, and a spec whose
//! file or axes cannot work is refused when read.

use analysis::chart::{Axis, ChartSettings, chart};
use analysis::parameter::Parameter;
use analysis::quasipoly::Quasipolynomial;
use sweeps::analyses::{Analysis, Cell, State};
use sweeps::point::Point;
use sweeps::spec::Spec;

fn template() -> String {
    format!(
        "{}/../data/systems/oscillator_delay_template.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn spec(settings: &str, fixed: &str) -> Result<Analysis, String> {
    let text = format!(
        "analysis = \"chart\"\n[fixed]\n{fixed}\n[[axis]]\nname = \"c\"\nvalues = [0.5]\n\
         [settings]\n{settings}\n[output]\ndir = \"out/x\"\n"
    );
    let spec = Spec::parse(&text, "chart.toml").map_err(|e| e.to_string())?;
    Analysis::new(&spec).map_err(|e| e.to_string())
}

fn standard() -> String {
    format!(
        "qp = \"{}\"\nx = \"tau[1]=0:3\"\ny = \"g=-2:2\"\nraster = 60\nlines = 4",
        template()
    )
}

fn number(c: &Cell) -> f64 {
    match c {
        Cell::Number(x) => *x,
        Cell::Count(n) => *n as f64,
        other => panic!("not a number: {other:?}"),
    }
}

/// `m s^2 + c s + k + g e^{-tau s}` for m = k = 1: the sweep's columns are the chart's, and
/// the stable share lies between the delay-independent band `|g| < c sqrt(1 - c^2/4)` (stable
/// for every delay: `|g| < min_w |1 - w^2 + i c w|`) and `g > -1` (a real root in the right
/// half-plane below it): 0.242 and 0.75 of the box at c = 0.5.
#[test]
fn each_point_is_the_library_chart_within_the_closed_form_bounds() {
    let analysis = spec(&standard(), "m = 1.0\nk = 1.0").unwrap();
    assert_eq!(
        analysis.columns(),
        [
            "curves",
            "regions",
            "stable_regions",
            "stable_fraction",
            "max_rhp_count",
            "w_max"
        ]
    );
    for c in [0.25, 0.5, 1.0] {
        let p = Point::from_values(&[(Parameter::M, 1.0), (Parameter::C, c), (Parameter::K, 1.0)]);
        let out = analysis.evaluate(&p, &mut State::default()).unwrap();
        assert_eq!(out.status, "verified");
        let family = |q: &[f64]| -> Result<Quasipolynomial, String> {
            Quasipolynomial::new(vec![0.0, q[0]], vec![vec![1.0, c, 1.0], vec![q[1]]])
                .map_err(|e| e.to_string())
        };
        let x = Axis {
            name: "tau[1]".into(),
            lo: 0.0,
            hi: 3.0,
        };
        let y = Axis {
            name: "g".into(),
            lo: -2.0,
            hi: 2.0,
        };
        let settings = ChartSettings {
            raster: 60,
            lines: 4,
            ..ChartSettings::default()
        };
        let direct = chart(&family, &x, &y, &settings).unwrap();
        let v: Vec<f64> = out.values.iter().map(number).collect();
        assert_eq!(out.values[0], Cell::Count(direct.curves.len()));
        assert_eq!(out.values[1], Cell::Count(direct.regions.len()));
        assert_eq!(v[5].to_bits(), direct.w_max.to_bits());
        let band = 2.0 * c * (1.0 - c * c / 4.0).sqrt() / 4.0;
        // a raster cell's share of slack on each side of the band
        let cell = 2.0 / 60.0;
        assert!(
            v[3] >= band - cell && v[3] <= 0.75 + cell,
            "c = {c}: stable share {} outside [{band}, 0.75]",
            v[3]
        );
        assert_eq!(
            out.values[2],
            Cell::Count(1),
            "one stable region at c = {c}"
        );
        assert!(v[4] >= 1.0);
    }
}

/// Refused when read, with the reason: an axis that is also a sweep parameter, a placeholder
/// no parameter sets, the scale of every delay, no file or two, a missing file.
#[test]
fn specs_that_cannot_chart_are_refused_when_read() {
    let cases = [
        (standard(), "m = 1.0", "unknown placeholder {k}"),
        (
            standard().replace("g=-2:2", "k=0:2"),
            "m = 1.0\nk = 1.0",
            "both a chart axis and a sweep parameter",
        ),
        (
            standard().replace("tau[1]=0:3", "scale=0:3"),
            "m = 1.0\nk = 1.0",
            "no placeholder {scale}",
        ),
        (
            standard()
                .replace("qp =", "tds =")
                .replace("\nx", "\nqp = \"a\"\nx"),
            "m = 1.0\nk = 1.0",
            "give one file",
        ),
        (
            standard().replace("oscillator_delay_template", "missing"),
            "m = 1.0\nk = 1.0",
            "missing.toml",
        ),
        (
            standard().replace("raster = 60", "raster = 5"),
            "m = 1.0\nk = 1.0",
            "raster",
        ),
    ];
    for (settings, fixed, why) in cases {
        let err = spec(&settings, fixed).unwrap_err();
        assert!(err.contains(why), "expected '{why}' in: {err}");
    }
}

/// An H-infinity sweep's file and settings are checked when the spec is read.
#[test]
fn hinf_specs_that_cannot_work_are_refused_when_read() {
    let file = format!(
        "{}/../data/systems/plant_force_template.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let fixed = "m = 1.0\nk = 1.0\nh = 0.1\nkd = 0.0";
    let cases = [
        (format!("tds = \"{file}\""), "needs output"),
        (
            format!("system = \"{file}\"\noutput = [0]"),
            "belong to a tds file",
        ),
        (
            format!("tds = \"{file}\"\noutput = [0]\nrtol = 2.0"),
            "rtol",
        ),
        (format!("tds = \"{file}\"\noutput = [5]"), "output"),
        ("output = [0]".to_string(), "give one file"),
    ];
    for (settings, why) in cases {
        let text = format!(
            "analysis = \"hinf\"\n[fixed]\n{fixed}\n[[axis]]\nname = \"c\"\nvalues = [0.5]\n\
             [settings]\n{settings}\n[output]\ndir = \"out/x\"\n"
        );
        // the spec's analysis is checked when it is parsed
        let err = match Spec::parse(&text, "hinf.toml") {
            Err(e) => e.to_string(),
            Ok(spec) => Analysis::new(&spec).unwrap_err().to_string(),
        };
        assert!(err.contains(why), "expected '{why}' in: {err}");
    }
}
