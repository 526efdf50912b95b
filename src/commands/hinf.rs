//! `drtk hinf`: the H-infinity norm of an input-output system file, its strong norm, the
//! stability it rests on and the distance to instability (`docs/theory.md` section 17).

use crate::report::sig;
use analysis::hinf::{
    Distance, HinfNorm, HinfSettings, HinfStatus, IoSpec, IoSystem, PseudospectralAbscissa,
    distance_to_instability, hinf_norm, pseudospectral_abscissa,
};
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// `drtk hinf` flags.
#[derive(Debug, Clone, Args)]
pub struct HinfCommand {
    /// The system (.json or .toml): `A`, `hA`, `B`, `hB`, `C`, `hC`, `D`, `hD` in
    /// TDS-CONTROL's layout (`x' = sum A_i x(t - hA_i) + sum B_j u(t - hB_j)`,
    /// `y = sum C_k x(t - hC_k) + sum D_l u(t - hD_l)`), optionally `E` (`E x' = ...`,
    /// possibly singular) and neutral `H`, `hH` (`+ sum H_k x'(t - hH_k)` on the left).
    file: PathBuf,
    /// Relative tolerance of the certificate (the proved upper bound within it of the norm).
    #[arg(long, default_value_t = HinfSettings::default().rtol)]
    rtol: f64,
    /// Also the distance to instability, with these weights on the `A_i` (one per term, in
    /// the file's order; `--distance` alone: all 1).
    #[arg(long, value_name = "W1,W2,...", num_args = 0..=1, default_missing_value = "")]
    distance: Option<String>,
    /// Also the EPS-pseudospectral abscissa (the rightmost real part that perturbations
    /// `||dA_i|| <= EPS w_i` can give a root), with the weights of --distance (else all 1).
    #[arg(long, value_name = "EPS")]
    pseudospectral: Option<f64>,
    /// Read FILE as a `roots --tds` system (the mechanical form `M`, `C`, `K`, `feedback`,
    /// with the force's distribution `input`) and take the gain from that force to these
    /// states (`0,2`; for the mechanical form `k < dofs` is the displacement `q_k`: the
    /// receptance).
    #[arg(long, value_name = "K1,K2,...", value_delimiter = ',')]
    output: Vec<usize>,
    /// With --output: without the file's feedback terms (the structure with the DR off).
    #[arg(long, requires = "output")]
    passive: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// What `drtk hinf --json` prints.
#[derive(Debug, Serialize)]
struct HinfOutput<'a> {
    hinf: &'a HinfNorm,
    distance: Option<&'a Distance>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pseudospectral: Option<&'a PseudospectralAbscissa>,
    input_sha256: String,
}

fn weights(text: &str) -> anyhow::Result<Option<Vec<f64>>> {
    if text.trim().is_empty() {
        return Ok(None);
    }
    text.split(',')
        .map(|w| {
            w.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .with_context(|| format!("--distance '{text}': '{w}' is not a finite number"))
        })
        .collect::<anyhow::Result<Vec<f64>>>()
        .map(Some)
}

/// Runs `drtk hinf`; whether everything printed is proved (exit 1 otherwise, and for an
/// unstable system, whose norm is infinite).
pub fn run(cmd: &HinfCommand) -> anyhow::Result<bool> {
    let path = &cmd.file;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let origin = path.display().to_string();
    let json = crate::io::is_json(path)?;
    let sys = if cmd.output.is_empty() {
        let spec: IoSpec =
            sweeps::family::parse_text(&origin, &text, json).map_err(anyhow::Error::msg)?;
        spec.to_system()
            .with_context(|| format!("{origin}: invalid system"))?
    } else {
        let mut spec: analysis::model::SystemSpec =
            sweeps::family::parse_text(&origin, &text, json).map_err(anyhow::Error::msg)?;
        if cmd.passive {
            spec.feedback.clear();
        }
        let tds = spec
            .to_tds()
            .with_context(|| format!("{origin}: invalid system"))?;
        IoSystem::from_tds(&tds, &cmd.output).with_context(|| format!("{origin}: --output"))?
    };
    let settings = HinfSettings {
        rtol: cmd.rtol,
        ..HinfSettings::default()
    };
    let norm = hinf_norm(&sys, &settings)?;
    let distance = match &cmd.distance {
        Some(w) => Some(distance_to_instability(
            &sys,
            weights(w)?.as_deref(),
            &settings,
        )?),
        None => None,
    };
    let pseudospectral = match cmd.pseudospectral {
        Some(eps) => {
            let w = cmd.distance.as_deref().map(weights).transpose()?.flatten();
            Some(pseudospectral_abscissa(&sys, eps, w.as_deref(), &settings)?)
        }
        None => None,
    };
    // a strong bound the algebraic part cannot give is infinite: printed, never exit 0
    let proved = norm.status == HinfStatus::Verified
        && norm.strong_upper.is_finite()
        && distance
            .as_ref()
            .is_none_or(|d| d.status == HinfStatus::Verified)
        && pseudospectral
            .as_ref()
            .is_none_or(|p| p.status == HinfStatus::Verified);
    if cmd.json {
        if norm.status == HinfStatus::Unstable {
            // JSON has no infinity: the verdict alone, and exit 1
            println!(
                "{}",
                serde_json::json!({"status": "unstable", "stability": norm.stability})
            );
            return Ok(false);
        }
        let out = HinfOutput {
            hinf: &norm,
            distance: distance.as_ref(),
            pseudospectral: pseudospectral.as_ref(),
            input_sha256: crate::io::file_sha256(path)?,
        };
        println!("{}", serde_json::to_string(&out)?);
    } else {
        print!("{}", render(&norm, distance.as_ref()));
        if let Some(p) = &pseudospectral {
            println!(
                "pseudospectral abscissa (eps = {}): {} (at w = {}), proved in [{}, {}]: {}",
                p.epsilon,
                sig(p.abscissa, 12),
                sig(p.frequency, 8),
                sig(p.abscissa, 12),
                sig(p.upper, 12),
                p.status.name()
            );
        }
    }
    Ok(proved)
}

fn render(n: &HinfNorm, d: Option<&Distance>) -> String {
    let mut s = String::new();
    let st = &n.stability;
    match st.spectral_abscissa {
        Some(a) => s.push_str(&format!(
            "state equation: spectral abscissa {} (every root with Re s >= {} found: {})\n",
            sig(a, 10),
            sig(st.floor, 6),
            st.status
        )),
        None if st.floor.is_finite() => s.push_str(&format!(
            "state equation: no root with Re s >= {} ({})\n",
            sig(st.floor, 6),
            st.status
        )),
        None => s.push_str("no state: G = D\n"),
    }
    if n.status == HinfStatus::Unstable {
        s.push_str("unstable: the H-infinity norm is infinite\n");
        return s;
    }
    let at = n
        .frequency
        .map_or(" (approached as w -> inf)".to_string(), |w| {
            format!(" at w = {}", sig(w, 8))
        });
    s.push_str(&format!(
        "H-infinity norm: {}{at}, proved in [{}, {}]: {}\n",
        sig(n.norm, 12),
        sig(n.lower, 12),
        sig(n.upper, 12),
        n.status.name()
    ));
    s.push_str(&format!(
        "strong norm (small changes of the delays): {} (at most {}); feedthrough sup {}\n",
        sig(n.strong, 12),
        sig(n.strong_upper, 12),
        sig(n.feedthrough, 12)
    ));
    if let Some(d) = d {
        match d.status {
            HinfStatus::Unstable => s.push_str("distance to instability: 0 (unstable)\n"),
            _ => s.push_str(&format!(
                "distance to instability: {} at w = {}, proved in [{}, {}]: {}\n",
                sig(d.distance, 12),
                sig(d.frequency.unwrap_or(f64::NAN), 8),
                sig(d.lower, 12),
                sig(d.upper, 12),
                d.status.name()
            )),
        }
    }
    s.push_str(&format!("{} frequencies sampled\n", n.evaluations));
    s
}
