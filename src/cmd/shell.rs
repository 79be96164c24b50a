//! `completions` and `man`: the shell completion scripts (`clap_complete`) and the man page
//! (`clap_mangen`), both generated from the one clap definition in [`super::args`], so they
//! cannot disagree with the parser.

use super::args::{Cli, CompletionsArgs};
use super::output;
use clap::CommandFactory;
use rngharness::{Error, Result};

/// `rngharness completions SHELL`: the script on stdout.
pub fn completions(args: &CompletionsArgs) -> Result<u8> {
    let mut cmd = Cli::command();
    let mut bytes = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "rngharness", &mut bytes);
    output::stdout(&String::from_utf8_lossy(&bytes))?;
    Ok(0)
}

/// `rngharness man`: the man page (section 1, roff) on stdout.
pub fn man() -> Result<u8> {
    let mut bytes = Vec::new();
    clap_mangen::Man::new(Cli::command())
        .render(&mut bytes)
        .map_err(|e| Error::io("man page", e))?;
    output::stdout(&String::from_utf8_lossy(&bytes))?;
    Ok(0)
}
