//! The tokens of a `.spl` program (see `language.md`, "Lexical").
//!
//! The sources of a run are read in order as one stream of tokens ([`Tokens`], read lazily, one
//! token at a time); every token keeps the [`Span`] it covers (file index, line, column and
//! length in characters).

use std::fmt;

use super::ast::Span;
use super::error::LangError;
use super::source::Source;
use crate::allen::Allen;

/// What a token is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TokenKind {
    /// A name `[a-z_][a-z0-9_]*`, or a relation name written with `-` or `^-1` (`met-by`,
    /// `b^-1`). Keywords (`horizon`, `operator`, `inf`, `x`, ...) are names too.
    Name(String),
    /// A variable `?name`, stored without the `?`.
    Var(String),
    /// An integer `-?[0-9]+`.
    Int(i64),
    /// `(`
    LParen,
    /// `)`
    RParen,
    /// `[`
    LBracket,
    /// `]`
    RBracket,
    /// `{`
    LBrace,
    /// `}`
    RBrace,
    /// `<`
    Lt,
    /// `>`
    Gt,
    /// `,`
    Comma,
    /// `:`
    Colon,
    /// `=`
    Eq,
}

impl TokenKind {
    /// The punctuation character of the token, if it is one.
    pub fn punct(&self) -> Option<char> {
        Some(match self {
            TokenKind::LParen => '(',
            TokenKind::RParen => ')',
            TokenKind::LBracket => '[',
            TokenKind::RBracket => ']',
            TokenKind::LBrace => '{',
            TokenKind::RBrace => '}',
            TokenKind::Lt => '<',
            TokenKind::Gt => '>',
            TokenKind::Comma => ',',
            TokenKind::Colon => ':',
            TokenKind::Eq => '=',
            TokenKind::Name(_) | TokenKind::Var(_) | TokenKind::Int(_) => return None,
        })
    }
}

/// Describes the token for an error message: ``name `cup1` ``, `` `(` ``, ``integer `5` ``.
impl fmt::Display for TokenKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TokenKind::Name(n) => write!(f, "name `{n}`"),
            TokenKind::Var(v) => write!(f, "variable `?{v}`"),
            TokenKind::Int(i) => write!(f, "integer `{i}`"),
            other => match other.punct() {
                Some(c) => write!(f, "`{c}`"),
                None => Ok(()),
            },
        }
    }
}

/// One token and where it was read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Token {
    /// What it is.
    pub kind: TokenKind,
    /// What it covers (tokens never span lines).
    pub span: Span,
}

impl Token {
    /// The point just past the token's last character.
    pub fn end(&self) -> Span {
        Span::point(self.span.file, self.span.line, self.span.end_col())
    }
}

/// Reads every source in order as one list of tokens (see [`Tokens`]).
pub fn tokenize(sources: &[Source]) -> Result<Vec<Token>, LangError> {
    Tokens::new(sources).collect()
}

/// Every source in order as one stream of tokens, read as they are asked for. Comments and
/// whitespace are dropped; anything that is not a token is an error at its position, and the
/// stream ends after it.
pub struct Tokens<'a> {
    sources: &'a [Source],
    /// The source being read.
    lexer: Option<Lexer<'a>>,
    /// The index of the next source to read.
    next_file: usize,
    /// An error was returned: nothing more.
    failed: bool,
}

impl<'a> Tokens<'a> {
    /// The tokens of `sources`, none read yet.
    pub fn new(sources: &'a [Source]) -> Tokens<'a> {
        Tokens {
            sources,
            lexer: None,
            next_file: 0,
            failed: false,
        }
    }
}

impl Iterator for Tokens<'_> {
    type Item = Result<Token, LangError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        loop {
            if let Some(lexer) = &mut self.lexer {
                match lexer.next_token() {
                    Some(Ok(token)) => return Some(Ok(token)),
                    Some(Err(e)) => {
                        self.failed = true;
                        return Some(Err(e));
                    }
                    None => self.lexer = None,
                }
            }
            let source = self.sources.get(self.next_file)?;
            self.lexer = Some(Lexer {
                sources: self.sources,
                text: &source.text,
                pos: 0,
                file: u32::try_from(self.next_file).unwrap_or(u32::MAX),
                line: 1,
                col: 1,
            });
            self.next_file += 1;
        }
    }
}

/// The relation names written with a hyphen; a name followed by `-by` joins only into these.
const HYPHENATED: [&str; 4] = ["met-by", "overlapped-by", "started-by", "finished-by"];

/// A cursor over one source.
struct Lexer<'a> {
    sources: &'a [Source],
    text: &'a str,
    /// Byte offset, always on a character boundary.
    pos: usize,
    file: u32,
    line: u32,
    col: u32,
}

fn is_name_start(c: char) -> bool {
    c.is_ascii_lowercase() || c == '_'
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'
}

impl<'a> Lexer<'a> {
    fn rest(&self) -> &'a str {
        self.text.get(self.pos..).unwrap_or("")
    }

    fn peek(&self) -> Option<char> {
        self.rest().chars().next()
    }

    /// The point at the current position.
    fn span(&self) -> Span {
        Span::point(self.file, self.line, self.col)
    }

    /// The current character's span (a point at the end of the input).
    fn char_span(&self) -> Span {
        Span {
            len: u32::from(self.peek().is_some()),
            ..self.span()
        }
    }

    /// The span from `start` (a point) to the current position, on one line.
    fn since(&self, start: Span) -> Span {
        start.to(Span {
            len: 0,
            ..self.span()
        })
    }

    /// Moves past one character.
    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        if c == '\n' {
            self.line = self.line.saturating_add(1);
            self.col = 1;
        } else {
            self.col = self.col.saturating_add(1);
        }
        Some(c)
    }

    /// Moves past `n` bytes of characters that are not newlines.
    fn skip_bytes(&mut self, n: usize) {
        let end = self.pos.saturating_add(n);
        while self.pos < end && self.bump().is_some() {}
    }

    fn error(&self, span: Span, message: String) -> LangError {
        LangError::at(self.sources, span, message)
    }

    /// The next token of this source, `None` at its end.
    fn next_token(&mut self) -> Option<Result<Token, LangError>> {
        self.token().transpose()
    }

    fn token(&mut self) -> Result<Option<Token>, LangError> {
        while let Some(c) = self.peek() {
            let span = self.span();
            let start = self.pos;
            let kind = match c {
                '#' => {
                    while self.peek().is_some_and(|c| c != '\n') {
                        self.bump();
                    }
                    continue;
                }
                c if c.is_whitespace() => {
                    self.bump();
                    continue;
                }
                c if is_name_start(c) => TokenKind::Name(self.name()),
                '?' => {
                    self.bump();
                    match self.peek() {
                        Some(c) if is_name_start(c) => TokenKind::Var(self.plain_name()),
                        found => {
                            let found = describe_char(found);
                            let message = format!(
                                "expected a variable name (`[a-z_][a-z0-9_]*`) after `?`, \
                                 found {found}"
                            );
                            return Err(self.error(self.char_span(), message));
                        }
                    }
                }
                '-' | '0'..='9' => self.integer(span)?,
                c => {
                    let kind = match c {
                        '(' => TokenKind::LParen,
                        ')' => TokenKind::RParen,
                        '[' => TokenKind::LBracket,
                        ']' => TokenKind::RBracket,
                        '{' => TokenKind::LBrace,
                        '}' => TokenKind::RBrace,
                        '<' => TokenKind::Lt,
                        '>' => TokenKind::Gt,
                        ',' => TokenKind::Comma,
                        ':' => TokenKind::Colon,
                        '=' => TokenKind::Eq,
                        c => return Err(self.error(self.char_span(), unexpected_char(c))),
                    };
                    self.bump();
                    kind
                }
            };
            let len = self
                .text
                .get(start..self.pos)
                .map_or(0, |s| s.chars().count());
            let span = Span {
                len: u32::try_from(len).unwrap_or(u32::MAX),
                ..span
            };
            return Ok(Some(Token { kind, span }));
        }
        Ok(None)
    }

    /// `[a-z_][a-z0-9_]*` from the current position (which holds a name start).
    fn plain_name(&mut self) -> String {
        let start = self.pos;
        while self.peek().is_some_and(is_name_char) {
            self.bump();
        }
        self.text.get(start..self.pos).unwrap_or("").to_string()
    }

    /// A name, joined with a following `-by` when that makes a relation name (`met-by`), and
    /// with a following `^-1` when that makes one (`b^-1`).
    fn name(&mut self) -> String {
        let mut name = self.plain_name();
        let rest = self.rest();
        if let Some(after) = rest.strip_prefix('-') {
            let suffix_len = after
                .char_indices()
                .find(|&(_, c)| !is_name_char(c))
                .map_or(after.len(), |(i, _)| i);
            let suffix = after.get(..suffix_len).unwrap_or("");
            let joined = format!("{name}-{suffix}");
            if HYPHENATED.contains(&joined.as_str()) {
                self.skip_bytes(1 + suffix_len);
                name = joined;
            }
        }
        if let Some(after) = self.rest().strip_prefix("^-1") {
            let joined = format!("{name}^-1");
            let ends = !after.chars().next().is_some_and(is_name_char);
            if ends && Allen::from_name(&joined).is_some() {
                self.skip_bytes(3);
                name = joined;
            }
        }
        name
    }

    /// `-?[0-9]+` as an i64.
    fn integer(&mut self, span: Span) -> Result<TokenKind, LangError> {
        let start = self.pos;
        if self.peek() == Some('-') {
            self.bump();
            if !self.peek().is_some_and(|c| c.is_ascii_digit()) {
                return Err(self.error(
                    self.since(span),
                    format!(
                        "expected a digit after `-` (negative integers are written `-5`), found {}",
                        describe_char(self.peek())
                    ),
                ));
            }
        }
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.bump();
        }
        let text = self.text.get(start..self.pos).unwrap_or("");
        text.parse::<i64>().map(TokenKind::Int).map_err(|_| {
            self.error(
                self.since(span),
                format!(
                    "integer `{text}` is too large: expected an integer between {} and {}",
                    i64::MIN,
                    i64::MAX
                ),
            )
        })
    }
}

/// `` `c` `` for a character, with control characters escaped, or "end of input".
fn describe_char(c: Option<char>) -> String {
    match c {
        Some(c) if c.is_whitespace() => format!("whitespace `{}`", c.escape_debug()),
        Some(c) => format!("`{}`", c.escape_debug()),
        None => "end of input".to_string(),
    }
}

/// The message for a character that starts no token.
fn unexpected_char(c: char) -> String {
    if c.is_uppercase() {
        format!(
            "found `{c}`, expected a lower-case name: names are `[a-z_][a-z0-9_]*` (no capitals)"
        )
    } else if c == '^' {
        "found `^`, expected a name, an integer or punctuation: `^-1` may only follow a relation \
         name such as `b` or `m` (`b^-1`)"
            .to_string()
    } else {
        format!(
            "found {}, expected a name, a `?variable`, an integer, one of \
             `( ) [ ] {{ }} < > , : =` or a `#` comment",
            describe_char(Some(c))
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(text: &str) -> Vec<TokenKind> {
        tokenize(&[Source::new("t.spl", text)])
            .unwrap()
            .into_iter()
            .map(|t| t.kind)
            .collect()
    }

    fn name(s: &str) -> TokenKind {
        TokenKind::Name(s.to_string())
    }

    fn lex_err(text: &str) -> LangError {
        tokenize(&[Source::new("t.spl", text)]).unwrap_err()
    }

    #[test]
    fn names_variables_integers_and_punctuation() {
        use TokenKind::*;
        assert_eq!(
            kinds("resource located(?obj) = 1 # comment ( ] \n x -42 {}<>,:[]"),
            vec![
                name("resource"),
                name("located"),
                LParen,
                Var("obj".into()),
                RParen,
                Eq,
                Int(1),
                name("x"),
                Int(-42),
                LBrace,
                RBrace,
                Lt,
                Gt,
                Comma,
                Colon,
                LBracket,
                RBracket,
            ]
        );
    }

    #[test]
    fn relation_names_with_hyphen_and_inverse_are_one_token() {
        use TokenKind::*;
        assert_eq!(
            kinds("met-by overlapped-by started-by finished-by b^-1 m^-1 d[5,inf)[5,inf)"),
            vec![
                name("met-by"),
                name("overlapped-by"),
                name("started-by"),
                name("finished-by"),
                name("b^-1"),
                name("m^-1"),
                name("d"),
                LBracket,
                Int(5),
                Comma,
                name("inf"),
                RParen,
                LBracket,
                Int(5),
                Comma,
                name("inf"),
                RParen,
            ]
        );
        // `-` after a name that does not make a relation is an integer sign, not a join.
        assert_eq!(kinds("d-5"), vec![name("d"), Int(-5)]);
    }

    #[test]
    fn rectangle_forms_lex() {
        use TokenKind::*;
        assert_eq!(
            kinds("at [0,58] x [0,58]"),
            vec![
                name("at"),
                LBracket,
                Int(0),
                Comma,
                Int(58),
                RBracket,
                name("x"),
                LBracket,
                Int(0),
                Comma,
                Int(58),
                RBracket,
            ]
        );
        assert_eq!(kinds("x1[0,5]")[..2], [name("x1"), LBracket]);
    }

    #[test]
    fn spans_count_lines_and_characters_with_tabs_as_whitespace() {
        let toks = tokenize(&[Source::new("t.spl", "# é comment\n\tconcept  é")]);
        let err = toks.unwrap_err();
        assert_eq!((err.line, err.col), (2, 11));
        let toks = tokenize(&[Source::new("t.spl", "a\n\tbb  met-by c")]).unwrap();
        let spans: Vec<(u32, u32, u32)> = toks
            .iter()
            .map(|t| (t.span.line, t.span.col, t.span.len))
            .collect();
        assert_eq!(spans, vec![(1, 1, 1), (2, 2, 2), (2, 6, 6), (2, 13, 1)]);
        assert_eq!(toks[2].end().col, 12);
    }

    #[test]
    fn several_sources_are_one_stream_with_file_indices() {
        let toks = tokenize(&[
            Source::new("a.spl", "horizon 5"),
            Source::new("b.spl", ""),
            Source::new("c.spl", "\n  space 7"),
        ])
        .unwrap();
        let spans: Vec<(u32, u32, u32, u32)> = toks
            .iter()
            .map(|t| (t.span.file, t.span.line, t.span.col, t.span.len))
            .collect();
        assert_eq!(
            spans,
            vec![(0, 1, 1, 7), (0, 1, 9, 1), (2, 2, 3, 5), (2, 2, 9, 1)]
        );
    }

    #[test]
    fn the_stream_reads_lazily_and_ends_after_an_error() {
        let sources = [
            Source::new("a.spl", "horizon 5"),
            Source::new("b.spl", "space @ 7"),
        ];
        let mut tokens = Tokens::new(&sources);
        let first: Vec<TokenKind> = tokens.by_ref().take(3).map(|t| t.unwrap().kind).collect();
        assert_eq!(
            first,
            vec![name("horizon"), TokenKind::Int(5), name("space")]
        );
        let e = tokens.next().unwrap().unwrap_err();
        assert_eq!((e.file.as_str(), e.line, e.col), ("b.spl", 1, 7));
        assert!(tokens.next().is_none(), "nothing after the error");
    }

    #[test]
    fn unknown_characters_are_errors_at_their_position() {
        let e = lex_err("concept Fork");
        assert_eq!((e.line, e.col, e.len), (1, 9, 1));
        assert!(e.message.contains("found `F`"), "{}", e.message);
        assert!(e.message.contains("lower-case"), "{}", e.message);
        let e = lex_err("object a : b\n  @x");
        assert_eq!((e.file.as_str(), e.line, e.col), ("t.spl", 2, 3));
        assert!(e.message.contains("found `@`"), "{}", e.message);
        assert!(e.message.contains("expected a name"), "{}", e.message);
        let e = lex_err("foo^-1");
        assert_eq!((e.line, e.col), (1, 4));
        let e = lex_err("? x");
        assert_eq!((e.line, e.col), (1, 2));
        assert!(e.message.contains("after `?`"), "{}", e.message);
        let e = lex_err("[- 5]");
        assert_eq!((e.line, e.col), (1, 2));
        assert!(e.message.contains("after `-`"), "{}", e.message);
    }

    #[test]
    fn integer_overflow_is_an_error_at_the_integer() {
        let e = lex_err("horizon\n   99999999999999999999");
        assert_eq!((e.line, e.col, e.len), (2, 4, 20), "the whole integer");
        assert!(e.message.contains("too large"), "{}", e.message);
        assert_eq!(
            kinds("-9223372036854775808"),
            vec![TokenKind::Int(i64::MIN)]
        );
    }
}
