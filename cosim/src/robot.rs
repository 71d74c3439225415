//! The robot closed loop that `cosim run` runs without a file: `systems/robot.json`,
//! embedded in the binary. Robot knowledge stays here, in the command line tool, out of
//! the generic master library.

use cosim::system_description::{Base, SystemDescription};
use std::path::{Path, PathBuf};

/// `systems/robot.json`, the one definition of the robot's wiring.
const ROBOT_SYSTEM: &str = include_str!("../../systems/robot.json");

/// The embedded system, its FMU paths (`target/fmu/…` of the workspace) taken from the
/// current directory when they exist there, else from the workspace the binary was built
/// in (`<workspace>/target/<profile>/cosim`), so it also works when started elsewhere.
pub fn default_system() -> SystemDescription {
    let mut description =
        SystemDescription::from_json("default system (systems/robot.json)", ROBOT_SYSTEM, Base::CurrentDir)
            .expect("the embedded system parses");
    description.rebase_paths(Path::new("systems"));
    let first = description
        .fmus
        .first()
        .map(|f| PathBuf::from(&f.path))
        .unwrap_or_default();
    if !first.exists() {
        let workspace = std::env::current_exe()
            .ok()
            .and_then(|exe| Some(exe.parent()?.parent()?.parent()?.to_path_buf()));
        if let Some(workspace) = workspace.filter(|w| w.join(&first).exists()) {
            description.base = Base::Dir(workspace);
        }
    }
    description
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_system_names_the_packed_fmus_of_the_workspace() {
        let description = default_system();
        let paths: Vec<&str> = description.fmus.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(paths, ["target/fmu/BalancingRobot.fmu", "target/fmu/PDController.fmu"]);
    }
}
