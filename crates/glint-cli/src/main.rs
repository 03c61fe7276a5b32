//! `glint`: the command line of the glint ray tracer.

mod bench_cmd;
mod cli;
mod farm_cmd;
mod merge_cmd;
mod progress;
mod render_cmd;
mod view_cmd;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Usage errors (and --help, --version) leave through clap, with its exit codes (2, 0).
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Render(args) => render_cmd::run(&args),
        cli::Command::View(args) => view_cmd::run(&args),
        cli::Command::Bench(args) => bench_cmd::run(&args),
        cli::Command::Merge(args) => merge_cmd::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            // `{:#}` prints the whole chain of causes on one line.
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
