//! `sph`: runs weakly compressible SPH cases (see README.md and docs/). The command line and
//! its exit statuses are [`sph_host::cli`].

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    match sph_host::cli::Cli::parse().command.dispatch() {
        Ok(status) => ExitCode::from(status),
        Err(e) => {
            sph_host::output::io::err_line(&format!("error: {e}"));
            ExitCode::from(e.exit_code())
        }
    }
}
