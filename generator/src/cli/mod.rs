//! The `icgen` command line (clap derive). `main.rs` only calls [`main`].

mod check;

use std::io::Write;
use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

use crate::Error;

/// icgen — certified interpolating-control code generator for constrained, uncertain
/// linear plants.
///
/// The main job, `icgen --target c LAW.toml -o DIR`, turns a law.toml problem description
/// into self-contained C (or Rust) that evaluates an explicit piecewise-affine control
/// law. Subcommands inspect the stages on the way.
///
/// Exit status: 0 success, 2 invalid input (message on stderr), 1 numerical or internal
/// failure.
#[derive(Debug, Parser)]
#[command(
    name = "icgen",
    version,
    args_conflicts_with_subcommands = true,
    arg_required_else_help = true
)]
pub struct Cli {
    /// Emit code for this target (the main job; needs LAW).
    #[arg(long, value_enum, requires = "law")]
    pub target: Option<Target>,
    /// The law.toml file to generate code for (with --target).
    #[arg(value_name = "LAW", requires = "target")]
    pub law: Option<PathBuf>,
    /// Output directory for the generated files (with --target; default: current directory).
    #[arg(short = 'o', long = "out", value_name = "DIR", requires = "target")]
    pub out: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Code generation targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Target {
    /// C99 source and header, no heap, no libm.
    C,
    /// A `no_std` Rust module.
    Rust,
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
    match (&cli.command, cli.target, &cli.law) {
        (Some(Command::Check { law }), _, _) => {
            let out = std::io::stdout();
            let mut out = out.lock();
            check::check(law, &mut out).map_err(|e| (Some(law.clone()), e))
        }
        (None, Some(target), Some(law)) => {
            // Validate first so that input errors are reported as such.
            crate::spec::load_problem(law).map_err(|e| (Some(law.clone()), e))?;
            let name = match target {
                Target::C => "c",
                Target::Rust => "rust",
            };
            Err((
                Some(law.clone()),
                Error::NotImplemented(format!(
                    "code generation (--target {name}) is not implemented yet; \
                     `icgen check` validates the file"
                )),
            ))
        }
        // clap makes LAW and --target require each other; with neither, show the help.
        (None, _, _) => {
            use clap::CommandFactory;
            let _ = Cli::command().print_help();
            Ok(())
        }
    }
}
