//! Compiles the FMU logger callback: FMI 2.0's `fmi2CallbackLogger` is variadic (a printf
//! format and its arguments), which stable Rust can call but not define.

fn main() {
    println!("cargo:rerun-if-changed=src/fmu_logger.c");
    cc::Build::new().file("src/fmu_logger.c").compile("cosim_fmu_logger");
}
