//! A small document model rendered both as Markdown and as self-contained HTML, so the
//! two reports always say the same thing.

use base64::Engine as _;
use std::path::Path;

pub enum Block {
    Heading(u8, String),
    Paragraph(String),
    List(Vec<String>),
    Table {
        header: Vec<String>,
        rows: Vec<Vec<String>>,
    },
    /// A figure by file stem (`fig04_desired_path`), next to the report.
    Figure {
        stem: String,
        caption: String,
    },
}

pub struct Document {
    pub title: String,
    pub blocks: Vec<Block>,
}

impl Document {
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    pub fn h(&mut self, level: u8, text: impl Into<String>) {
        self.blocks.push(Block::Heading(level, text.into()));
    }

    pub fn p(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Paragraph(text.into()));
    }

    pub fn list(&mut self, items: Vec<String>) {
        self.blocks.push(Block::List(items));
    }

    pub fn table(&mut self, header: &[&str], rows: Vec<Vec<String>>) {
        self.blocks.push(Block::Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows,
        });
    }

    pub fn figure(&mut self, stem: impl Into<String>, caption: impl Into<String>) {
        self.blocks.push(Block::Figure {
            stem: stem.into(),
            caption: caption.into(),
        });
    }

    pub fn markdown(&self) -> String {
        let mut s = format!("# {}\n\n", self.title);
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => s += &format!("{} {t}\n\n", "#".repeat(*l as usize + 1)),
                Block::Paragraph(t) => s += &format!("{t}\n\n"),
                Block::List(items) => {
                    for i in items {
                        s += &format!("- {i}\n");
                    }
                    s += "\n";
                }
                Block::Table { header, rows } => {
                    s += &format!(
                        "| {} |\n|{}\n",
                        header.join(" | "),
                        "---|".repeat(header.len())
                    );
                    for r in rows {
                        s += &format!("| {} |\n", r.join(" | "));
                    }
                    s += "\n";
                }
                Block::Figure { stem, caption } => {
                    s += &format!("![{caption}]({stem}.png)\n\n*{caption}*\n\n")
                }
            }
        }
        s
    }

    /// HTML with every figure inlined as a base64 PNG read from `dir`.
    pub fn html(&self, dir: &Path) -> std::io::Result<String> {
        let mut s = format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n<style>{}</style></head><body>\n<h1>{}</h1>\n",
            escape(&self.title),
            CSS,
            escape(&self.title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => s += &format!("<h{0}>{1}</h{0}>\n", l + 1, inline(t)),
                Block::Paragraph(t) => s += &format!("<p>{}</p>\n", inline(t)),
                Block::List(items) => {
                    s += "<ul>\n";
                    for i in items {
                        s += &format!("<li>{}</li>\n", inline(i));
                    }
                    s += "</ul>\n";
                }
                Block::Table { header, rows } => {
                    s += "<table><thead><tr>";
                    for h in header {
                        s += &format!("<th>{}</th>", inline(h));
                    }
                    s += "</tr></thead><tbody>\n";
                    for r in rows {
                        s += "<tr>";
                        for c in r {
                            s += &format!("<td>{}</td>", inline(c));
                        }
                        s += "</tr>\n";
                    }
                    s += "</tbody></table>\n";
                }
                Block::Figure { stem, caption } => {
                    let png = std::fs::read(dir.join(format!("{stem}.png")))?;
                    let data = base64::engine::general_purpose::STANDARD.encode(png);
                    s += &format!(
                        "<figure><img alt=\"{0}\" src=\"data:image/png;base64,{data}\"><figcaption>{0}</figcaption></figure>\n",
                        escape(caption)
                    );
                }
            }
        }
        s += "</body></html>\n";
        Ok(s)
    }
}

const CSS: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}\
th{background:#eee}figure{margin:1.5em 0}img{max-width:100%}figcaption{font-style:italic;color:#555}\
code{background:#f3f3f3;padding:0 3px}pre{background:#f3f3f3;padding:0.8em;overflow-x:auto}";

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escapes, then renders `code` and **bold** spans.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in escape(s).split('`').enumerate() {
        if i % 2 == 1 {
            out += &format!("<code>{part}</code>");
        } else {
            for (j, bold) in part.split("**").enumerate() {
                if j % 2 == 1 {
                    out += &format!("<b>{bold}</b>");
                } else {
                    out += bold;
                }
            }
        }
    }
    out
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

    #[test]
    fn both_renderings_carry_the_content() {
        let mut d = Document::new("T");
        d.h(1, "Results");
        d.p("a `b` **c** <d>");
        d.table(&["x", "y"], vec![vec!["1".into(), "2".into()]]);
        let md = d.markdown();
        assert!(md.contains("## Results") && md.contains("| 1 | 2 |"));
        let html = d.html(Path::new(".")).unwrap();
        assert!(
            html.contains("<code>b</code>")
                && html.contains("<b>c</b>")
                && html.contains("&lt;d&gt;")
        );
    }
}
