//! `glint merge`: the parts of `glint render --tile` back into one image, checked first.

use anyhow::Result;
use clap::Args;
use glint::output::{ImageFormat, write_image};
use std::io::Write;
use std::path::PathBuf;

pub const MERGE_LONG_ABOUT: &str = "\
Merge the OpenEXR parts written by `glint render --tile I/N` into the whole image.

Every part must come from the same scene file (and the same meshes and textures), the \
same settings (size, samples, seed, max depth, integrator, exposure, frame, glint \
version) and the same tile count, and together they must hold every tile exactly once. \
A missing, duplicated, foreign or truncated part is refused with a message that names it \
and the array index to rerun, and nothing is written. Otherwise the image is written \
atomically (a temporary file renamed), byte for byte the file `glint render` writes for \
the whole image.";

/// `glint merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The parts (OpenEXR files from `glint render --tile`), in any order.
    #[arg(value_name = "PARTS", required = true, num_args = 1..)]
    pub parts: Vec<PathBuf>,

    /// The image file to write. Its extension picks the format: .png, .exr or .pfm.
    #[arg(short, long, value_name = "OUT", required = true)]
    pub output: PathBuf,
}

pub fn run(args: &MergeArgs) -> Result<()> {
    // A typo in the extension must not cost reading every part.
    ImageFormat::from_path(&args.output)?;
    let merged = glint::parts::merge(&args.parts)?;
    write_image(&args.output, &merged.film, merged.exposure)?;
    writeln!(
        std::io::stdout().lock(),
        "wrote {}: {}x{} from {} parts",
        args.output.display(),
        merged.film.width,
        merged.film.height,
        args.parts.len()
    )?;
    Ok(())
}
