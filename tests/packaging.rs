//! What each packed FMU's library exports: exactly the FMI 2.0 Co-Simulation functions and
//! the two packaging functions, because only the `*-fmi2` crates expand `export_fmu!` (the
//! model crates link into tools and tests without any FMI symbol); and each FMI 3.0 FMU's
//! (`*-fmi3`, under `target/fmu/fmi3/`, the library in `binaries/x86_64-linux/`) exactly
//! the 75 FMI 3.0 functions and its two packaging functions.

use packed_fmu_tests::packed_path;
use std::io::Read;

/// The defined dynamic symbols of the FMU's binary (`nm -D --defined-only`).
fn exported_functions(fmu: &str, model_identifier: &str) -> Vec<String> {
    let platform = if fmu.starts_with("fmi3/") {
        "x86_64-linux"
    } else {
        "linux64"
    };
    let mut archive = zip::ZipArchive::new(std::fs::File::open(packed_path(fmu)).unwrap()).unwrap();
    let mut binary = Vec::new();
    archive
        .by_name(&format!("binaries/{platform}/{model_identifier}.so"))
        .unwrap()
        .read_to_end(&mut binary)
        .unwrap();
    let library = std::env::temp_dir().join(format!(
        "cosim-packaging-{}-{platform}-{model_identifier}.so",
        std::process::id()
    ));
    std::fs::write(&library, binary).unwrap();
    let out = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&library)
        .output()
        .expect("nm (binutils) runs");
    std::fs::remove_file(&library).unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut names: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|line| match line.split_whitespace().collect::<Vec<_>>()[..] {
            [_, "T", name] => Some(name.to_string()),
            _ => None,
        })
        .collect();
    names.sort();
    names
}

#[test]
fn each_fmu_library_exports_exactly_the_fmi_and_packaging_functions() {
    let mut expected: Vec<String> = fmi2_testing::CO_SIMULATION_FUNCTIONS
        .iter()
        .map(|f| f.to_string())
        .collect();
    expected.extend([
        "fmi2exportDocumentation".to_string(),
        "fmi2exportModelDescription".to_string(),
    ]);
    expected.sort();
    for (fmu, model_identifier) in [
        ("BalancingRobot.fmu", "BalancingRobot"),
        ("PDController.fmu", "PDController"),
        ("test/Gain.fmu", "Gain"),
        ("test/Integrator.fmu", "Integrator"),
        ("test/Feedthrough.fmu", "Feedthrough"),
    ] {
        assert_eq!(exported_functions(fmu, model_identifier), expected, "{fmu}");
    }
}

#[test]
fn each_fmi3_library_exports_exactly_the_fmi3_and_packaging_functions() {
    let mut expected: Vec<String> = fmi3_testing::FUNCTIONS.iter().map(|f| f.to_string()).collect();
    assert_eq!(expected.len(), 75);
    expected.extend([
        "fmi3exportDocumentation".to_string(),
        "fmi3exportModelDescription".to_string(),
    ]);
    expected.sort();
    for (fmu, model_identifier) in [
        ("fmi3/BalancingRobot.fmu", "BalancingRobot"),
        ("fmi3/PDController.fmu", "PDController"),
        ("fmi3/clocked/PDController.fmu", "PDController"),
        ("fmi3/test/Gain.fmu", "Gain"),
        ("fmi3/test/Integrator.fmu", "Integrator"),
        ("fmi3/test/Feedthrough.fmu", "Feedthrough"),
    ] {
        assert_eq!(exported_functions(fmu, model_identifier), expected, "{fmu}");
    }
}
