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

// Large blocks on huge pages: a mesh's build faults in its memory 2 MiB at a time, not
// 4 KiB (`glint::huge_pages`).
#[global_allocator]
static ALLOC: glint::huge_pages::HugePages = glint::huge_pages::HugePages;

fn main() -> ExitCode {
    // Usage errors (and --help, --version) leave through clap, with its exit codes (2, 0).
    let cli = cli::Cli::parse();
    remove_temp_files_on_signal();
    let result = match cli.command {
        cli::Command::Render(args) => render_cmd::run(&args),
        cli::Command::View(args) => view_cmd::run(&args),
        cli::Command::Bench(args) => bench_cmd::run(&args),
        cli::Command::Merge(args) => merge_cmd::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", one_line(&err));
            ExitCode::FAILURE
        }
    }
}

/// The error and its chain of causes on one line, `a: b: c`, leaving out a cause whose
/// text the line already holds: glint's errors quote their cause ("cannot write x.png:
/// No such file or directory"), and `{:#}` would print it a second time.
fn one_line(err: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if line.is_empty() {
            line = text;
        } else if !line.contains(&text) {
            line = format!("{line}: {text}");
        }
    }
    line
}

/// SIGINT and SIGTERM remove the temporary file of an image being written and exit with
/// 128 + the signal (130, 143), as a shell reports a process killed by it. The handler
/// runs on its own thread, so it may take locks and touch files.
fn remove_temp_files_on_signal() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    // Without the handler glint still works; it only cannot clean up after a signal.
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            glint::output::remove_temp_files_and_exit(128 + signal);
        }
    });
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_quoted_cause_is_not_repeated() {
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let err = anyhow::Error::new(io).context("cannot read x.obj");
        assert_eq!(super::one_line(&err), "cannot read x.obj: entity not found");
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let quoted = format!("cannot write y.png: {io}");
        let err = anyhow::Error::new(io).context(quoted);
        assert_eq!(super::one_line(&err), "cannot write y.png: entity not found");
    }
}
