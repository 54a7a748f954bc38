//! Reading a scenario file for `skyfront plan`: the scenario itself (skyfront-trajectory's
//! format, docs/scenario.md) plus an optional `[plan]` table that only `skyfront plan` reads:
//!
//! ```toml
//! [plan]
//! geographic_origin = { latitude = 47.37, longitude = 8.54, altitude = 400.0 }
//!
//! [[plan.choices]]
//! rule = "weighted"
//! label = "fast"
//! weights = [0.7, 0.1, 0.05, 0.05, 0.05, 0.05]
//! ```
//!
//! The `[plan]` table is taken out before the rest is handed to
//! [`Scenario::from_toml_str`] / [`Scenario::from_json_str`].

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};
use skyfront_trajectory::Scenario;

use super::choice::ChoiceRule;
use super::report::GeographicOrigin;

/// The `[plan]` table of a scenario file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanSection {
    /// WGS84 position of the planar origin; enables WGS84 GeoJSON and QGroundControl missions.
    pub geographic_origin: Option<GeographicOrigin>,
    /// Decision rules replacing the paper's six (the command line's, if any, win).
    pub choices: Option<Vec<ChoiceRule>>,
}

/// A scenario read from a file, with its `[plan]` table.
#[derive(Debug, Clone)]
pub struct ScenarioFile {
    /// The scenario.
    pub scenario: Scenario,
    /// The plan settings of the file (empty when it has none).
    pub plan: PlanSection,
}

/// Reads a `.toml` or `.json` scenario file.
pub fn read_scenario_file(path: &Path) -> anyhow::Result<ScenarioFile> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read scenario file {}", path.display()))?;
    let context = || format!("scenario file {}", path.display());
    let (mut scenario, plan) = match extension.as_deref() {
        Some("toml") => {
            let mut table: toml::Table = toml::from_str(&text).with_context(context)?;
            match table.remove("plan") {
                // Without a [plan] table the text goes through unchanged, so that errors
                // point at the user's own lines.
                None => (
                    Scenario::from_toml_str(&text).with_context(context)?,
                    PlanSection::default(),
                ),
                Some(plan) => {
                    let plan: PlanSection = plan.try_into().with_context(|| {
                        format!("[plan] table of scenario file {}", path.display())
                    })?;
                    let rest = toml::to_string(&table).with_context(context)?;
                    (Scenario::from_toml_str(&rest).with_context(context)?, plan)
                }
            }
        }
        Some("json") => {
            let mut value: serde_json::Value = serde_json::from_str(&text).with_context(context)?;
            let plan = match value.as_object_mut().and_then(|o| o.remove("plan")) {
                None => PlanSection::default(),
                Some(plan) => serde_json::from_value(plan).with_context(|| {
                    format!("\"plan\" object of scenario file {}", path.display())
                })?,
            };
            let rest = serde_json::to_string(&value).with_context(context)?;
            (Scenario::from_json_str(&rest).with_context(context)?, plan)
        }
        _ => anyhow::bail!(
            "scenario file {} must end in .toml or .json",
            path.display()
        ),
    };
    // Relative terrain paths start at the scenario file's directory, as Scenario::from_path does.
    scenario.base_dir = Some(
        path.parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
    );
    if let Some(origin) = &plan.geographic_origin {
        super::geo::validate_origin(origin).map_err(|reason| {
            anyhow::anyhow!("[plan] table of scenario file {}: {reason}", path.display())
        })?;
    }
    for rule in plan.choices.iter().flatten() {
        rule.validate()
            .with_context(|| format!("[plan] table of scenario file {}", path.display()))?;
    }
    Ok(ScenarioFile { scenario, plan })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn the_plan_table_is_read_and_the_rest_is_the_scenario() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(
            dir.path(),
            "s.toml",
            "nodes = 7\n[plan]\ngeographic_origin = { latitude = 47.0, longitude = 8.0, altitude = 400.0 }\n\
             [[plan.choices]]\nrule = \"knee\"\nlabel = \"k\"\n",
        );
        let file = read_scenario_file(&path).unwrap();
        assert_eq!(file.scenario.nodes, 7);
        assert_eq!(file.plan.geographic_origin.unwrap().latitude, 47.0);
        assert_eq!(file.plan.choices.unwrap()[0].label(), "k");
    }

    #[test]
    fn json_works_too() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(
            dir.path(),
            "s.json",
            r#"{"nodes": 9, "plan": {"choices": []}}"#,
        );
        let file = read_scenario_file(&path).unwrap();
        assert_eq!(file.scenario.nodes, 9);
        assert_eq!(file.plan.choices, Some(Vec::new()));
    }

    #[test]
    fn bad_files_are_errors_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("none.toml");
        let error = format!("{:#}", read_scenario_file(&missing).unwrap_err());
        assert!(error.contains("none.toml"), "{error}");
        let path = write(dir.path(), "bad.toml", "nodes = [");
        let error = format!("{:#}", read_scenario_file(&path).unwrap_err());
        assert!(error.contains("bad.toml"), "{error}");
        let path = write(dir.path(), "s.yaml", "nodes: 3");
        let error = format!("{:#}", read_scenario_file(&path).unwrap_err());
        assert!(error.contains(".toml or .json"), "{error}");
        let path = write(dir.path(), "p.toml", "[plan]\nunknown = 1\n");
        let error = format!("{:#}", read_scenario_file(&path).unwrap_err());
        assert!(error.contains("[plan]"), "{error}");
        let path = write(
            dir.path(),
            "o.toml",
            "[plan]\ngeographic_origin = { latitude = 95.0, longitude = 8.0, altitude = 0.0 }\n",
        );
        let error = format!("{:#}", read_scenario_file(&path).unwrap_err());
        assert!(error.contains("latitude"), "{error}");
    }
}
