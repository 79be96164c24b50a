//! A built-in's parameters, `key=value,…`, read against its row: the keys it lists, each
//! number parsed as its [`ParamKind`] says (the seed first), the required ones present.
//! The result is a [`BuiltInSpec`], which validates what only the generator can (an LCG's
//! m, a, c and seed).

use super::number::{parse_number, parse_u64};
use crate::generator::builtin::{BuiltIn, BuiltInSpec, ParamKind};
use crate::{Error, Result};

/// Read `text` (the part after `name:`, possibly empty) as the parameters of `generator`;
/// `what` names the whole spec in errors about missing parameters.
pub(crate) fn parse(generator: &'static BuiltIn, text: &str, what: &str) -> Result<BuiltInSpec> {
    let name = generator.name;
    let keys: Vec<&str> = generator.params.iter().map(|p| p.key).collect();
    let given = if text.is_empty() {
        Vec::new()
    } else {
        parse_params(name, text, &keys)?
    };
    let seeds = generator
        .params
        .iter()
        .filter(|p| p.kind == ParamKind::Seed);
    let others = generator
        .params
        .iter()
        .filter(|p| p.kind != ParamKind::Seed);
    let mut values = Vec::new();
    for p in seeds.chain(others) {
        let field = format!("{name}: {}", p.key);
        match get(&given, p.key) {
            Some(v) => values.push((
                p.key,
                match p.kind {
                    ParamKind::Seed | ParamKind::Word => parse_u64(v, &field)? as u128,
                    ParamKind::Number | ParamKind::Modulus => parse_number(v, &field)?,
                },
            )),
            None if p.required => {
                return Err(Error::invalid(
                    what.to_string(),
                    format!("missing `{}=`: {name} needs {}", p.key, required(generator)),
                ));
            }
            None => {}
        }
    }
    BuiltInSpec::new(generator, values)
}

/// The required keys as prose: `m, a and c`.
fn required(generator: &BuiltIn) -> String {
    let keys: Vec<&str> = generator
        .params
        .iter()
        .filter(|p| p.required)
        .map(|p| p.key)
        .collect();
    match keys.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// Parse `key=value,…` into pairs, rejecting keys not in `allowed`.
fn parse_params<'a>(
    name: &str,
    text: &'a str,
    allowed: &[&str],
) -> Result<Vec<(&'a str, &'a str)>> {
    let mut out: Vec<(&str, &str)> = Vec::new();
    for item in text.split(',') {
        let Some((k, v)) = item.split_once('=') else {
            return Err(Error::invalid(
                format!("{name}: `{item}`"),
                format!("expected key=value (keys: {})", allowed.join(", ")),
            ));
        };
        let k = k.trim();
        if !allowed.contains(&k) {
            let hint = crate::error::closest(k, allowed.iter().copied())
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            return Err(Error::invalid(
                format!("{name}: `{k}`"),
                format!(
                    "unknown parameter{hint}; {name} takes {}",
                    allowed.join(", ")
                ),
            ));
        }
        if out.iter().any(|(q, _)| *q == k) {
            return Err(Error::invalid(format!("{name}: {k}"), "given twice"));
        }
        out.push((k, v.trim()));
    }
    Ok(out)
}

/// The value given for `key`, if any.
fn get<'a>(params: &[(&str, &'a str)], key: &str) -> Option<&'a str> {
    params.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
}
