//! `sph cases`, `sph new` and `sph config show`: the shipped cases, and a case as it would run.

use super::{CaseOverrides, Outcome};
use crate::output::io::out_line;
use clap::{Args, Subcommand};
use std::io::Write as _;
use std::path::PathBuf;

/// The arguments of `sph new`.
#[derive(Args)]
pub struct NewArgs {
    /// The new folder.
    dir: PathBuf,
    /// The shipped case to copy (`sph cases`).
    #[arg(long, default_value = "fault_rupture")]
    from: String,
}

/// The arguments of `sph config`.
#[derive(Args)]
pub struct ConfigArgs {
    #[command(subcommand)]
    what: ConfigSub,
}

#[derive(Subcommand)]
enum ConfigSub {
    /// Print the case fully resolved (every key with its value after the defaults and
    /// overrides; the keys left at a default without a value listed as comments).
    Show {
        /// Case file, or the name of a shipped case; without it, the default run's case.
        case: Option<PathBuf>,
        /// --dx, --t-end and --set.
        #[command(flatten)]
        overrides: CaseOverrides,
    },
}

/// `sph cases`: the shipped cases on stdout.
pub fn cases() -> Outcome {
    let _ = write!(std::io::stdout(), "{}", crate::case::catalog::listing());
    Ok(0)
}

/// `sph new DIR --from NAME`: the copy's files, and what to do next, on stdout.
pub fn new(a: NewArgs) -> Outcome {
    let files = crate::case::catalog::new_case(&a.dir, &a.from)?;
    for f in &files {
        out_line(&format!("wrote {}", f.display()));
    }
    out_line(&format!("edit it, then: sph run {}", files[0].display()));
    Ok(0)
}

/// `sph config show`: the resolved case on stdout (exit 2 for a case that does not validate).
pub fn config(a: ConfigArgs) -> Outcome {
    let ConfigSub::Show { case, overrides } = a.what;
    let c = overrides.resolve(case.as_deref())?;
    let cfg = c.scene_config().map_err(|e| c.locate(e))?;
    crate::run::validate(&c, &cfg).map_err(|e| c.locate(e))?;
    let path = sph_kernel::VectorPath::best().path().name();
    let table = crate::case::resolved::resolved_table(&c, &cfg, "plate_motion.csv", path);
    let text = crate::case::resolved::resolved_text(&c, &cfg, path);
    let body = text
        .lines()
        .skip_while(|l| l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n");
    let text = format!(
        "# The case as `sph run` would run it ({}): every default and override applied, as \
         case.resolved.toml records it.\n{}\n\n# Keys left at a default that has no value \
         to write:\n{}",
        c.source,
        body.trim(),
        crate::case::schema::unset_defaults(&table)
    );
    out_line(text.trim_end());
    Ok(0)
}
