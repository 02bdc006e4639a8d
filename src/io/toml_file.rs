//! TOML model files: strict parsing (unknown keys are errors) with one-line messages that name
//! the file, the line and the key.

use crate::error::{Error, Result};
use serde::{de::DeserializeOwned, Serialize};
use std::path::Path;

/// Parse `text` as TOML into `T`; `origin` names the source in errors (a path or `<string>`).
///
/// The error message is a single line: `origin:line:column: message (near `key = value`)`.
pub fn from_toml_str<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T> {
    toml::from_str::<T>(text).map_err(|e| {
        let message = e.message().replace('\n', " ").trim().to_string();
        let (file, near) = match e.span() {
            Some(span) => {
                let start = span.start.min(text.len());
                // Lines end at `\n` (a CR-only file is one TOML line; quote at most 60 chars).
                let start = (0..=start).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
                let line = text[..start].matches('\n').count() + 1;
                let line_start = text[..start].rfind('\n').map(|i| i + 1).unwrap_or(0);
                let col = text[line_start..start].chars().count() + 1;
                let full_line = text[line_start..].split(['\n', '\r']).next().unwrap_or("");
                let full_line = if full_line.chars().count() > 60 {
                    let from = text[line_start..start].chars().count().saturating_sub(20);
                    let cut: String = full_line.chars().skip(from).take(60).collect();
                    if from > 0 {
                        format!("…{cut}…")
                    } else {
                        format!("{cut}…")
                    }
                } else {
                    full_line.to_string()
                };
                let full_line = full_line.as_str();
                // Drop a trailing comment so the message stays short.
                let line_text = full_line
                    .split(" #")
                    .next()
                    .unwrap_or(full_line)
                    .trim()
                    .to_string();
                let near = if line_text.is_empty() {
                    String::new()
                } else {
                    format!(" (at `{line_text}`)")
                };
                (format!("{origin}:{line}:{col}"), near)
            }
            None => (origin.to_string(), String::new()),
        };
        let message = if text.trim().is_empty() {
            format!("file is empty: {message}")
        } else {
            message
        };
        Error::Parse {
            file,
            message: format!("{message}{near}"),
        }
    })
}

/// Read and parse a TOML file.
pub fn load_toml<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = super::read_text(path)?;
    from_toml_str(&text, &path.display().to_string())
}

/// Serialise `value` as TOML with every number in shortest round-trip form (`4.23e-12`, not
/// `0.00000000000423`) and every matrix (an array of arrays) written one row per line.
///
/// Tables come after the plain keys of their parent, arrays of tables as `[[name]]`; the
/// reader ([`from_toml_str`]) accepts this and any other valid layout.
pub fn to_toml_string<T: Serialize>(value: &T) -> Result<String> {
    let table = toml::Table::try_from(value).map_err(|e| Error::invalid("TOML output", e.to_string()))?;
    let mut out = String::new();
    write_table(&mut out, &[], &table);
    Ok(out)
}

/// A float as TOML: shortest round trip, always with a `.` or an exponent (`1.0`, `2.5e-9`).
pub fn format_toml_float(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{v:?}")
    }
}

fn key(k: &str) -> String {
    if !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        k.to_string()
    } else {
        toml::Value::String(k.to_string()).to_string()
    }
}

fn is_table_array(v: &toml::Value) -> bool {
    matches!(v, toml::Value::Array(a) if !a.is_empty() && a.iter().all(|x| x.is_table()))
}

fn inline(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format_toml_float(*f),
        toml::Value::Array(a) => {
            let items: Vec<String> = a.iter().map(inline).collect();
            format!("[{}]", items.join(", "))
        }
        toml::Value::Table(t) => {
            let items: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{} = {}", key(k), inline(v)))
                .collect();
            format!("{{ {} }}", items.join(", "))
        }
        other => other.to_string(),
    }
}

fn value_text(v: &toml::Value) -> String {
    match v {
        // A matrix: one row per line.
        toml::Value::Array(a) if !a.is_empty() && a.iter().all(|x| x.is_array()) => {
            let rows: Vec<String> = a.iter().map(|r| format!("    {},\n", inline(r))).collect();
            format!("[\n{}]", rows.concat())
        }
        other => inline(other),
    }
}

fn write_table(out: &mut String, path: &[String], t: &toml::Table) {
    for (k, v) in t {
        if !v.is_table() && !is_table_array(v) {
            out.push_str(&format!("{} = {}\n", key(k), value_text(v)));
        }
    }
    for (k, v) in t {
        let mut p = path.to_vec();
        p.push(key(k));
        match v {
            toml::Value::Table(sub) => {
                if !out.is_empty() {
                    out.push('\n');
                }
                out.push_str(&format!("[{}]\n", p.join(".")));
                write_table(out, &p, sub);
            }
            toml::Value::Array(a) if is_table_array(v) => {
                for item in a {
                    if !out.is_empty() {
                        out.push('\n');
                    }
                    out.push_str(&format!("[[{}]]\n", p.join(".")));
                    if let toml::Value::Table(sub) = item {
                        write_table(out, &p, sub);
                    }
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, Serialize, serde::Deserialize)]
    struct Row {
        name: String,
        k: f64,
    }

    #[derive(Debug, PartialEq, Serialize, serde::Deserialize)]
    struct Inner {
        a: f64,
        matrix: Vec<Vec<f64>>,
        list: Vec<f64>,
        rows: Vec<Row>,
    }

    #[derive(Debug, PartialEq, Serialize, serde::Deserialize)]
    struct Doc {
        n: usize,
        inner: Inner,
    }

    #[test]
    fn numbers_shortest_matrices_one_row_per_line_and_the_text_reads_back() {
        let d = Doc {
            n: 3,
            inner: Inner {
                a: 4.23e-12,
                matrix: vec![vec![1.0, 2.5e-9], vec![-3.0, 0.1]],
                list: vec![1e20, 0.5],
                rows: vec![
                    Row {
                        name: "a b".into(),
                        k: 1e6,
                    },
                    Row {
                        name: "c".into(),
                        k: 2.0,
                    },
                ],
            },
        };
        let text = to_toml_string(&d).unwrap();
        assert!(text.contains("a = 4.23e-12\n"), "{text}");
        assert!(
            text.contains("matrix = [\n    [1.0, 2.5e-9],\n    [-3.0, 0.1],\n]\n"),
            "{text}"
        );
        assert!(text.contains("list = [1e20, 0.5]\n"), "{text}");
        assert!(
            text.contains("[[inner.rows]]\nk = 1000000.0\nname = \"a b\"\n"),
            "{text}"
        );
        let back: Doc = from_toml_str(&text, "<test>").unwrap();
        assert_eq!(back, d);
    }
}
