//! The command line: every clap type ([`args`]), each command's printing and file naming,
//! and the one output rule ([`output`]). Part of the binary, not of the library: the library
//! knows nothing of clap, terminals or file names.

pub mod args;
mod bench;
mod compare;
mod dist;
mod lattice;
mod list;
mod merge;
mod noise;
mod output;
mod plan;
mod progress;
mod render;
mod run;
mod sampler;
mod schema;
mod shell;
mod words;

use args::{Cli, Command};
use clap::Parser;

/// Parse the command line and carry it out; returns the exit status (0 nothing failed, 1 a
/// check failed, 2 the harness could not do its job). A bare `rngharness` runs the default
/// job, `rngharness run`.
pub fn main() -> u8 {
    let cli = Cli::parse();
    let command = match cli.command {
        Some(c) => c,
        None => Cli::parse_from(["rngharness", "run"])
            .command
            .expect("`run` parses"),
    };
    let result = match command {
        Command::Run(args) => run::command(&args),
        Command::Gen(args) => words::command(&args),
        Command::List(args) => list::command(&args),
        Command::Plan(args) => plan::command(&args),
        Command::Render(args) => render::command(&args),
        Command::Noise(args) => noise::command(&args),
        Command::Bench(args) => bench::command(&args),
        Command::Sampler(args) => sampler::command(&args),
        Command::Lattice(args) => lattice::command(&args),
        Command::Dist(args) => dist::dist_command(&args),
        Command::Table(args) => dist::table_command(&args),
        Command::Completions(args) => shell::completions(&args),
        Command::Man => shell::man(),
        Command::Schema(args) => schema::command(&args),
        Command::Compare(args) => compare::command(&args),
        Command::Merge(args) => merge::command(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("rngharness: error: {e}");
            2
        }
    }
}
