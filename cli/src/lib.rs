//! The `vfc` command line: argument definitions and one module per command.
//! `src/main.rs` only installs the counting allocator and calls [`main`].

/// A line to standard output (see [`out`]).
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::out::write(false, format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// A line to standard error (see [`out`]).
macro_rules! tell {
    ($($arg:tt)*) => {
        $crate::out::write(true, format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// Text to standard error, as written (see [`out`]).
macro_rules! tell_raw {
    ($($arg:tt)*) => {
        $crate::out::write(true, format_args!($($arg)*))
    };
}

pub mod out;

/// An error and its sources, joined by `: ` (`cannot read `x`: no such file`).
pub(crate) fn error_chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut next = e.source();
    while let Some(source) = next {
        out += ": ";
        out += &source.to_string();
        next = source.source();
    }
    out
}

pub mod bench;
pub mod check;
pub mod diff;
pub mod robot;
pub mod run;
pub mod solve;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use vfc::optimizer::BackendKind;

/// Virtual fixtures for robot control.
#[derive(Debug, Parser)]
#[command(name = "vfc", version, about)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Solve one problem given in the JSON tableau form; print the result as JSON.
    ///
    /// Exit code 0 when solved (optimal, infeasible, empty), 1 for a malformed
    /// problem, 2 for a usage or I/O error.
    Solve {
        /// The problem file (`-` for standard input).
        file: PathBuf,
        /// The solver backend.
        #[arg(long, default_value = "dense")]
        backend: BackendKind,
    },
    /// Print a URDF chain's joints and limits, and its tip pose and Jacobian at q.
    ///
    /// Exit code 1 for a malformed URDF or an impossible chain, 2 for a usage or
    /// I/O error (a bad --q, a missing file).
    Robot {
        /// The URDF file.
        urdf: PathBuf,
        /// The chain's tip link (default: down the most actuated branch).
        #[arg(long)]
        tip: Option<String>,
        /// The chain's base link (default: the root link).
        #[arg(long)]
        base: Option<String>,
        /// Joint positions, comma-separated, in chain order (default: zeros).
        #[arg(long, allow_hyphen_values = true)]
        q: Option<String>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Run a scenario: a controller loaded from .vf files against a simulated robot.
    ///
    /// Prints a summary, writes a CSV log (next to the scenario unless --csv) and
    /// with --plot an SVG. Exit code 0 when every cycle was optimal, 1 when some
    /// were not or a .vf file did not load, 2 for a usage or I/O error.
    Run {
        /// The TOML scenario.
        scenario: PathBuf,
        /// Write an SVG plot (next to the scenario, or to the path given).
        #[arg(long)]
        #[allow(clippy::option_option)]
        plot: Option<Option<PathBuf>>,
        /// Where to write the CSV log.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// The solver backend.
        #[arg(long, default_value = "dense")]
        backend: BackendKind,
    },
    /// Check .vf files: names, types, units, dimensions, constants.
    ///
    /// Exit code 0 when clean, 1 on errors (or warnings under --deny warnings),
    /// 2 on a usage or I/O error.
    Check {
        /// The files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// The robot: a TOML manifest or a URDF (overrides the files' `robot`).
        #[arg(long)]
        robot: Option<PathBuf>,
        /// A frame the application adds to `--robot`'s (a goal, a tool, a
        /// table), over all its joints; repeatable.
        #[arg(long = "frame", value_name = "NAME", requires = "robot")]
        frames: Vec<String>,
        /// A sensor the application adds to `--robot`'s, `NAME:KIND` with
        /// KIND wrench, force, torque, scalar or `vector[k]`; repeatable.
        #[arg(long = "sensor", value_name = "NAME:KIND", requires = "robot")]
        sensors: Vec<String>,
        /// Output format.
        #[arg(long, value_enum, default_value = "human")]
        format: check::Format,
        /// `--deny warnings` makes warnings fail the check.
        #[arg(long, value_parser = ["warnings"])]
        deny: Option<String>,
    },
    /// Rewrite .vf files in the canonical layout (comments kept).
    ///
    /// Exit code 0 when done (or, with --check, when every file is formatted),
    /// 1 for a syntax error or, with --check, a file that would change, 2 for an
    /// I/O error.
    Fmt {
        /// The files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Only report files that are not formatted, with a unified diff of
        /// what would change; change nothing.
        #[arg(long)]
        check: bool,
    },
    /// Print the long explanation of a diagnostic code (all codes without one).
    Explain {
        /// The code, such as E0101.
        code: Option<String>,
    },
    /// Run the built-in benchmark suite on both backends.
    Bench {
        /// Print one JSON array instead of a table.
        #[arg(long)]
        json: bool,
        /// Print the README's Markdown table of the measured figures.
        #[arg(long, conflicts_with = "json")]
        markdown: bool,
        /// Instances per scenario.
        #[arg(long, default_value_t = 1000)]
        instances: usize,
        /// Timed cycles per scenario for the dense backend.
        #[arg(long, default_value_t = 50_000)]
        cycles: usize,
        /// Only run scenarios whose name contains this text.
        #[arg(long)]
        only: Option<String>,
        /// Instead of the suite, run `controller-teleop7` for this many cycles
        /// (default ten million) with a parameter change and a fixture added or
        /// removed from another thread every 1000 cycles.
        #[arg(long, num_args = 0..=1, default_missing_value = "10000000", value_name = "CYCLES")]
        soak: Option<u64>,
    },
}

/// Parses the process's arguments and runs the command.
pub fn main() -> ExitCode {
    run(std::env::args_os())
}

/// Parses `args` (the first is the program's name) and runs the command; with
/// [`out::capture`] around it, in-process with its output captured.
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            if out::capturing() {
                out::write(e.use_stderr(), format_args!("{}", e.render()));
            } else {
                let _ = e.print();
            }
            // clap's own exit code is 2 for usage errors and 0 for --help/--version.
            return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
        }
    };
    match cli.command {
        Command::Solve { file, backend } => solve::run(&file, backend),
        Command::Robot {
            urdf,
            tip,
            base,
            q,
            json,
        } => robot::run(&urdf, base.as_deref(), tip.as_deref(), q.as_deref(), json),
        Command::Run {
            scenario,
            plot,
            csv,
            backend,
        } => run::run(&scenario, backend, csv.as_deref(), plot),
        Command::Check {
            files,
            robot,
            frames,
            sensors,
            format,
            deny,
        } => check::run(
            &files,
            robot.as_deref().map(|r| (r, &frames[..], &sensors[..])),
            format,
            deny.is_some(),
        ),
        Command::Explain { code } => check::explain(code.as_deref()),
        Command::Fmt { files, check } => check::fmt(&files, check),
        Command::Bench {
            json,
            soak: Some(cycles),
            ..
        } => bench_soak(cycles, json),
        Command::Bench {
            json,
            markdown,
            instances,
            cycles,
            only,
            soak: None,
        } => {
            let options = bench::BenchOptions {
                instances: instances.max(1),
                dense_cycles: cycles,
                clarabel_passes: 1,
            };
            let selected = |name: &str| only.as_deref().is_none_or(|o| name.contains(o));
            let mut rows: Vec<_> = bench::suite(options.instances)
                .iter()
                .filter(|s| selected(s.name()))
                .flat_map(|s| bench::run_scenario(s.as_ref(), options))
                .collect();
            if selected("check-1000") {
                rows.push(bench::check::run(1000, 50));
            }
            if json {
                match serde_json::to_string_pretty(&rows) {
                    Ok(text) => say!("{text}"),
                    Err(e) => {
                        tell!("error: {e}");
                        return ExitCode::from(2);
                    }
                }
            } else if markdown {
                say!("{}", bench::markdown::table(&rows));
            } else {
                say!("{}", bench::table(&rows).trim_end());
            }
            ExitCode::SUCCESS
        }
    }
}

fn bench_soak(cycles: u64, json: bool) -> ExitCode {
    let report = match bench::soak::run(cycles) {
        Ok(r) => r,
        Err(e) => {
            tell!("error: the soak could not start: {e}");
            return ExitCode::from(2);
        }
    };
    if json {
        match serde_json::to_string_pretty(&report) {
            Ok(text) => say!("{text}"),
            Err(e) => {
                tell!("error: {e}");
                return ExitCode::from(2);
            }
        }
    } else {
        let r = &report;
        say!("soak: controller-teleop7, {} cycles, dense", r.cycles);
        say!("  cycle median        {:.3} us", r.median_us);
        say!("  cycle p99.99        {:.3} us", r.p9999_us);
        say!("  cycle max           {:.3} us", r.max_us);
        say!("  allocations/cycle   {}", r.allocs_per_cycle);
        say!("  not optimal         {}", r.not_optimal);
        say!("  parameter changes   {}", r.parameter_changes);
        say!("  adds and removes    {}", r.adds_and_removes);
        say!(
            "  resident memory     {} KiB after warm-up, {} KiB at the end",
            r.rss_start_kib,
            r.rss_end_kib
        );
    }
    ExitCode::from(u8::from(
        report.allocs_per_cycle > 0.0 || report.not_optimal > 0,
    ))
}
