//! Parser for expression strings in model files: `r*sin(theta) - l/2`, `pi/2`, `x^2`.
//!
//! Grammar (usual precedence; `^` binds tighter than unary minus and is right-associative, so
//! `-x^2 = -(x^2)` and `2^3^2 = 2^9`):
//! ```text
//! expr  := term (('+' | '-') term)*
//! term  := unary (('*' | '/') unary)*
//! unary := '-' unary | '+' unary | power
//! power := atom ('^' unary)?
//! atom  := number | name | name '(' expr (',' expr)* ')' | '(' expr ')'
//! ```

use std::fmt;

/// Byte range inside the expression string.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

/// A parsed expression with source spans.
#[derive(Clone, Debug, PartialEq)]
pub struct Ast {
    pub kind: AstKind,
    pub span: Span,
}

/// Binary operators.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

/// Expression forms. Depth is bounded by [`MAX_DEPTH`]; length is not, so every pass over an
/// `Ast` recurses only into nesting (parentheses, calls, unary minus, `^`), never along a chain.
#[derive(Clone, Debug, PartialEq)]
pub enum AstKind {
    Num(f64),
    Name(String),
    Neg(Box<Ast>),
    /// `x ^ y` (the only binary form the parser builds; `^` nests to the right).
    Bin(BinOp, Box<Ast>, Box<Ast>),
    /// `first op₁ x₁ op₂ x₂ …`, left-associative: a flat chain of `+`/`-` or of `*`/`/`, so a
    /// 10⁵-term sum is one node rather than a tree 10⁵ levels deep.
    Chain(Box<Ast>, Vec<(BinOp, Ast)>),
    Call(String, Vec<Ast>),
}

/// A syntax error at a byte offset of the expression string.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyntaxError {
    pub span: Span,
    pub message: String,
}

impl fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at offset {}", self.message, self.span.start)
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Op(char),
    End,
}

struct Lexer<'a> {
    src: &'a str,
    pos: usize,
}

impl Lexer<'_> {
    fn next(&mut self) -> Result<(Tok, Span), SyntaxError> {
        let bytes = self.src.as_bytes();
        while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        let Some(&b) = bytes.get(start) else {
            return Ok((Tok::End, Span { start, end: start }));
        };
        if b.is_ascii_digit() || b == b'.' {
            let mut end = start;
            while end < bytes.len() && (bytes[end].is_ascii_digit() || bytes[end] == b'.') {
                end += 1;
            }
            // exponent: e or E, optional sign, digits
            if end < bytes.len() && (bytes[end] == b'e' || bytes[end] == b'E') {
                let mut e = end + 1;
                if e < bytes.len() && (bytes[e] == b'+' || bytes[e] == b'-') {
                    e += 1;
                }
                if e < bytes.len() && bytes[e].is_ascii_digit() {
                    while e < bytes.len() && bytes[e].is_ascii_digit() {
                        e += 1;
                    }
                    end = e;
                }
            }
            self.pos = end;
            let span = Span { start, end };
            let text = &self.src[start..end];
            return match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok((Tok::Num(v), span)),
                _ => Err(SyntaxError {
                    span,
                    message: format!("malformed number `{text}`"),
                }),
            };
        }
        if b.is_ascii_alphabetic() || b == b'_' {
            let mut end = start;
            while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_') {
                end += 1;
            }
            self.pos = end;
            return Ok((
                Tok::Name(self.src[start..end].to_string()),
                Span { start, end },
            ));
        }
        if b"+-*/^(),".contains(&b) {
            self.pos += 1;
            return Ok((
                Tok::Op(b as char),
                Span {
                    start,
                    end: start + 1,
                },
            ));
        }
        let ch = self.src[start..].chars().next().unwrap_or('?');
        Err(SyntaxError {
            span: Span {
                start,
                end: start + ch.len_utf8(),
            },
            message: format!("unexpected character `{ch}`"),
        })
    }
}

struct Parser<'a> {
    lex: Lexer<'a>,
    tok: Tok,
    span: Span,
    depth: usize,
}

/// Nesting (parentheses, calls, unary signs, `^`) deeper than this is rejected instead of
/// risking the stack. Operator chains do not nest, so expression length has no limit.
pub const MAX_DEPTH: usize = 200;

/// Parses an expression string.
pub fn parse(src: &str) -> Result<Ast, SyntaxError> {
    let mut lex = Lexer { src, pos: 0 };
    let (tok, span) = lex.next()?;
    let mut p = Parser {
        lex,
        tok,
        span,
        depth: 0,
    };
    if p.tok == Tok::End {
        return Err(SyntaxError {
            span: p.span,
            message: "empty expression".into(),
        });
    }
    let e = p.expr()?;
    if p.tok != Tok::End {
        return Err(p.unexpected("an operator or the end of the expression"));
    }
    Ok(e)
}

impl Parser<'_> {
    fn bump(&mut self) -> Result<(), SyntaxError> {
        let (tok, span) = self.lex.next()?;
        self.tok = tok;
        self.span = span;
        Ok(())
    }

    fn unexpected(&self, expected: &str) -> SyntaxError {
        let found = match &self.tok {
            Tok::Num(_) | Tok::Name(_) => {
                format!("`{}`", &self.lex.src[self.span.start..self.span.end])
            }
            Tok::Op(c) => format!("`{c}`"),
            Tok::End => "end of expression".to_string(),
        };
        SyntaxError {
            span: self.span,
            message: format!("expected {expected}, found {found}"),
        }
    }

    fn enter(&mut self) -> Result<(), SyntaxError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(SyntaxError {
                span: self.span,
                message: format!("expression nested deeper than {MAX_DEPTH} levels"),
            });
        }
        Ok(())
    }

    fn expr(&mut self) -> Result<Ast, SyntaxError> {
        self.enter()?;
        let first = self.term()?;
        let mut rest = Vec::new();
        while let Tok::Op(c @ ('+' | '-')) = self.tok {
            self.bump()?;
            let op = if c == '+' { BinOp::Add } else { BinOp::Sub };
            rest.push((op, self.term()?));
        }
        self.depth -= 1;
        Ok(chain(first, rest))
    }

    fn term(&mut self) -> Result<Ast, SyntaxError> {
        let first = self.unary()?;
        let mut rest = Vec::new();
        while let Tok::Op(c @ ('*' | '/')) = self.tok {
            self.bump()?;
            let op = if c == '*' { BinOp::Mul } else { BinOp::Div };
            rest.push((op, self.unary()?));
        }
        Ok(chain(first, rest))
    }

    fn unary(&mut self) -> Result<Ast, SyntaxError> {
        self.enter()?;
        let r = match self.tok {
            Tok::Op('-') => {
                let start = self.span.start;
                self.bump()?;
                let inner = self.unary()?;
                let span = Span {
                    start,
                    end: inner.span.end,
                };
                Ok(Ast {
                    kind: AstKind::Neg(Box::new(inner)),
                    span,
                })
            }
            Tok::Op('+') => {
                self.bump()?;
                self.unary()
            }
            _ => self.power(),
        };
        self.depth -= 1;
        r
    }

    fn power(&mut self) -> Result<Ast, SyntaxError> {
        let base = self.atom()?;
        if self.tok == Tok::Op('^') {
            self.bump()?;
            let exp = self.unary()?;
            return Ok(bin(BinOp::Pow, base, exp));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Ast, SyntaxError> {
        let span = self.span;
        match self.tok.clone() {
            Tok::Num(v) => {
                self.bump()?;
                Ok(Ast {
                    kind: AstKind::Num(v),
                    span,
                })
            }
            Tok::Name(name) => {
                self.bump()?;
                if self.tok != Tok::Op('(') {
                    return Ok(Ast {
                        kind: AstKind::Name(name),
                        span,
                    });
                }
                self.bump()?;
                let mut args = vec![self.expr()?];
                while self.tok == Tok::Op(',') {
                    self.bump()?;
                    args.push(self.expr()?);
                }
                if self.tok != Tok::Op(')') {
                    return Err(self.unexpected("`,` or `)`"));
                }
                let end = self.span.end;
                self.bump()?;
                Ok(Ast {
                    kind: AstKind::Call(name, args),
                    span: Span {
                        start: span.start,
                        end,
                    },
                })
            }
            Tok::Op('(') => {
                self.bump()?;
                let mut inner = self.expr()?;
                if self.tok != Tok::Op(')') {
                    return Err(self.unexpected("`)`"));
                }
                inner.span = Span {
                    start: span.start,
                    end: self.span.end,
                };
                self.bump()?;
                Ok(inner)
            }
            _ => Err(self.unexpected("a number, a name or `(`")),
        }
    }
}

/// `first` alone, or the chain `first op₁ x₁ …`.
fn chain(first: Ast, rest: Vec<(BinOp, Ast)>) -> Ast {
    let Some(last) = rest.last() else {
        return first;
    };
    let span = Span {
        start: first.span.start,
        end: last.1.span.end,
    };
    Ast {
        kind: AstKind::Chain(Box::new(first), rest),
        span,
    }
}

fn bin(op: BinOp, lhs: Ast, rhs: Ast) -> Ast {
    let span = Span {
        start: lhs.span.start,
        end: rhs.span.end,
    };
    Ast {
        kind: AstKind::Bin(op, Box::new(lhs), Box::new(rhs)),
        span,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sym(op: BinOp) -> &'static str {
        match op {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }

    fn show(a: &Ast) -> String {
        match &a.kind {
            AstKind::Num(v) => format!("{v}"),
            AstKind::Name(n) => n.clone(),
            AstKind::Neg(x) => format!("(-{})", show(x)),
            AstKind::Bin(op, l, r) => format!("({} {} {})", show(l), sym(*op), show(r)),
            // Left-associative: `a - b - c` shows as `((a - b) - c)`.
            AstKind::Chain(first, rest) => rest.iter().fold(show(first), |acc, (op, x)| {
                format!("({acc} {} {})", sym(*op), show(x))
            }),
            AstKind::Call(f, args) => {
                let a: Vec<String> = args.iter().map(show).collect();
                format!("{f}({})", a.join(", "))
            }
        }
    }

    #[test]
    fn precedence_and_associativity() {
        let cases = [
            ("1 + 2*3", "(1 + (2 * 3))"),
            ("-x^2", "(-(x ^ 2))"),
            ("2^3^2", "(2 ^ (3 ^ 2))"),
            ("a - b - c", "((a - b) - c)"),
            ("a / b * c", "((a / b) * c)"),
            ("atan2(y, -x)", "atan2(y, (-x))"),
            ("1.5e-3*pi/2", "((0.0015 * pi) / 2)"),
            ("2^-1", "(2 ^ (-1))"),
            ("(a + b)*c", "((a + b) * c)"),
        ];
        for (src, want) in cases {
            assert_eq!(show(&parse(src).unwrap()), want, "{src}");
        }
    }

    #[test]
    fn errors_point_at_the_character() {
        let e = parse("l1 * * 2").unwrap_err();
        assert_eq!(e.span.start, 5);
        assert!(e.message.contains("expected a number"), "{}", e.message);
        assert_eq!(parse("sin(x").unwrap_err().span.start, 5);
        assert_eq!(parse("a $ b").unwrap_err().span.start, 2);
        assert_eq!(parse("a b").unwrap_err().span.start, 2);
        assert_eq!(parse("").unwrap_err().message, "empty expression");
        assert!(parse(&"(".repeat(1000)).is_err());
    }

    #[test]
    fn spans_cover_subexpressions() {
        let a = parse("m1 / (l - 2)").unwrap();
        let AstKind::Chain(_, rest) = a.kind else {
            panic!("not a chain")
        };
        assert_eq!(rest[0].0, BinOp::Div);
        assert_eq!(rest[0].1.span, Span { start: 5, end: 12 });
    }

    #[test]
    fn operator_chains_are_flat() {
        let src = vec!["x"; 50_000].join(" - ");
        let a = parse(&src).unwrap();
        let AstKind::Chain(_, rest) = &a.kind else {
            panic!("not a chain")
        };
        assert_eq!(rest.len(), 49_999);
        assert!(rest
            .iter()
            .all(|(op, x)| *op == BinOp::Sub && x.kind == AstKind::Name("x".into())));
        assert_eq!(
            a.span,
            Span {
                start: 0,
                end: src.len()
            }
        );
        // `^` and unary signs nest, so they stay under the depth limit.
        assert!(parse(&vec!["x"; 50_000].join("^")).is_err());
        assert!(parse(&format!("{}x", "-".repeat(50_000))).is_err());
    }
}
