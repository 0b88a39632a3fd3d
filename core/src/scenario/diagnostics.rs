//! Scenario errors that point at the file, line, column and field, and say what would be valid;
//! and the translation of toml_edit's and serde's errors into them.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use toml_edit::{ImDocument, Item, Value};

/// Why a scenario could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read (missing, a directory, unreadable, not UTF-8).
    #[error("{}: cannot read scenario: {reason}", path.display())]
    Read { path: PathBuf, reason: String },
    /// The file was read but is not a valid scenario.
    #[error("{0}")]
    Invalid(Box<Diagnostic>),
}

/// What kind of problem a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Problem {
    /// Not a scenario: TOML syntax, an unknown or missing field, a wrong type.
    Format,
    /// A value outside its own valid range (a mass ≤ 0, a negative noise).
    Range,
    /// Values each valid alone that do not fit together (an initial error outside the barrier,
    /// κ ≤ L_δ for SMC, a bound that crosses the reference).
    Infeasible,
}

impl ScenarioError {
    /// The same error, of `kind`.
    pub fn of_kind(mut self, kind: Problem) -> Self {
        if let ScenarioError::Invalid(d) = &mut self {
            d.kind = kind;
        }
        self
    }

    /// The located diagnostic, for an invalid (not unreadable) scenario.
    pub fn diagnostic(&self) -> Option<&Diagnostic> {
        match self {
            ScenarioError::Invalid(d) => Some(d),
            ScenarioError::Read { .. } => None,
        }
    }
}

/// One located problem in a scenario file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub kind: Problem,
    pub file: PathBuf,
    /// 1-based.
    pub line: usize,
    /// 1-based, in characters.
    pub column: usize,
    /// Dotted key path of the offending field, e.g. `channels.roll.gains.kappa`.
    pub field: String,
    /// What is wrong and what would be valid.
    pub message: String,
    /// The offending source line, for display.
    source_line: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let field = if self.field.is_empty() {
            "(top level)"
        } else {
            &self.field
        };
        writeln!(
            f,
            "{}:{}:{}: error in `{field}`: {}",
            self.file.display(),
            self.line,
            self.column,
            self.message
        )?;
        let gutter = self.line.to_string().len();
        writeln!(f, "{:gutter$} |", "")?;
        writeln!(f, "{} | {}", self.line, self.source_line)?;
        write!(f, "{:gutter$} | {:>col$}", "", "^", col = self.column)
    }
}

/// One step of a key path into a TOML document.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    Key(String),
    Index(usize),
}

/// A key path into the scenario file, e.g. `controllers[1].gains.roll`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct FieldPath(pub Vec<Segment>);

impl FieldPath {
    pub fn key(mut self, key: &str) -> Self {
        self.0.push(Segment::Key(key.to_owned()));
        self
    }

    pub fn index(mut self, index: usize) -> Self {
        self.0.push(Segment::Index(index));
        self
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, segment) in self.0.iter().enumerate() {
            match segment {
                Segment::Key(key) if i == 0 => write!(f, "{key}")?,
                Segment::Key(key) => write!(f, ".{key}")?,
                Segment::Index(index) => write!(f, "[{index}]")?,
            }
        }
        Ok(())
    }
}

/// Turns spans and key paths of one parsed document into [`Diagnostic`]s.
pub struct Locator<'a> {
    pub file: &'a Path,
    pub text: &'a str,
    pub document: Option<&'a ImDocument<String>>,
}

impl Locator<'_> {
    /// A diagnostic at byte offset `at`.
    pub fn at(&self, at: usize, field: String, message: String) -> ScenarioError {
        let at = at.min(self.text.len());
        let line_start = self.text[..at].rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.text[at..].find('\n').map_or(self.text.len(), |i| at + i);
        let line = self.text[..at].matches('\n').count() + 1;
        let column = self.text[line_start..at].chars().count() + 1;
        ScenarioError::Invalid(Box::new(Diagnostic {
            kind: Problem::Format,
            file: self.file.to_owned(),
            line,
            column,
            field,
            message,
            source_line: self.text[line_start..line_end].trim_end_matches('\r').to_owned(),
        }))
    }

    /// A diagnostic at the value of `path`, or at its nearest ancestor present in the file.
    pub fn field(&self, path: &FieldPath, message: impl Into<String>) -> ScenarioError {
        let at = self
            .document
            .and_then(|doc| span_of(doc.as_item(), &path.0))
            .map_or(0, |s| s.start);
        self.at(at, path.to_string(), message.into())
    }

    /// Whether the file itself gives `path`, rather than leaving it at a default.
    pub fn gives(&self, path: &FieldPath) -> bool {
        let Some(mut item) = self.document.map(|doc| doc.as_item()) else {
            return false;
        };
        for segment in &path.0 {
            let child = match segment {
                Segment::Key(key) => item.get(key.as_str()),
                Segment::Index(index) => item.get(*index),
            };
            match child {
                Some(child) => item = child,
                None => return false,
            }
        }
        true
    }

    /// The dotted path of the innermost key or value whose span contains `at`.
    pub fn path_at(&self, at: usize) -> String {
        let mut path = FieldPath::default();
        if let Some(doc) = self.document {
            find_path(doc.as_item(), at, &mut path);
        }
        path.to_string()
    }

    /// Where `key` is, and its dotted path, in the table that [`path_at`](Self::path_at)`(at)`
    /// names.
    pub fn key_in_table_at(&self, at: usize, key: &str) -> Option<(usize, String)> {
        let doc = self.document?;
        let mut path = FieldPath::default();
        find_path(doc.as_item(), at, &mut path);
        let mut item = doc.as_item();
        for segment in &path.0 {
            item = match segment {
                Segment::Key(k) => item.get(k.as_str())?,
                Segment::Index(i) => item.get(*i)?,
            };
        }
        let (k, _) = item.as_table_like()?.get_key_value(key)?;
        Some((k.span()?.start, path.key(key).to_string()))
    }
}

impl Locator<'_> {
    /// A toml_edit syntax error, on one line.
    pub fn syntax(&self, e: &toml_edit::TomlError) -> ScenarioError {
        let at = e.span().map_or(0, |s| s.start);
        // toml_edit puts its "expected ..." on a line of its own: keep the message on one line.
        let lines: Vec<&str> = e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect();
        let message = match lines.join("; ") {
            // toml_edit says nothing when the file ends after a `key =`.
            m if m.is_empty() && at >= self.text.trim_end().len() => {
                "the file ends where a value is expected after `=`".to_owned()
            }
            m if m.is_empty() => "unexpected text".to_owned(),
            m => m,
        };
        let field = duplicate_key_field(&message).unwrap_or_default();
        self.at(at, field, format!("TOML syntax: {message}"))
    }

    /// A serde error from reading the document into the file types, at the field it is about.
    pub fn serde(&self, e: &toml_edit::de::Error) -> ScenarioError {
        let at = e.span().map_or(0, |s| s.start);
        let message = explain_serde(e.message());
        // An error about the root table (a missing top-level field) has the root's span, which
        // starts at the first key: that key is not the field.
        let about_root = e.span().is_none() || e.span() == self.document.and_then(|d| d.as_item().span());
        let mut field = if about_root { String::new() } else { self.path_at(at) };
        // A document built in memory has no spans: toml_edit then names the keys in its text.
        if e.span().is_none()
            && let Some(keys) = e
                .to_string()
                .lines()
                .find_map(|l| quoted_after(l.strip_prefix("in ")?, ""))
        {
            field = keys;
        }
        if let Some(missing) = quoted_after(e.message(), "missing field") {
            field = if field.is_empty() {
                missing
            } else {
                format!("{field}.{missing}")
            };
        }
        // Internally tagged enums (`reference`) are buffered by serde, which loses the span of
        // an unknown key: the error points at the table, so find the key in it.
        if let Some(unknown) = quoted_after(e.message(), "unknown field")
            && field != unknown
            && !field.ends_with(&format!(".{unknown}"))
            && let Some((key_at, key_field)) = self.key_in_table_at(at, &unknown)
        {
            return self.at(key_at, key_field, message);
        }
        self.at(at, field, message)
    }
}

/// The dotted key a toml_edit "duplicate key `K` in table `T`" (or "in document root") names.
fn duplicate_key_field(message: &str) -> Option<String> {
    let marker = "duplicate key `";
    let (key, rest) = message[message.find(marker)? + marker.len()..].split_once('`')?;
    if rest.starts_with(" in document root") {
        return Some(key.to_owned());
    }
    let (table, _) = rest.strip_prefix(" in table `")?.split_once('`')?;
    Some(format!("{table}.{key}"))
}

/// The first back-quoted word after `marker` in a serde message.
fn quoted_after(message: &str, marker: &str) -> Option<String> {
    let rest = &message[message.find(marker)? + marker.len()..];
    let start = rest.find('`')? + 1;
    let end = start + rest[start..].find('`')?;
    Some(rest[start..end].to_owned())
}

/// serde's message in the file's words, with a "did you mean" for a misspelt key or variant.
fn explain_serde(message: &str) -> String {
    let message = plain_types(message.trim());
    let message = message.as_str();
    let unknown = quoted_after(message, "unknown field").or_else(|| quoted_after(message, "unknown variant"));
    let (Some(unknown), Some(list)) = (unknown, message.split_once("expected ").map(|(_, l)| l)) else {
        return message.to_owned();
    };
    let candidates: Vec<&str> = list.split('`').skip(1).step_by(2).collect();
    let best = candidates
        .iter()
        .map(|c| (strsim::damerau_levenshtein(&unknown, c), *c))
        .min()
        // Not when every character would change: `x` is not a misspelt `dt`.
        .filter(|(distance, c)| *distance <= 2.max(c.len() / 3) && *distance < unknown.chars().count());
    match best {
        Some((_, suggestion)) => format!("{message}; did you mean `{suggestion}`?"),
        None => message.to_owned(),
    }
}

/// serde names the Rust type it expected (`struct GainTable`, `internally tagged enum
/// Reference`), which the file's author never sees: say what TOML would do instead.
fn plain_types(message: &str) -> String {
    const TYPES: [(&str, &str); 4] = [
        (
            "internally tagged enum ",
            "a table with a `kind` (scenarios/reference.toml lists each kind's fields)",
        ),
        ("tuple struct ", "an array"),
        ("struct ", "a table"),
        ("enum ", "one of its names"),
    ];
    let mut message = message
        .replace("expected a sequence", "expected an array")
        .replace("expected a map", "expected a table");
    for (rust, toml) in TYPES {
        let marker = format!("expected {rust}");
        if let Some(start) = message.find(&marker) {
            let name = start + marker.len();
            let end = message[name..]
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .map_or(message.len(), |n| name + n);
            message = format!("{}expected {toml}{}", &message[..start], &message[end..]);
            break;
        }
    }
    message
}

fn span_of(item: &Item, path: &[Segment]) -> Option<Range<usize>> {
    let Some((first, rest)) = path.split_first() else {
        return item.span();
    };
    let child = match first {
        Segment::Key(key) => item.get(key.as_str()),
        Segment::Index(index) => item.get(*index),
    };
    match child {
        Some(child) => span_of(child, rest)
            .or_else(|| key_span(item, first))
            .or_else(|| child.span()),
        None => item.span(),
    }
}

fn key_span(item: &Item, segment: &Segment) -> Option<Range<usize>> {
    let Segment::Key(key) = segment else { return None };
    item.as_table_like()?.get_key_value(key).and_then(|(k, _)| k.span())
}

/// Descend into the child whose key or value span contains `at`.
fn find_path(item: &Item, at: usize, path: &mut FieldPath) {
    let contains = |span: Option<Range<usize>>| span.is_some_and(|s| s.start <= at && at < s.end.max(s.start + 1));
    if let Some(table) = item.as_table_like() {
        for (key, child) in table.iter() {
            let key_span = table.get_key_value(key).and_then(|(k, _)| k.span());
            if contains(key_span) {
                path.0.push(Segment::Key(key.to_owned()));
                return;
            }
            // Header tables, and the entries of arrays of tables, may be spread over the file.
            let spread = child.is_table() || child.is_array_of_tables();
            if contains(child.span()) || spread && contains_any(child, at) {
                path.0.push(Segment::Key(key.to_owned()));
                return find_path(child, at, path);
            }
        }
    } else if let Some(tables) = item.as_array_of_tables() {
        for (i, table) in tables.iter().enumerate() {
            if contains(table.span()) || contains_any(&Item::Table(table.clone()), at) {
                path.0.push(Segment::Index(i));
                return find_path(&Item::Table(table.clone()), at, path);
            }
        }
    } else if let Some(Value::Array(array)) = item.as_value() {
        for (i, value) in array.iter().enumerate() {
            if contains(value.span()) {
                path.0.push(Segment::Index(i));
                return find_path(&Item::Value(value.clone()), at, path);
            }
        }
    }
}

/// Whether any key or value below a (header) table spans `at`: a table's own span may cover only
/// its header.
fn contains_any(item: &Item, at: usize) -> bool {
    let mut probe = FieldPath::default();
    find_path(item, at, &mut probe);
    !probe.0.is_empty()
}
