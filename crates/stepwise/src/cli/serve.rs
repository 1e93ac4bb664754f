//! `stepwise serve [--db DB | --mocap DIR --set NAME] [--port P] [--host ADDR]
//! [--character C.bvh]…`:
//! the local web editor (`stepwise::serve`). The database is loaded (or
//! built and cached in `out/cache/`, as for `stepwise compose`) once at
//! start; the server listens on 127.0.0.1 unless `--host` names another
//! address, prints the page's URL and runs until stopped (Ctrl-C).

use super::CliResult;
use composer::character::Character;
use composer::compose::Composer;
use std::io::Write as _;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use stepwise::serve::{ServeOptions, start};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    database: super::compose::DatabaseArgs,
    /// The port (0: any free port; the URL printed says which).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// The address to listen on (default 127.0.0.1: this machine only).
    #[arg(long, value_name = "ADDR")]
    host: Option<IpAddr>,
    /// A character the page may compose onto (a BVH file's skeleton; its
    /// motion is ignored), named by its file name without `.bvh`;
    /// repeatable.
    #[arg(long, value_name = "BVH")]
    character: Vec<PathBuf>,
}

pub fn run(args: Args) -> CliResult {
    let db = args.database.load()?;
    let composer = Composer::new(db).map_err(|e| e.to_string())?;
    let host = args.host.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST));
    let mut options = ServeOptions::default();
    for path in &args.character {
        let mut c = Character::from_file(path, None)?;
        c.name = path.file_stem().map_or_else(
            || path.display().to_string(),
            |s| s.to_string_lossy().into_owned(),
        );
        if options.characters.iter().any(|o| o.name == c.name) {
            return Err(format!(
                "{}: a character named `{}` is given twice",
                path.display(),
                c.name
            ));
        }
        options.characters.push(c);
    }
    let set = composer.database().steps.set.clone();
    let server = start(composer, SocketAddr::new(host, args.port), &options)
        .map_err(|e| format!("cannot listen on {host}:{}: {e}", args.port))?;
    println!(
        "stepwise serve: the `{set}` database, at most {} compositions at once",
        options.max_compositions
    );
    println!("{}", server.url());
    let _ = std::io::stdout().flush();
    server.wait().map_err(|e| e.to_string())
}
