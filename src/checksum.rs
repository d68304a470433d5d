//! The checksum of a journal line (`shard.jsonl`, `journals/RUN.jsonl`;
//! docs/reference/outputs.md#the-journal-journalsrunjsonl): every line is one JSON object whose
//! last field, `checksum`, is the FNV-1a 64 (hex) of the line without that field. A merge
//! assembles a study's results from its shards' journals and a resume replays a journal
//! instead of running again: an edited value would pass into the results unseen, so a line
//! whose checksum fails is refused rather than read.
//!
//! The canonical text is the line as written, not a re-serialisation of what it parses to,
//! so the check does not depend on how numbers are formatted on reading.

/// The name of the checksum field, always the last of a line.
pub const FIELD: &str = "checksum";

use crate::error::{Error, InputError};

const PREFIX: &str = ",\"checksum\":\"";

/// `json` (one JSON object, as serde_json writes it) with its checksum as a last field.
pub fn seal(json: &str) -> String {
    let body = json
        .strip_suffix('}')
        .expect("a journal line is a JSON object");
    format!("{body}{PREFIX}{}\"}}", fnv(json.as_bytes()))
}

/// FNV-1a 64, hex: a content hash to notice a changed input or line (not a defence against
/// forgery). The study files' input hashes and fingerprints use it too.
pub fn fnv(bytes: &[u8]) -> String {
    format!("{:016x}", fnv64(bytes))
}

/// FNV-1a 64 of `bytes` (the shards' item hash mixes it further).
pub fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// What [`unseal`] found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Unsealed {
    /// The checksum holds: the line without it.
    Valid(String),
    /// The line has no checksum field at its end (a journal of an older format, or an edit).
    Missing,
    /// The checksum does not match the line.
    Wrong {
        /// The line without its checksum field.
        canonical: String,
        /// The checksum the line carries (16 hex digits, or whatever stands there).
        found: String,
    },
}

/// Check a line (its trailing newline and spaces ignored) against its checksum.
pub fn unseal(line: &str) -> Unsealed {
    let line = line.trim_end();
    let Some(at) = line.rfind(PREFIX) else {
        return Unsealed::Missing;
    };
    let tail = &line[at + PREFIX.len()..];
    let Some(found) = tail.strip_suffix("\"}") else {
        return Unsealed::Missing;
    };
    if found.len() != 16 || !found.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Unsealed::Missing;
    }
    let canonical = format!("{}}}", &line[..at]);
    if fnv(canonical.as_bytes()) == found {
        Unsealed::Valid(canonical)
    } else {
        Unsealed::Wrong {
            canonical,
            found: found.into(),
        }
    }
}

/// A line of `src` whose checksum fails: `src:LINE: checksum = FOUND: ...`.
pub fn refused(src: &str, line: usize, u: Unsealed, what: &str, redo: &str) -> Error {
    let (value, why) = match u {
        Unsealed::Wrong { found, .. } => (found, "does not match the line"),
        _ => (String::new(), "missing"),
    };
    InputError::new(
        FIELD,
        value,
        format!("{why} ({what}): the line was edited or damaged; {redo}"),
    )
    .in_source(format!("{src}:{line}"))
    .into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sealed_line_unseals_and_an_edit_is_caught() {
        let json = r#"{"key":"speed|a|3","time_s":0.5,"out":{"x":[1.25,2]}}"#;
        let line = seal(json);
        assert!(
            line.ends_with("\"}") && line.contains(",\"checksum\":\""),
            "{line}"
        );
        assert_eq!(unseal(&(line.clone() + "\n")), Unsealed::Valid(json.into()));
        // Pinned: FNV-1a 64 of the line without its checksum, the same on every build.
        assert_eq!(
            seal("{\"a\":1}"),
            format!("{{\"a\":1,\"checksum\":\"{}\"}}", fnv(b"{\"a\":1}"))
        );
        let edited = line.replace("1.25", "1.26");
        assert!(matches!(unseal(&edited), Unsealed::Wrong { .. }));
        assert_eq!(unseal(json), Unsealed::Missing);
        assert_eq!(unseal(&line[..line.len() - 3]), Unsealed::Missing);
    }
}
