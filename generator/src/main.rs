//! The `icgen` binary; everything lives in [`icgen::cli`].

fn main() {
    std::process::exit(icgen::cli::main());
}
