//! How a varied field is drawn: the distribution of a `[[vary]]` entry, read from the campaign's
//! document item by item, so that every form's arity, types and keys are checked and each problem
//! is located at the item at fault with the form that would be valid.

use toml_edit::{Item, TableLike, Value};

use crate::scenario::{FieldPath, Problem};

/// How one field varies. In a campaign file: one `[[vary]]` entry with `field` and exactly one
/// of these keys.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Uniform on [lo, hi].
    Uniform { lo: f64, hi: f64 },
    /// Log-uniform on [lo, hi], 0 < lo.
    LogUniform { lo: f64, hi: f64 },
    /// Normal (mean, std), truncated to [lo, hi] by redrawing.
    Normal { mean: f64, std: f64, lo: f64, hi: f64 },
    /// One of these values, each equally likely.
    Choose(Vec<f64>),
    /// Every one of these values: the campaign runs the cartesian product of its grids.
    Grid(Vec<f64>),
}

impl Distribution {
    /// The values that bound what it can give: what a campaign checks against the field's range.
    pub fn support(&self) -> Vec<f64> {
        match self {
            Distribution::Uniform { lo, hi }
            | Distribution::LogUniform { lo, hi }
            | Distribution::Normal { lo, hi, .. } => vec![*lo, *hi],
            Distribution::Choose(values) | Distribution::Grid(values) => values.clone(),
        }
    }

    /// Its key in a `[[vary]]` entry.
    pub fn key(&self) -> &'static str {
        match self {
            Distribution::Uniform { .. } => UNIFORM.key,
            Distribution::LogUniform { .. } => LOG_UNIFORM.key,
            Distribution::Normal { .. } => NORMAL.key,
            Distribution::Choose(_) => CHOOSE.key,
            Distribution::Grid(_) => GRID.key,
        }
    }
}

/// One form of distribution: which, its key, and what it takes (for the messages).
#[derive(Clone, Copy)]
struct Form {
    which: Which,
    key: &'static str,
    takes: &'static str,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Which {
    Uniform,
    LogUniform,
    Normal,
    Choose,
    Grid,
}

const fn form(which: Which, key: &'static str, takes: &'static str) -> Form {
    Form { which, key, takes }
}

const UNIFORM: Form = form(Which::Uniform, "uniform", "[lo, hi], two numbers with lo < hi");
const LOG_UNIFORM: Form = form(
    Which::LogUniform,
    "log_uniform",
    "[lo, hi], two numbers with 0 < lo < hi",
);
const NORMAL: Form = form(
    Which::Normal,
    "normal",
    "{ mean = m, std = s, lo = a, hi = b }, four numbers with s > 0 and a ≤ m ≤ b, a < b",
);
const CHOOSE: Form = form(Which::Choose, "choose", "[v1, v2, …], one number or more");
const GRID: Form = form(
    Which::Grid,
    "grid",
    "[v1, v2, …], one number or more, each once; or { from = a, to = b, count = n }, n ≥ 2 evenly spaced values from a to b ≠ a (or n = 1 with a = b)",
);

/// Every form, in the order the messages list them.
const FORMS: [Form; 5] = [UNIFORM, LOG_UNIFORM, NORMAL, CHOOSE, GRID];

/// Why a distribution is refused: the item at fault, what kind of problem, and what is wrong and
/// would be valid.
#[derive(Debug)]
pub struct Refusal {
    pub at: FieldPath,
    /// Where in the text, when that is a key rather than the value at `at` (an unknown key).
    pub key_offset: Option<usize>,
    pub kind: Problem,
    pub message: String,
}

type Read<T> = Result<T, Refusal>;

/// A value of the wrong shape (type, arity, key) at `at`: the problem, and the form's own.
fn shape<T>(at: FieldPath, form: Form, problem: String) -> Read<T> {
    let message = format!("{problem} ({} takes {})", form.key, form.takes);
    Err(Refusal::new(at, Problem::Format, message))
}

/// A value of the right shape outside what the form allows.
fn range<T>(at: FieldPath, message: String) -> Read<T> {
    Err(Refusal::new(at, Problem::Range, message))
}

impl Refusal {
    fn new(at: FieldPath, kind: Problem, message: String) -> Self {
        let key_offset = None;
        Refusal {
            at,
            key_offset,
            kind,
            message,
        }
    }
}

/// The distribution of one `[[vary]]` entry (`entry`, at `at`, e.g. `vary[2]`); a grid may have
/// at most `max_values` values.
pub fn read(entry: &dyn TableLike, at: &FieldPath, max_values: u64) -> Read<Distribution> {
    let given: Vec<Form> = FORMS.into_iter().filter(|f| entry.contains_key(f.key)).collect();
    let (Some(form), 1) = (given.first().copied(), given.len()) else {
        let got = given.iter().map(|f| f.key).collect::<Vec<_>>().join(", ");
        return range(
            at.clone().key("field"),
            format!(
                "a [[vary]] entry needs exactly one of {}; got {}",
                FORMS.map(|f| f.key).join(", "),
                if got.is_empty() { "none" } else { &got }
            ),
        );
    };
    let at = at.clone().key(form.key);
    let item = entry.get(form.key).unwrap_or(&Item::None);
    match form.which {
        Which::Uniform | Which::LogUniform => {
            let [lo, hi] = pair(item, &at, form)?;
            if lo >= hi {
                return range(at, format!("{} = [lo, hi] needs lo < hi, got [{lo}, {hi}]", form.key));
            }
            if form.which == Which::LogUniform {
                if lo <= 0.0 {
                    return range(at, format!("log_uniform needs 0 < lo, got lo = {lo}"));
                }
                return Ok(Distribution::LogUniform { lo, hi });
            }
            if !(hi - lo).is_finite() {
                return range(
                    at,
                    format!("uniform = [{lo:e}, {hi:e}] is wider than the largest number (hi − lo overflows)"),
                );
            }
            Ok(Distribution::Uniform { lo, hi })
        }
        Which::Normal => normal(item, &at),
        Which::Choose => {
            let values = numbers(item, &at, form)?;
            if values.is_empty() {
                return range(at, "choose needs at least one value".into());
            }
            Ok(Distribution::Choose(values))
        }
        Which::Grid => grid(item, &at, max_values).map(Distribution::Grid),
    }
}

/// `item`'s numbers, if it is an array of numbers.
fn numbers(item: &Item, at: &FieldPath, form: Form) -> Read<Vec<f64>> {
    let Some(array) = item.as_array() else {
        return shape(
            at.clone(),
            form,
            format!("invalid type: {}, expected an array", kind_of(item)),
        );
    };
    array
        .iter()
        .enumerate()
        .map(|(k, value)| number(value, at.clone().index(k), form))
        .collect()
}

/// `item` as `[lo, hi]`.
fn pair(item: &Item, at: &FieldPath, form: Form) -> Read<[f64; 2]> {
    let values = numbers(item, at, form)?;
    let n = values.len();
    <[f64; 2]>::try_from(values).or_else(|_| {
        shape(
            at.clone(),
            form,
            format!(
                "an array of {n} item{} where exactly 2 are needed",
                if n == 1 { "" } else { "s" }
            ),
        )
    })
}

fn number(value: &Value, at: FieldPath, form: Form) -> Read<f64> {
    match value {
        Value::Integer(i) => Ok(*i.value() as f64),
        Value::Float(f) => Ok(*f.value()),
        other => shape(
            at,
            form,
            format!("invalid type: {}, expected a number", value_kind(other)),
        ),
    }
}

/// What `item` is, for a message: `string "x"`, `an array`.
fn kind_of(item: &Item) -> String {
    match item {
        Item::Value(value) => value_kind(value),
        Item::Table(_) => "a table".into(),
        Item::ArrayOfTables(_) => "an array of tables".into(),
        Item::None => "nothing".into(),
    }
}

fn value_kind(value: &Value) -> String {
    match value {
        Value::String(s) => format!("string {:?}", s.value()),
        Value::Integer(i) => format!("integer {}", i.value()),
        Value::Float(f) => format!("floating point {:?}", f.value()),
        Value::Boolean(b) => format!("boolean {}", b.value()),
        Value::Datetime(d) => format!("datetime {}", d.value()),
        Value::Array(_) => "an array".into(),
        Value::InlineTable(_) => "a table".into(),
    }
}

/// The values of a table form's `keys`, each given once, no other key; or the first problem.
fn fields<'a, const N: usize>(item: &'a Item, at: &FieldPath, form: Form, keys: [&str; N]) -> Read<[&'a Value; N]> {
    let Some(table) = item.as_table_like() else {
        return shape(
            at.clone(),
            form,
            format!("invalid type: {}, expected a table", kind_of(item)),
        );
    };
    let expected = keys.map(|k| format!("`{k}`")).join(", ");
    for (key, _) in table.iter() {
        if !keys.contains(&key) {
            let near = keys
                .iter()
                .map(|k| (strsim::damerau_levenshtein(key, k), *k))
                .min()
                .filter(|(d, _)| *d <= 2 && *d < key.chars().count())
                .map_or(String::new(), |(_, k)| format!("; did you mean `{k}`?"));
            let refused = shape(
                at.clone().key(key),
                form,
                format!("unknown field `{key}`, expected one of {expected}{near}"),
            );
            let key_offset = table.get_key_value(key).and_then(|(k, _)| k.span()).map(|s| s.start);
            return refused.map_err(|r| Refusal { key_offset, ..r });
        }
    }
    let mut values = Vec::with_capacity(N);
    for key in keys {
        match table.get(key) {
            Some(Item::Value(value)) => values.push(value),
            Some(other) => {
                return shape(
                    at.clone().key(key),
                    form,
                    format!("invalid type: {}, expected a number", kind_of(other)),
                );
            }
            None => return shape(at.clone().key(key), form, format!("missing field `{key}`")),
        }
    }
    Ok(values.try_into().unwrap_or_else(|_| unreachable!("one value per key")))
}

fn normal(item: &Item, at: &FieldPath) -> Read<Distribution> {
    let keys = ["mean", "std", "lo", "hi"];
    let mut numbers = [0.0; 4];
    for (k, value) in fields(item, at, NORMAL, keys)?.into_iter().enumerate() {
        numbers[k] = number(value, at.clone().key(keys[k]), NORMAL)?;
    }
    let [mean, std, lo, hi] = numbers;
    if lo >= hi {
        return range(at.clone(), format!("normal needs lo < hi, got lo = {lo}, hi = {hi}"));
    }
    if std <= 0.0 {
        return range(at.clone(), format!("normal needs std > 0, got {std}"));
    }
    if !(lo..=hi).contains(&mean) {
        return range(
            at.clone(),
            format!("normal's mean {mean} must lie in [lo, hi] = [{lo}, {hi}]"),
        );
    }
    Ok(Distribution::Normal { mean, std, lo, hi })
}

/// A grid's values: a list, or `{ from, to, count }` evenly spaced (linspace); each once.
fn grid(item: &Item, at: &FieldPath, max_values: u64) -> Read<Vec<f64>> {
    if item.is_array() {
        let values = numbers(item, at, GRID)?;
        if values.is_empty() {
            return range(at.clone(), "a grid needs at least one value".into());
        }
        if let Some((first, k)) = repeat(&values) {
            return range(
                at.clone().index(k),
                format!(
                    "the grid gives {} twice (items {first} and {k}): each value is a cell of the grid, so a repeated one would run its cells twice",
                    values[k]
                ),
            );
        }
        return Ok(values);
    }
    if !item.is_table_like() {
        return shape(
            at.clone(),
            GRID,
            format!("invalid type: {}, expected an array or a table", kind_of(item)),
        );
    }
    let [from, to, count] = fields(item, at, GRID, ["from", "to", "count"])?;
    let (from, to) = (
        number(from, at.clone().key("from"), GRID)?,
        number(to, at.clone().key("to"), GRID)?,
    );
    let Value::Integer(count) = count else {
        let problem = format!("invalid type: {}, expected a whole number", value_kind(count));
        return shape(at.clone().key("count"), GRID, problem);
    };
    let count = *count.value();
    let values: Vec<f64> = match count {
        ..=0 => return range(at.clone(), format!("a grid needs count ≥ 1, got {count}")),
        n if n as u64 > max_values => {
            return range(
                at.clone(),
                format!("a grid of {n} values is more than the {max_values} runs a campaign may have"),
            );
        }
        // One value cannot span from..to: it would silently run `from` only.
        1 if from != to => {
            return range(
                at.clone(),
                format!(
                    "grid = {{ from = {from}, to = {to}, count = 1 }} would run only from = {from}: give count ≥ 2 to span from to to, or a list of values such as grid = [{from}]"
                ),
            );
        }
        1 => vec![from],
        n if from == to => {
            return range(
                at.clone(),
                format!(
                    "grid = {{ from = {from}, to = {to}, count = {n} }} would run the one value {from} {n} times: give to ≠ from, or grid = [{from}]"
                ),
            );
        }
        _ if !(to - from).is_finite() => {
            return range(
                at.clone(),
                format!(
                    "grid = {{ from = {from:e}, to = {to:e} }} is wider than the largest number (to − from overflows)"
                ),
            );
        }
        n => (0..n).map(|k| from + (to - from) * k as f64 / (n - 1) as f64).collect(),
    };
    if repeat(&values).is_some() {
        return range(
            at.clone(),
            format!(
                "grid = {{ from = {from}, to = {to}, count = {count} }} repeats values: {count} values do not fit between {from} and {to}"
            ),
        );
    }
    Ok(values)
}

/// The first value given twice: the positions of its first and second appearance.
fn repeat(values: &[f64]) -> Option<(usize, usize)> {
    let mut sorted: Vec<(f64, usize)> = values.iter().copied().zip(0..).collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    sorted
        .windows(2)
        // 0.0 and -0.0 are one value.
        .filter(|w| w[0].0 == w[1].0)
        .map(|w| (w[0].1.min(w[1].1), w[0].1.max(w[1].1)))
        .min_by_key(|&(_, second)| second)
}
