//! `skytop`: see `skytop --help`.

fn main() {
    std::process::exit(skytop::cli::main_with_args());
}
