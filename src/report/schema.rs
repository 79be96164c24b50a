//! The JSON Schema of every document the tool writes, generated from the types that are
//! serialized (`schemars`, draft 2020-12, the serialized form: what a reader sees), so the
//! schema cannot drift from the code: `schema/*.schema.json` are these schemas, committed,
//! and a test fails when they are stale or when any JSON the test suite writes does not
//! validate.
//!
//! A document is the [`Envelope`] followed by the body of its command, flattened into one
//! object ([`super::envelope::Document`]); its schema pins `kind` to the command.

use super::envelope::Document;
use schemars::JsonSchema;
use serde::Serialize;

/// The schema of a `kind` document whose body is a `T`, as pretty JSON with a trailing
/// newline (the committed form).
pub fn document<T: JsonSchema + Serialize + 'static>(kind: &str) -> String {
    let settings = schemars::generate::SchemaSettings::draft2020_12().for_serialize();
    let mut schema = settings
        .into_generator()
        .into_root_schema_for::<Document<'static, T>>();
    schema.insert(
        "$id".into(),
        format!("https://rngharness.invalid/schema/{kind}.schema.json").into(),
    );
    schema.insert("title".into(), format!("rngharness {kind} document").into());
    schema.insert(
        "description".into(),
        format!(
            "What `rngharness {kind}` writes: the envelope (schema_version {}, tool, kind, \
             command, created), then the body of the command.",
            super::envelope::SCHEMA_VERSION
        )
        .into(),
    );
    if let Some(props) = schema.get_mut("properties").and_then(|p| p.as_object_mut()) {
        props.insert("kind".into(), serde_json::json!({ "const": kind }));
        props.insert(
            "schema_version".into(),
            serde_json::json!({ "const": super::envelope::SCHEMA_VERSION }),
        );
    }
    let mut text = serde_json::to_string_pretty(&schema).expect("a schema serializes");
    text.push('\n');
    text
}
