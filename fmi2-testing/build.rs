//! The workspace test links every FMU crate into one binary, and each exports the same
//! `fmi2*` C symbols; the test calls none of them, so the first definition may win.
fn main() {
    println!("cargo:rustc-link-arg-tests=-Wl,--allow-multiple-definition");
}
