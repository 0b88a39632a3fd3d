//! The registry and what is written from it: every law is named once and every gain name has
//! one slot; `docs/laws.md` holds [`laws::table`] between its markers, so that a law's name,
//! gains, units, defaults and signals are written once, in its file (`QUADVIZ_BLESS=1` writes
//! the table afresh after a law changes); `scenarios/reference.toml` names every law and default.

use std::path::Path;

use quadviz_core::control::laws::{self, ChannelGains, gain_named};
use quadviz_core::control::{Gains, Law, PidGains};

const START: &str =
    "<!-- the law table: written from core/src/control/laws/ (QUADVIZ_BLESS=1 cargo test --test law_table) -->\n";
const END: &str = "<!-- end of the law table -->";

#[test]
fn the_docs_law_table_is_the_registrys() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/laws.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text.find(START).expect("docs/laws.md marks its table") + START.len();
    let end = start + text[start..].find(END).expect("docs/laws.md ends its table");
    let table = laws::table();
    if std::env::var_os("QUADVIZ_BLESS").is_some() {
        std::fs::write(&path, format!("{}{table}{}", &text[..start], &text[end..])).unwrap();
        return;
    }
    assert_eq!(
        text[start..end],
        table,
        "docs/laws.md's table is not the registry's: bless it with QUADVIZ_BLESS=1"
    );
}

#[test]
fn the_tables_have_a_row_per_law_and_per_gain() {
    let table = laws::table();
    for law in Law::ALL {
        let row = table
            .lines()
            .find(|line| line.starts_with(&format!("| `{}` |", law.name())))
            .unwrap_or_else(|| panic!("no row for {}", law.name()));
        for gain in law.spec().gains {
            assert!(
                row.contains(&format!("`{}`", gain.name)),
                "{}: {}",
                law.name(),
                gain.name
            );
            let read = table.lines().any(|line| {
                line.starts_with(&format!("| `{}` |", gain.name))
                    && line.contains(&format!("| {} |", gain.unit))
                    && line.contains(&format!("`{}`", law.name()))
            });
            assert!(read, "{}: {} has no row with its unit", law.name(), gain.name);
        }
        for signal in law.spec().signals {
            assert!(
                row.contains(&format!("`{}`", signal.name)),
                "{}: {}",
                law.name(),
                signal.name
            );
        }
    }
}

/// `scenarios/reference.toml` documents every law by name and every gain with a default at that
/// default (`#   phi = 0.1 …`), so that the file a user copies from says what the registry does.
#[test]
fn the_reference_scenario_documents_every_law_and_default() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/reference.toml");
    let text = std::fs::read_to_string(path).unwrap();
    for law in Law::ALL {
        assert!(text.contains(&format!("law = \"{}\"", law.name())), "{}", law.name());
        for gain in law.spec().gains {
            let Some(default) = gain.default else { continue };
            let documented = text.lines().any(|line| {
                let line = line.trim_start_matches('#').trim_start();
                line.strip_prefix(gain.name)
                    .and_then(|rest| rest.trim_start().strip_prefix('='))
                    .and_then(|rest| rest.split_whitespace().next())
                    .and_then(|value| value.parse::<f64>().ok())
                    == Some(default)
            });
            assert!(documented, "reference.toml gives no `{} = {default}`", gain.name);
        }
    }
}

#[test]
fn every_law_is_named_once_and_every_gain_name_has_one_slot() {
    let mut names = Law::NAMES.to_vec();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), Law::ALL.len());
    let start = ChannelGains {
        sliding: Gains::paper(2.0, 5.0, 1.0),
        pid: PidGains::default(),
    };
    for law in Law::ALL {
        for gain in law.spec().gains {
            let (mut mine, mut first) = (start, start);
            *(gain.slot)(&mut mine) = 123.0;
            *(gain_named(gain.name).unwrap().slot)(&mut first) = 123.0;
            assert_eq!(mine, first, "{}'s {}", law.name(), gain.name);
            assert_ne!(mine, start, "{}'s {} moves a gain", law.name(), gain.name);
        }
    }
}
