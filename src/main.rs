//! The `clearance` command line: thin rendering of library results and errors.

mod cli;

/// mimalloc: the control loop's many small matrices cost ~9 % fewer instructions per run
/// than with the system allocator (callgrind, paper world, twin). A library user keeps
/// their own allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    cli::main()
}
