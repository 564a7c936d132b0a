//! The grammar of a `.spl` program (see `language.md`): a recursive-descent reader from the
//! tokens of [`super::lexer`] to the syntax tree of [`super::ast`].
//!
//! The parser checks syntax only, plus the few facts that belong to a single token or bound:
//! `inf` only as an upper bound, `l <= u`, integers within ±2^29 in bounds, `horizon` and
//! `space` within `1..=2^29`, resource capacities and amounts within `0..=2^29`. Names,
//! arities, bound counts and convexity are left to the resolver.

use super::ast::{
    Atom, Bound, ConceptFlag, Decl, FluentDecl, HoldsDecl, Ident, IntervalBounds, LabeledAtom,
    Operator, OperatorItem, RectBounds, RelationExpr, ResourceUse, Span, Term, UnaryKind,
};
use super::error::LangError;
use super::lexer::{Token, TokenKind, Tokens};
use super::source::{file_start, Source};
use super::suggest::did_you_mean;
use crate::allen::{Allen, Range, INF};

/// The largest magnitude of an integer in a bound, of `horizon` and `space`, and of a resource's
/// capacity and amounts: 2^29.
pub const MAX_MAGNITUDE: i64 = 1 << 29;

/// The keywords that begin a top-level declaration.
const DECL_KEYWORDS: [&str; 11] = [
    "horizon",
    "space",
    "resource",
    "concept",
    "object",
    "size",
    "spatial",
    "operator",
    "fluent",
    "goal",
    "constraint",
];

const EXPECTED_DECL: &str = "a declaration (`horizon`, `space`, `resource`, `concept`, `object`, \
     `size`, `spatial`, `operator`, `fluent`, `goal` or `constraint`)";

const RELATION_NAMES: &str = "before (b), after (bi), meets (m), met-by (mi), overlaps (o), \
     overlapped-by (oi), during (d), contains (di), starts (s), started-by (si), finishes (f), \
     finished-by (fi), equals (eq)";

/// Reads the sources in order, as if they were one file, into their declarations.
///
/// An input without any declaration (empty, or only comments) is an error at the start of the
/// first file. Every error names the file, line and column of the offending token (just past
/// the last token at the end of the input), what was expected and what was found. Tokens are
/// read as the parser needs them, so the first fault in reading order is the one reported.
pub fn parse(sources: &[Source]) -> Result<Vec<Decl>, LangError> {
    let mut parser = Parser {
        sources,
        tokens: Tokens::new(sources),
        current: None,
        lex_error: None,
        end: file_start(0),
    };
    parser.advance();
    if parser.current.is_none() {
        return Err(parser.lex_error.take().unwrap_or_else(|| {
            LangError::at(
                sources,
                file_start(0),
                "the input is empty: expected a declaration such as `horizon`, `concept`, \
                 `object`, `fluent` or `goal`",
            )
        }));
    }
    let mut decls = Vec::new();
    while parser.peek().is_some() {
        match parser.decl() {
            Ok(decl) => decls.push(decl),
            // A fault of the lexer is what made the parser stop, wherever it stopped.
            Err(e) => return Err(parser.lex_error.take().unwrap_or(e)),
        }
    }
    match parser.lex_error.take() {
        Some(e) => Err(e),
        None => Ok(decls),
    }
}

/// The unary constraint keyword a name stands for.
fn unary_kind(name: &str) -> Option<UnaryKind> {
    match name {
        "duration" => Some(UnaryKind::Duration),
        "release" => Some(UnaryKind::Release),
        "deadline" => Some(UnaryKind::Deadline),
        _ => None,
    }
}

/// The concept flag a name stands for.
fn concept_flag(name: &str) -> Option<ConceptFlag> {
    match name {
        "support" => Some(ConceptFlag::Support),
        "unbounded" => Some(ConceptFlag::Unbounded),
        "fixed" => Some(ConceptFlag::Fixed),
        "movable" => Some(ConceptFlag::Movable),
        "group" => Some(ConceptFlag::Group),
        _ => None,
    }
}

/// Whether a name is a plain identifier (not a relation name with `-` or `^-1`).
fn is_plain(name: &str) -> bool {
    !name.contains(['-', '^'])
}

/// `[5,3]`, `[5,inf)` for messages.
fn show_bound(lo: i64, hi: i64) -> String {
    if hi == INF {
        format!("[{lo},inf)")
    } else {
        format!("[{lo},{hi}]")
    }
}

/// The stream of tokens and the one being looked at.
struct Parser<'a> {
    sources: &'a [Source],
    tokens: Tokens<'a>,
    /// The current token; `None` at the end of the input or after a fault of the lexer.
    current: Option<Token>,
    /// The lexer's fault, which ends the stream: it is the error to report.
    lex_error: Option<LangError>,
    /// Just past the last token read: where "end of input" is reported.
    end: Span,
}

impl Parser<'_> {
    // ----------------------------------------------------------------- cursor

    /// Reads the next token into `current`.
    fn advance(&mut self) {
        self.current = match self.tokens.next() {
            Some(Ok(token)) => {
                self.end = token.end();
                Some(token)
            }
            Some(Err(e)) => {
                self.lex_error = Some(e);
                None
            }
            None => None,
        };
    }

    fn peek(&self) -> Option<&TokenKind> {
        self.current.as_ref().map(|t| &t.kind)
    }

    fn peek_name(&self) -> Option<&str> {
        match self.peek() {
            Some(TokenKind::Name(n)) => Some(n),
            _ => None,
        }
    }

    fn peek_is(&self, kind: &TokenKind) -> bool {
        self.peek() == Some(kind)
    }

    /// The span of the current token, or just past the last one at the end.
    fn here(&self) -> Span {
        self.current.as_ref().map_or(self.end, |t| t.span)
    }

    /// Moves past the current token and returns its span.
    fn bump(&mut self) -> Span {
        let span = self.here();
        if self.current.is_some() {
            self.advance();
        }
        span
    }

    /// The current token described for a message.
    fn found(&self) -> String {
        match self.peek() {
            None => "end of input".to_string(),
            Some(TokenKind::Name(n)) if !is_plain(n) => format!("relation name `{n}`"),
            Some(kind) => kind.to_string(),
        }
    }

    fn error_at(&self, span: Span, message: impl Into<String>) -> LangError {
        LangError::at(self.sources, span, message)
    }

    /// "expected {expected}, found {the current token}" at the current token.
    fn fail(&self, expected: &str) -> LangError {
        self.error_at(
            self.here(),
            format!("expected {expected}, found {}", self.found()),
        )
    }

    /// Consumes the punctuation `kind` or fails with "expected `c` {context}".
    fn expect_punct(&mut self, kind: TokenKind, context: &str) -> Result<Span, LangError> {
        if self.peek_is(&kind) {
            return Ok(self.bump());
        }
        let c = kind.punct().map_or(String::new(), |c| c.to_string());
        Err(self.fail(&format!("`{c}` {context}")))
    }

    /// Consumes the keyword `kw` if it is next.
    fn eat_keyword(&mut self, kw: &str) -> Option<Span> {
        (self.peek_name() == Some(kw)).then(|| self.bump())
    }

    /// Consumes a plain name; `what` says what it should be ("a label after `goal`").
    fn ident(&mut self, what: &str) -> Result<Ident, LangError> {
        match self.peek() {
            Some(TokenKind::Name(n)) if is_plain(n) => {
                let name = n.clone();
                let span = self.bump();
                Ok(Ident { name, span })
            }
            _ => Err(self.fail(what)),
        }
    }

    /// Consumes an integer; `what` says what it should be.
    fn int(&mut self, what: &str) -> Result<(i64, Span), LangError> {
        match self.peek() {
            Some(&TokenKind::Int(v)) => Ok((v, self.bump())),
            _ => Err(self.fail(what)),
        }
    }

    /// Consumes a resource capacity or amount (`what` it should be), within `0..=2^29`;
    /// `noun` and `whose` name it in the message ("capacity", "of the resource `arm`").
    fn quantity(&mut self, what: &str, noun: &str, whose: &str) -> Result<i64, LangError> {
        let (v, span) = self.int(what)?;
        if !(0..=MAX_MAGNITUDE).contains(&v) {
            return Err(self.error_at(
                span,
                format!(
                    "bad {noun} {v} {whose}: expected an integer between 0 and {MAX_MAGNITUDE} (2^29, \
                     the bound of every number in the language)"
                ),
            ));
        }
        Ok(v)
    }

    /// After a declaration that may be followed by optional parts (introduced by `keywords`):
    /// the next token must begin a declaration (or the input ends), otherwise "expected
    /// {options} or a declaration", with the closest keyword to a misspelt one as a hint.
    fn end_of_decl(&self, options: &str, keywords: &[&str]) -> Result<(), LangError> {
        match self.peek_name() {
            None if self.peek().is_none() => Ok(()),
            Some(n) if DECL_KEYWORDS.contains(&n) => Ok(()),
            name => {
                let all = keywords.iter().chain(&DECL_KEYWORDS).copied();
                let hint = name.and_then(|n| did_you_mean(n, all, str::to_string));
                Err(self
                    .fail(&format!("{options} or a new declaration"))
                    .with_hint(hint))
            }
        }
    }

    // ----------------------------------------------------------------- declarations

    fn decl(&mut self) -> Result<Decl, LangError> {
        let keyword = match self.peek_name() {
            Some(n) if DECL_KEYWORDS.contains(&n) => n.to_string(),
            Some("end") => {
                return Err(self.fail(&format!(
                    "{EXPECTED_DECL} (`end` only closes an `operator`)"
                )))
            }
            Some(n) => {
                let hint = did_you_mean(n, DECL_KEYWORDS, str::to_string);
                return Err(self.fail(EXPECTED_DECL).with_hint(hint));
            }
            None => return Err(self.fail(EXPECTED_DECL)),
        };
        let span = self.bump();
        match keyword.as_str() {
            "horizon" => Ok(Decl::Horizon(self.extent("horizon")?, span)),
            "space" => Ok(Decl::Space(self.extent("space")?, span)),
            "resource" => self.resource(),
            "concept" => self.concept(),
            "object" => self.object(),
            "size" => self.size(),
            "spatial" => self.spatial(),
            "operator" => Ok(Decl::Operator(self.operator(span)?)),
            "fluent" => Ok(Decl::Fluent(Box::new(self.fluent("fluent", span)?))),
            "goal" => Ok(Decl::Goal(Box::new(self.fluent("goal", span)?))),
            _ => self.constraint(),
        }
    }

    /// The integer after `horizon` or `space`, in `1..=2^29`.
    fn extent(&mut self, keyword: &str) -> Result<i64, LangError> {
        let (v, span) = self.int(&format!("an integer after `{keyword}`"))?;
        if !(1..=MAX_MAGNITUDE).contains(&v) {
            return Err(self.error_at(
                span,
                format!(
                    "bad `{keyword}` {v}: expected an integer between 1 and {MAX_MAGNITUDE} (2^29)"
                ),
            ));
        }
        Ok(v)
    }

    /// `resource name = cap` or `resource name(?v, ...) = cap`, after the keyword.
    fn resource(&mut self) -> Result<Decl, LangError> {
        let name = self.ident("a resource name after `resource`")?;
        let mut params = Vec::new();
        if self.peek_is(&TokenKind::LParen) {
            self.bump();
            if !self.peek_is(&TokenKind::RParen) {
                loop {
                    match self.peek() {
                        Some(TokenKind::Var(v)) => {
                            let name = v.clone();
                            let span = self.bump();
                            params.push(Ident { name, span });
                        }
                        _ => {
                            return Err(self.fail(&format!(
                                "a parameter variable such as `?obj` in `resource {}(...)`",
                                name.name
                            )))
                        }
                    }
                    if self.peek_is(&TokenKind::Comma) {
                        self.bump();
                    } else {
                        break;
                    }
                }
            }
            self.expect_punct(TokenKind::RParen, "or `,` after a resource parameter")?;
        }
        self.expect_punct(TokenKind::Eq, "and a capacity after the resource name")?;
        let capacity = self.quantity(
            "the capacity (an integer) after `=`",
            "capacity",
            &format!("of the resource `{}`", name.name),
        )?;
        Ok(Decl::Resource {
            name,
            params,
            capacity,
        })
    }

    /// `concept name flags...`, after the keyword.
    fn concept(&mut self) -> Result<Decl, LangError> {
        let name = self.ident("a concept name after `concept`")?;
        let mut flags = Vec::new();
        while let Some(flag) = self.peek_name().and_then(concept_flag) {
            flags.push((flag, self.bump()));
        }
        self.end_of_decl(
            "a concept flag (`support`, `unbounded`, `fixed`, `movable` or `group`)",
            &["support", "unbounded", "fixed", "movable", "group"],
        )?;
        Ok(Decl::Concept { name, flags })
    }

    /// `object name : concept [at ...] [holds K G]...`, after the keyword.
    fn object(&mut self) -> Result<Decl, LangError> {
        let name = self.ident("an object name after `object`")?;
        self.expect_punct(TokenKind::Colon, "after the object name")?;
        let concept = self.ident("the object's concept after `:`")?;
        let at = match self.eat_keyword("at") {
            Some(span) => Some(Box::new(self.rect(span)?)),
            None => None,
        };
        let mut holds = Vec::new();
        while self.eat_keyword("holds").is_some() {
            let (count, count_span) = self.int("the number of instances `K` of `holds K GROUP`")?;
            let group = self.ident("a group concept after `holds K`")?;
            holds.push(HoldsDecl {
                count,
                count_span,
                group,
            });
        }
        if at.is_none() && holds.is_empty() {
            self.end_of_decl("`at` or `holds`", &["at", "holds"])?;
        } else {
            self.end_of_decl("`holds`", &["holds"])?;
        }
        Ok(Decl::Object {
            name,
            concept,
            at,
            holds,
        })
    }

    /// `size concept [lw,uw] x [lh,uh]`, after the keyword.
    fn size(&mut self) -> Result<Decl, LangError> {
        let concept = self.ident("a concept name after `size`")?;
        let width = self.bound("the width bound `[lw,uw]`")?;
        if self.eat_keyword("x").is_none() {
            return Err(self.fail("`x` between the width and the height of `size`"));
        }
        let height = self.bound("the height bound `[lh,uh]`")?;
        Ok(Decl::Size {
            concept,
            width,
            height,
        })
    }

    /// `spatial A <rx, ry> B`, after the keyword.
    fn spatial(&mut self) -> Result<Decl, LangError> {
        let a = self.ident("a concept name after `spatial`")?;
        self.expect_punct(
            TokenKind::Lt,
            "after the first concept of `spatial A <rx, ry> B`",
        )?;
        let rx = self.relation("the relation on x")?;
        self.expect_punct(
            TokenKind::Comma,
            "between the x and y relations of `<rx, ry>`",
        )?;
        let ry = self.relation("the relation on y")?;
        self.expect_punct(TokenKind::Gt, "after the y relation of `<rx, ry>`")?;
        let b = self.ident("the second concept of `spatial A <rx, ry> B`")?;
        Ok(Decl::Spatial { a, rx, ry, b })
    }

    /// `fluent label: atom [[..],[..]] at ... uses ...` (or `goal`), after the keyword.
    fn fluent(&mut self, keyword: &str, span: Span) -> Result<FluentDecl, LangError> {
        let label = self.ident(&format!("a label after `{keyword}`"))?;
        self.expect_punct(TokenKind::Colon, &format!("after the {keyword} label"))?;
        let atom = self.atom(&format!("the {keyword}'s predicate after `:`"))?;
        let interval = if self.peek_is(&TokenKind::LBracket) {
            self.bump();
            let start = self.bound("the start bound `[ls,us]` of `[[ls,us],[le,ue]]`")?;
            self.expect_punct(
                TokenKind::Comma,
                "between the start and end bounds of `[[ls,us],[le,ue]]`",
            )?;
            let end = self.bound("the end bound `[le,ue]` of `[[ls,us],[le,ue]]`")?;
            self.expect_punct(TokenKind::RBracket, "to close `[[ls,us],[le,ue]]`")?;
            Some(IntervalBounds { start, end })
        } else {
            None
        };
        let mut at = None;
        let mut uses = None;
        loop {
            let here = self.here();
            if let Some(at_span) = self.eat_keyword("at") {
                if at.is_some() {
                    return Err(self.error_at(
                        here,
                        format!("`at` is given twice for the {keyword} `{}`", label.name),
                    ));
                }
                at = Some(self.rect(at_span)?);
            } else if self.eat_keyword("uses").is_some() {
                if uses.is_some() {
                    return Err(self.error_at(
                        here,
                        format!("`uses` is given twice for the {keyword} `{}`", label.name),
                    ));
                }
                uses = Some(self.uses_list()?);
            } else {
                break;
            }
        }
        let options = if interval.is_none() && at.is_none() && uses.is_none() {
            "`[[ls,us],[le,ue]]`, `at`, `uses`"
        } else {
            "`at`, `uses`"
        };
        self.end_of_decl(options, &["at", "uses"])?;
        Ok(FluentDecl {
            label,
            atom,
            interval,
            at,
            uses: uses.unwrap_or_default(),
            span,
        })
    }

    /// `constraint A rel B` or `constraint duration A [l,u]` (release, deadline), after the
    /// keyword. A leading `duration`, `release` or `deadline` is always the unary form.
    fn constraint(&mut self) -> Result<Decl, LangError> {
        if let Some(kind) = self.peek_name().and_then(unary_kind) {
            let keyword = self.peek_name().unwrap_or("duration").to_string();
            self.bump();
            let label = self.ident(&format!("a label after `constraint {keyword}`"))?;
            let bound = self.bound(&format!("the {keyword} bound `[l,u]`"))?;
            return Ok(Decl::ConstraintUnary { kind, label, bound });
        }
        let a = self.ident("a label, `duration`, `release` or `deadline` after `constraint`")?;
        let rel = self.relation(&format!("a relation after `constraint {}`", a.name))?;
        let b = self.ident("a label after the relation")?;
        Ok(Decl::ConstraintRelation { a, rel, b })
    }

    // ----------------------------------------------------------------- operators

    /// `operator head items... end`, after the keyword at `span`.
    fn operator(&mut self, span: Span) -> Result<Operator, LangError> {
        let head = self.atom("the operator's head such as `place(?obj, ?loc)`")?;
        let close = format!(
            "`end` to close the operator `{}` (line {})",
            head.predicate.name, span.line
        );
        let mut items = Vec::new();
        // Labels declared so far by `requires`/`achieves`: a declaration keyword that is not
        // one of them begins a new declaration, so the operator lacks its `end`.
        let mut labels: Vec<String> = Vec::new();
        loop {
            let Some(name) = self.peek_name().map(str::to_string) else {
                let what = if self.peek().is_none() {
                    close.clone()
                } else {
                    format!(
                        "an operator line (`duration`, `release`, `deadline`, `uses`, \
                         `requires`, `achieves` or a relation `X rel Y`) or {close}"
                    )
                };
                return Err(self.fail(&what));
            };
            if name == "end" {
                self.bump();
                break;
            }
            if let Some(kind) = unary_kind(&name) {
                self.bump();
                let target = if self.peek_is(&TokenKind::LBracket) {
                    None
                } else {
                    Some(self.ident(&format!("a bound `[l,u]` or a label after `{name}`"))?)
                };
                let bound = self.bound(&format!("the {name} bound `[l,u]`"))?;
                items.push(OperatorItem::Unary {
                    kind,
                    target,
                    bound,
                });
                continue;
            }
            match name.as_str() {
                "uses" => {
                    self.bump();
                    items.push(OperatorItem::Uses(self.uses_list()?));
                }
                "requires" | "achieves" => {
                    self.bump();
                    let (role, kind) = if name == "requires" {
                        ("precondition", "requires")
                    } else {
                        ("effect", "achieves")
                    };
                    let label = self.ident(&format!("a label after `{kind}`"))?;
                    self.expect_punct(TokenKind::Colon, &format!("after the {role} label"))?;
                    let atom = self.atom(&format!("the {role}'s predicate after `:`"))?;
                    let uses = if self.eat_keyword("uses").is_some() {
                        self.uses_list()?
                    } else {
                        Vec::new()
                    };
                    labels.push(label.name.clone());
                    let fluent = LabeledAtom { label, atom, uses };
                    items.push(if name == "requires" {
                        OperatorItem::Requires(fluent)
                    } else {
                        OperatorItem::Achieves(fluent)
                    });
                }
                n if DECL_KEYWORDS.contains(&n) && !labels.iter().any(|l| l == n) => {
                    return Err(self.fail(&close));
                }
                _ => {
                    let a = self.ident(&format!(
                        "an operator line (`duration`, `uses`, `requires`, `achieves`, a \
                         relation `X rel Y`) or {close}"
                    ))?;
                    let rel = self.relation(&format!("a relation after `{}`", a.name))?;
                    let b = self.ident("`this` or a label after the relation")?;
                    items.push(OperatorItem::Relation { a, rel, b });
                }
            }
        }
        Ok(Operator { head, items, span })
    }

    // ----------------------------------------------------------------- parts

    /// A relation name; `what` is what was expected.
    fn relation_name(&mut self, what: &str) -> Result<(Allen, Span), LangError> {
        if let Some(name) = self.peek_name() {
            if let Some(rel) = Allen::from_name(name) {
                return Ok((rel, self.bump()));
            }
            let message = format!(
                "unknown relation `{name}`: expected {what}, one of {RELATION_NAMES} \
                 (or `b^-1` etc.)"
            );
            let hint = did_you_mean(name, Allen::ALL.map(Allen::name), str::to_string);
            return Err(self.error_at(self.here(), message).with_hint(hint));
        }
        Err(self.fail(&format!(
            "{what} (a relation such as `before[1,10]`, `met-by` or `{{starts, overlaps}}`)"
        )))
    }

    /// `rel[l,u]...` or `{r1, r2, ...}`.
    fn relation(&mut self, what: &str) -> Result<RelationExpr, LangError> {
        if self.peek_is(&TokenKind::LBrace) {
            let span = self.bump();
            let mut members = Vec::new();
            loop {
                members.push(self.relation_name("a relation name in the set `{...}`")?);
                match self.peek() {
                    Some(TokenKind::Comma) => {
                        self.bump();
                    }
                    Some(TokenKind::RBrace) => {
                        let close = self.bump();
                        return Ok(RelationExpr::Set {
                            members,
                            span: span.to(close),
                        });
                    }
                    Some(TokenKind::LBracket) => {
                        return Err(self.fail(
                            "`,` or `}` after a member of the set (the members of a set \
                             `{r1, r2}` carry no bounds)",
                        ))
                    }
                    _ => return Err(self.fail("`,` or `}` after a member of the set")),
                }
            }
        }
        let (rel, span) = self.relation_name(what)?;
        let mut bounds = Vec::new();
        while self.peek_is(&TokenKind::LBracket) {
            bounds.push(self.bound(&format!("a bound `[l,u]` of `{}`", rel.name()))?);
        }
        Ok(RelationExpr::Atomic { rel, bounds, span })
    }

    /// An integer of a bound, within ±2^29.
    fn bound_int(&mut self, v: i64) -> Result<i64, LangError> {
        let span = self.bump();
        if v.unsigned_abs() > MAX_MAGNITUDE.unsigned_abs() {
            return Err(self.error_at(
                span,
                format!(
                    "integer {v} is out of range: expected a bound within \
                     -{MAX_MAGNITUDE}..{MAX_MAGNITUDE} (2^29)"
                ),
            ));
        }
        Ok(v)
    }

    /// `[l,u]` or `[l,inf)`; `what` names it in messages ("the width bound").
    fn bound(&mut self, what: &str) -> Result<Bound, LangError> {
        let span = self.expect_punct(TokenKind::LBracket, &format!("to begin {what}"))?;
        let lo = match self.peek() {
            Some(&TokenKind::Int(v)) => self.bound_int(v)?,
            Some(TokenKind::Name(n)) if n == "inf" => {
                return Err(self.error_at(
                    self.here(),
                    format!(
                        "`inf` is allowed only as an upper bound: expected an integer lower \
                         bound in {what}, found `inf`"
                    ),
                ))
            }
            _ => return Err(self.fail(&format!("an integer lower bound after `[` in {what}"))),
        };
        self.expect_punct(TokenKind::Comma, "after the lower bound")?;
        let hi = match self.peek() {
            Some(&TokenKind::Int(v)) => self.bound_int(v)?,
            Some(TokenKind::Name(n)) if n == "inf" => {
                self.bump();
                INF
            }
            _ => return Err(self.fail("an integer or `inf` as the upper bound")),
        };
        let close = match self.peek() {
            Some(TokenKind::RBracket) => self.bump(),
            Some(TokenKind::RParen) if hi == INF => self.bump(),
            Some(TokenKind::RParen) => {
                return Err(self.fail(&format!(
                    "`]` to close the bound `[{lo},{hi}]` (only `[l,inf)` ends with `)`)"
                )))
            }
            _ if hi == INF => return Err(self.fail("`)` to close the bound `[l,inf)`")),
            _ => return Err(self.fail("`]` to close the bound `[l,u]`")),
        };
        let span = span.to(close);
        if lo > hi {
            return Err(self.error_at(
                span,
                format!(
                    "bad bound {}: the lower bound exceeds the upper",
                    show_bound(lo, hi)
                ),
            ));
        }
        Ok(Bound {
            range: Range::new(lo, hi),
            span,
        })
    }

    /// After `at` (at `span`): `[x1,x2] x [y1,y2]` (exact) or parts `x1[l,u] x2[l,u] y1[l,u]
    /// y2[l,u]`, each optional but at least one, in any order.
    fn rect(&mut self, span: Span) -> Result<RectBounds, LangError> {
        let mut rect = RectBounds {
            span,
            ..RectBounds::default()
        };
        if self.peek_is(&TokenKind::LBracket) {
            let x = self.exact_extent("the x extent `[x1,x2]`")?;
            if self.eat_keyword("x").is_none() {
                return Err(self.fail("`x` between the x and y extents of `at [x1,x2] x [y1,y2]`"));
            }
            let y = self.exact_extent("the y extent `[y1,y2]`")?;
            let corner = |v: i64, b: &Bound| Bound {
                range: Range::exact(v),
                span: b.span,
            };
            rect.x1 = Some(corner(x.range.lo, &x));
            rect.x2 = Some(corner(x.range.hi, &x));
            rect.y1 = Some(corner(y.range.lo, &y));
            rect.y2 = Some(corner(y.range.hi, &y));
            return Ok(rect);
        }
        let mut any = false;
        while let Some(part) = self.peek_name().map(str::to_string) {
            let slot = match part.as_str() {
                "x1" => &mut rect.x1,
                "x2" => &mut rect.x2,
                "y1" => &mut rect.y1,
                "y2" => &mut rect.y2,
                _ => break,
            };
            let here = self.here();
            if slot.is_some() {
                return Err(self.error_at(here, format!("`{part}` is given twice after `at`")));
            }
            self.bump();
            *slot = Some(self.bound(&format!("the bound `[l,u]` of `{part}`"))?);
            any = true;
        }
        if !any {
            return Err(self.fail(
                "`[x1,x2] x [y1,y2]` or bounded corners `x1[l,u] x2[l,u] y1[l,u] y2[l,u]` \
                 after `at`",
            ));
        }
        Ok(rect)
    }

    /// One extent of the exact rectangle form: a bound without `inf`.
    fn exact_extent(&mut self, what: &str) -> Result<Bound, LangError> {
        let b = self.bound(what)?;
        if b.range.hi == INF {
            return Err(self.error_at(
                b.span,
                format!(
                    "bad extent {}: `at [x1,x2] x [y1,y2]` fixes the corners exactly, so \
                     `inf` is not allowed (write `at x2[l,inf)` etc. for an open corner)",
                    show_bound(b.range.lo, b.range.hi)
                ),
            ));
        }
        Ok(b)
    }

    /// `predicate(args)`; `what` names the predicate for the first message.
    fn atom(&mut self, what: &str) -> Result<Atom, LangError> {
        let predicate = self.ident(what)?;
        self.expect_punct(
            TokenKind::LParen,
            &format!(
                "after the predicate `{}` (a predicate without arguments is written `{}()`)",
                predicate.name, predicate.name
            ),
        )?;
        let args = self.terms(&predicate.name)?;
        Ok(Atom { predicate, args })
    }

    /// The arguments after `(` up to and including `)`; `of` names what they belong to.
    fn terms(&mut self, of: &str) -> Result<Vec<Term>, LangError> {
        let mut args = Vec::new();
        if self.peek_is(&TokenKind::RParen) {
            self.bump();
            return Ok(args);
        }
        loop {
            let term = match self.peek() {
                Some(TokenKind::Name(n)) if is_plain(n) => {
                    let name = n.clone();
                    Term::Const(Ident {
                        name,
                        span: self.bump(),
                    })
                }
                Some(TokenKind::Var(v)) => {
                    let name = v.clone();
                    Term::Var(Ident {
                        name,
                        span: self.bump(),
                    })
                }
                _ => {
                    return Err(
                        self.fail(&format!("an argument of `{of}` (a name or a `?variable`)"))
                    )
                }
            };
            args.push(term);
            match self.peek() {
                Some(TokenKind::Comma) => {
                    self.bump();
                }
                Some(TokenKind::RParen) => {
                    self.bump();
                    return Ok(args);
                }
                _ => return Err(self.fail(&format!("`,` or `)` in the arguments of `{of}`"))),
            }
        }
    }

    /// After `uses`: `R n, R2(args) m, ...`.
    fn uses_list(&mut self) -> Result<Vec<ResourceUse>, LangError> {
        let mut uses = Vec::new();
        let mut after = "`uses`";
        loop {
            let resource = self.ident(&format!("a resource name after {after}"))?;
            let args = if self.peek_is(&TokenKind::LParen) {
                self.bump();
                self.terms(&resource.name)?
            } else {
                Vec::new()
            };
            let amount = self.quantity(
                &format!("the amount (an integer) of `{}` used", resource.name),
                "amount",
                &format!("of `{}` used", resource.name),
            )?;
            uses.push(ResourceUse {
                resource,
                args,
                amount,
            });
            if self.peek_is(&TokenKind::Comma) {
                self.bump();
                after = "`,` in a `uses` list";
            } else {
                return Ok(uses);
            }
        }
    }
}

#[cfg(test)]
mod tests;
