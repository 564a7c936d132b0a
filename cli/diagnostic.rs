//! Faults of the input as people read them, and as programs read them.
//!
//! For people (on stderr): the line `file:line:col: message` exactly as the core's error
//! displays it, then the source line with a caret under the span, then the hint:
//!
//! ```text
//! error: problem.spl:2:15: unknown concept `cpu`: expected a concept declared with `concept cpu`
//!  2 | object cup1 : cpu
//!    |               ^^^
//! help: did you mean `cup`?
//! ```
//!
//! Colours only when stderr is a terminal (and `NO_COLOR` is not set). For programs (`--json`,
//! on stdout): `{"status": "error", "error": {"file", "line", "col", "len", "message",
//! "hint"}}`, with `null` for what is not known (a file that cannot be read has no line).

use std::fmt;
use std::io::IsTerminal;

use serde_json::{json, Value};
use spatula_core::lang::LangError;

/// The widest source line shown whole; a longer one is cut to a window around the span.
const MAX_SHOWN: usize = 100;
/// How many characters of a cut line are shown before the span.
const BEFORE_SPAN: usize = 40;

/// Why the input files could not be read into a program.
#[derive(Debug)]
pub enum ReadError {
    /// A file could not be read at all.
    Io {
        /// The file as given.
        file: String,
        /// What went wrong.
        message: String,
    },
    /// A file's text is wrong.
    Lang {
        /// The core's error.
        error: LangError,
        /// The source line it points into, if known.
        line: Option<String>,
    },
}

impl ReadError {
    /// Prints the fault: the human form on stderr and, when `json`, the JSON form on stdout.
    pub fn report(&self, json: bool) {
        let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
        eprintln!("{}", self.render(color));
        if json {
            println!("{}", self.json());
        }
    }

    /// The human form, starting with `error: `; with ANSI colours when `color`.
    pub fn render(&self, color: bool) -> String {
        let paint = Paint(color);
        let (error, line) = match self {
            ReadError::Io { file, message } => {
                return format!("{} {file}: {message}", paint.red("error:"));
            }
            ReadError::Lang { error, line } => (error, line),
        };
        let mut out = format!("{} {error}", paint.red("error:"));
        if let Some(text) = line {
            let number = error.line.to_string();
            let gutter = " ".repeat(number.len());
            let (shown, pad, carets) = excerpt(text, error.col, error.len);
            out += &format!("\n {} {shown}", paint.blue(&format!("{number} |")));
            out += &format!(
                "\n {} {pad}{}",
                paint.blue(&format!("{gutter} |")),
                paint.red(&carets)
            );
        }
        if let Some(hint) = &error.hint {
            out += &format!("\n{} {hint}", paint.cyan("help:"));
        }
        out
    }

    /// The JSON form.
    pub fn json(&self) -> Value {
        let error = match self {
            ReadError::Io { file, message } => json!({
                "file": file, "line": null, "col": null, "len": null,
                "message": message, "hint": null,
            }),
            ReadError::Lang { error: e, .. } => json!({
                "file": e.file, "line": e.line, "col": e.col, "len": e.len,
                "message": e.message, "hint": e.hint.as_ref().map(ToString::to_string),
            }),
        };
        json!({"status": "error", "error": error})
    }
}

/// The human form without colours.
impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.render(false).trim_start_matches("error: "))
    }
}

/// The source line as shown (cut around the span when it is long) and the line beneath it:
/// blanks up to the span (tabs kept, so the caret lines up whatever the tab width), then one
/// `^` per character of the span (one for a point).
fn excerpt(text: &str, col: u32, len: u32) -> (String, String, String) {
    let chars: Vec<char> = text.chars().collect();
    let start = (col.max(1) - 1) as usize;
    let (from, to) = if chars.len() <= MAX_SHOWN {
        (0, chars.len())
    } else {
        let from = start
            .saturating_sub(BEFORE_SPAN)
            .min(chars.len() - MAX_SHOWN);
        (from, from + MAX_SHOWN)
    };
    let mut shown: String = chars[from..to].iter().collect();
    let mut under: String = chars[from..start.clamp(from, to)]
        .iter()
        .map(|&c| if c == '\t' { '\t' } else { ' ' })
        .collect();
    if from > 0 {
        shown.insert_str(0, "...");
        under.insert_str(0, "   ");
    }
    if to < chars.len() {
        shown += "...";
    }
    // The carets stop at the end of what is shown (a point just past it gets one).
    let room = to.saturating_sub(start.max(from)).max(1);
    let carets = "^".repeat((len as usize).clamp(1, room));
    (shown, under, carets)
}

/// ANSI colours, or none.
struct Paint(bool);

impl Paint {
    fn code(&self, code: &str, text: &str) -> String {
        if self.0 {
            format!("\x1b[{code}m{text}\x1b[0m")
        } else {
            text.to_string()
        }
    }

    fn red(&self, text: &str) -> String {
        self.code("1;31", text)
    }

    fn blue(&self, text: &str) -> String {
        self.code("1;34", text)
    }

    fn cyan(&self, text: &str) -> String {
        self.code("1;36", text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spatula_core::lang::Hint;

    fn lang(line: u32, col: u32, len: u32, text: &str, hint: Option<&str>) -> ReadError {
        ReadError::Lang {
            error: LangError {
                file: "t.spl".to_string(),
                line,
                col,
                len,
                message: "unknown concept `cpu`".to_string(),
                hint: hint.map(|h| Hint::DidYouMean(h.to_string())),
            },
            line: Some(text.to_string()),
        }
    }

    #[test]
    fn the_caret_is_under_the_span_after_the_first_line() {
        let e = lang(12, 15, 3, "object cup1 : cpu", Some("cup"));
        assert_eq!(
            e.render(false),
            "error: t.spl:12:15: unknown concept `cpu`\n\
             \x2012 | object cup1 : cpu\n\
             \x20   |               ^^^\n\
             help: did you mean `cup`?"
        );
        assert!(e
            .to_string()
            .starts_with("t.spl:12:15: unknown concept `cpu`\n"));
        assert!(!e.render(false).contains('\x1b'), "no colours unless asked");
        assert!(e.render(true).contains("\x1b[1;31m^^^\x1b[0m"));
    }

    #[test]
    fn tabs_are_kept_and_a_point_gets_one_caret() {
        let (shown, pad, carets) = excerpt("\tobject a", 8, 1);
        assert_eq!((shown.as_str(), pad.as_str()), ("\tobject a", "\t      "));
        assert_eq!(carets, "^");
        let (_, pad, carets) = excerpt("concept", 8, 0);
        assert_eq!(
            (pad.as_str(), carets.as_str()),
            ("       ", "^"),
            "the end of the input, just past the line"
        );
    }

    #[test]
    fn a_long_line_is_cut_around_the_span() {
        let text = format!("{}cup{}", "a ".repeat(200), " b".repeat(200));
        let (shown, pad, carets) = excerpt(&text, 401, 3);
        assert!(
            shown.starts_with("...") && shown.ends_with("..."),
            "{shown}"
        );
        assert_eq!(shown.chars().count(), MAX_SHOWN + 6);
        let at = pad.len();
        assert_eq!(&shown[at..at + 3], "cup", "{shown}\n{pad}{carets}");
        assert_eq!(carets, "^^^");
        // A span past the end of a cut line stops at what is shown.
        let (_, _, carets) = excerpt(&"a".repeat(300), 299, 50);
        assert_eq!(carets, "^^");
        let (shown, pad, carets) = excerpt(&"a".repeat(300), 151, 200);
        assert_eq!(pad.len() + carets.len(), shown.len() - 3, "up to the `...`");
    }

    #[test]
    fn the_json_form_names_everything_or_null() {
        let e = lang(2, 15, 3, "object cup1 : cpu", Some("cup"));
        let v = e.json();
        assert_eq!(v["status"], "error");
        assert_eq!(v["error"]["line"], 2);
        assert_eq!(v["error"]["len"], 3);
        assert_eq!(v["error"]["hint"], "did you mean `cup`?");
        let io = ReadError::Io {
            file: "x.spl".to_string(),
            message: "cannot read the file".to_string(),
        };
        assert_eq!(io.json()["error"]["line"], Value::Null);
        assert_eq!(io.to_string(), "x.spl: cannot read the file");
    }
}
