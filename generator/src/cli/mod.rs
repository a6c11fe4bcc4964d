//! The `icgen` command line (clap derive). `main.rs` only calls [`main`].

mod check;
mod law;
mod sets;

use std::io::Write;
use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::Error;

/// icgen — certified interpolating-control code generator for constrained, uncertain
/// linear plants.
///
/// icgen reads a law.toml problem description (a polytopic uncertain plant, its
/// constraint sets and the chosen controllers). This version validates problems and
/// prints their summary, computes their invariant sets and explicit laws, and
/// certifies them; code generation follows.
///
/// Exit status: 0 success, 2 invalid input (message on stderr), 1 numerical or internal
/// failure.
#[derive(Debug, Parser)]
#[command(name = "icgen", version, arg_required_else_help = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Validate LAW.toml and print a summary: dimensions, model vertices, constraint sets
    /// (rows and vertices), controllers and law.
    Check {
        /// The law.toml file.
        #[arg(value_name = "LAW")]
        law: PathBuf,
    },
    /// Compute the invariant sets of LAW.toml (Ω_max and C_N or Ω_s) and print them in
    /// minimal normalised H-representation with their vertices.
    Sets {
        /// The law.toml file.
        #[arg(value_name = "LAW")]
        law: PathBuf,
        /// Also write the sets as JSON to FILE (`-`: standard output, instead of the listing).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Compute the explicit law of LAW.toml (PWA partition, merged when law.merge) and
    /// print its affine laws and certificate.
    Law {
        /// The law.toml file.
        #[arg(value_name = "LAW")]
        law: PathBuf,
        /// Also write the law as JSON to FILE (`-`: standard output, instead of the listing).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Prove recursive feasibility of the explicit law: every region vertex, every model
    /// vertex and every disturbance vertex keep u in U and the successor in the domain,
    /// and c* never increases. Exit 0 only when it holds.
    Verify {
        /// The law.toml file.
        #[arg(value_name = "LAW")]
        law: PathBuf,
    },
}

/// Parses the command line, runs it, reports errors on stderr and returns the exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => 0,
        Err((path, e)) => {
            let code = e.exit_code();
            let mut err = std::io::stderr().lock();
            let _ = match path {
                Some(p) => writeln!(err, "error: {}: {e}", p.display()),
                None => writeln!(err, "error: {e}"),
            };
            code
        }
    }
}

/// Runs a parsed command line; an error comes with the file it is about.
pub fn run(cli: &Cli) -> Result<(), (Option<PathBuf>, Error)> {
    match &cli.command {
        Command::Check { law } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            check::check(law, &mut out).map_err(|e| (Some(law.clone()), e))
        }
        Command::Sets { law, json } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            sets::sets(law, json.as_deref(), &mut out).map_err(|e| (Some(law.clone()), e))
        }
        Command::Law { law, json } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            law::law(law, json.as_deref(), &mut out).map_err(|e| (Some(law.clone()), e))
        }
        Command::Verify { law } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            law::verify(law, &mut out).map_err(|e| (Some(law.clone()), e))
        }
    }
}
