//! The report, written once as Markdown: `report.md` is that text, and `report.html` is
//! pulldown-cmark's rendering of it in one self-contained page (figures embedded as
//! base64 PNG), so the two always say the same thing.

use base64::Engine as _;
use pulldown_cmark::{CowStr, Event, Options, Parser, Tag};
use std::path::Path;

/// A Markdown document, built block by block.
pub struct Document {
    title: String,
    markdown: String,
}

impl Document {
    pub fn new(title: impl Into<String>) -> Self {
        let title = title.into();
        Self {
            markdown: format!("# {title}\n\n"),
            title,
        }
    }

    /// A heading one level below the title's per `level`.
    pub fn h(&mut self, level: u8, text: impl Into<String>) {
        let hashes = "#".repeat(level as usize + 1);
        self.markdown += &format!("{hashes} {}\n\n", text.into());
    }

    pub fn p(&mut self, text: impl Into<String>) {
        self.markdown += &format!("{}\n\n", text.into());
    }

    pub fn list(&mut self, items: Vec<String>) {
        self.markdown += &list(items);
        self.markdown += "\n\n";
    }

    /// A table; a `|` in a cell is escaped, so it stays in its cell.
    pub fn table(&mut self, header: &[&str], rows: Vec<Vec<String>>) {
        self.markdown += &table(header, rows);
        self.markdown += "\n\n";
    }

    /// A figure by file stem (`fig04_desired_path`), its PNG next to the report.
    pub fn figure(&mut self, stem: impl Into<String>, caption: impl Into<String>) {
        let (stem, caption) = (stem.into(), caption.into());
        self.markdown += &format!("![{caption}]({stem}.png)\n\n*{caption}*\n\n");
    }

    /// A document written whole, as a filled template: its title is its first line's
    /// `# ` heading, and `None` without one.
    pub fn from_markdown(markdown: String) -> Option<Self> {
        let title = markdown.lines().next()?.strip_prefix("# ")?.to_string();
        Some(Self { title, markdown })
    }

    /// The Markdown text (`report.md`).
    pub fn markdown(&self) -> &str {
        &self.markdown
    }

    /// The HTML page (`report.html`), with the figures read from `dir`.
    pub fn html(&self, dir: &Path) -> std::io::Result<String> {
        html(&self.title, &self.markdown, dir)
    }
}

/// A bullet list, as a block for a template (no blank line after it).
pub fn list(items: Vec<String>) -> String {
    let items: Vec<String> = items.iter().map(|i| format!("- {i}")).collect();
    items.join("\n")
}

/// A table cell's text: a `|` escaped, so that it stays in its cell.
pub fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// A table, as a block for a template (no blank line after it).
pub fn table<S: AsRef<str>>(header: &[S], rows: Vec<Vec<String>>) -> String {
    let row = |cells: Vec<String>| {
        let cells: Vec<String> = cells.iter().map(|c| cell(c)).collect();
        format!("| {} |", cells.join(" | "))
    };
    let mut lines = vec![row(header.iter().map(|s| s.as_ref().to_string()).collect())];
    lines.push(format!("|{}", "---|".repeat(header.len())));
    lines.extend(rows.into_iter().map(row));
    lines.join("\n")
}

const CSS: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}\
th{background:#eee}img{max-width:100%}\
code{background:#f3f3f3;padding:0 3px}pre{background:#f3f3f3;padding:0.8em;overflow-x:auto}";

/// `markdown` as a self-contained HTML page: pulldown-cmark's HTML (with tables), every
/// image a PNG from `dir` embedded as base64, and raw HTML shown as text, so the page
/// refers to nothing outside itself.
pub fn html(title: &str, markdown: &str, dir: &Path) -> std::io::Result<String> {
    let mut events = Vec::new();
    for event in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        events.push(match event {
            Event::Start(Tag::Image {
                link_type,
                dest_url,
                title,
                id,
            }) => {
                let png = std::fs::read(dir.join(dest_url.as_ref()))?;
                let data = base64::engine::general_purpose::STANDARD.encode(png);
                Event::Start(Tag::Image {
                    link_type,
                    dest_url: CowStr::from(format!("data:image/png;base64,{data}")),
                    title,
                    id,
                })
            }
            Event::Html(text) | Event::InlineHtml(text) => Event::Text(text),
            other => other,
        });
    }
    let mut s =
        String::from("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>");
    pulldown_cmark::html::push_html(&mut s, std::iter::once(Event::Text(title.into())));
    s += &format!("</title>\n<style>{CSS}</style></head><body>\n");
    pulldown_cmark::html::push_html(&mut s, events.into_iter());
    s += "</body></html>\n";
    Ok(s)
}

/// A number for a report table: four decimals in `[1e-3, 1e4)`, else three significant
/// decimals in scientific form, and a plain `0`.
pub fn number(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-3 && v.abs() < 1e4 {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Document {
        let mut d = Document::new("T & co");
        d.h(1, "Results");
        d.p("a `b` **c** *d* <e> & f");
        d.list(vec!["one".into(), "`two`".into()]);
        d.table(
            &["x", "y"],
            vec![
                vec!["1".into(), "2".into()],
                vec!["|τ|/τ_max ≤ 1".into(), "**no**".into()],
            ],
        );
        d.figure("fig01", "Fig. 1: one.");
        d.p("between");
        d.table(&["z"], vec![vec!["3".into()]]);
        d.figure("fig02", "Fig. 2: two.");
        d
    }

    #[test]
    fn the_markdown_is_the_text_of_the_report() {
        let md = sample().markdown().to_string();
        assert!(md.starts_with("# T & co\n\n## Results\n\n"));
        assert!(md.contains("| x | y |\n|---|---|\n| 1 | 2 |\n"));
        assert!(md.contains("| \\|τ\\|/τ_max ≤ 1 | **no** |\n"));
        assert!(md.contains("![Fig. 1: one.](fig01.png)\n\n*Fig. 1: one.*\n"));
    }

    #[test]
    fn the_html_has_every_table_and_figure_and_nothing_outside() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("fig01.png"), b"\x89PNG one").unwrap();
        std::fs::write(dir.path().join("fig02.png"), b"\x89PNG two").unwrap();
        let html = sample().html(dir.path()).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("<title>T &amp; co</title>"));
        assert!(html.contains("<h1>T &amp; co</h1>") && html.contains("<h2>Results</h2>"));
        assert_eq!(html.matches("<table>").count(), 2);
        // The escaped pipe stays in its cell: two cells in every row.
        assert!(html.contains("<td>|τ|/τ_max ≤ 1</td><td><strong>no</strong></td>"));
        assert_eq!(html.matches("<img ").count(), 2);
        let b64 = base64::engine::general_purpose::STANDARD;
        for (name, bytes) in [("one", &b"\x89PNG one"[..]), ("two", b"\x89PNG two")] {
            let src = format!("src=\"data:image/png;base64,{}\"", b64.encode(bytes));
            assert!(html.contains(&src), "{name}");
        }
        assert!(html.contains("<em>Fig. 2: two.</em>"));
        assert!(html.contains("<code>b</code>") && html.contains("<strong>c</strong>"));
        assert!(html.contains("<em>d</em>") && html.contains("&lt;e&gt; &amp; f"));
        assert!(html.contains("<li><code>two</code></li>"));
        // Self-contained: no reference to another file or address.
        for attr in ["src=", "href="] {
            for at in html.match_indices(attr) {
                let rest = &html[at.0 + attr.len() + 1..];
                assert!(rest.starts_with("data:"), "{}", &rest[..40.min(rest.len())]);
            }
        }
        assert!(!html.contains("fig01.png"));
        // A missing figure is an error, not a broken page.
        std::fs::remove_file(dir.path().join("fig02.png")).unwrap();
        assert!(sample().html(dir.path()).is_err());
    }
}
