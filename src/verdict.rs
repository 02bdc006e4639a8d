//! Verdicts: how far a result can be trusted. Every fit, design and sweep result carries one —
//! a list of checks, each with the number that was measured, the limit it was held to and
//! whether it passed — plus hints (a known cause that fits, what to try). The library only
//! builds them; the CLI prints them on stderr, puts them in the JSON output and, with
//! `--strict`, refuses a result whose verdict has a failed check (exit code 3).
//!
//! Hints speak the library's terms: the setting to change is named by a [`Hint::setting`] key
//! (e.g. `input_hold=zoh`, `band_hz`), which a front end translates into its own spelling (the
//! CLI into its flags).

use serde::Serialize;

/// Which side of the limit passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// value ≤ limit passes.
    AtMost,
    /// value ≥ limit passes.
    AtLeast,
}

/// One check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// What was checked (short, stable: e.g. `rms weighted residual`).
    pub name: String,
    /// The measured number (`null` in JSON when not finite; see `detail`).
    pub value: f64,
    /// The limit it was held to.
    pub limit: f64,
    /// Which side passes.
    pub bound: Bound,
    /// Passed?
    pub pass: bool,
    /// One sentence: what the number means, and when it fails what it implies.
    pub detail: String,
}

impl Check {
    /// A check of `value` against `limit`; NaN fails.
    pub fn new(name: &str, value: f64, bound: Bound, limit: f64, detail: impl Into<String>) -> Self {
        let pass = match bound {
            Bound::AtMost => value <= limit,
            Bound::AtLeast => value >= limit,
        };
        Check {
            name: name.to_string(),
            value,
            limit,
            bound,
            pass,
            detail: detail.into(),
        }
    }
}

/// The verdict on one result.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Verdict {
    /// What was judged (e.g. `identify fit`, `system design`).
    pub subject: String,
    /// The checks, in the order made.
    pub checks: Vec<Check>,
    /// Hints: a known cause that fits the failures, a better setting to try.
    pub hints: Vec<Hint>,
}

/// A hint: a known cause that fits the failed checks, and the setting to change.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hint {
    /// One sentence, in the library's terms.
    pub text: String,
    /// The setting the hint is about, as a stable key: `name` or `name=value` (e.g.
    /// `input_hold=zoh`, `input_hold=continuous`, `band_hz`, `speeds_hz`, `reduced_model`,
    /// `start_gain`, `rtol`); `None` when it is not about a setting.
    pub setting: Option<String>,
}

impl Hint {
    /// `text` about `setting`.
    pub fn about(setting: &str, text: impl Into<String>) -> Self {
        Hint {
            text: text.into(),
            setting: Some(setting.to_string()),
        }
    }

    /// Does the hint (its text or its setting) mention `needle`?
    pub fn mentions(&self, needle: &str) -> bool {
        self.text.contains(needle) || self.setting.as_deref().is_some_and(|s| s.contains(needle))
    }
}

impl From<String> for Hint {
    fn from(text: String) -> Self {
        Hint { text, setting: None }
    }
}

impl From<&str> for Hint {
    fn from(text: &str) -> Self {
        Hint::from(text.to_string())
    }
}

impl Verdict {
    /// An empty verdict on `subject`.
    pub fn new(subject: &str) -> Self {
        Verdict {
            subject: subject.to_string(),
            ..Verdict::default()
        }
    }

    /// Add a check.
    pub fn push(&mut self, c: Check) {
        self.checks.push(c);
    }

    /// Add a hint (a sentence, or a [`Hint`] naming its setting).
    pub fn hint(&mut self, h: impl Into<Hint>) {
        self.hints.push(h.into());
    }

    /// Append the checks and hints of `other` (a verdict on another aspect of the same result).
    pub fn merge(&mut self, other: Verdict) {
        self.checks.extend(other.checks);
        self.hints.extend(other.hints);
    }

    /// Every check passed.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.pass)
    }

    /// The failed checks.
    pub fn failures(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| !c.pass)
    }

    /// One line per check (`PASS`/`WARN`), then the hints: the text the CLI prints on stderr.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "verdict on the {}: {}\n",
            self.subject,
            if self.passed() {
                "all checks pass".to_string()
            } else {
                format!("{} of {} checks FAIL", self.failures().count(), self.checks.len())
            }
        );
        for c in &self.checks {
            let rel = match c.bound {
                Bound::AtMost => "≤",
                Bound::AtLeast => "≥",
            };
            s.push_str(&format!(
                "  {} {}: {} (limit {rel} {}): {}\n",
                if c.pass { "PASS" } else { "WARN" },
                c.name,
                number(c.value),
                number(c.limit),
                c.detail
            ));
        }
        for h in &self.hints {
            s.push_str(&format!("  hint: {}\n", h.text));
        }
        s
    }
}

/// A number for a verdict line: 4 significant digits, `inf`/`-inf`/`nan` written as such.
fn number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        format!("{}", (v * 1e4).round() / 1e4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_pass_and_fail_on_their_side() {
        assert!(Check::new("a", 1.0, Bound::AtMost, 2.0, "").pass);
        assert!(!Check::new("a", 3.0, Bound::AtMost, 2.0, "").pass);
        assert!(Check::new("a", 3.0, Bound::AtLeast, 2.0, "").pass);
        assert!(!Check::new("a", f64::NAN, Bound::AtLeast, 2.0, "").pass);
        let mut v = Verdict::new("test");
        v.push(Check::new("x", 1.0, Bound::AtMost, 2.0, "fine"));
        assert!(v.passed());
        v.push(Check::new("y", 5.0, Bound::AtMost, 2.0, "too big"));
        v.hint("try less");
        assert!(!v.passed());
        let t = v.to_text();
        assert!(
            t.contains("1 of 2 checks FAIL") && t.contains("WARN y: 5") && t.contains("hint: try less"),
            "{t}"
        );
        let j = serde_json::to_string(&v).unwrap();
        assert!(
            j.contains("\"bound\":\"at_most\"") && j.contains("\"pass\":false"),
            "{j}"
        );
    }
}
