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
use crate::temporal::allen::{Allen, Range, INF};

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
mod tests {
    use super::*;
    use proptest::prelude::*;

    const G5: &str = include_str!("../../../examples/domains/g5.spl");
    const PR2: &str = include_str!("../../../examples/domains/pr2.spl");
    const LAYOUT_LEFT: &str = include_str!("../../../examples/domains/layout-left.spl");
    const LAYOUT_RIGHT: &str = include_str!("../../../examples/domains/layout-right.spl");
    const EXP1: &str = include_str!("../../../examples/domains/exp1.spl");
    const EXP2: &str = include_str!("../../../examples/domains/exp2.spl");
    const EXP3: &str = include_str!("../../../examples/domains/exp3.spl");
    const EXP4: &str = include_str!("../../../examples/domains/exp4.spl");
    const EXP5: &str = include_str!("../../../examples/domains/exp5.spl");

    const ALL: [(&str, &str); 9] = [
        ("g5.spl", G5),
        ("pr2.spl", PR2),
        ("layout-left.spl", LAYOUT_LEFT),
        ("layout-right.spl", LAYOUT_RIGHT),
        ("exp1.spl", EXP1),
        ("exp2.spl", EXP2),
        ("exp3.spl", EXP3),
        ("exp4.spl", EXP4),
        ("exp5.spl", EXP5),
    ];

    fn parse_one(text: &str) -> Result<Vec<Decl>, LangError> {
        parse(&[Source::new("t.spl", text)])
    }

    fn parse_err(text: &str) -> LangError {
        parse_one(text).unwrap_err()
    }

    fn assert_err(text: &str, line: u32, col: u32, phrase: &str) {
        let e = parse_err(text);
        assert_eq!(
            (e.line, e.col),
            (line, col),
            "wrong position for {text:?}: {e}"
        );
        assert!(e.message.contains(phrase), "{phrase:?} not in: {e}");
    }

    fn operators(decls: &[Decl]) -> Vec<&Operator> {
        decls
            .iter()
            .filter_map(|d| match d {
                Decl::Operator(op) => Some(op),
                _ => None,
            })
            .collect()
    }

    fn fluent<'a>(decls: &'a [Decl], label: &str) -> &'a FluentDecl {
        decls
            .iter()
            .find_map(|d| match d {
                Decl::Fluent(f) | Decl::Goal(f) if f.label.name == label => Some(&**f),
                _ => None,
            })
            .unwrap()
    }

    fn exact(b: &Option<Bound>) -> i64 {
        let r = b.unwrap().range;
        assert_eq!(r.lo, r.hi);
        r.lo
    }

    fn const_names(args: &[Term]) -> Vec<&str> {
        args.iter()
            .map(|t| match t {
                Term::Const(i) | Term::Var(i) => i.name.as_str(),
            })
            .collect()
    }

    #[test]
    fn every_shared_domain_file_parses_alone_and_in_runs() {
        for (name, text) in ALL {
            let decls = parse(&[Source::new(name, text)]);
            assert!(decls.is_ok(), "{name}: {:?}", decls.err());
        }
        let runs: [&[&str]; 5] = [
            &[G5, LAYOUT_RIGHT, EXP1],
            &[G5, LAYOUT_RIGHT, EXP2],
            &[G5, LAYOUT_LEFT, EXP3],
            &[PR2, EXP4],
            &[PR2, EXP5],
        ];
        for run in runs {
            let sources: Vec<Source> = run
                .iter()
                .enumerate()
                .map(|(i, t)| Source::new(format!("f{i}.spl"), *t))
                .collect();
            assert!(parse(&sources).is_ok());
        }
    }

    #[test]
    fn g5_declarations() {
        let decls = parse_one(G5).unwrap();
        assert!(matches!(decls[0], Decl::Horizon(100000, _)));
        assert!(matches!(decls[1], Decl::Space(1000, _)));
        match &decls[2] {
            Decl::Resource {
                name,
                params,
                capacity,
            } => {
                assert_eq!((name.name.as_str(), params.len(), *capacity), ("arm", 0, 1));
            }
            d => panic!("{d:?}"),
        }
        match &decls[3] {
            Decl::Resource { name, params, .. } => {
                assert_eq!(name.name, "located");
                assert_eq!(params[0].name, "obj");
            }
            d => panic!("{d:?}"),
        }
        match &decls[5] {
            Decl::Concept { name, flags } => {
                assert_eq!(name.name, "tray");
                let flags: Vec<ConceptFlag> = flags.iter().map(|f| f.0).collect();
                assert_eq!(flags, vec![ConceptFlag::Support, ConceptFlag::Unbounded]);
            }
            d => panic!("{d:?}"),
        }
        let size = decls
            .iter()
            .find_map(|d| match d {
                Decl::Size {
                    concept,
                    width,
                    height,
                } if concept.name == "fork" => Some((width.range, height.range)),
                _ => None,
            })
            .unwrap();
        assert_eq!(size, (Range::new(4, 5), Range::new(15, 18)));
        let spatial = decls
            .iter()
            .find_map(|d| match d {
                Decl::Spatial { a, rx, ry, b } if a.name == "fork" => Some((rx, ry, b)),
                _ => None,
            })
            .unwrap();
        match spatial {
            (
                RelationExpr::Atomic {
                    rel: Allen::During,
                    bounds: bx,
                    ..
                },
                RelationExpr::Atomic {
                    rel: Allen::During,
                    bounds: by,
                    ..
                },
                b,
            ) => {
                let bx: Vec<Range> = bx.iter().map(|b| b.range).collect();
                let by: Vec<Range> = by.iter().map(|b| b.range).collect();
                assert_eq!(bx, vec![Range::at_least(5), Range::at_least(5)]);
                assert_eq!(by, vec![Range::new(5, 20), Range::at_least(5)]);
                assert_eq!(b.name, "table");
            }
            s => panic!("{s:?}"),
        }
        let table = decls
            .iter()
            .find_map(|d| match d {
                Decl::Object {
                    name, concept, at, ..
                } if name.name == "table1" => Some((concept, at)),
                _ => None,
            })
            .unwrap();
        assert_eq!(table.0.name, "table");
        let at = table.1.as_deref().unwrap();
        assert_eq!(
            [exact(&at.x1), exact(&at.x2), exact(&at.y1), exact(&at.y2)],
            [0, 58, 0, 58]
        );
    }

    #[test]
    fn g5_operators() {
        let decls = parse_one(G5).unwrap();
        let ops = operators(&decls);
        assert_eq!(ops.len(), 2);
        let pick = ops[0];
        assert_eq!(pick.head.predicate.name, "pick");
        assert_eq!(const_names(&pick.head.args), vec!["obj", "loc"]);
        assert!(matches!(pick.head.args[0], Term::Var(_)));
        assert!(matches!(
            &pick.items[0],
            OperatorItem::Unary {
                kind: UnaryKind::Duration,
                target: None,
                bound
            } if bound.range == Range::at_least(5)
        ));
        assert!(matches!(&pick.items[1], OperatorItem::Uses(u) if u[0].resource.name == "arm"));
        match &pick.items[3] {
            OperatorItem::Achieves(f) => {
                assert_eq!(f.label.name, "h");
                assert_eq!(f.atom.predicate.name, "holding");
                assert_eq!(f.uses.len(), 2);
                assert_eq!(f.uses[1].resource.name, "located");
                assert_eq!(const_names(&f.uses[1].args), vec!["obj"]);
                assert_eq!(f.uses[1].amount, 1);
            }
            i => panic!("{i:?}"),
        }
        match &pick.items[5] {
            OperatorItem::Relation {
                a,
                rel: RelationExpr::Atomic { rel, bounds, .. },
                b,
            } => {
                assert_eq!(
                    (a.name.as_str(), *rel, b.name.as_str()),
                    ("h", Allen::MetBy, "this")
                );
                assert!(bounds.is_empty());
            }
            i => panic!("{i:?}"),
        }
        let place = ops[1];
        assert_eq!(place.head.predicate.name, "place");
        assert_eq!(place.items.len(), 6);
        assert!(matches!(&place.items[2], OperatorItem::Requires(f) if f.label.name == "h"));
        match &place.items[5] {
            OperatorItem::Relation {
                a,
                rel: RelationExpr::Set { members, span },
                b,
            } => {
                assert_eq!((a.name.as_str(), b.name.as_str()), ("this", "o"));
                let rels: Vec<Allen> = members.iter().map(|m| m.0).collect();
                assert_eq!(rels, vec![Allen::Starts, Allen::Overlaps]);
                assert_eq!((span.line, span.col), (41, 8));
                assert_eq!((members[1].1.line, members[1].1.col), (41, 17));
            }
            i => panic!("{i:?}"),
        }
    }

    #[test]
    fn pr2_has_four_operators() {
        let decls = parse_one(PR2).unwrap();
        let ops = operators(&decls);
        let names: Vec<&str> = ops.iter().map(|o| o.head.predicate.name.as_str()).collect();
        assert_eq!(names, vec!["move", "sense", "pick", "place"]);
        // `b` is a label there even though it is also the short name of `before`.
        assert!(matches!(
            &ops[0].items[5],
            OperatorItem::Relation { a, rel: RelationExpr::Atomic { rel: Allen::MetBy, .. }, b }
                if a.name == "b" && b.name == "this"
        ));
    }

    #[test]
    fn exp1_fluents() {
        let decls = parse_one(EXP1).unwrap();
        let fork = fluent(&decls, "fork");
        assert!(matches!(decls[3], Decl::Fluent(_)));
        assert_eq!(fork.atom.predicate.name, "on");
        assert_eq!(const_names(&fork.atom.args), vec!["fork1", "table1"]);
        assert!(matches!(fork.atom.args[0], Term::Const(_)));
        let iv = fork.interval.unwrap();
        assert_eq!(iv.start.range, Range::exact(0));
        assert_eq!(iv.end.range, Range::at_least(1));
        let at = fork.at.as_ref().unwrap();
        assert_eq!(
            [exact(&at.x1), exact(&at.x2), exact(&at.y1), exact(&at.y2)],
            [24, 28, 10, 26]
        );
        assert_eq!((at.span.line, at.span.col), (8, 50));
        assert_eq!(fork.uses.len(), 1);
        assert_eq!(fork.uses[0].resource.name, "located");
        assert_eq!(const_names(&fork.uses[0].args), vec!["fork1"]);
        assert_eq!(fork.uses[0].amount, 1);
        let held = fluent(&decls, "held");
        assert_eq!(held.uses.len(), 2);
        assert!(held.at.is_none());
        let cup = fluent(&decls, "cup");
        assert!(matches!(decls.last(), Some(Decl::Goal(_))));
        assert!(cup.interval.is_none() && cup.at.is_none() && cup.uses.is_empty());
        assert_eq!((cup.span.line, cup.span.col), (10, 1));
    }

    #[test]
    fn multi_file_spans_carry_the_file_index() {
        let sources = [
            Source::new("g5.spl", G5),
            Source::new("layout-right.spl", LAYOUT_RIGHT),
            Source::new("exp1.spl", EXP1),
        ];
        let decls = parse(&sources).unwrap();
        let spatial_files: Vec<u32> = decls
            .iter()
            .filter_map(|d| match d {
                Decl::Spatial { a, .. } => Some(a.span.file),
                _ => None,
            })
            .collect();
        assert_eq!(spatial_files, vec![0, 0, 0, 1, 1]);
        let fork = fluent(&decls, "fork");
        assert_eq!(
            fork.span,
            Span {
                file: 2,
                line: 8,
                col: 1,
                len: 6
            }
        );
        let e = parse(&[
            Source::new("a.spl", "horizon 10\n"),
            Source::new("b.spl", "concept x\n  object"),
        ])
        .unwrap_err();
        assert_eq!((e.file.as_str(), e.line, e.col), ("b.spl", 2, 9));
        assert!(e.message.contains("found end of input"), "{e}");
    }

    #[test]
    fn the_whole_grammar() {
        let text = "
            resource r(?a, ?b) = 3
            concept c fixed movable
            object o : c at x1[0,5] y2[3,inf)
            object p : c at [1,2] x [3,4]
            operator op(?x, k)
              release h [0,10]
              deadline [0,100]
              uses r(?x, k) 2, s 1
              requires h: p()
              achieves e: q(?x)
              this b^-1[3,4] h
              e overlaps[1,2][1,inf)[0,0] this
            end
            fluent f: p() uses s 1 at y1[1,1]
            goal g: q(a) [[0,5],[5,inf)]
            constraint f {b, m} g
            constraint deadline g [0,1000]
            constraint duration f [-3,7]
        ";
        let decls = parse_one(text).unwrap();
        assert_eq!(decls.len(), 10);
        match &decls[2] {
            Decl::Object { at: Some(at), .. } => {
                assert_eq!(at.x1.unwrap().range, Range::new(0, 5));
                assert!(at.x2.is_none() && at.y1.is_none());
                assert_eq!(at.y2.unwrap().range, Range::at_least(3));
            }
            d => panic!("{d:?}"),
        }
        let op = operators(&decls)[0];
        assert!(matches!(op.head.args[1], Term::Const(_)));
        assert!(matches!(
            &op.items[0],
            OperatorItem::Unary { kind: UnaryKind::Release, target: Some(t), .. } if t.name == "h"
        ));
        assert!(matches!(
            &op.items[1],
            OperatorItem::Unary {
                kind: UnaryKind::Deadline,
                target: None,
                ..
            }
        ));
        assert!(matches!(&op.items[3], OperatorItem::Requires(f) if f.atom.args.is_empty()));
        let rel_of = |item: &OperatorItem| match item {
            OperatorItem::Relation {
                rel: RelationExpr::Atomic { rel, bounds, .. },
                ..
            } => Some((*rel, bounds.iter().map(|b| b.range).collect::<Vec<_>>())),
            _ => None,
        };
        assert_eq!(
            rel_of(&op.items[5]),
            Some((Allen::After, vec![Range::new(3, 4)]))
        );
        assert_eq!(
            rel_of(&op.items[6]),
            Some((
                Allen::Overlaps,
                vec![Range::new(1, 2), Range::at_least(1), Range::exact(0)]
            ))
        );
        let f = fluent(&decls, "f");
        assert_eq!(f.uses[0].resource.name, "s");
        assert_eq!(f.at.as_ref().unwrap().y1.unwrap().range, Range::exact(1));
        let g = fluent(&decls, "g");
        assert_eq!(g.interval.unwrap().end.range, Range::at_least(5));
        assert!(matches!(
            &decls[7],
            Decl::ConstraintRelation { rel: RelationExpr::Set { members, .. }, .. }
                if members.len() == 2
        ));
        assert!(matches!(
            &decls[9],
            Decl::ConstraintUnary { kind: UnaryKind::Duration, bound, .. }
                if bound.range == Range::new(-3, 7)
        ));
        // Labels may be named like keywords outside their keyword position.
        let decls = parse_one("goal goal: on(cup1, table2)\nconstraint goal before goal").unwrap();
        assert_eq!(decls.len(), 2);
    }

    #[test]
    fn error_missing_colon() {
        assert_err(
            "horizon 10\nfluent o1 on(fork1, table1)",
            2,
            11,
            "expected `:` after the fluent label, found name `on`",
        );
        assert_err(
            "object fork1 fork",
            1,
            14,
            "expected `:` after the object name",
        );
        assert_err(
            "fluent o1(a)",
            1,
            10,
            "expected `:` after the fluent label, found `(`",
        );
    }

    #[test]
    fn error_unknown_character() {
        assert_err("concept cup\nconcept Fork", 2, 9, "found `F`");
        assert_err("size cup [1,2] @ [1,2]", 1, 16, "found `@`");
    }

    #[test]
    fn error_inf_as_lower_bound() {
        assert_err(
            "operator p()\n  duration [inf,5]\nend",
            2,
            13,
            "`inf` is allowed only as an upper bound",
        );
    }

    #[test]
    fn error_lower_exceeds_upper() {
        assert_err(
            "size cup [5,7] x\n [5,3]",
            2,
            2,
            "bad bound [5,3]: the lower bound exceeds the upper",
        );
    }

    #[test]
    fn error_integer_too_big() {
        assert_err(
            "spatial a <b[1,536870913], d> b",
            1,
            16,
            "integer 536870913 is out of range",
        );
        assert_err("spatial a <b[-536870913,0], d> b", 1, 14, "out of range");
        assert!(parse_one("spatial a <b[-536870912,536870912], d> b").is_ok());
        assert_err("horizon 536870913", 1, 9, "between 1 and 536870912");
        assert_err("space 0", 1, 7, "bad `space` 0");
        assert_err("horizon 99999999999999999999", 1, 9, "too large");
    }

    #[test]
    fn capacities_and_amounts_are_within_two_to_the_29() {
        assert_err(
            "resource r = 9223372036854775806",
            1,
            14,
            "bad capacity 9223372036854775806 of the resource `r`: expected an integer",
        );
        assert_err(
            "resource r = 536870913",
            1,
            14,
            "between 0 and 536870912 (2^29",
        );
        assert_err("resource r(?o) = -1", 1, 18, "bad capacity");
        assert_err(
            "fluent f: p() uses r 4611686018427387904",
            1,
            22,
            "bad amount 4611686018427387904 of `r` used",
        );
        assert_err("operator o()\n uses r -2\nend", 2, 9, "between 0 and");
        let e = parse_err("resource r = 536870913");
        assert_eq!(e.len, 9, "the whole integer is underlined");
        assert!(parse_one("resource r = 536870912\nfluent f: p() uses r 536870912, s 0").is_ok());
    }

    #[test]
    fn spans_cover_the_token_or_the_whole_bound_or_set() {
        let e = parse_err("object a : b at x1[0,1] x1[0,1]");
        assert_eq!((e.col, e.len), (25, 2), "the repeated `x1`");
        let e = parse_err("size cup [5,7] x [5,   3]");
        assert_eq!((e.col, e.len), (18, 8), "the whole bound `[5,   3]`");
        let e = parse_err("size cup [5,\n3] x [1,1]");
        assert_eq!(
            (e.line, e.col, e.len),
            (1, 10, 1),
            "a bound across lines: its `[`"
        );
        let decls = parse_one("constraint f {b, m} g").unwrap();
        match &decls[0] {
            Decl::ConstraintRelation {
                rel: RelationExpr::Set { span, .. },
                ..
            } => assert_eq!((span.col, span.len), (14, 6)),
            d => panic!("{d:?}"),
        }
        let e = parse_err("horizon 10\nconcept");
        assert_eq!(
            (e.line, e.col, e.len),
            (2, 8, 0),
            "the end of input is a point"
        );
    }

    #[test]
    fn misspelt_keywords_and_relations_get_a_suggestion() {
        let hint = |text: &str| parse_err(text).hint.map(|h| h.to_string());
        let dym = |s: &str| Some(format!("did you mean `{s}`?"));
        assert_eq!(hint("concept a suport"), dym("support"));
        assert_eq!(hint("concept a\nobjct b : a"), dym("object"));
        assert_eq!(hint("fluen f: p()"), dym("fluent"));
        assert_eq!(hint("fluent f: p() usse r 1"), dym("uses"));
        assert_eq!(hint("spatial a <durring, d> b"), dym("during"));
        assert_eq!(hint("constraint f met_by g"), dym("met-by"));
        assert_eq!(hint("spatial a <sideways, d> b"), None);
        assert_eq!(hint("widget a"), None);
        assert_eq!(
            hint("object a b"),
            None,
            "a missing `:` is not a misspelling"
        );
    }

    #[test]
    fn error_unterminated_operator() {
        assert_err(
            "operator pick(?o)\n  duration [5,inf)\n  this meets h\n",
            3,
            15,
            "expected `end` to close the operator `pick` (line 1), found end of input",
        );
        assert_err(
            "operator pick(?o)\n  this meets h\nobject a : b",
            3,
            1,
            "expected `end` to close the operator `pick`",
        );
        // `b` is also `before`: still a missing `end`, not a relation line.
        assert_err(
            "operator pick(?o)\n  this meets h\nobject b : c",
            3,
            1,
            "expected `end` to close the operator `pick`",
        );
        // A label named like a keyword, once declared, may begin a relation line.
        assert!(parse_one("operator p()\n achieves object: q()\n object meets this\nend").is_ok());
    }

    #[test]
    fn the_first_fault_in_reading_order_is_reported() {
        // A syntax error before a bad character: the tokens after it are never read.
        assert_err("object : c\nconcept Fork", 1, 8, "an object name");
        // A bad character where the parser stops, or before a later syntax error.
        assert_err("size cup [5,3] @", 1, 16, "found `@`");
        assert_err("concept @\nobject : c", 1, 9, "found `@`");
        assert_err("horizon 5\n# only\n@", 3, 1, "found `@`");
    }

    #[test]
    fn error_empty_input() {
        for sources in [
            vec![Source::new("e.spl", "")],
            vec![Source::new("e.spl", "# only a comment\n\n   # another\n")],
            vec![Source::new("e.spl", "\n"), Source::new("f.spl", "  ")],
        ] {
            let e = parse(&sources).unwrap_err();
            assert_eq!((e.file.as_str(), e.line, e.col), ("e.spl", 1, 1));
            assert!(e.message.contains("the input is empty"), "{e}");
        }
        assert_eq!(parse(&[]).unwrap_err().line, 1);
    }

    #[test]
    fn error_other_faults() {
        assert_err("widget a", 1, 1, "expected a declaration");
        assert_err("concept a suport", 1, 11, "expected a concept flag");
        assert_err(
            "spatial a <sideways, d> b",
            1,
            12,
            "unknown relation `sideways`",
        );
        assert_err("spatial a <{s[1,2], o}, d> b", 1, 14, "carry no bounds");
        assert_err("spatial a <{}, d> b", 1, 13, "a relation name in the set");
        assert_err(
            "size a [1,5) x [1,2]",
            1,
            12,
            "only `[l,inf)` ends with `)`",
        );
        assert_err(
            "object t : a at [0,inf) x [0,5]",
            1,
            17,
            "`inf` is not allowed",
        );
        assert_err("object t : a at uses", 1, 17, "after `at`");
        assert_err(
            "object t : a at x1[0,1] x1[0,1]",
            1,
            25,
            "`x1` is given twice",
        );
        assert_err(
            "fluent f: p() at [0,1] x [0,1] at [0,1] x [0,1]",
            1,
            32,
            "`at` is given twice",
        );
        assert_err("fluent f: p() use r 1", 1, 15, "`at`, `uses`");
        assert_err("fluent f: p uses r 1", 1, 13, "`p()`");
        assert_err("fluent f: p(A)", 1, 13, "found `A`");
        assert_err("fluent f: p(a b)", 1, 15, "`,` or `)`");
        assert_err(
            "goal g: p() uses r",
            1,
            19,
            "the amount (an integer) of `r`",
        );
        assert_err("resource r(x) = 1", 1, 12, "a parameter variable");
        assert_err("resource r 1", 1, 12, "expected `=`");
        assert_err("object met-by : c", 1, 8, "found relation name `met-by`");
        assert_err("end", 1, 1, "`end` only closes an `operator`");
        assert_err("operator p()\n  this\nend", 3, 1, "a relation after `this`");
        assert_err(
            "operator p()\n  requires h on()\nend",
            2,
            14,
            "after the precondition label",
        );
        assert_err("constraint a b", 1, 15, "a label after the relation");
    }

    /// Applies `edits` (kind, position, character) to the text, at character positions.
    fn mutate(text: &str, edits: &[(u8, usize, char)]) -> String {
        let mut chars: Vec<char> = text.chars().collect();
        for &(kind, pos, c) in edits {
            let n = chars.len();
            match kind % 3 {
                0 if n > 0 => {
                    chars.remove(pos % n);
                }
                1 => chars.insert(pos % (n + 1), c),
                _ if n > 0 => chars[pos % n] = c,
                _ => chars.push(c),
            }
        }
        chars.into_iter().collect()
    }

    fn interesting_char() -> impl Strategy<Value = char> {
        prop_oneof![
            prop::sample::select(vec![
                '[', ']', '(', ')', '{', '}', '<', '>', ',', ':', '=', '-', '^', '?', '#', '\n',
                ' ', '\t', '0', '9', 'a', 'x', 'i', 'A', '@', 'é', '\u{0}',
            ]),
            any::<char>(),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        #[test]
        fn arbitrary_strings_never_panic(
            text in "\\PC*",
            bytes in prop::collection::vec(any::<u8>(), 0..200),
        ) {
            let _ = parse_one(&text);
            let lossy = String::from_utf8_lossy(&bytes).into_owned();
            let _ = parse(&[Source::new("a", lossy), Source::new("b", text)]);
        }

        #[test]
        fn mutated_domain_files_never_panic(
            file in 0..ALL.len(),
            edits in prop::collection::vec((any::<u8>(), any::<usize>(), interesting_char()), 1..8),
        ) {
            let text = ALL.get(file).map_or("", |f| f.1);
            let mutated = mutate(text, &edits);
            if let Err(e) = parse_one(&mutated) {
                prop_assert!(e.line >= 1 && e.col >= 1);
                prop_assert!(!e.message.is_empty());
            }
        }

        #[test]
        fn token_soup_never_panics(
            toks in prop::collection::vec(prop::sample::select(vec![
                "operator", "end", "fluent", "goal", "constraint", "at", "uses", "x", "x1",
                "inf", "duration", "this", "met-by", "b^-1", "{", "}", "[", "]", "(", ")",
                "<", ">", ",", ":", "=", "5", "-3", "?v", "a", "horizon", "size", "spatial",
                "resource", "concept", "support", "object", "requires", "achieves",
            ]), 0..60),
        ) {
            let _ = parse_one(&toks.join(" "));
        }
    }
}
