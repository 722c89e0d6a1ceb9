//! `sph completions` and `sph man`: the command line described for shells and `man`.

use super::{Cli, Outcome};
use crate::error::RunError;
use clap::{Args, CommandFactory};
use std::path::PathBuf;

/// The arguments of `sph completions`.
#[derive(Args)]
pub struct CompletionsArgs {
    /// The shell.
    shell: clap_complete::Shell,
}

/// The arguments of `sph man`.
#[derive(Args)]
pub struct ManArgs {
    /// Folder for one page per command.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// `sph completions SHELL`: the completion script on stdout.
pub fn completions(a: CompletionsArgs) -> Outcome {
    clap_complete::generate(a.shell, &mut Cli::command(), "sph", &mut std::io::stdout());
    Ok(0)
}

/// `sph man`: the page of `sph` to stdout, or one page per command into `--out`.
pub fn man(a: ManArgs) -> Outcome {
    let cmd = Cli::command();
    let r = match a.out.as_deref() {
        None => clap_mangen::Man::new(cmd).render(&mut std::io::stdout()),
        Some(d) => std::fs::create_dir_all(d).and_then(|()| clap_mangen::generate_to(cmd, d)),
    };
    r.map(|()| 0).map_err(|e| RunError::Io(format!("man: {e}")))
}
