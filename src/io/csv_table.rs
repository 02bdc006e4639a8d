//! CSV tables: a header plus columns of numbers, written with full precision.

use crate::error::{Error, Result};
use std::path::Path;

/// A table of named numeric columns, all the same length.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// Column names, written as the header line.
    pub header: Vec<String>,
    /// Rows of values; each row has `header.len()` entries.
    pub rows: Vec<Vec<f64>>,
}

impl CsvTable {
    /// An empty table with the given header.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        CsvTable {
            header: header.iter().map(|s| s.as_ref().to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Append a row; panics in debug builds if the length does not match the header.
    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    /// Render as CSV text (shortest round-trip numbers, see [`format_number`]).
    pub fn to_csv_string(&self) -> String {
        let mut out = String::with_capacity(32 * self.rows.len() * self.header.len().max(1));
        out.push_str(&self.header.join(","));
        out.push('\n');
        for row in &self.rows {
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&format_number(*v));
            }
            out.push('\n');
        }
        out
    }

    /// Render as JSON, `{"columns": [...], "data": [[row], ...]}` (pandas' `orient="split"`),
    /// one row per line, numbers as in the CSV (non-finite values as `null`).
    pub fn to_json_string(&self) -> String {
        let cols: Vec<String> = self
            .header
            .iter()
            .map(|h| serde_json::Value::String(h.clone()).to_string())
            .collect();
        let mut out = format!("{{\n  \"columns\": [{}],\n  \"data\": [", cols.join(", "));
        for (k, row) in self.rows.iter().enumerate() {
            out.push_str(if k == 0 { "\n    [" } else { ",\n    [" });
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                if v.is_finite() {
                    out.push_str(&format_number(*v));
                } else {
                    out.push_str("null");
                }
            }
            out.push(']');
        }
        out.push_str(if self.rows.is_empty() {
            "]\n}\n"
        } else {
            "\n  ]\n}\n"
        });
        out
    }

    /// Write atomically to `path`.
    pub fn write(&self, path: &Path) -> Result<()> {
        super::write_atomic(path, self.to_csv_string().as_bytes())
    }

    /// The column called `name`, if present.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// Shortest representation that round-trips, in exponent form outside 1e-5 ≤ |v| < 1e16
/// (`2.148508064396176e-9`, not `0.000000002148508064396176`; the same digits as ryu), whole
/// numbers without a fraction (`0`, `250`), `NaN` as `nan`, infinities as `inf`/`-inf`.
pub fn format_number(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        let s = format!("{v:?}");
        match s.strip_suffix(".0") {
            Some(whole) => whole.to_string(),
            None => s,
        }
    }
}

/// Read numeric columns from a CSV file with a header line.
///
/// `wanted` lists the column names to return, in that order. Every value must parse as a finite
/// number; the error names the file, the line and the column otherwise.
pub fn read_csv_columns(path: &Path, wanted: &[&str]) -> Result<Vec<Vec<f64>>> {
    let origin = path.display().to_string();
    let text = super::read_text(path)?;
    parse_csv_columns(&text, &origin, wanted)
}

/// A cell as quoted in an error: on one line (line breaks shown as `⏎`), at most 40 characters.
fn short_cell(cell: &str) -> String {
    let one_line: String = cell
        .chars()
        .map(|c| if c == '\n' || c == '\r' { '⏎' } else { c })
        .collect();
    if one_line.chars().count() > 40 {
        one_line.chars().take(40).collect::<String>() + "…"
    } else {
        one_line
    }
}

/// [`read_csv_columns`] on text already in memory; `origin` names it in errors.
pub fn parse_csv_columns(text: &str, origin: &str, wanted: &[&str]) -> Result<Vec<Vec<f64>>> {
    let parse_err = |message: String| Error::Parse {
        file: origin.to_string(),
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| parse_err(format!("cannot read header: {e}")))?
        .iter()
        .map(|s| s.to_string())
        .collect();
    if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
        return Err(parse_err("file is empty (no header line)".into()));
    }
    let mut idx = Vec::with_capacity(wanted.len());
    for w in wanted {
        match header.iter().position(|h| h == w) {
            Some(i) => idx.push(i),
            None => {
                return Err(parse_err(format!(
                    "no column `{w}` (columns are: {})",
                    header.iter().map(|h| short_cell(h)).collect::<Vec<_>>().join(",")
                )))
            }
        }
    }
    let mut cols = vec![Vec::new(); wanted.len()];
    for (r, rec) in reader.records().enumerate() {
        let line = r + 2;
        let rec = rec.map_err(|e| parse_err(format!("line {line}: {e}")))?;
        for (k, &i) in idx.iter().enumerate() {
            let cell = rec
                .get(i)
                .ok_or_else(|| parse_err(format!("line {line}: missing value for column `{}`", wanted[k])))?;
            let v: f64 = cell.parse().map_err(|_| {
                parse_err(format!(
                    "line {line}: column `{}`: `{}` is not a number{}",
                    wanted[k],
                    short_cell(cell),
                    if cell.contains('\n') {
                        " (an unbalanced `\"` quote runs over several lines)"
                    } else {
                        ""
                    }
                ))
            })?;
            if !v.is_finite() {
                return Err(parse_err(format!(
                    "line {line}: column `{}`: value {cell} is not finite",
                    wanted[k]
                )));
            }
            cols[k].push(v);
        }
    }
    if cols.first().map(|c| c.is_empty()).unwrap_or(true) {
        return Err(parse_err("no data rows".into()));
    }
    Ok(cols)
}

#[cfg(test)]
mod tests {
    use super::format_number;

    #[test]
    fn numbers_are_shortest_round_trip_with_exponents_for_extremes() {
        assert_eq!(format_number(0.000000002148508064396176), "2.148508064396176e-9");
        assert_eq!(format_number(4.23e-12), "4.23e-12");
        assert_eq!(format_number(0.1), "0.1");
        assert_eq!(format_number(250.0), "250");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(-1.5e20), "-1.5e20");
        assert_eq!(format_number(f64::INFINITY), "inf");
        assert_eq!(format_number(f64::NAN), "nan");
        // Every value reads back bit for bit.
        for v in [
            1.0 / 3.0,
            2.0f64.sqrt() * 1e-300,
            6.02214076e23,
            -7.1e-6,
            f64::MIN_POSITIVE,
        ] {
            assert_eq!(format_number(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
    }
}
