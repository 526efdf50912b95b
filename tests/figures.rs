//! `drtk figures` and the figures of `drtk paper`: every figure renders to SVG and PNG from
//! saved results, with its labels and series; PNGs have their size and are not blank; bad
//! inputs name the file; no system font is needed.

mod common;

use common::{drtk, drtk_env, ok, table_one, tmp};
use std::path::Path;

/// Size and pixel statistics of a PNG: (width, height, fraction of non-white pixels, distinct
/// colours).
fn png_stats(path: &Path) -> (u32, u32, f64, usize) {
    let img = image::open(path).unwrap().to_rgb8();
    let (w, h) = img.dimensions();
    let mut colours = std::collections::HashSet::new();
    let mut ink = 0usize;
    for p in img.pixels() {
        colours.insert(p.0);
        if p.0 != [255, 255, 255] {
            ink += 1;
        }
    }
    (w, h, ink as f64 / (w * h) as f64, colours.len())
}

fn check(dir: &Path, name: &str, size: (u32, u32), labels: &[(&str, usize)], polylines: usize) {
    let svg = std::fs::read_to_string(dir.join(format!("{name}.svg")))
        .unwrap_or_else(|e| panic!("{name}.svg: {e}"));
    for (label, count) in labels {
        let n = svg.matches(label).count();
        assert!(
            n >= *count,
            "{name}.svg: '{label}' {n} times, expected {count}"
        );
    }
    let lines = svg.matches("<polyline").count();
    assert!(
        lines >= polylines,
        "{name}.svg: {lines} polylines, expected {polylines}"
    );
    let (w, h, ink, colours) = png_stats(&dir.join(format!("{name}.png")));
    assert_eq!((w, h), size, "{name}.png size");
    assert!(
        ink > 0.02 && ink < 0.7,
        "{name}.png: {ink} of the pixels drawn"
    );
    assert!(colours > 8, "{name}.png: {colours} colours");
}

#[test]
fn the_paper_figures_are_drawn_by_drtk_paper() {
    let dir = tmp("paper");
    let out = dir.to_str().unwrap();
    let text = ok(&drtk(&["paper", "--out", out]));
    assert!(text.contains("gamma.svg, gamma.png"), "{text}");
    let p = dir.join("paper");
    check(
        &p,
        "gamma",
        (640, 880),
        &[
            ("b₁ = g₁/m (1/s²)", 2),
            ("b₂ = g₂/m (1/s)", 2),
            ("ωd = 13.823 rad/s", 1),
            ("ωd = 16.537 rad/s", 1),
            ("∂Γ", 1),
            // the numbers of roots the curves move
            ("1 root (s = 0)", 1),
            ("2 roots", 2),
        ],
        4,
    );
    // experiment 1: one figure per design, ideal and as implemented in both panels
    for wd in ["13.823", "16.537"] {
        check(
            &p,
            &format!("experiment1_wd{wd}"),
            (1280, 640),
            &[
                ("x (mm)", 1),
                ("u (N)", 1),
                ("t (s)", 2),
                ("ideal, ωd", 2),
                ("sampled at 1 kHz", 2),
                ("DR on", 2),
            ],
            4,
        );
    }
    check(
        &p,
        "experiment2_w13.823",
        (1280, 640),
        &[
            ("primary alone", 1),
            ("passive absorber", 2),
            ("DR absorber", 2),
        ],
        5,
    );
    // `drtk figures` draws the same from the saved files, byte for byte
    let again = dir.join("again");
    ok(&drtk(&[
        "figures",
        "--from",
        p.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]));
    for f in ["gamma.svg", "gamma.png", "experiment1_wd13.823.png"] {
        assert_eq!(
            std::fs::read(p.join(f)).unwrap(),
            std::fs::read(again.join(f)).unwrap(),
            "{f}"
        );
    }
    // no system fonts: an empty font configuration changes nothing
    let bare = dir.join("bare");
    let empty = dir.join("fonts.conf");
    std::fs::write(&empty, "<?xml version=\"1.0\"?><fontconfig></fontconfig>").unwrap();
    ok(&drtk_env(
        &[
            "figures",
            "--from",
            p.to_str().unwrap(),
            "--out",
            bare.to_str().unwrap(),
            "--format",
            "png",
        ],
        &[
            ("FONTCONFIG_FILE", empty.to_str().unwrap()),
            ("XDG_DATA_HOME", "/nonexistent"),
            ("HOME", "/nonexistent"),
        ],
    ));
    assert_eq!(
        std::fs::read(p.join("gamma.png")).unwrap(),
        std::fs::read(bare.join("gamma.png")).unwrap()
    );
    assert!(!bare.join("gamma.svg").exists());
    // one-column and two-column sizes, and every figure's data beside it as CSV: the curves
    // at full resolution (the gamma polygon's vertices as in gamma.csv), finite numbers only
    let sized = dir.join("sized");
    for (size, width) in [("one-column", 640), ("two-column", 1280)] {
        let out = sized.join(size);
        ok(&drtk(&[
            "figures",
            "--from",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--size",
            size,
        ]));
        for name in ["gamma", "experiment1_wd13.823", "experiment2_w16.537"] {
            let (w, h, _, _) = png_stats(&out.join(format!("{name}.png")));
            assert_eq!(w, width, "{size} {name}");
            assert!((480..=920).contains(&h), "{size} {name}: height {h}");
        }
    }
    let data = std::fs::read_to_string(sized.join("one-column/gamma.data.csv")).unwrap();
    let mut lines = data.lines();
    assert_eq!(lines.next(), Some("panel,kind,series,label,x,y,z"));
    let gamma_rows = std::fs::read_to_string(p.join("gamma.csv"))
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("0,"))
        .count();
    let boundary = data.lines().filter(|l| l.starts_with("0,line,0,")).count();
    // the polygon closed by its first vertex
    assert_eq!(boundary, gamma_rows + 1);
    for l in data.lines().skip(1) {
        for field in l.rsplit(',').take(3) {
            assert!(
                field.is_empty() || field.parse::<f64>().is_ok_and(f64::is_finite),
                "{l}"
            );
        }
    }
    let out = drtk(&["figures", "--from", p.to_str().unwrap(), "--size", "10x10"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--size '10x10'"));
    std::fs::remove_dir_all(&dir).ok();
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn every_other_figure_renders_from_small_fixtures() {
    let dir = tmp("fixtures");
    let sens = dir.join("sens");
    write(
        &sens.join("sensitivity.csv"),
        "parameter,value,d_re,d_im,d_re_per_percent,d_im_per_percent\nm,1.861,0.037,-3.19,0.0007,-0.059\nc,2.495,-0.23,-0.0027,-0.0058,-6.7e-5\ng2,-25.37,-0.228,0.035,0.058,-0.009\n",
    );
    let mut mc = String::from(
        "index,error_m_percent,growth_rate,frequency,decay_margin,rhp_count,stable,status,residual_amplitude,coupled_stable\n",
    );
    for i in 0..400 {
        let g = ((i * 37) % 400) as f64 / 400.0 - 0.5;
        mc += &format!(
            "{i},{g},{},13.8,-288,0,{},verified,{},true\n",
            0.2 * g,
            g < 0.0,
            1e-4 * (1.0 + g)
        );
    }
    write(&sens.join("monte_carlo.csv"), &mc);
    write(
        &sens.join("sampled.csv"),
        "fs_hz,velocity,cutoff_hz,latency,growth_rate\n500,difference,,0,-0.0133\n1000,difference,,0,-0.0066\n2000,difference,,0,-0.0033\n500,filtered,100,0,-0.035\n1000,filtered,100,0,-0.028\n2000,filtered,100,0,-0.025\n",
    );
    let mut map = String::from("h,zeta_bar,wd,decay_margin,rhp_count,w_hat,floor,status\n");
    for h in [0.006, 0.009, 0.012] {
        for z in [0.3, 0.5] {
            for k in 0..10 {
                let wd = 5.0 + 10.0 * k as f64;
                let (dm, rhp) = if wd < 60.0 {
                    (-100.0 * (1.0 + z) - wd, 0)
                } else {
                    (f64::NAN, 2)
                };
                let dm = if dm.is_nan() {
                    String::new()
                } else {
                    dm.to_string()
                };
                map += &format!(
                    "{h},{z},{wd},{dm},{rhp},{},{},verified\n",
                    1.0 / h,
                    -5.0 / h
                );
            }
        }
    }
    write(&dir.join("maps/map.csv"), &map);
    let mut frf = String::from("omega,measured_re,measured_im,fit_re,fit_im,peak_re,peak_im\n");
    for i in 1..100 {
        let w = 0.3 * i as f64;
        let (a, b) = (355.6 - 1.861 * w * w, 2.495 * w);
        let d = a * a + b * b;
        frf += &format!(
            "{w},{},{},{},{},{},{}\n",
            a / d,
            -b / d,
            a / d,
            -b / d,
            a / d,
            -b / d
        );
    }
    write(&dir.join("ident/frf.csv"), &frf);
    let out = dir.join("fig");
    let text = ok(&drtk(&[
        "figures",
        "--from",
        dir.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    assert_eq!(text.lines().count(), 18, "{text}"); // 6 figures, 2 formats and the data
    check(
        &out.join("sens"),
        "sensitivity",
        (640, 640),
        &[
            ("growth rate (1/s)", 1),
            ("frequency shift (rad/s)", 1),
            ("g2", 2),
        ],
        0,
    );
    check(
        &out.join("sens"),
        "monte_carlo",
        (640, 640),
        &[
            ("growth rate Re s* (1/s)", 1),
            ("primary residual amplitude (mm)", 1),
            ("sustained", 1),
        ],
        1,
    );
    check(
        &out.join("sens"),
        "sampled",
        (640, 460),
        &[
            ("sampling rate", 1),
            ("difference", 1),
            ("filter 100 Hz", 1),
        ],
        2,
    );
    check(
        &out.join("maps"),
        "admissible_map_h_wd",
        (640, 460),
        &[("decay margin (1/s)", 1), ("Theorem 1", 1), ("ζ̄ = 0.5", 1)],
        1,
    );
    check(
        &out.join("maps"),
        "admissible_map_zeta_wd",
        (640, 460),
        &[("h = 9 ms", 1)],
        1,
    );
    check(
        &out.join("ident"),
        "frf",
        (640, 640),
        &[
            ("|X/U| (mm/N)", 1),
            ("phase (°)", 1),
            ("least-squares fit", 2),
        ],
        6,
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_inputs_name_the_file() {
    let dir = tmp("bad");
    write(
        &dir.join("gamma.csv"),
        "branch,w,b1,b2,rhp_side\n0,0,abc,1,0\n0,1,2,3,0\n",
    );
    let out = drtk(&[
        "figures",
        "--from",
        dir.to_str().unwrap(),
        "--out",
        dir.join("f").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("gamma.csv, line 2") && err.contains("'abc' is not a number"),
        "{err}"
    );
    write(&dir.join("gamma.csv"), "branch,w,b2\n0,0,1\n");
    let out = drtk(&[
        "figures",
        "--from",
        dir.to_str().unwrap(),
        "--out",
        dir.join("f").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("gamma.csv") && err.contains("no column 'b1'"),
        "{err}"
    );
    let out = drtk(&["figures", "--from", "/nonexistent/results"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/results"));
    let out = drtk(&[
        "figures",
        "--from",
        dir.to_str().unwrap(),
        "--format",
        "pdf",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown format 'pdf'"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The structure study's two figures (`drtk design --structure --out`) and the sampled heat map
/// of `drtk map --sampled`, drawn by `drtk figures`.
#[test]
fn structure_and_sampled_map_figures_are_drawn() {
    let dir = common::tmp("figures-structure");
    let study = dir.join("carts");
    let o = common::drtk(&[
        "design",
        "--structure",
        "data/structures/three_carts.toml",
        "--t-end",
        "40",
        "--out",
        study.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let map = dir.join("map.csv");
    let o = common::drtk(&table_one(
        "map",
        &[
            "--h",
            "0.004:0.012:5",
            "--zeta-bar",
            "0.5",
            "--wd",
            "2:40:20",
            "--sampled",
            "fs=1000,fc=100",
            "--out",
            map.to_str().unwrap(),
        ],
    ));
    assert!(o.status.success());
    let figs = dir.join("fig");
    let o = common::drtk(&[
        "figures",
        "--from",
        dir.to_str().unwrap(),
        "--out",
        figs.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check(
        &figs.join("carts"),
        "structure_response",
        (640, 640),
        &[
            ("target q1", 1),
            ("host q2", 1),
            ("with DR", 2),
            ("passive", 2),
        ],
        4,
    );
    check(
        &figs.join("carts"),
        "structure_time",
        (1280, 640),
        &[("target q1", 1), ("DR on", 2)],
        2,
    );
    check(
        &figs,
        "admissible_map_h_wd_sampled",
        (640, 460),
        &[("nominal gains", 1), ("delay h (ms)", 1)],
        0,
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_stability_chart_is_drawn_from_chart_out() {
    let dir = common::tmp("figures-chart");
    let file = dir.join("two.json");
    // s + 0.5 + e^{-s t1} + 0.8 e^{-s t2}: four crossing curves, six regions in [0, 6]^2
    write(
        &file,
        r#"{"delays": [0, {t1}, {t2}], "coefs": [[0.5, 1], [1], [0.8]]}"#,
    );
    let out = dir.join("chart");
    ok(&drtk(&[
        "chart",
        "--qp",
        file.to_str().unwrap(),
        "--x",
        "t1=0:6",
        "--y",
        "t2=0:6",
        "--out",
        out.to_str().unwrap(),
    ]));
    let figs = dir.join("fig");
    ok(&drtk(&[
        "figures",
        "--from",
        dir.to_str().unwrap(),
        "--out",
        figs.to_str().unwrap(),
    ]));
    check(
        &figs.join("chart"),
        "stability_chart",
        (640, 460),
        // the region counts as text of their own: beside the ticks 0, 2, 4 of both axes and the
        // colour bar, one region reads 0, three 2 and one 4
        &[
            ("t1", 1),
            ("t2", 1),
            ("verified", 1),
            ("a root enters Re s &gt; 0 as t1 grows", 1),
            ("a root leaves Re s &gt; 0 as t1 grows", 1),
            (">\n0\n<", 4),
            (">\n2\n<", 6),
            (">\n4\n<", 4),
        ],
        4,
    );
}
