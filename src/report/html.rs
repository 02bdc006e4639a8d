//! A small HTML page builder: escaped text, tables, inline SVG figures, one inline style sheet.
//!
//! Every piece of text goes through [`escape`]; only the builder's own tags and the SVG of
//! [`crate::plot::render_svg`] enter the page unescaped. The page has no script, no external
//! style sheet, image or font, and no URL: it opens the same from a mail attachment as from disk.

use crate::error::{Error, Result};

/// `text` with `&`, `<`, `>`, `"` and `'` replaced by character references.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&#39;"),
            c => s.push(c),
        }
    }
    s
}

/// The page's style sheet (inline; no fonts or images to fetch).
const STYLE: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;color:#1b1b1b;\
margin:0 auto;max-width:1180px;padding:1.5em 2em 4em;line-height:1.45}\
h1{font-size:1.7em;margin-bottom:.2em}h2{margin-top:2em;border-bottom:2px solid #d0d7de;padding-bottom:.2em}\
h3{margin-top:1.4em}\
table{border-collapse:collapse;margin:.8em 0;font-size:.9em;display:block;overflow-x:auto}\
th,td{border:1px solid #c8ced6;padding:.3em .55em;text-align:left;vertical-align:top}\
th{background:#eef1f4}tbody tr:nth-child(even){background:#f8f9fa}\
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\
figure{margin:1em 0;border:1px solid #e1e4e8;padding:.5em}\
figure svg{width:100%;height:auto;display:block}figcaption{font-size:.9em;color:#555;margin-top:.3em}\
.reading{background:#f3f7fb;border-left:4px solid #3b7dd8;padding:.6em 1em;margin:1em 0}\
.pass{color:#116329;font-weight:600}.fail{color:#b3261e;font-weight:600}.unknown{color:#8a5a00;font-weight:600}\
.note{background:#fff8e1;border-left:4px solid #d4a017;padding:.5em 1em}\
code{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:.92em;background:#f1f3f5;padding:0 .2em}\
nav ol{columns:2}footer{margin-top:3em;font-size:.85em;color:#555}";

/// Verdict class of a table cell or sentence: shown green, red or amber.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// Meets the criterion.
    Pass,
    /// Fails it.
    Fail,
    /// Cannot be judged (missing data, beyond the range).
    Unknown,
}

impl Mark {
    fn class(self) -> &'static str {
        match self {
            Mark::Pass => "pass",
            Mark::Fail => "fail",
            Mark::Unknown => "unknown",
        }
    }
}

/// One cell of a [`Page::table`].
#[derive(Debug, Clone)]
pub enum Cell {
    /// Text (escaped), left-aligned.
    Text(String),
    /// A number or quantity (escaped), right-aligned.
    Num(String),
    /// A verdict word (escaped), coloured by its [`Mark`].
    Marked(String, Mark),
    /// Already-escaped HTML (from [`inline`]).
    Html(String),
}

impl Cell {
    fn to_html(&self) -> String {
        match self {
            Cell::Text(t) => format!("<td>{}</td>", escape(t)),
            Cell::Num(t) => format!("<td class=\"num\">{}</td>", escape(t)),
            Cell::Marked(t, m) => format!("<td class=\"{}\">{}</td>", m.class(), escape(t)),
            Cell::Html(h) => format!("<td>{h}</td>"),
        }
    }
}

/// Escape `text` and turn `` `code` `` spans into `<code>` (the Markdown of the summaries).
pub fn inline(text: &str) -> String {
    let mut out = String::new();
    let mut parts = text.split('`');
    let mut in_code = false;
    if let Some(first) = parts.next() {
        out.push_str(&escape(first));
    }
    let rest: Vec<&str> = parts.collect();
    let n = rest.len();
    for (i, p) in rest.iter().enumerate() {
        // An unmatched last backtick stays a backtick.
        if !in_code && i + 1 == n {
            out.push('`');
            out.push_str(&escape(p));
            break;
        }
        in_code = !in_code;
        if in_code {
            out.push_str("<code>");
            out.push_str(&escape(p));
            out.push_str("</code>");
        } else {
            out.push_str(&escape(p));
        }
    }
    out
}

/// The SVG document `svg` (from [`crate::plot::render_svg`]) made fit to sit inside HTML: no XML
/// declaration, no namespace URL (HTML parsers put `<svg>` in the SVG namespace themselves).
pub fn inline_svg(svg: &str) -> Result<String> {
    let s = svg.trim();
    let s = match s.strip_prefix("<?xml") {
        Some(rest) => rest.split_once("?>").map(|x| x.1).unwrap_or("").trim_start(),
        None => s,
    };
    if !s.starts_with("<svg") || !s.ends_with("</svg>") {
        return Err(Error::invalid("report figure", "not an SVG document"));
    }
    Ok(s.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
        .replace(" xmlns:xlink=\"http://www.w3.org/1999/xlink\"", ""))
}

/// A self-contained HTML page under construction.
#[derive(Debug, Clone)]
pub struct Page {
    title: String,
    subtitle: Vec<String>,
    toc: Vec<(String, String)>,
    body: String,
    n_figures: usize,
}

impl Page {
    /// An empty page with this `<title>` and `<h1>`.
    pub fn new(title: &str) -> Self {
        Page {
            title: title.to_string(),
            subtitle: Vec::new(),
            toc: Vec::new(),
            body: String::new(),
            n_figures: 0,
        }
    }

    /// A line under the title (escaped, with `code` spans).
    pub fn subtitle(&mut self, text: &str) {
        self.subtitle.push(inline(text));
    }

    /// Start a section: an `<h2>` with anchor `id`, listed in the contents.
    pub fn section(&mut self, id: &str, heading: &str) {
        let id: String = id
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
            .collect();
        self.body
            .push_str(&format!("<h2 id=\"{id}\">{}</h2>\n", inline(heading)));
        self.toc.push((id, heading.to_string()));
    }

    /// A sub-heading.
    pub fn heading3(&mut self, heading: &str) {
        self.body.push_str(&format!("<h3>{}</h3>\n", inline(heading)));
    }

    /// A paragraph (escaped, with `code` spans).
    pub fn para(&mut self, text: &str) {
        self.body.push_str(&format!("<p>{}</p>\n", inline(text)));
    }

    /// A highlighted note (e.g. what the page does not cover).
    pub fn note(&mut self, text: &str) {
        self.body
            .push_str(&format!("<p class=\"note\">{}</p>\n", inline(text)));
    }

    /// A paragraph whose sentences are coloured by their marks.
    pub fn marked_list(&mut self, items: &[(String, Option<Mark>)]) {
        if items.is_empty() {
            return;
        }
        self.body.push_str("<ul>\n");
        for (t, m) in items {
            match m {
                Some(m) => self.body.push_str(&format!(
                    "<li><span class=\"{}\">{}</span></li>\n",
                    m.class(),
                    inline(t)
                )),
                None => self.body.push_str(&format!("<li>{}</li>\n", inline(t))),
            }
        }
        self.body.push_str("</ul>\n");
    }

    /// The reading of a figure: a box of paragraphs, each item a (label, text) pair and an
    /// optional mark that colours the label.
    pub fn reading(&mut self, items: &[(String, String, Option<Mark>)]) {
        self.body.push_str("<div class=\"reading\">\n");
        for (label, text, mark) in items {
            let t = inline(text);
            let class = mark
                .map(|m| format!(" class=\"{}\"", m.class()))
                .unwrap_or_default();
            if label.is_empty() {
                self.body.push_str(&format!("<p{class}>{t}</p>\n"));
            } else {
                self.body
                    .push_str(&format!("<p><strong{class}>{}</strong> {t}</p>\n", inline(label)));
            }
        }
        self.body.push_str("</div>\n");
    }

    /// A table with a header row.
    pub fn table(&mut self, header: &[&str], rows: &[Vec<Cell>]) {
        self.body.push_str("<table>\n<thead><tr>");
        for h in header {
            self.body.push_str(&format!("<th>{}</th>", inline(h)));
        }
        self.body.push_str("</tr></thead>\n<tbody>\n");
        for r in rows {
            self.body.push_str("<tr>");
            for c in r {
                self.body.push_str(&c.to_html());
            }
            self.body.push_str("</tr>\n");
        }
        self.body.push_str("</tbody>\n</table>\n");
    }

    /// An SVG figure (the text of [`crate::plot::render_svg`]) with a caption.
    pub fn figure(&mut self, svg: &str, caption: &str) -> Result<()> {
        self.n_figures += 1;
        let svg = inline_svg(svg)?;
        let label = escape(caption);
        // role/aria-label: screen readers announce the figure by its caption.
        let svg = svg.replacen("<svg ", &format!("<svg role=\"img\" aria-label=\"{label}\" "), 1);
        self.body.push_str(&format!(
            "<figure>\n{svg}\n<figcaption>Figure {}: {}</figcaption>\n</figure>\n",
            self.n_figures,
            inline(caption)
        ));
        Ok(())
    }

    /// HTML already escaped by the caller (from [`inline`] or [`Page`]'s own helpers).
    pub fn raw(&mut self, html: &str) {
        self.body.push_str(html);
    }

    /// Number of figures added so far.
    pub fn n_figures(&self) -> usize {
        self.n_figures
    }

    /// The finished document.
    pub fn finish(&self, footer: &str) -> String {
        let mut s = String::from("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        s.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
        s.push_str(&format!("<title>{}</title>\n", escape(&self.title)));
        s.push_str(&format!("<style>{STYLE}</style>\n</head>\n<body>\n"));
        s.push_str(&format!("<header>\n<h1>{}</h1>\n", inline(&self.title)));
        for l in &self.subtitle {
            s.push_str(&format!("<p>{l}</p>\n"));
        }
        s.push_str("</header>\n");
        if self.toc.len() > 1 {
            s.push_str("<nav>\n<h2>Contents</h2>\n<ol>\n");
            for (id, h) in &self.toc {
                s.push_str(&format!("<li><a href=\"#{id}\">{}</a></li>\n", inline(h)));
            }
            s.push_str("</ol>\n</nav>\n");
        }
        s.push_str("<main>\n");
        s.push_str(&self.body);
        s.push_str("</main>\n");
        s.push_str(&format!("<footer><p>{}</p></footer>\n", inline(footer)));
        s.push_str("</body>\n</html>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_code_spans_kept() {
        assert_eq!(
            escape("a<b & \"c\" > 'd'"),
            "a&lt;b &amp; &quot;c&quot; &gt; &#39;d&#39;"
        );
        assert_eq!(inline("run `a<b` & go"), "run <code>a&lt;b</code> &amp; go");
        assert_eq!(inline("one ` tick"), "one ` tick");
    }

    #[test]
    fn svg_loses_its_namespace_url_and_declaration() {
        let s = inline_svg(
            "<?xml version=\"1.0\"?>\n<svg width=\"1\" xmlns=\"http://www.w3.org/2000/svg\"><g/></svg>",
        )
        .unwrap();
        assert_eq!(s, "<svg width=\"1\"><g/></svg>");
        assert!(inline_svg("<p>no</p>").is_err());
    }
}
