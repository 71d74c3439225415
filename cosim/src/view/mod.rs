//! `cosim view`: one self-contained HTML page of a robot run (docs/view.md). The page's
//! template, style and script are the files beside this one, embedded at build time; the
//! run's data goes in as one JSON object. No network is needed to open the page.
//!
//! The page finds its roles by their columns: the plant is the instance with both `theta` and `p`
//! columns, the controller the other instance with a `motor_command` column. The geometry
//! comes from the plant's parameters (start values of its model description, overridden
//! by the system's); a column or parameter the page does not find is named on the page.

mod decimate;
pub mod sweep;

use crate::csv::Table;
use crate::error::system;
use crate::system_description::values::{item_name, number_for, number_text};
use crate::system_description::{FmuSpec, SystemDescription};
use crate::{FmuSet, Result};
use fmi2_model_description::{Causality, ModelDescription};
use serde_json::{Map, Value as Json, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const TEMPLATE: &str = include_str!("template.html");
const STYLE: &str = include_str!("view.css");
const SCRIPT: &str = include_str!("view.js");
/// The style both pages share, before each page's own.
const PAGE_STYLE: &str = include_str!("page.css");
/// The script both pages share (the axes' ticks), before each page's own.
const PAGE_SCRIPT: &str = include_str!("axis.js");

/// Rows drawn at most; a longer run is decimated with its peaks kept.
pub const MAX_ROWS: usize = 4000;

/// The plant's columns the page draws: (role, its variable).
const PLANT_COLUMNS: [(&str, &[&str]); 8] = [
    ("theta", &["theta"]),
    ("p", &["p"]),
    ("fallen", &["fallen"]),
    ("encoder", &["encoder_left"]),
    ("ir_front_left", &["ir_front_left"]),
    ("ir_front_right", &["ir_front_right"]),
    ("ir_back_left", &["ir_back_left"]),
    ("ir_back_right", &["ir_back_right"]),
];

/// The controller's columns the page draws: (role, its variables, the first one recorded
/// wins). The estimate is the one the control law reads (`tilt_estimate`, of the
/// controller's estimator) or, in a controller without estimators, the IR tilt angle.
const CONTROLLER_COLUMNS: [(&str, &[&str]); 3] = [
    ("tilt_estimate", &["tilt_estimate", "tilt_angle"]),
    ("motor_command", &["motor_command"]),
    ("reference", &["reference_position"]),
];

/// The series whose peaks decimation keeps: the plotted ones.
const PEAK_ROLES: [&str; 4] = ["theta", "tilt_estimate", "p", "motor_command"];

/// One instance of the run: its entry in the system and its model description.
struct Instance<'a> {
    spec: &'a FmuSpec,
    model: &'a ModelDescription,
}

/// Where the view of `csv` goes: beside it, `.html` instead of `.csv`.
pub fn path_beside(csv: &Path) -> PathBuf {
    csv.with_extension("html")
}

/// Writes the view of the run in `csv`, made from `description` with the FMUs `fmus`, to
/// `output`.
pub fn write(csv: &Path, description: &SystemDescription, fmus: &FmuSet, output: &Path) -> Result<()> {
    write_compared(&[(csv, description)], fmus, output)
}

/// Writes the view of the first run compared with the others (`cosim view a.csv b.csv`):
/// each run's CSV with the system it ran, to `output`.
pub fn write_compared(runs: &[(&Path, &SystemDescription)], fmus: &FmuSet, output: &Path) -> Result<()> {
    let mut data = Vec::with_capacity(runs.len());
    for (csv, description) in runs {
        data.push(page_data(&Table::read(csv)?, csv, description, fmus)?);
    }
    let mut first = data.remove(0);
    if !data.is_empty() {
        first["compare"] = Json::Array(data);
    }
    let html = fill(TEMPLATE, STYLE, SCRIPT, &first);
    std::fs::write(output, html).map_err(|e| system(format!("{}: cannot write the view ({e})", output.display())))?;
    Ok(())
}

/// The page of a run already read (from a file, or a run kept in memory): `csv` names it.
pub fn page(table: &Table, csv: &Path, description: &SystemDescription, fmus: &FmuSet) -> Result<String> {
    Ok(fill(
        TEMPLATE,
        STYLE,
        SCRIPT,
        &page_data(table, csv, description, fmus)?,
    ))
}

/// The page's data of one run.
fn page_data(table: &Table, csv: &Path, description: &SystemDescription, fmus: &FmuSet) -> Result<Json> {
    let instances: Vec<Instance> = description
        .fmus
        .iter()
        .filter_map(|spec| {
            let fmu = fmus.get(&spec.path)?;
            Some(Instance {
                spec,
                model: &fmu.description,
            })
        })
        .collect();
    run_data(table, csv, description, &instances)
}

/// The instance that has `variable` columns for every name in `variables`, other than `not`.
pub(crate) fn instance_with<'t>(table: &'t Table, variables: &[&str], not: Option<&str>) -> Option<&'t str> {
    table.names.iter().find_map(|name| {
        let (instance, variable) = name.split_once('.')?;
        let complete = variables
            .iter()
            .all(|v| table.column(&format!("{instance}.{v}")).is_some());
        (variable == variables[0] && complete && Some(instance) != not).then_some(instance)
    })
}

/// The run's series by role, from the plant's and the controller's columns, with the
/// column each came from; the columns not found are listed in `missing`.
fn role_series(
    table: &Table,
    plant: &str,
    controller: Option<&str>,
    missing: &mut Vec<String>,
) -> (BTreeMap<&'static str, Vec<f64>>, BTreeMap<&'static str, String>) {
    let (mut series, mut sources) = (BTreeMap::new(), BTreeMap::new());
    let groups = [(Some(plant), &PLANT_COLUMNS[..]), (controller, &CONTROLLER_COLUMNS[..])];
    for (instance, columns) in groups {
        for (role, variables) in columns {
            let names: Vec<String> = variables
                .iter()
                .map(|v| format!("{}.{v}", instance.unwrap_or("controller")))
                .collect();
            let found = instance.and(names.iter().find_map(|name| Some((name, table.column(name)?))));
            match found {
                Some((name, values)) => {
                    series.insert(*role, values.to_vec());
                    sources.insert(*role, name.clone());
                }
                None => missing.push(names.join(" or ")),
            }
        }
    }
    (series, sources)
}

fn run_data(table: &Table, csv: &Path, description: &SystemDescription, instances: &[Instance]) -> Result<Json> {
    let plant = instance_with(table, &["theta", "p"], None).ok_or_else(|| {
        system(format!(
            "{}: no plant columns (INSTANCE.theta and INSTANCE.p): the view needs a run of the robot that records its plant",
            csv.display()
        ))
    })?;
    let controller = instance_with(table, &["motor_command"], Some(plant));
    // Table::read checks that `time` is the first column.
    let time = &table.columns[0];
    if time.is_empty() {
        return Err(system(format!(
            "{}: no rows: the run has nothing to show",
            csv.display()
        )));
    }
    let mut missing = Vec::new();
    let (mut series, columns) = role_series(table, plant, controller, &mut missing);
    let find = |name: &str| instances.iter().find(|i| i.spec.name == name);
    let mut reference_from = series.contains_key("reference").then_some("column");
    let unrecorded = controller.and_then(find).filter(|_| reference_from.is_none());
    if let Some(instance) = unrecorded
        && let Some((values, from)) = input_series(description, instance, "reference_position", time)
    {
        missing.retain(|m| *m != format!("{}.reference_position", instance.spec.name));
        series.insert("reference", values);
        reference_from = Some(from);
    }
    let headline = headline(time, series.get("theta"), series.get("fallen"));
    let kept = rows_for_display(time.len(), &series);
    let pick = |all: &[f64]| -> Vec<f64> { kept.iter().map(|&row| all[row]).collect() };
    let shown: BTreeMap<&str, Vec<f64>> = series.iter().map(|(role, values)| (*role, pick(values))).collect();
    Ok(json!({
        "title": csv.display().to_string(),
        "sweepPage": sweep::page_of_run(csv),
        "plant": plant,
        "controller": controller,
        "rows": time.len(),
        "time": pick(time),
        "series": shown,
        "columns": columns,
        "missingColumns": missing,
        "referenceFrom": reference_from,
        "parameters": {
            "plant": find(plant).map(parameters),
            "controller": controller.and_then(find).map(parameters),
        },
        "headline": headline,
    }))
}

/// An input not recorded in the CSV, as the run set it: the system's signal on it, else
/// its start value (system first, model description second); with where it came from.
fn input_series(
    description: &SystemDescription,
    instance: &Instance,
    variable: &str,
    time: &[f64],
) -> Option<(Vec<f64>, &'static str)> {
    let target = format!("{}.{variable}", instance.spec.name);
    if let Some(signal) = description.signals.iter().find(|s| s.to == target) {
        return Some((time.iter().map(|&t| signal.shape.at(t)).collect(), "signal"));
    }
    let model_variable = instance.model.variable(variable)?;
    let start = match instance.spec.start.get(variable) {
        Some(value) => number_for(instance.model, model_variable, value, "").ok(),
        None => model_variable.start.as_deref().and_then(number_text),
    };
    start.map(|value| (vec![value; time.len()], "start value"))
}

/// Every parameter of an instance as the run used it: name → {value, unit, set}, `set`
/// when the system (or `--param`) gave it rather than the model description.
fn parameters(instance: &Instance) -> Json {
    let mut out = Map::new();
    for variable in instance
        .model
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let set = instance.spec.parameters.get(&variable.name);
        let value = set
            .and_then(|value| number_for(instance.model, variable, value, "").ok())
            .or_else(|| variable.start.as_deref().and_then(number_text));
        // An Enumeration's value is shown by its item's name, as the system file gives it.
        let item = value.and_then(|value| item_name(instance.model, variable, value));
        out.insert(
            variable.name.clone(),
            json!({ "value": value, "item": item, "unit": instance.model.unit_of(variable), "set": set.is_some() }),
        );
    }
    Json::Object(out)
}

/// The numbers on top of the page, from every row (not the decimated ones).
fn headline(time: &[f64], theta: Option<&Vec<f64>>, fallen: Option<&Vec<f64>>) -> Json {
    // The first row of the largest |θ| (a fallen robot's θ stays at its last value).
    let peak = theta.and_then(|theta| {
        theta
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .fold(None, |best: Option<(usize, f64)>, (row, v)| match best {
                Some((_, b)) if b >= v.abs() => best,
                _ => Some((row, v.abs())),
            })
    });
    let fell_at = fallen
        .and_then(|f| f.iter().position(|&v| v != 0.0))
        .map(|row| time[row]);
    json!({
        "maxAbsTheta": peak.map(|(_, v)| v),
        "maxAbsThetaAt": peak.map(|(row, _)| time[row]),
        "fellAt": fell_at,
        "start": time.first(),
        "stop": time.last(),
    })
}

/// The rows drawn: every row of a short run; of a long one, the peaks of the plotted
/// series and the row where the robot fell.
fn rows_for_display(rows: usize, series: &BTreeMap<&str, Vec<f64>>) -> Vec<usize> {
    let peaks: Vec<&[f64]> = PEAK_ROLES
        .iter()
        .filter_map(|role| series.get(role))
        .map(Vec::as_slice)
        .collect();
    let fall: Vec<usize> = series
        .get("fallen")
        .and_then(|f| f.iter().position(|&v| v != 0.0))
        .into_iter()
        .collect();
    decimate::rows_to_keep(rows, &peaks, &fall, MAX_ROWS)
}

/// A page (a run's, a sweep's): template with style, script and data inline. Inside the
/// JSON, `<`, `>`, `&`, U+2028 and U+2029 are written as `\u` escapes, which `JSON.parse`
/// reads back as the same characters: no name or file name in the data can then close
/// its script element (`</script>`) or open a comment or a script in it (`<!--<script>`
/// makes the parser swallow the page's own script, a blank page).
/// The data goes in last, so that nothing in it is taken for a placeholder.
fn fill(template: &str, style: &str, script: &str, data: &Json) -> String {
    let data = script_safe(&data.to_string());
    template
        .replace("/*{{style}}*/", &format!("{PAGE_STYLE}{style}"))
        .replace("/*{{script}}*/", &format!("{PAGE_SCRIPT}{script}"))
        .replace("/*{{data}}*/", &data)
}

/// JSON text with the characters that mean something to an HTML script element (or end a
/// line in old JavaScript) escaped; they occur only inside strings, where an escape is
/// the same character.
fn script_safe(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' | '>' | '&' | '\u{2028}' | '\u{2029}' => out.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_enumeration_parameter_shows_its_item_however_it_was_given() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0"><TypeDefinitions>
            <SimpleType name="Mode"><Enumeration><Item name="pd" value="1"/><Item name="lqr" value="3"/></Enumeration></SimpleType>
            </TypeDefinitions><ModelVariables>
            <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
            <ScalarVariable name="other" valueReference="1" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
            </ModelVariables></fmiModelDescription>"#;
        let model = ModelDescription::parse("m.xml", xml).unwrap();
        let mut spec: FmuSpec = serde_json::from_str(r#"{ "path": "m.fmu", "name": "c" }"#).unwrap();
        spec.parameters
            .insert("mode".into(), crate::system_description::Value::Text("lqr".into()));
        let shown = parameters(&Instance {
            spec: &spec,
            model: &model,
        });
        assert_eq!(
            shown["mode"],
            json!({ "value": 3.0, "item": "lqr", "unit": null, "set": true })
        );
        assert_eq!(
            shown["other"],
            json!({ "value": 1.0, "item": "pd", "unit": null, "set": false })
        );
    }

    fn table(names: &[&str]) -> Table {
        Table::from_columns(
            names.iter().map(|n| n.to_string()).collect(),
            vec![vec![0.0]; names.len()],
        )
    }

    #[test]
    fn roles_are_found_by_their_columns_whatever_the_instances_are_called() {
        let run = table(&[
            "time",
            "pd.motor_command",
            "robot.p",
            "robot.theta",
            "robot.motor_command",
        ]);
        assert_eq!(instance_with(&run, &["theta", "p"], None), Some("robot"));
        assert_eq!(instance_with(&run, &["motor_command"], Some("robot")), Some("pd"));
        assert_eq!(
            instance_with(&table(&["time", "robot.theta"]), &["theta", "p"], None),
            None
        );
    }

    #[test]
    fn no_text_in_the_data_can_close_or_comment_out_its_script_element() {
        let title = "runs/</script><script>alert(1)</script><!--<script>&amp;\u{2028}\u{2029}.csv";
        let html = fill(
            TEMPLATE,
            STYLE,
            SCRIPT,
            &json!({ "title": title, "names": { title: [title] } }),
        );
        assert_eq!(
            html.matches("</script>").count(),
            2,
            "the data's and the page script's own"
        );
        let open = r#"<script type="application/json" id="run-data">"#;
        let start = html.find(open).unwrap() + open.len();
        let text = &html[start..start + html[start..].find("</script>").unwrap()];
        assert!(!text.contains(['<', '>', '&', '\u{2028}', '\u{2029}']), "{text}");
        assert!(text.contains(r"runs/\u003c/script\u003e"), "{text}");
        let data: Json = serde_json::from_str(text).unwrap();
        assert_eq!(
            (data["title"].as_str(), data["names"][title][0].as_str()),
            (Some(title), Some(title))
        );
    }
}
