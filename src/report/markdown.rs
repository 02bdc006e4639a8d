//! The Markdown that [`crate::paper`] writes into `summary.md`, as HTML: the same text and the
//! same numbers, so the page and the summary cannot disagree.
//!
//! Only the subset the summaries use is read: `#` headings, paragraphs (lines joined), pipe
//! tables with a `|---|` rule (`\|` is a literal bar), `` `code` `` spans. Everything else is
//! text and is escaped.

use super::html::inline;

/// One block of the Markdown text.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// `#`…`######` heading: level and text.
    Heading(usize, String),
    /// A paragraph (its lines joined by spaces).
    Paragraph(String),
    /// A pipe table: header cells and rows of cells (bars unescaped).
    Table(Vec<String>, Vec<Vec<String>>),
}

/// Cells of one table line `| a | b \| c |` → `["a", "b | c"]`.
fn cells(line: &str) -> Vec<String> {
    let t = line.trim();
    let t = t.strip_prefix('|').unwrap_or(t);
    let t = t.strip_suffix('|').filter(|s| !s.ends_with('\\')).unwrap_or(t);
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = t.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                cur.push('|');
                chars.next();
            }
            '|' => out.push(std::mem::take(&mut cur).trim().to_string()),
            c => cur.push(c),
        }
    }
    out.push(cur.trim().to_string());
    out
}

fn is_rule(line: &str) -> bool {
    let t = line.trim();
    t.starts_with('|') && t.contains('-') && t.chars().all(|c| matches!(c, '|' | '-' | ':' | ' '))
}

/// Split `md` into blocks.
pub fn parse(md: &str) -> Vec<Block> {
    let lines: Vec<&str> = md.lines().collect();
    let mut blocks = Vec::new();
    let mut i = 0;
    let mut para: Vec<&str> = Vec::new();
    let flush = |para: &mut Vec<&str>, blocks: &mut Vec<Block>| {
        if !para.is_empty() {
            blocks.push(Block::Paragraph(para.join(" ")));
            para.clear();
        }
    };
    while i < lines.len() {
        let l = lines[i];
        let t = l.trim();
        if t.is_empty() {
            flush(&mut para, &mut blocks);
            i += 1;
        } else if let Some(level) = heading_level(t) {
            flush(&mut para, &mut blocks);
            blocks.push(Block::Heading(level, t[level..].trim().to_string()));
            i += 1;
        } else if t.starts_with('|') && i + 1 < lines.len() && is_rule(lines[i + 1]) {
            flush(&mut para, &mut blocks);
            let header = cells(t);
            let mut rows = Vec::new();
            i += 2;
            while i < lines.len() && lines[i].trim().starts_with('|') {
                rows.push(cells(lines[i]));
                i += 1;
            }
            blocks.push(Block::Table(header, rows));
        } else {
            para.push(t);
            i += 1;
        }
    }
    flush(&mut para, &mut blocks);
    blocks
}

fn heading_level(t: &str) -> Option<usize> {
    let n = t.chars().take_while(|&c| c == '#').count();
    ((1..=6).contains(&n) && t[n..].starts_with(' ')).then_some(n)
}

/// Whether a table cell reads as a number or quantity (right-aligned).
fn numeric(cell: &str) -> bool {
    let c = cell.trim_start_matches(['≥', '≤', ' ', '+', '-', '×']);
    c.chars().next().is_some_and(|ch| ch.is_ascii_digit()) && cell.len() < 48
}

/// Blocks as HTML; headings are shifted so that a `##` becomes `<h{2 + shift}>`.
pub fn to_html(blocks: &[Block], shift: usize) -> String {
    let mut s = String::new();
    for b in blocks {
        match b {
            Block::Heading(level, text) => {
                let h = (level + shift).clamp(1, 6);
                s.push_str(&format!("<h{h}>{}</h{h}>\n", inline(text)));
            }
            Block::Paragraph(text) => s.push_str(&format!("<p>{}</p>\n", inline(text))),
            Block::Table(header, rows) => {
                s.push_str("<table>\n<thead><tr>");
                for h in header {
                    s.push_str(&format!("<th>{}</th>", inline(h)));
                }
                s.push_str("</tr></thead>\n<tbody>\n");
                for r in rows {
                    s.push_str("<tr>");
                    for c in r {
                        let class = match c.as_str() {
                            "pass" => " class=\"pass\"",
                            "FAIL" => " class=\"fail\"",
                            _ if numeric(c) => " class=\"num\"",
                            _ => "",
                        };
                        s.push_str(&format!("<td{class}>{}</td>", inline(c)));
                    }
                    s.push_str("</tr>\n");
                }
                s.push_str("</tbody>\n</table>\n");
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_subset_is_read() {
        let md = "## Fig. 1 <x>\n\nline one\nline `two`\n\n| a | b |\n|---|---|\n| 1 \\| 2 | x & y |\n\nFiles: `f.svg`.\n";
        let b = parse(md);
        assert_eq!(b[0], Block::Heading(2, "Fig. 1 <x>".into()));
        assert_eq!(b[1], Block::Paragraph("line one line `two`".into()));
        assert_eq!(
            b[2],
            Block::Table(
                vec!["a".into(), "b".into()],
                vec![vec!["1 | 2".into(), "x & y".into()]]
            )
        );
        let h = to_html(&b, 0);
        assert!(h.contains("<h2>Fig. 1 &lt;x&gt;</h2>"));
        assert!(h.contains("<td class=\"num\">1 | 2</td><td>x &amp; y</td>"));
        assert!(h.contains("<code>f.svg</code>"));
    }
}
