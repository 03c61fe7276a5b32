//! `glint view`: the interactive window, or with `--screenshot` its picture rendered
//! headless.

use crate::cli::ViewArgs;
use anyhow::{Result, anyhow};
use std::io::Write;

/// Runs `glint view`.
pub fn run(args: &ViewArgs) -> Result<()> {
    let scene = args.scene.as_deref();
    if let Some(out) = &args.screenshot {
        let frames = args.frames.unwrap_or(1);
        let report =
            glint_view::headless(scene, args.threads, frames, out).map_err(|e| anyhow!("{e}"))?;
        let fps = if report.seconds > 0.0 { report.frames as f64 / report.seconds } else { 0.0 };
        let mrays =
            if report.seconds > 0.0 { report.rays as f64 / report.seconds / 1e6 } else { 0.0 };
        writeln!(
            std::io::stdout().lock(),
            "wrote {}: 1024x512, {} frames in {:.2} s ({fps:.1} frames/s still, {mrays:.2} Mrays/s), \
             2D view {:.2} ms",
            out.display(),
            report.frames,
            report.seconds,
            report.view2d * 1e3,
        )?;
        return Ok(());
    }
    let viewer = glint_view::Viewer::new(scene, args.threads).map_err(|e| anyhow!("{e}"))?;
    glint_view::run(viewer).map_err(|e| anyhow!("{e}"))
}
