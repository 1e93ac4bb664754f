//! `stepwise graphs DB [--plot DIR]`: the velocity transition graphs of a
//! step database (Section 4.2 of the paper): the summary of what is
//! learned and what falls back, and Figure 8 for every learned pair.

use super::CliResult;
use std::io::Write as _;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A step database written by `stepwise build-db`.
    db: PathBuf,
    /// Draw Figure 8 (SVG and PNG) for every learned pair into this folder.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

pub fn run(args: Args) -> CliResult {
    // The graphs saved with the database by `stepwise build-db`.
    let graphs = composer::database::Database::load(&args.db)?.transitions;
    let mut out = graphs.summary();
    if let Some(dir) = &args.plot {
        let files =
            stepwise::plots::transitions::plot_all(&graphs, dir).map_err(|e| e.to_string())?;
        out.push_str(&format!(
            "\nwrote {} plots of {} graphs to {}\n",
            files.len(),
            graphs.graphs.len(),
            dir.display()
        ));
    }
    // A closed pipe (`| head`) is an error message, not a panic.
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(out.as_bytes())
        .and_then(|()| stdout.flush())
        .map_err(|e| format!("cannot write the summary: {e}"))
}
