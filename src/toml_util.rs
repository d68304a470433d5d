//! TOML parsing with one-line errors that name the line and the key.

use serde::de::DeserializeOwned;

use crate::error::InputError;

/// Parse `text` into `T`; a syntax, type or unknown-key error becomes a one-line
/// [`InputError`] `line N: <message>`.
pub fn parse<T: DeserializeOwned>(text: &str) -> Result<T, InputError> {
    toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let msg = e.message().replace('\n', " ").trim().to_string();
        InputError {
            source: String::new(),
            field: String::new(),
            value: match line {
                Some(l) => format!("line {l}"),
                None => "TOML".into(),
            },
            reason: msg,
        }
    })
}
