//! Parameter expressions: numbers, names, `+ - * / ^`, unary minus, parentheses, the
//! functions of [`Func`] and the constant `pi`.
//!
//! Spans are byte offsets inside the expression string; the caller maps them to the file.

use crate::diagnostic::hint;
use crate::model::{Expr, Func};
use std::ops::Range;

/// Nesting deeper than this is an error, so that no input can overflow the stack.
const MAX_DEPTH: usize = 64;
/// A long flat chain (`1+1+...`) also makes a deep tree; bound it the same way.
const MAX_TOKENS: usize = 2000;

pub const FUNCTIONS: [(&str, Func); 13] = [
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("asin", Func::Asin),
    ("acos", Func::Acos),
    ("atan", Func::Atan),
    ("atan2", Func::Atan2),
    ("sqrt", Func::Sqrt),
    ("abs", Func::Abs),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("min", Func::Min),
    ("max", Func::Max),
];

/// Names that cannot be parameters.
pub fn is_reserved(name: &str) -> bool {
    name == "pi" || FUNCTIONS.iter().any(|(n, _)| *n == name)
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[derive(Debug, Clone, PartialEq)]
pub enum AstKind {
    Num(f64),
    Name(String),
    Neg(Box<Ast>),
    Bin(BinOp, Box<Ast>, Box<Ast>),
    Call(Func, Vec<Ast>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Ast {
    pub kind: AstKind,
    pub span: Range<usize>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ExprError {
    pub span: Range<usize>,
    pub message: String,
    pub help: Option<String>,
}

fn err<T>(
    span: Range<usize>,
    message: impl Into<String>,
    help: Option<String>,
) -> Result<T, ExprError> {
    Err(ExprError {
        span,
        message: message.into(),
        help,
    })
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    Op(char),
    End,
}

fn tokenize(text: &str) -> Result<Vec<(Tok, Range<usize>)>, ExprError> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == b'.' {
            i = scan_number(bytes, i);
            let s = &text[start..i];
            match s.parse::<f64>() {
                Ok(v) => out.push((Tok::Num(v), start..i)),
                Err(_) => return err(start..i, format!("`{s}` is not a number"), None),
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            out.push((Tok::Ident(text[start..i].to_string()), start..i));
        } else if b"+-*/^(),".contains(&c) {
            i += 1;
            out.push((Tok::Op(c as char), start..i));
        } else {
            let ch = text[i..].chars().next().unwrap_or('?');
            let end = i + ch.len_utf8();
            let help =
                "expressions use numbers, parameter names, + - * / ^, parentheses and functions";
            return err(
                start..end,
                format!("unexpected character `{ch}` in expression"),
                Some(help.into()),
            );
        }
    }
    out.push((Tok::End, text.len()..text.len()));
    Ok(out)
}

fn scan_number(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
        i += 1;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            i = j;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
        }
    }
    i
}

struct Parser {
    toks: Vec<(Tok, Range<usize>)>,
    pos: usize,
    depth: usize,
}

/// Parses an expression string.
pub fn parse(text: &str) -> Result<Ast, ExprError> {
    let toks = tokenize(text)?;
    if toks.len() > MAX_TOKENS {
        return err(
            0..text.len(),
            format!("expression longer than {MAX_TOKENS} tokens"),
            Some("split it into several parameters".into()),
        );
    }
    if toks.len() == 1 {
        return err(
            0..text.len(),
            "empty expression",
            Some("write a number or an expression such as \"l1 / 2\"".into()),
        );
    }
    let mut p = Parser {
        toks,
        pos: 0,
        depth: 0,
    };
    let ast = p.sum()?;
    match p.peek() {
        Tok::End => Ok(ast),
        _ => {
            let span = p.span();
            err(
                span,
                "unexpected token after the end of the expression",
                Some("an operator may be missing".into()),
            )
        }
    }
}

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].0
    }
    fn span(&self) -> Range<usize> {
        self.toks[self.pos].1.clone()
    }
    fn bump(&mut self) -> (Tok, Range<usize>) {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }
    fn is_op(&self, c: char) -> bool {
        *self.peek() == Tok::Op(c)
    }
    fn enter(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return err(self.span(), "expression nested too deeply", None);
        }
        Ok(())
    }

    fn sum(&mut self) -> Result<Ast, ExprError> {
        self.enter()?;
        let mut lhs = self.product()?;
        while self.is_op('+') || self.is_op('-') {
            let op = if self.is_op('+') {
                BinOp::Add
            } else {
                BinOp::Sub
            };
            self.bump();
            let rhs = self.product()?;
            lhs = bin(op, lhs, rhs);
        }
        self.depth -= 1;
        Ok(lhs)
    }

    fn product(&mut self) -> Result<Ast, ExprError> {
        let mut lhs = self.unary()?;
        while self.is_op('*') || self.is_op('/') {
            let op = if self.is_op('*') {
                BinOp::Mul
            } else {
                BinOp::Div
            };
            self.bump();
            let rhs = self.unary()?;
            lhs = bin(op, lhs, rhs);
        }
        Ok(lhs)
    }

    /// Unary minus binds looser than `^`: `-x^2` is `-(x^2)`.
    fn unary(&mut self) -> Result<Ast, ExprError> {
        if self.is_op('-') || self.is_op('+') {
            self.enter()?;
            let (t, span) = self.bump();
            let inner = self.unary()?;
            self.depth -= 1;
            if t == Tok::Op('+') {
                return Ok(inner);
            }
            let span = span.start..inner.span.end;
            return Ok(Ast {
                kind: AstKind::Neg(Box::new(inner)),
                span,
            });
        }
        self.power()
    }

    /// `^` is right-associative: `a^b^c` is `a^(b^c)`.
    fn power(&mut self) -> Result<Ast, ExprError> {
        let base = self.atom()?;
        if self.is_op('^') {
            self.enter()?;
            self.bump();
            let exp = self.unary()?;
            self.depth -= 1;
            return Ok(bin(BinOp::Pow, base, exp));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Ast, ExprError> {
        let (tok, span) = self.bump();
        match tok {
            Tok::Num(v) => Ok(Ast {
                kind: AstKind::Num(v),
                span,
            }),
            Tok::Ident(name) if self.is_op('(') => self.call(name, span),
            Tok::Ident(name) => self.name(name, span),
            Tok::Op('(') => {
                let inner = self.sum()?;
                let close = self.span();
                self.expect(')', "a closing parenthesis `)`")?;
                Ok(Ast {
                    span: span.start..close.end,
                    ..inner
                })
            }
            Tok::End => err(
                span,
                "the expression ends too early",
                Some("an operand is missing".into()),
            ),
            Tok::Op(c) => err(
                span,
                format!("unexpected `{c}`"),
                Some("an operand is missing".into()),
            ),
        }
    }

    fn name(&mut self, name: String, span: Range<usize>) -> Result<Ast, ExprError> {
        if name == "pi" {
            return Ok(Ast {
                kind: AstKind::Num(std::f64::consts::PI),
                span,
            });
        }
        if FUNCTIONS.iter().any(|(n, _)| *n == name) {
            return err(
                span,
                format!("`{name}` is a function"),
                Some(format!("call it: {name}(...)")),
            );
        }
        Ok(Ast {
            kind: AstKind::Name(name),
            span,
        })
    }

    fn call(&mut self, name: String, span: Range<usize>) -> Result<Ast, ExprError> {
        let Some(&(_, func)) = FUNCTIONS.iter().find(|(n, _)| *n == name) else {
            let help = hint(&name, FUNCTIONS.iter().map(|(n, _)| *n)).unwrap_or_else(|| {
                "functions: sin cos tan asin acos atan atan2 sqrt abs exp ln min max".into()
            });
            return err(span, format!("unknown function `{name}`"), Some(help));
        };
        self.enter()?;
        self.bump(); // (
        let mut args = vec![self.sum()?];
        while self.is_op(',') {
            self.bump();
            args.push(self.sum()?);
        }
        let close = self.span();
        self.expect(')', "`)` after the arguments")?;
        self.depth -= 1;
        if args.len() != func.arity() {
            let n = func.arity();
            let msg = format!(
                "`{name}` takes {n} argument{}, not {}",
                if n == 1 { "" } else { "s" },
                args.len()
            );
            return err(span.start..close.end, msg, None);
        }
        Ok(Ast {
            kind: AstKind::Call(func, args),
            span: span.start..close.end,
        })
    }

    fn expect(&mut self, c: char, what: &str) -> Result<(), ExprError> {
        if self.is_op(c) {
            self.bump();
            Ok(())
        } else {
            err(self.span(), format!("expected {what}"), None)
        }
    }
}

fn bin(op: BinOp, a: Ast, b: Ast) -> Ast {
    let span = a.span.start..b.span.end;
    Ast {
        kind: AstKind::Bin(op, Box::new(a), Box::new(b)),
        span,
    }
}

impl Ast {
    /// Every parameter name used, with its span.
    pub fn names(&self, out: &mut Vec<(String, Range<usize>)>) {
        match &self.kind {
            AstKind::Num(_) => {}
            AstKind::Name(n) => out.push((n.clone(), self.span.clone())),
            AstKind::Neg(a) => a.names(out),
            AstKind::Bin(_, a, b) => {
                a.names(out);
                b.names(out);
            }
            AstKind::Call(_, args) => args.iter().for_each(|a| a.names(out)),
        }
    }

    /// The model expression, with each name replaced by `id(name)`.
    pub fn lower(&self, id: &dyn Fn(&str) -> usize) -> Expr {
        let b = |a: &Ast| Box::new(a.lower(id));
        match &self.kind {
            AstKind::Num(v) => Expr::Num(*v),
            AstKind::Name(n) => Expr::Param(id(n)),
            AstKind::Neg(a) => Expr::Neg(b(a)),
            AstKind::Bin(op, x, y) => match op {
                BinOp::Add => Expr::Add(b(x), b(y)),
                BinOp::Sub => Expr::Sub(b(x), b(y)),
                BinOp::Mul => Expr::Mul(b(x), b(y)),
                BinOp::Div => Expr::Div(b(x), b(y)),
                BinOp::Pow => Expr::Pow(b(x), b(y)),
            },
            AstKind::Call(f, args) => Expr::Call(*f, args.iter().map(|a| a.lower(id)).collect()),
        }
    }

    /// Value given the values of the names (`None`: unknown, e.g. a parameter that is
    /// itself in error, so nothing is reported twice). Division by zero and non-finite
    /// intermediate results are errors at the operation that produced them.
    pub fn eval(&self, value: &dyn Fn(&str) -> Option<f64>) -> Result<Option<f64>, ExprError> {
        let v = match &self.kind {
            AstKind::Num(v) => Some(*v),
            AstKind::Name(n) => value(n),
            AstKind::Neg(a) => a.eval(value)?.map(|x| -x),
            AstKind::Bin(op, x, y) => {
                let (Some(a), Some(b)) = (x.eval(value)?, y.eval(value)?) else {
                    return Ok(None);
                };
                if *op == BinOp::Div && b == 0.0 {
                    return err(
                        self.span.clone(),
                        "division by zero",
                        Some("the divisor is 0 at the default parameter values".into()),
                    );
                }
                Some(match op {
                    BinOp::Add => a + b,
                    BinOp::Sub => a - b,
                    BinOp::Mul => a * b,
                    BinOp::Div => a / b,
                    BinOp::Pow => a.powf(b),
                })
            }
            AstKind::Call(f, args) => {
                let mut v = Vec::with_capacity(args.len());
                for a in args {
                    let Some(x) = a.eval(value)? else {
                        return Ok(None);
                    };
                    v.push(x);
                }
                Some(f.apply(&v))
            }
        };
        match v {
            Some(x) if !x.is_finite() => err(
                self.span.clone(),
                format!("this evaluates to {x} at the default parameter values"),
                Some("the result must be a finite number (check the arguments of functions such as sqrt, ln, asin)".into()),
            ),
            _ => Ok(v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn val(s: &str) -> f64 {
        parse(s)
            .unwrap()
            .eval(&|n| if n == "a" { Some(2.0) } else { None })
            .unwrap()
            .unwrap()
    }

    #[test]
    fn precedence_and_functions() {
        assert_eq!(val("1 + 2 * 3"), 7.0);
        assert_eq!(val("-a^2"), -4.0);
        assert_eq!(val("2^3^2"), 512.0);
        assert_eq!(val("(1 + 2) * 3 / 3"), 3.0);
        assert_eq!(val("max(a, 3) - min(1, a)"), 2.0);
        assert_eq!(val("1e-3 * 1000"), 1.0);
        assert!((val("cos(pi)") + 1.0).abs() < 1e-15);
        assert!((val("atan2(1, 1) * 4 - pi").abs()) < 1e-15);
    }

    #[test]
    fn errors_have_columns() {
        assert_eq!(parse("1 + ").unwrap_err().span, 4..4);
        assert_eq!(parse("a $ b").unwrap_err().span, 2..3);
        let e = parse("2 * sine(a)").unwrap_err();
        assert_eq!(
            (e.span, e.help.as_deref()),
            (4..8, Some("did you mean `sin`?"))
        );
        assert_eq!(
            parse("atan2(1)").unwrap_err().message,
            "`atan2` takes 2 arguments, not 1"
        );
        assert_eq!(
            parse("a / (a - 2)")
                .unwrap()
                .eval(&|_| Some(2.0))
                .unwrap_err()
                .span,
            0..11
        );
        assert!(parse(&"(".repeat(10000)).is_err());
        assert!(parse(&"-".repeat(10000)).is_err());
    }
}
