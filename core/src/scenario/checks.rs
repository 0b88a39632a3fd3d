//! The located checks every part of a scenario file is validated with.

use toml_edit::{Item, Value};

use super::diagnostics::{Locator, Segment};
use super::{FieldPath, Problem, ScenarioError};
pub(super) use crate::numbers::{number, round6};

pub(super) type Checked<T> = Result<T, ScenarioError>;

/// Located failures for one file.
pub(super) struct Checks<'a> {
    pub locator: &'a Locator<'a>,
}

impl Checks<'_> {
    /// Fail at `path` with `message`: a value outside its range.
    pub fn fail<T>(&self, path: FieldPath, message: String) -> Checked<T> {
        Err(self.locator.field(&path, message).of_kind(Problem::Range))
    }

    /// Fail at `path` with `message`: values that do not fit together.
    pub fn fail_jointly<T>(&self, path: FieldPath, message: String) -> Checked<T> {
        Err(self.locator.field(&path, message).of_kind(Problem::Infeasible))
    }

    /// Fail at `path` with `message` unless `ok`, where `ok` depends on other fields too.
    pub fn ensure_jointly(&self, ok: bool, path: FieldPath, message: impl FnOnce() -> String) -> Checked<()> {
        if ok { Ok(()) } else { self.fail_jointly(path, message()) }
    }

    /// Fail at `path` with `message` unless `ok`.
    pub fn ensure(&self, ok: bool, path: FieldPath, message: impl FnOnce() -> String) -> Checked<()> {
        if ok { Ok(()) } else { self.fail(path, message()) }
    }

    /// `value` > 0, or "`what` must be > 0, got `value`".
    pub fn positive(&self, path: FieldPath, value: f64, what: &str) -> Checked<()> {
        self.ensure(value > 0.0, path, || format!("{what} must be > 0, got {value}"))
    }
}

/// TOML allows `inf` and `nan`; quadviz does not, anywhere.
pub fn check_finite(locator: &Locator, item: &Item, path: &mut FieldPath) -> Checked<()> {
    let mut child = |segment: Segment, item: &Item| {
        path.0.push(segment);
        let result = check_finite(locator, item, path);
        path.0.pop();
        result
    };
    if let Some(table) = item.as_table_like() {
        for (key, value) in table.iter() {
            child(Segment::Key(key.to_owned()), value)?;
        }
    } else if let Some(tables) = item.as_array_of_tables() {
        for (i, table) in tables.iter().enumerate() {
            child(Segment::Index(i), &Item::Table(table.clone()))?;
        }
    } else if let Some(value) = item.as_value() {
        match value {
            Value::Float(f) if !f.value().is_finite() => {
                return Err(locator.at(
                    f.span().map_or(0, |s| s.start),
                    path.to_string(),
                    format!("{} is not a finite number: every number must be finite", f.value()),
                ));
            }
            Value::Array(array) => {
                for (i, v) in array.iter().enumerate() {
                    child(Segment::Index(i), &Item::Value(v.clone()))?;
                }
            }
            Value::InlineTable(t) => {
                for (key, v) in t.iter() {
                    child(Segment::Key(key.to_owned()), &Item::Value(v.clone()))?;
                }
            }
            _ => {}
        }
    }
    Ok(())
}
