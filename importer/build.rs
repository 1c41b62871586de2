//! Compiles the printf-style FMI logger (`c/logger.c`): a variadic C function, which stable
//! Rust cannot define.

fn main() {
    println!("cargo:rerun-if-changed=c/logger.c");
    cc::Build::new().file("c/logger.c").warnings(true).extra_warnings(true).compile("fmi2_importer_logger");
}
