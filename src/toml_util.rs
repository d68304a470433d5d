//! TOML parsing with one-line errors that name the line and the key.

use serde::de::DeserializeOwned;

use crate::error::InputError;

/// Parse `text` into `T`; a syntax, type or unknown-key error becomes a one-line
/// [`InputError`] `line N: <message>`.
pub fn parse<T: DeserializeOwned>(text: &str) -> Result<T, InputError> {
    toml::from_str(text).map_err(|e| {
        let at = e.span().map(|s| s.start.min(text.len()));
        let msg = e.message().replace('\n', " ").trim().to_string();
        let value = match at {
            Some(at) => {
                let line = text[..at].matches('\n').count() + 1;
                // Quote the offending line (it names the key) when it is short.
                let content = text.lines().nth(line - 1).unwrap_or("").trim();
                if !content.is_empty() && content.chars().count() <= 80 {
                    format!("line {line} `{content}`")
                } else {
                    format!("line {line}")
                }
            }
            None => "TOML".into(),
        };
        InputError {
            source: String::new(),
            field: String::new(),
            value,
            reason: msg,
        }
    })
}
