//! The `dmocc` command line.
fn main() {}
