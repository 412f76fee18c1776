//! A small document model written as Markdown (images beside it) and as a
//! self-contained HTML page (images embedded as data URIs).

use std::path::Path;

use base64::Engine;

/// One block of the report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading of level 1–3.
    Heading(u8, String),
    /// A paragraph (plain text; `code` in backticks is kept).
    Para(String),
    /// A table: header and rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// An image: path relative to the report, caption.
    Image(String, String),
    /// A row of images side by side: (path, caption).
    Images(Vec<(String, String)>),
    /// A link: path or URL relative to the report, text.
    Link(String, String),
    /// A video: path relative to the report, caption, and whether the HTML
    /// page embeds it (else it plays from beside the page).
    Video(String, String, bool),
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Inline `code` spans to `<code>`.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in escape(s).split('`').enumerate() {
        if i % 2 == 1 {
            out.push_str("<code>");
            out.push_str(part);
            out.push_str("</code>");
        } else {
            out.push_str(part);
        }
    }
    out
}

/// The Markdown text.
pub fn markdown(blocks: &[Block]) -> String {
    let mut md = String::new();
    for b in blocks {
        match b {
            Block::Heading(level, text) => {
                md.push_str(&"#".repeat(usize::from(*level)));
                md.push(' ');
                md.push_str(text);
                md.push_str("\n\n");
            }
            Block::Para(text) => {
                md.push_str(text);
                md.push_str("\n\n");
            }
            Block::Table(header, rows) => {
                md.push_str(&format!("| {} |\n", header.join(" | ")));
                md.push_str(&format!("|{}\n", "---|".repeat(header.len())));
                for r in rows {
                    md.push_str(&format!("| {} |\n", r.join(" | ")));
                }
                md.push('\n');
            }
            Block::Image(path, caption) => md.push_str(&format!("![{caption}]({path})\n\n*{caption}*\n\n")),
            Block::Images(list) => {
                for (path, caption) in list {
                    md.push_str(&format!("![{caption}]({path})\n\n*{caption}*\n\n"));
                }
            }
            Block::Link(path, text) => md.push_str(&format!("[{text}]({path})\n\n")),
            Block::Video(path, caption, _) => md.push_str(&format!("[video: {caption}]({path})\n\n")),
        }
    }
    md
}

fn data_uri(base: &Path, rel: &str) -> String {
    let path = base.join(rel);
    let mime = if rel.ends_with(".svg") {
        "image/svg+xml"
    } else if rel.ends_with(".mp4") {
        "video/mp4"
    } else {
        "image/png"
    };
    match std::fs::read(&path) {
        Ok(bytes) => format!("data:{mime};base64,{}", base64::engine::general_purpose::STANDARD.encode(bytes)),
        // A missing image stays a relative link (and shows as broken).
        Err(_) => escape(rel),
    }
}

/// A self-contained HTML page; images under `base` are embedded.
pub fn html(title: &str, blocks: &[Block], base: &Path) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", escape(title)));
    h.push_str(
        "<style>\nbody{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1180px;margin:2em auto;\
padding:0 1em;color:#222;line-height:1.45}\ntable{border-collapse:collapse;margin:1em 0}\nth,td{border:1px solid \
#ccc;padding:.35em .6em;text-align:left}\nth{background:#f2f2f2}\ntd.pass{color:#0a7d2c;font-weight:600}\n\
td.fail{color:#c0261b;font-weight:600}\ntd.na{color:#777}\nimg,video{max-width:100%;border:1px solid #ddd}\n\
figure{margin:1em 0}\nfigcaption{color:#555;font-size:.92em}\n.row{display:flex;gap:8px;flex-wrap:wrap}\n\
.row figure{flex:1 1 45%;margin:.4em 0}\ncode{background:#f4f4f4;padding:0 .25em}\n</style>\n</head>\n<body>\n",
    );
    for b in blocks {
        match b {
            Block::Heading(level, text) => h.push_str(&format!("<h{level}>{}</h{level}>\n", inline(text))),
            Block::Para(text) => h.push_str(&format!("<p>{}</p>\n", inline(text))),
            Block::Table(header, rows) => {
                h.push_str("<table>\n<tr>");
                for c in header {
                    h.push_str(&format!("<th>{}</th>", inline(c)));
                }
                h.push_str("</tr>\n");
                for r in rows {
                    h.push_str("<tr>");
                    for c in r {
                        let class = match c.as_str() {
                            "pass" => " class=\"pass\"",
                            "FAIL" => " class=\"fail\"",
                            "not evaluated" => " class=\"na\"",
                            _ => "",
                        };
                        h.push_str(&format!("<td{class}>{}</td>", inline(c)));
                    }
                    h.push_str("</tr>\n");
                }
                h.push_str("</table>\n");
            }
            Block::Image(path, caption) => h.push_str(&format!(
                "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                data_uri(base, path),
                escape(caption),
                inline(caption)
            )),
            Block::Images(list) => {
                h.push_str("<div class=\"row\">\n");
                for (path, caption) in list {
                    h.push_str(&format!(
                        "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                        data_uri(base, path),
                        escape(caption),
                        inline(caption)
                    ));
                }
                h.push_str("</div>\n");
            }
            Block::Link(path, text) => {
                h.push_str(&format!("<p><a href=\"{}\">{}</a></p>\n", escape(path), inline(text)))
            }
            Block::Video(path, caption, embed) => {
                let src = if *embed { data_uri(base, path) } else { escape(path) };
                h.push_str(&format!(
                    "<figure><video controls muted playsinline preload=\"metadata\" src=\"{src}\" \
                     title=\"{}\"></video><figcaption>{} (<a href=\"{}\">{}</a>)</figcaption></figure>\n",
                    escape(caption),
                    inline(caption),
                    escape(path),
                    escape(path)
                ));
            }
        }
    }
    h.push_str("</body>\n</html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_html_agree() {
        let blocks = vec![
            Block::Heading(1, "Report".into()),
            Block::Table(vec!["a".into(), "b".into()], vec![vec!["1 < 2".into(), "pass".into()]]),
            Block::Para("use `safecell paper`".into()),
        ];
        let md = markdown(&blocks);
        assert!(md.contains("# Report") && md.contains("| 1 < 2 | pass |"));
        let page = html("Report", &blocks, Path::new("."));
        assert!(page.contains("<td>1 &lt; 2</td><td class=\"pass\">pass</td>"));
        assert!(page.contains("<code>safecell paper</code>"));
    }
}
