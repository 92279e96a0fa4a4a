//! The `graspmap` binary: parse the command line and hand over to the library.

fn main() -> std::process::ExitCode {
    graspmap::cli::main()
}
