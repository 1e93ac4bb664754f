//! `stepwise patterns DB [--plot DIR]`.
//!
//! The footprint patterns learned from a step database (`Patterns::learn`):
//! the summary of the limits recognition and correction use, and with
//! `--plot`, the pictures of `stepwise::plots::patterns` in DIR: Figure 4
//! (`global-patterns.svg`/`.png`: per-family stride distributions and
//! ranges with the overlaps shaded) and the jump patterns
//! (`jump-patterns.svg`/`.png`: θ against d of every two-feet take-off and
//! landing, with the thresholds).

use super::CliResult;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A step database written by `stepwise build-db`.
    db: PathBuf,
    /// Write the pictures (SVG and PNG) into this folder (created if needed).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

pub fn run(args: Args) -> CliResult {
    // The patterns saved with the database by `stepwise build-db`.
    let p = composer::database::Database::load(&args.db)?.patterns;
    print!("{}", p.summary());
    if let Some(dir) = &args.plot {
        let files = stepwise::plots::patterns::plot_all(&p, dir).map_err(|e| e.to_string())?;
        for f in files {
            println!("wrote {}", f.display());
        }
    }
    Ok(())
}
