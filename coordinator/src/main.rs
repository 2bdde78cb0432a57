//! The `arlequin` binary: parses the command line, sets up logging and runs the command. The
//! commands (`cli/`) are a thin layer over the `coordinator` library's public API.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
