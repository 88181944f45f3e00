//! The built-in materials of `examples/`, compiled in for the submission form.

use serde_json::{Map, Value};

const EXAMPLES: [(&str, &str); 6] = [
    ("threefold-chainmail", include_str!("../../../../examples/threefold-chainmail.json")),
    ("threefold-chainmail-elliptical", include_str!("../../../../examples/threefold-chainmail-elliptical.json")),
    ("square-4in1", include_str!("../../../../examples/square-4in1.json")),
    ("european-4in1", include_str!("../../../../examples/european-4in1.json")),
    ("torus-knot", include_str!("../../../../examples/torus-knot.json")),
    ("scale-mail", include_str!("../../../../examples/scale-mail.json")),
];

/// Every built-in material spec, keyed by name.
pub fn examples() -> Value {
    let specs: Map<String, Value> = EXAMPLES
        .iter()
        .map(|(name, text)| {
            // The files are part of the build; a test below parses each one.
            (name.to_string(), serde_json::from_str(text).unwrap_or(Value::Null))
        })
        .collect();
    Value::Object(specs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_example_is_embedded_and_parses() {
        let examples = examples();
        let names: Vec<&String> = examples.as_object().unwrap().keys().collect();
        let mut on_disk: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples"))
            .unwrap()
            .filter_map(|entry| entry.unwrap().file_name().to_str()?.strip_suffix(".json").map(str::to_owned))
            .collect();
        on_disk.sort();
        let mut embedded: Vec<String> = names.iter().map(|n| n.to_string()).collect();
        embedded.sort();
        assert_eq!(embedded, on_disk);
        for (name, spec) in examples.as_object().unwrap() {
            assert_eq!(spec["name"], name.as_str(), "{name}");
        }
    }
}
