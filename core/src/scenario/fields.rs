//! Scenario fields by their dotted path, as a campaign and Python's `Scenario.with_values` name them: resolved against the base
//! scenario (`*` over the four channels, a controller by its name), written into a copy of it, and
//! checked by the scenario's own validation.

use std::path::Path;

use toml_edit::{DocumentMut, InlineTable, Item, Table, TableLike, Value};

use super::{Problem, Scenario};
use crate::channel::Channel;

/// One step into the scenario's TOML.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Step {
    Key(String),
    /// `controllers`, and its `[[controllers]]` entry at this index.
    Controller(usize),
    /// An item of an array of numbers (or of arrays of them), by its index: `center.2`,
    /// `points.1.0`.
    Index(usize),
}

/// One field to set, `*` expanded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Target {
    steps: Vec<Step>,
    /// Its name as a results column, e.g. `channels.roll.disturbance.phase`.
    pub column: String,
    /// Its name in the scenario's own errors, e.g. `controllers[1].gains.roll.kappa`.
    scenario_field: String,
}

/// The base scenario, for resolving and checking fields.
pub struct FieldSet<'a> {
    document: &'a DocumentMut,
    base: &'a Scenario,
}

impl<'a> FieldSet<'a> {
    pub fn new(document: &'a DocumentMut, base: &'a Scenario) -> Self {
        Self { document, base }
    }

    /// The targets `field` names, or why it names none (with a "did you mean").
    pub fn targets(&self, field: &str) -> Result<Vec<Target>, String> {
        let parts: Vec<&str> = field.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(format!("`{field}` is not a dotted field path such as vehicle.mass"));
        }
        let expansions: Vec<Vec<&str>> = match parts.as_slice() {
            ["channels", "*", rest @ ..] => Channel::ALL
                .iter()
                .map(|c| [&["channels", c.name()][..], rest].concat())
                .collect(),
            _ if parts.contains(&"*") => {
                return Err(format!(
                    "{field}: `*` stands only for the channel, as in channels.*.disturbance.phase"
                ));
            }
            _ => vec![parts.clone()],
        };
        let mut targets = Vec::with_capacity(expansions.len());
        for parts in expansions {
            let target = self.resolve(&parts)?;
            // The field exists where the scenario reads it: a number there parses, or fails on its
            // value, not on its name.
            if let Err((Problem::Format, message)) = self.outcome(&target, 1.0) {
                return Err(format!(
                    "{} is not a number field of the scenario: {}",
                    target.column,
                    without_probe(&message)
                ));
            }
            targets.push(target);
        }
        Ok(targets)
    }

    fn resolve(&self, parts: &[&str]) -> Result<Target, String> {
        let mut steps = Vec::with_capacity(parts.len());
        let mut scenario_field = Vec::with_capacity(parts.len());
        let mut k = 0;
        while k < parts.len() {
            if parts[k] == "controllers" && k + 1 < parts.len() {
                let name = parts[k + 1];
                let names: Vec<&str> = self.base.controllers.iter().map(|c| c.name.as_str()).collect();
                let index = names.iter().position(|n| *n == name).ok_or_else(|| {
                    let near = names
                        .iter()
                        .min_by_key(|n| strsim::damerau_levenshtein(name, n))
                        .map_or(String::new(), |n| format!("; did you mean `{n}`?"));
                    format!(
                        "the base scenario has no controller named `{name}` (it has {}){near}",
                        names.join(", ")
                    )
                })?;
                steps.push(Step::Controller(index));
                scenario_field.push(format!("controllers[{index}]"));
                k += 2;
            } else if let (Ok(index), Some(last)) = (parts[k].parse::<usize>(), scenario_field.last_mut()) {
                steps.push(Step::Index(index));
                *last = format!("{last}[{index}]");
                k += 1;
            } else {
                steps.push(Step::Key(parts[k].to_owned()));
                scenario_field.push(parts[k].to_owned());
                k += 1;
            }
        }
        if let Some(k) = steps.iter().position(|s| matches!(s, Step::Index(_)))
            && steps[k..].iter().any(|s| !matches!(s, Step::Index(_)))
        {
            return Err(format!(
                "`{}`: after an index come only indices, as in position.reference.points.1.0 (arrays here hold numbers or arrays of them)",
                parts.join(".")
            ));
        }
        Ok(Target {
            steps,
            column: parts.join("."),
            scenario_field: scenario_field.join("."),
        })
    }

    /// Whether `value` is in the field's own valid range; if not, what the scenario says.
    pub fn check(&self, target: &Target, value: f64) -> Result<(), String> {
        match self.outcome(target, value) {
            Err((Problem::Range, message)) => Err(format!(
                "{} = {value} is outside its valid range: {message}",
                target.column
            )),
            _ => Ok(()),
        }
    }

    /// The base with `target` set to `value`, validated: the kind of error at the target itself.
    fn outcome(&self, target: &Target, value: f64) -> Result<(), (Problem, String)> {
        let mut document = self.document.clone();
        set(&mut document, target, value).map_err(|e| (Problem::Format, e))?;
        match Scenario::from_document(document, Path::new("campaign run")) {
            Ok(_) => Ok(()),
            Err(e) => match e.diagnostic() {
                Some(d) if d.field == target.scenario_field || d.kind == Problem::Format => {
                    Err((d.kind, d.message.clone()))
                }
                _ => Ok(()),
            },
        }
    }
}

/// Write `value` at `target` in `document`, making the tables on the way that are missing; or say
/// why the document has no place for it.
pub fn set(document: &mut DocumentMut, target: &Target, value: f64) -> Result<(), String> {
    let keys = target
        .steps
        .iter()
        .position(|s| matches!(s, Step::Index(_)))
        .unwrap_or(target.steps.len());
    let (steps, indices) = target.steps.split_at(keys);
    let Some((Step::Key(last), path)) = steps.split_last() else {
        return Err(format!("{} names a controller, not one of its fields", target.column));
    };
    let mut table: &mut dyn TableLike = document.as_table_mut();
    let mut inline = false;
    for step in path {
        let item = match step {
            Step::Key(key) => table.entry(key).or_insert_with(|| {
                if inline {
                    Item::Value(Value::InlineTable(InlineTable::new()))
                } else {
                    let mut table = Table::new();
                    table.set_implicit(true);
                    Item::Table(table)
                }
            }),
            Step::Controller(index) => {
                let entry = table
                    .get_mut("controllers")
                    .and_then(Item::as_array_of_tables_mut)
                    .and_then(|tables| tables.get_mut(*index));
                match entry {
                    Some(controller) => {
                        table = controller;
                        inline = false;
                        continue;
                    }
                    None => {
                        return Err(
                            "campaigns set controller fields in [[controllers]] tables, not in an inline array".into(),
                        );
                    }
                }
            }
            // `steps` ends before the first index.
            Step::Index(_) => unreachable!("indices come after the keys"),
        };
        inline = !item.is_table();
        match item.as_table_like_mut() {
            Some(next) => table = next,
            None => {
                return Err(format!(
                    "{}: the scenario has a value where a table would hold this field",
                    target.column
                ));
            }
        }
    }
    if indices.is_empty() {
        table.insert(last, toml_edit::value(value));
        return Ok(());
    }
    let mut array = table
        .get_mut(last)
        .and_then(Item::as_array_mut)
        .ok_or_else(|| format!("{}: the scenario has no array `{last}` here to index", target.column))?;
    for (k, step) in indices.iter().enumerate() {
        let Step::Index(index) = *step else {
            return Err(format!("{}: after an index come only indices", target.column));
        };
        let len = array.len();
        if index >= len {
            return Err(format!(
                "{}: index {index} is past the end of an array of {len} item{}",
                target.column,
                if len == 1 { "" } else { "s" }
            ));
        }
        if k + 1 == indices.len() {
            array.replace(index, value);
            return Ok(());
        }
        array = array
            .get_mut(index)
            .and_then(Value::as_array_mut)
            .ok_or_else(|| format!("{}: item {index} is a number, not an array to index", target.column))?;
    }
    Ok(())
}

/// A probe's failure, said without the probe: the field was tried with 1.0, which the author
/// never wrote, so "invalid type: floating point `1.0`, expected u64" becomes what the field
/// takes ("it takes a whole number, and campaigns and with_values set real numbers").
fn without_probe(message: &str) -> String {
    let Some(expected) = message.strip_prefix("invalid type: floating point `1.0`, expected ") else {
        return message.to_owned();
    };
    let takes = match expected {
        "u8" | "u16" | "u32" | "u64" | "usize" | "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number",
        other => other,
    };
    format!("it takes {takes}, and campaigns and with_values set real numbers: give it in the file")
}
