//! Errors of reading and validating a material specification.

use std::fmt;

/// The JSON text is not a material specification: the message names the field
/// path and the line and column.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct SpecError {
    /// The dotted path of the offending value (`elements.flat.segments`); empty for the
    /// document as a whole.
    pub field: String,
    /// What is wrong, naming the field path and the line and column of the JSON text.
    pub message: String,
}

/// One problem with a specification, naming the field it is about with a
/// dotted path (e.g. `elements.flat.minor_radius`, `cell.instances[2].element`).
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationError {
    /// The dotted path of the offending field.
    pub field: String,
    /// What is wrong, in words a user can act on.
    pub message: String,
}

impl fmt::Display for ValidationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

/// Every problem found in a specification (never empty).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ValidationErrors(pub Vec<ValidationError>);

impl fmt::Display for ValidationErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lines: Vec<String> = self.0.iter().map(ToString::to_string).collect();
        f.write_str(&lines.join("; "))
    }
}

/// Collects validation errors.
#[derive(Default)]
pub(crate) struct Report(pub(crate) Vec<ValidationError>);

impl Report {
    pub(crate) fn add(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.0.push(ValidationError { field: field.into(), message: message.into() });
    }
}
