//! Scenario files: a TOML schema ([`schema`]), its conversion into the model with every
//! check of sense ([`convert()`]), and errors that name the file, line, column, field and fix
//! ([`error`]).
pub mod convert;
pub mod error;
mod exact;
pub mod input;
pub mod muscles;
pub mod overrides;
pub mod probe;
pub mod report;
pub mod schema;

pub use convert::{convert, Scenario};
pub use error::ScenarioError;
pub use schema::ScenarioFile;

use std::path::Path;

/// Parses TOML text into a scenario; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let spec: ScenarioFile =
        toml::from_str(text).map_err(|e| ScenarioError::from_toml(&e, text, file))?;
    convert(spec, file).map_err(|e| e.located(text))
}

/// Reads and converts a scenario file.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let text =
        input::read_text(path, input::SCENARIO_LIMIT).map_err(|source| ScenarioError::Io {
            file: file.clone(),
            source,
        })?;
    parse(&text, &file)
}

/// Parses TOML text with the values at the overrides' paths replaced (see [`overrides`]);
/// `file` names it in errors.
pub fn parse_with_overrides(
    text: &str,
    file: &str,
    overrides: &[overrides::Override],
) -> Result<Scenario, overrides::OverrideError> {
    let (text, _) = overrides::apply(text, file, overrides)?;
    parse(&text, file).map_err(overrides::OverrideError::Scenario)
}
