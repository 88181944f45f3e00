//! Errors of the shape constructors: every problem with the parameters, each
//! naming the parameter it is about.

use std::fmt;

/// One problem with one constructor parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterProblem {
    /// Name of the parameter, as the material specification spells it
    /// (e.g. `minor_radius`, `curve.radius`); empty when the problem is about the
    /// whole input (e.g. an uploaded mesh).
    pub parameter: String,
    /// What is wrong, in words a user can act on.
    pub message: String,
}

/// Why a shape could not be built: every problem found, not just the first.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ShapeError {
    /// Every problem found, in the order checked.
    pub problems: Vec<ParameterProblem>,
}

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self
            .problems
            .iter()
            .map(|p| if p.parameter.is_empty() { p.message.clone() } else { format!("{}: {}", p.parameter, p.message) })
            .collect();
        f.write_str(&parts.join("; "))
    }
}

/// Collects parameter problems while a constructor checks its input.
#[derive(Default)]
pub(crate) struct Problems(Vec<ParameterProblem>);

impl Problems {
    pub(crate) fn add(&mut self, parameter: &str, message: impl Into<String>) {
        self.0.push(ParameterProblem { parameter: parameter.to_string(), message: message.into() });
    }

    /// Records a problem unless `value` is finite and strictly positive.
    pub(crate) fn positive(&mut self, parameter: &str, value: f64) {
        if !value.is_finite() {
            self.add(parameter, format!("must be a finite number, got {value}"));
        } else if value <= 0.0 {
            self.add(parameter, format!("must be positive, got {value}"));
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// `Ok(())` when nothing was recorded, else every recorded problem (taken out,
    /// leaving the collector empty for further checks).
    pub(crate) fn finish(&mut self) -> Result<(), ShapeError> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(ShapeError { problems: std::mem::take(&mut self.0) })
        }
    }
}
