//! The scene format's JSON Schema (the `schema` feature): derived from the serde types, whose
//! `JsonSchema` derives the feature switches on.

use super::{Coords, Scene};

/// The JSON Schema (draft 2020-12) of the scene format, generated from [`Scene`]'s types: what
/// `splinetess schema` prints and `scene.schema.json` holds.
pub fn json_schema() -> String {
    let mut schema = schemars::schema_for!(Scene);
    schema.insert("title".into(), "splinetess scene".into());
    let mut value = schema.to_value();
    strip_examples(&mut value);
    let mut text = serde_json::to_string_pretty(&value).unwrap_or_default();
    text.push('\n');
    text
}

/// Descriptions come from doc comments: without their Rust examples, which mean nothing to an
/// editor's user.
fn strip_examples(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            if let Some(serde_json::Value::String(d)) = map.get_mut("description") {
                if let Some(i) = d.find("\n\n```") {
                    d.truncate(i);
                }
            }
            map.values_mut().for_each(strip_examples);
        }
        serde_json::Value::Array(list) => list.iter_mut().for_each(strip_examples),
        _ => {}
    }
}

/// Coordinates are a JSON array of 2 or 3 numbers.
impl schemars::JsonSchema for Coords {
    fn inline_schema() -> bool {
        true
    }

    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Coords".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        <Vec<f64>>::json_schema(generator)
    }
}
