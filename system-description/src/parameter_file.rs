//! Parameter files: a named set of parameter values for a system's instances, kept apart
//! from the wiring so that one system runs with several robots or gain sets
//! (`cosim run --params FILE`, or `"parameter_files"` in a system file).
//!
//! ```json
//! { "description": "what this set is",
//!   "parameters": { "plant": { "M": 0.9 }, "controller": { "k_tilt": 3.2 } } }
//! ```

use crate::description::{SystemDescription, Value};
use crate::error::{Result, file_error, parse_json};
use crate::read::{PARAMETER_FILE, read_capped};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterFile {
    /// One line saying what the set is and where its figures come from.
    #[serde(default)]
    pub description: Option<String>,
    /// Instance name, then parameter name, then value.
    pub parameters: BTreeMap<String, BTreeMap<String, Value>>,
    /// The file it was read from, for messages.
    #[serde(skip)]
    pub file: String,
}

impl ParameterFile {
    pub fn load(path: &Path) -> Result<ParameterFile> {
        let file = path.display().to_string();
        let text = read_capped(path, PARAMETER_FILE)?;
        let mut parameters: ParameterFile = parse_json(&file, &text)?;
        parameters.file = file;
        Ok(parameters)
    }

    /// Sets every value of the file on its instance, replacing what the system had. The
    /// system checks later that each name is a parameter of its FMU.
    pub fn apply(&self, description: &mut SystemDescription) -> Result<()> {
        for (instance, values) in &self.parameters {
            let fmu = description.instance_mut(instance).map_err(|known| {
                file_error(
                    &self.file,
                    format!("no instance '{instance}' in the system (instances: {known})"),
                )
            })?;
            fmu.parameters
                .extend(values.iter().map(|(k, v)| (k.clone(), v.clone())));
        }
        Ok(())
    }
}

impl SystemDescription {
    /// Applies the system's own `parameter_files` in order, under the values the system
    /// file sets itself: a file is a default set, the system's lines are its exceptions.
    pub(crate) fn apply_parameter_files(&mut self) -> Result<()> {
        if self.parameter_files.is_empty() {
            return Ok(());
        }
        let own: Vec<_> = self
            .fmus
            .iter_mut()
            .map(|f| std::mem::take(&mut f.parameters))
            .collect();
        for file in self.parameter_files.clone() {
            ParameterFile::load(&self.resolve(&file))?.apply(self)?;
        }
        for (fmu, own) in self.fmus.iter_mut().zip(own) {
            fmu.parameters.extend(own);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::Base;

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        path
    }

    const SYSTEM: &str = r#"{ "fmus": [{ "path": "a.fmu", "name": "a", "parameters": { "k": 1 } }],
                              "stop_time": 1, "step_size": 0.1 }"#;

    #[test]
    fn a_file_replaces_the_values_of_its_instances() {
        let dir = std::env::temp_dir().join(format!("parameter-file-apply-{}", std::process::id()));
        let path = write(
            &dir,
            "set.json",
            r#"{ "description": "d", "parameters": { "a": { "k": 2, "on": true } } }"#,
        );
        let mut description = SystemDescription::from_json("s.json", SYSTEM, Base::CurrentDir).unwrap();
        ParameterFile::load(&path).unwrap().apply(&mut description).unwrap();
        let parameters = &description.fmus[0].parameters;
        assert_eq!(
            (&parameters["k"], &parameters["on"]),
            (&Value::Number(2.0), &Value::Bool(true))
        );
        let wrong = write(&dir, "wrong.json", r#"{ "parameters": { "b": { "k": 2 } } }"#);
        let error = ParameterFile::load(&wrong)
            .unwrap()
            .apply(&mut description)
            .unwrap_err();
        let expected = format!("{}: no instance 'b' in the system (instances: a)", wrong.display());
        assert_eq!(error.to_string(), expected);
        let typo = write(&dir, "typo.json", r#"{ "parameter": {} }"#);
        let error = ParameterFile::load(&typo).unwrap_err().to_string();
        assert!(
            error.starts_with(&format!("{}: unknown field `parameter`", typo.display())),
            "{error}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_system_file_applies_its_files_under_its_own_values() {
        let dir = std::env::temp_dir().join(format!("parameter-file-system-{}", std::process::id()));
        write(
            &dir,
            "one.json",
            r#"{ "parameters": { "a": { "k": 2, "m": 3, "n": 4 } } }"#,
        );
        write(&dir, "sets/two.json", r#"{ "parameters": { "a": { "m": 5 } } }"#);
        let system = r#"{ "fmus": [{ "path": "a.fmu", "name": "a", "parameters": { "k": 1 } }],
                          "parameter_files": ["one.json", "sets/two.json"], "stop_time": 1, "step_size": 0.1 }"#;
        let path = write(&dir, "system.json", system);
        let description = SystemDescription::from_json_file(&path).unwrap();
        let value = |name: &str| description.fmus[0].parameters[name].clone();
        assert_eq!(
            [value("k"), value("m"), value("n")],
            [Value::Number(1.0), Value::Number(5.0), Value::Number(4.0)]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
