//! `drtk`: the command line of the delayed-resonator toolkit.
//!
//! The binary is thin: it parses arguments, calls `analysis` and `sweeps` and formats the
//! results. Exit codes: 0 success, 1 a run that finished with failures (e.g. a number of the
//! paper not reproduced), 2 bad usage or input (with a one-line message on stderr).

/// `println!` for the whole binary (it shadows the standard one in every module below): a failed
/// write of standard output, e.g. to a full device, ends the run with exit 2 and a message
/// naming "standard output" instead of a panic.
macro_rules! println {
    () => {
        $crate::output::print_or_exit(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::print_or_exit(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` for the whole binary, like [`println!`] here.
macro_rules! print {
    ($($arg:tt)*) => {
        $crate::output::print_or_exit(format_args!($($arg)*))
    };
}

mod commands;
mod config;
mod family;
mod figures;
mod implementation;
mod inputs;
mod io;
mod optimum;
mod output;
mod report;
mod structure_study;
mod tables;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Delayed-resonator toolkit: design, stability, roots and simulations of time-delay systems.
#[derive(Debug, Parser)]
#[command(name = "drtk", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Design a DR (gains g1, g2, virtual damping kd) for a plant, delay and frequency.
    Design(commands::design::DesignCommand),
    /// Reproduce the paper's numbers (and, as they exist, its figures) under out/paper/.
    Paper(commands::paper::PaperCommand),
    /// Read a quasipolynomial file: its type (retarded / neutral), terms, and values q, q'.
    Qp(commands::qp::QpCommand),
    /// Characteristic roots in a region, verified by the argument principle.
    Roots(commands::roots::RootsCommand),
    /// Re-prove a saved `roots --json` result from its input, without the root finder.
    Check(commands::check::CheckCommand),
    /// Trace the stability boundary dGamma in the (b1, b2) plane.
    Boundary(commands::boundary::BoundaryCommand),
    /// Stability chart in two named parameters: crossing curves, regions with certified counts.
    Chart(commands::chart::ChartCommand),
    /// Delay margin and stability switches along one delay, or all delays scaled together.
    Margin(commands::margin::MarginCommand),
    /// H-infinity norm of an input-output system (certified), its strong norm, the distance
    /// to instability.
    Hinf(commands::hinf::HinfCommand),
    /// Stable, strongly stable (neutral), stable only for exact delays, or unstable.
    Stability(commands::stability::StabilityCommand),
    /// Minimise the spectral abscissa, the decay margin or the H-infinity norm over named
    /// parameters, every iterate certified.
    Optimise(commands::optimise::OptimiseCommand),
    /// Map the admissible design space over a grid of (h, zeta_bar, wd), as CSV.
    Map(commands::map::MapCommand),
    /// Simulate one of the paper's experiments (ideal, continuous time), as CSV.
    Simulate(commands::simulate::SimulateCommand),
    /// How the designed root moves with errors in m, c, k, h, g1, g2, kd: first order, Monte
    /// Carlo, worst case, sampled implementation.
    Sensitivity(commands::sensitivity::SensitivityCommand),
    /// Identify m, c, k from step tests and a sine sweep (CSV of t, u, x).
    Identify(commands::identify::IdentifyCommand),
    /// Draw the figures (SVG, PNG) that saved results allow, without recomputing.
    Figures(commands::figures::FiguresCommand),
    /// Parameter studies from a spec file: run (shards, threads, resume), merge, status, slurm.
    Sweep(commands::sweep::SweepCommand),
}

fn main() -> ExitCode {
    // Die quietly like other command-line tools when the reader of stdout goes away
    // (`drtk paper | head`), instead of panicking on the broken pipe.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            // bad usage: one line, the cause first, like every other input error; clap puts
            // what is missing or wrong on the lines after the first, up to "Usage:"
            let text = e.to_string();
            let cause: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
                .collect();
            eprintln!(
                "drtk: error: {}",
                cause.join(" ").trim_start_matches("error: ")
            );
            return ExitCode::from(2);
        }
    };
    let result = match &cli.command {
        Command::Design(cmd) => commands::design::run(cmd),
        Command::Paper(cmd) => commands::paper::run(cmd),
        Command::Qp(cmd) => commands::qp::run(cmd).map(|()| true),
        Command::Roots(cmd) => commands::roots::run(cmd),
        Command::Check(cmd) => commands::check::run(cmd),
        Command::Boundary(cmd) => commands::boundary::run(cmd),
        Command::Chart(cmd) => commands::chart::run(cmd),
        Command::Margin(cmd) => commands::margin::run(cmd),
        Command::Hinf(cmd) => commands::hinf::run(cmd),
        Command::Stability(cmd) => commands::stability::run(cmd),
        Command::Optimise(cmd) => commands::optimise::run(cmd),
        Command::Map(cmd) => commands::map::run(cmd),
        Command::Simulate(cmd) => commands::simulate::run(cmd).map(|()| true),
        Command::Sensitivity(cmd) => commands::sensitivity::run(cmd),
        Command::Sweep(cmd) => commands::sweep::run(cmd),
        Command::Figures(cmd) => commands::figures::run(cmd),
        Command::Identify(cmd) => commands::identify::run(cmd).map(|()| true),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(err) => {
            // Errors are bad input: the whole cause chain on one line.
            let text = format!("{err:#}");
            let one_line: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect();
            let mut line = one_line.join(" ");
            // a binary file quoted back at the user is no message: keep the cause readable
            if line.chars().count() > 400 {
                line = line.chars().take(400).collect::<String>() + " ...";
            }
            eprintln!("drtk: error: {line}");
            ExitCode::from(2)
        }
    }
}
