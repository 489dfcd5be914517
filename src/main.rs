//! The `clearance` command line: thin rendering of library results and errors.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
