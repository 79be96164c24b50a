//! The `rngharness` command: parse, run, exit status (0 pass, 1 a check failed, 2 error).
//! Everything of the command line lives in [`cmd`], which only this binary compiles.

mod cmd;

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(cmd::main())
}
