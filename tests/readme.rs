//! The README's tables come from the registries: its catalog is exactly what
//! `rngharness list --markdown` prints from the rows, and its hand-written tables of checks and
//! profiles name every row once (and nothing else).

use std::collections::BTreeSet;

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap()
}

/// The ids in the first column of the table whose header starts with `header`.
fn first_column(text: &str, header: &str) -> Vec<String> {
    let mut lines = text.lines().skip_while(|l| !l.starts_with(header));
    lines.next().expect("the table is in the README");
    lines
        .skip(1) // the --- row
        .take_while(|l| l.starts_with('|'))
        .flat_map(|l| {
            let first = l.split('|').nth(1).unwrap_or("");
            first
                .split(',')
                .filter_map(|id| {
                    let id = id.trim();
                    let id = id.split_whitespace().next()?;
                    Some(id.trim_matches('`').to_string())
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn catalog_matches_the_registries() {
    let out = crate::common::bin()
        .args(["list", "--markdown"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let generated = String::from_utf8(out.stdout).unwrap();
    let text = readme();
    let begin = "<!-- catalog:begin -->\n";
    let start = text.find(begin).expect("catalog markers") + begin.len();
    let end = text.find("<!-- catalog:end -->").expect("catalog markers");
    assert!(
        text[start..end] == generated,
        "README.md's catalog is stale: regenerate it with `rngharness list --markdown`"
    );
}

#[test]
fn hand_written_tables_name_every_row_once() {
    let text = readme();
    let ids: Vec<String> = rngharness::check::catalog()
        .iter()
        .map(|c| c.id.to_string())
        .collect();
    let listed = first_column(&text, "| check | what it finds | how |");
    let unique: BTreeSet<_> = listed.iter().cloned().collect();
    assert_eq!(
        unique.len(),
        listed.len(),
        "a check listed twice: {listed:?}"
    );
    assert_eq!(
        unique,
        ids.iter().cloned().collect::<BTreeSet<_>>(),
        "README's 'What it checks' table and the check registry differ"
    );
    let profiles: BTreeSet<String> = rngharness::profile::BUILT_IN
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    let listed: BTreeSet<String> = first_column(&text, "| profile | what | time")
        .into_iter()
        .collect();
    assert_eq!(
        listed, profiles,
        "README's profile table and the profiles differ"
    );
}
