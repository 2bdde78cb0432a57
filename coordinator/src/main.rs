//! The `arlequin` binary: parses the command line, sets up logging and runs the command.

use std::process::ExitCode;

fn main() -> ExitCode {
    coordinator::cli::main()
}
