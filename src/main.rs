//! The `dmocc` command line. Thin: every command is a few calls into the library.
mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}
