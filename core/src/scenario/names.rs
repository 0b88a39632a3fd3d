//! Controller names: what they may be, and why.

use super::checks::{Checked, Checks};
use super::{ControllerSpec, FieldPath};

/// The most characters a controller's name may have.
const MAX_NAME_CHARS: usize = 64;

/// A controller's name names its entities in the recording (`/world/NAME`), its fields in a
/// campaign (`controllers.NAME.gains…`, split at dots) and files (`--keep-worst`): so no dot, no
/// separator, a bounded length, and unique ignoring case (file systems that ignore case).
pub(super) fn check_name(checks: &Checks, path: FieldPath, name: &str, earlier: &[ControllerSpec]) -> Checked<()> {
    match name_problem(name, earlier) {
        Some(problem) => checks.fail(path, problem),
        None => Ok(()),
    }
}

/// What is wrong with `name` beside the `earlier` controllers, if anything.
pub(super) fn name_problem(name: &str, earlier: &[ControllerSpec]) -> Option<String> {
    let rule = format!(
        "a controller name is 1 to {MAX_NAME_CHARS} characters of ASCII letters, digits, '-', '_' and '+' (it names the controller's entities in the recording and its fields in a campaign)"
    );
    let length = name.chars().count();
    let problem = if name.is_empty() {
        Some("is empty".to_owned())
    } else if length > MAX_NAME_CHARS {
        Some(format!("is {length} characters long"))
    } else {
        name.chars()
            .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '+')))
            .map(|bad| format!("contains {}", describe_char(bad)))
    };
    if let Some(problem) = problem {
        return Some(format!("name \"{}\" {problem}: {rule}", shown(name)));
    }
    earlier.iter().find(|c| c.name.eq_ignore_ascii_case(name)).map(|c| {
        if c.name == name {
            format!("two controllers are named \"{name}\": names must be unique")
        } else {
            format!(
                "controllers \"{}\" and \"{name}\" differ only in case: names must be unique ignoring case (they name files, and some file systems ignore case)",
                c.name
            )
        }
    })
}

/// `name` for a message: its first 32 characters, escaped where not printable.
fn shown(name: &str) -> String {
    let mut shown: String = name.chars().take(32).flat_map(char::escape_default).collect();
    if name.chars().count() > 32 {
        shown.push('…');
    }
    shown
}

/// A character for a message: itself in quotes, or its code point if it does not show.
fn describe_char(c: char) -> String {
    if c == ' ' {
        "a space".to_owned()
    } else if c.is_control() || c.is_whitespace() {
        format!("U+{:04X}", u32::from(c))
    } else {
        format!("'{c}'")
    }
}
