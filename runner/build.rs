//! Compiles the C shim that gives the FMI 2.0 variadic logger callback a
//! fixed-arity Rust sink (stable Rust cannot define a variadic function).

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger.c");
    cc::Build::new()
        .file("csrc/logger.c")
        .warnings(true)
        .compile("skytop_logger");
}
