//! The `icgen` command line (clap derive). `main.rs` only calls [`main`].

mod check;
mod emit;
mod error;
mod law;
mod progress;
mod sets;
mod simulate;
mod svg;

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand, ValueEnum};

use crate::Error;
pub use error::CliError;

/// icgen — certified interpolating-control code generator for constrained, uncertain
/// linear plants.
///
/// icgen reads a law.toml problem description (a polytopic uncertain plant, its
/// constraint sets and the chosen controllers), computes the invariant sets and the
/// explicit law, certifies it, and emits dependency-free C, Rust or IEC 61131-3
/// Structured Text that evaluates it:
///
///   icgen --target c law.toml -o out/
///
/// The subcommands inspect each stage: check, sets, law, verify, simulate.
///
/// Exit status: 0 success, 2 invalid input (message on stderr), 1 numerical or internal
/// failure (or an uncertified law).
#[derive(Debug, Parser)]
#[command(
    name = "icgen",
    version,
    arg_required_else_help = true,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub emit: EmitArgs,
}

/// The main job: `icgen --target c|rust|st LAW.toml [-o DIR] [--allow-uncertified]`.
#[derive(Debug, clap::Args)]
pub struct EmitArgs {
    /// Emit code for TARGET: `c` writes PREFIX.h and PREFIX.c, `rust` writes PREFIX.rs,
    /// `st` writes PREFIX.st (IEC 61131-3 Structured Text, explicit and implicit laws).
    #[arg(long, value_enum, value_name = "TARGET", requires = "law")]
    pub target: Option<TargetArg>,
    /// The law.toml file.
    #[arg(value_name = "LAW", required = true)]
    pub law: Option<PathBuf>,
    /// The output directory (created when missing).
    #[arg(short = 'o', long = "out", value_name = "DIR", default_value = ".")]
    pub out: PathBuf,
    /// Emit the law even when its certificate fails (the banner then says NOT CERTIFIED).
    #[arg(long)]
    pub allow_uncertified: bool,
}

/// `--target c|rust|st`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TargetArg {
    /// C99 (also valid C++): PREFIX.h and PREFIX.c.
    C,
    /// A no_std Rust module: PREFIX.rs.
    Rust,
    /// IEC 61131-3 Structured Text: PREFIX.st, one FUNCTION_BLOCK (explicit and implicit laws).
    St,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Write a commented law.toml to start from (the double integrator of Example 4.1
    /// with interpolating control via LP; every section, with the alternatives as
    /// comments) to FILE, `-` for standard output.
    Init {
        /// Where to write it.
        #[arg(value_name = "FILE", default_value = "law.toml")]
        file: PathBuf,
        /// Overwrite FILE when it exists.
        #[arg(long)]
        force: bool,
    },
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
        /// Also draw the sets as SVG polygons to FILE (projected onto two coordinates when
        /// the plant has more than two states).
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// The two states to draw with --svg, numbered from 1 as in the labels x1 … xn and
        /// the CSV columns: the sets' vertices are projected onto them and their planar
        /// hull is drawn.
        #[arg(long, value_name = "I,J", default_value = "1,2")]
        plot_axes: String,
        /// Whether to list each set's vertices (text and JSON): `auto` lists them for
        /// plants with at most 4 states, where enumeration is quick.
        #[arg(long, value_enum, default_value = "auto")]
        vertices: sets::VertexListing,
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
        /// Also draw the partition as SVG to FILE, each region coloured by its affine law
        /// and numbered by its index (from 0, as in --json); for more than 2 states, its
        /// slice through the point of --slice-at.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// For --svg of a plant with n > 2 states: the states fixed to cut the partition
        /// down to the plane of the other two, e.g. `x3=0.5` (states by number from 1 or
        /// by their `[signals]` name, n - 2 of them, in law.toml's units). Default: x3 … xn
        /// fixed at 0.
        #[arg(
            long,
            value_name = "X=V,...",
            requires = "svg",
            allow_hyphen_values = true
        )]
        slice_at: Option<String>,
    },
    /// Prove recursive feasibility of the explicit law: every region vertex, every model
    /// vertex and every disturbance vertex keep u in U and the successor in the domain,
    /// and c* never increases. Exit 0 only when it holds.
    Verify {
        /// The law.toml file.
        #[arg(value_name = "LAW")]
        law: PathBuf,
        /// Also write the certificate as JSON to FILE (`-`: standard output, instead of
        /// the listing).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Simulate the closed loop from X0: each step the plant is a random convex
    /// combination of the model vertices and w is uniform in W (reproducible by seed).
    /// Prints the constraint violations (exit 1 unless 0), c*(k), the step at which the
    /// state enters Ω_max, the cost and the law's evaluation time. With several law
    /// files of one plant, runs each from X0 with the same model and disturbance
    /// sequence and prints a comparison table.
    Simulate {
        /// The law.toml file, or several of one plant to compare.
        #[arg(value_name = "LAW", required = true, num_args = 1..)]
        law: Vec<PathBuf>,
        /// The initial state, comma-separated (e.g. --x0 -2,3.3284). For an
        /// input-output plant: the realisation's state x = T z (see `icgen check`).
        #[arg(long, value_name = "A,B,...", allow_hyphen_values = true)]
        x0: String,
        /// Number of steps.
        #[arg(long, value_name = "K")]
        steps: usize,
        /// Seed of the model and disturbance sequences.
        #[arg(long, value_name = "S", default_value_t = 1)]
        seed: u64,
        /// The form of the law (default: explicit when the law has one).
        #[arg(long = "law", value_name = "FORM", value_enum)]
        law_form: Option<LawFormArg>,
        /// Report the first step from which |x| <= R (Euclidean norm, state units)
        /// holds to the end of the run.
        #[arg(long, value_name = "R", default_value_t = 0.01)]
        ball: f64,
        /// Write the trajectory as CSV (k,x1..xn,u1..um,c; an input-output plant's
        /// outputs y1..yp after the states) to FILE; with several laws, one file with a
        /// first column naming the law.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Draw the trajectory (over the sets, for 2-state plants) and x(k) (y(k) for an
        /// input-output plant), u(k), c*(k) as SVG to FILE; with several laws, their
        /// trajectories overlaid.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
}

/// `--law implicit|explicit` of `icgen simulate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LawFormArg {
    /// Solve the law's online problem each step (LP (4.10), vertex control's LP, MPC's QP).
    Implicit,
    /// Evaluate the explicit PWA law.
    Explicit,
}

/// Parses the command line, runs it, reports errors on stderr and returns the exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => 0,
        Err((path, e)) => {
            let code = e.exit_code();
            let mut err = std::io::stderr().lock();
            let message = one_line(&e.to_string());
            let _ = match path {
                Some(p) => writeln!(
                    err,
                    "error: {}: {message}",
                    one_line(&p.display().to_string())
                ),
                None => writeln!(err, "error: {message}"),
            };
            code
        }
    }
}

/// Longest error message printed (a message quoting a huge value is cut).
const MESSAGE_MAX_CHARS: usize = 2000;

/// `s` on one line: control characters escaped (so no value can start a second
/// `error:` line), cut after [`MESSAGE_MAX_CHARS`] characters.
fn one_line(s: &str) -> String {
    let mut out = String::new();
    for (count, c) in s.chars().enumerate() {
        if count == MESSAGE_MAX_CHARS {
            out += " …";
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// Runs a parsed command line; an error comes with the file it is about.
pub fn run(cli: &Cli) -> Result<(), (Option<PathBuf>, Error)> {
    let Some(command) = &cli.command else {
        let e = &cli.emit;
        let Some(law) = &e.law else {
            return Err((
                None,
                CliError::Usage("give a law.toml file: icgen --target c LAW.toml".into()).into(),
            ));
        };
        let Some(target) = e.target else {
            return Err((
                Some(law.clone()),
                CliError::Usage(
                    "say what to emit with --target c, --target rust or --target st, or use a subcommand (icgen --help)"
                        .into(),
                )
                .into(),
            ));
        };
        let target = match target {
            TargetArg::C => crate::codegen::Target::C,
            TargetArg::Rust => crate::codegen::Target::Rust,
            TargetArg::St => crate::codegen::Target::St,
        };
        let out = std::io::stdout();
        let mut out = out.lock();
        return emit::emit(law, target, &e.out, e.allow_uncertified, &mut out)
            .map_err(|err| (Some(law.clone()), err));
    };
    match command {
        Command::Init { file, force } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            init(file, *force, &mut out).map_err(|e| (None, e.into()))
        }
        Command::Check { law } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            check::check(law, &mut out).map_err(|e| (Some(law.clone()), e))
        }
        Command::Sets {
            law,
            json,
            svg,
            plot_axes,
            vertices,
        } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            let svg = svg.as_deref().map(|t| (t, plot_axes.as_str()));
            sets::sets(law, json.as_deref(), svg, *vertices, &mut out)
                .map_err(|e| (Some(law.clone()), e))
        }
        Command::Law {
            law,
            json,
            svg,
            slice_at,
        } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            let svg = svg.as_deref().map(|t| (t, slice_at.as_deref()));
            law::law(law, json.as_deref(), svg, &mut out).map_err(|e| (Some(law.clone()), e))
        }
        Command::Simulate {
            law,
            x0,
            steps,
            seed,
            law_form,
            ball,
            csv,
            svg,
        } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            let o = simulate::Options {
                x0,
                steps: *steps,
                seed: *seed,
                form: law_form.map(|f| match f {
                    LawFormArg::Implicit => crate::sim::LawForm::Implicit,
                    LawFormArg::Explicit => crate::sim::LawForm::Explicit,
                }),
                csv: csv.as_deref(),
                svg: svg.as_deref(),
                ball: *ball,
            };
            match law.as_slice() {
                [one] => simulate::simulate(one, &o, &mut out).map_err(|e| (Some(one.clone()), e)),
                several => simulate::compare(several, &o, &mut out),
            }
        }
        Command::Verify { law, json } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            law::verify(law, json.as_deref(), &mut out).map_err(|e| (Some(law.clone()), e))
        }
    }
}

/// The template `icgen init` writes.
pub const INIT_TEMPLATE: &str = include_str!("init_template.toml");

/// `icgen init`: the template to `file` (`-`: `out`), refusing to overwrite unless
/// `force`.
fn init(file: &Path, force: bool, out: &mut dyn Write) -> Result<(), CliError> {
    if file == Path::new("-") {
        let _ = out.write_all(INIT_TEMPLATE.as_bytes());
        return Ok(());
    }
    if file.exists() && !force {
        return Err(CliError::Usage(format!(
            "{} exists; choose another file, or add --force to overwrite it",
            file.display()
        )));
    }
    std::fs::write(file, INIT_TEMPLATE).map_err(CliError::io("write", file))?;
    let _ = writeln!(
        out,
        "wrote {}: a commented law.toml (Example 4.1's plant); next: icgen check {}",
        file.display(),
        file.display()
    );
    Ok(())
}
