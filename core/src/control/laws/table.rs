//! The docs' law tables, written from the registry: `docs/laws.md` holds them, and a test keeps
//! the two the same.

use super::{GainSpec, Law};

/// Two Markdown tables: every law (its name, what it computes, its gains and its signals), then
/// every gain (its meaning, unit and default, and the laws that read it; a gain whose unit differs
/// between laws has a row for each).
pub fn table() -> String {
    let escape = |text: &str| text.replace('|', "\\|");
    let mut text = String::from("| law | what it computes | gains | signals |\n|---|---|---|---|\n");
    for law in Law::ALL {
        let spec = law.spec();
        let gains: Vec<String> = spec.gains.iter().map(|g| format!("`{}`", g.name)).collect();
        let signals: Vec<String> = spec
            .signals
            .iter()
            .map(|s| format!("`{}` ({})", s.name, s.symbol))
            .collect();
        text.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            spec.name,
            escape(spec.summary),
            gains.join(", "),
            signals.join(", ")
        ));
    }
    text.push_str("\n| gain | meaning | unit | default | read by |\n|---|---|---|---|---|\n");
    let mut rows: Vec<(&GainSpec, Vec<&str>)> = Vec::new();
    for law in Law::ALL {
        for gain in law.spec().gains {
            match rows
                .iter_mut()
                .find(|(g, _)| g.name == gain.name && g.unit == gain.unit)
            {
                Some((_, readers)) => readers.push(law.name()),
                None => rows.push((gain, vec![law.name()])),
            }
        }
    }
    for (gain, readers) in rows {
        let default = gain.default.map_or("required".to_owned(), |d| d.to_string());
        let readers: Vec<String> = readers.iter().map(|r| format!("`{r}`")).collect();
        text.push_str(&format!(
            "| `{}` | {} | {} | {default} | {} |\n",
            gain.name,
            escape(gain.meaning),
            gain.unit,
            readers.join(", ")
        ));
    }
    text
}
