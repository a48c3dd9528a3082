//! The expression language of problem files.
//!
//! Everywhere a number goes in a problem file, an expression over the file's parameters may go:
//! numbers, names, `+ - * / ^`, parentheses, unary minus, the functions
//! `sin cos tan cot sec csc asin acos atan atan2 sqrt exp ln abs`, the constant `pi`, and a
//! `deg` suffix that turns degrees into radians (`30 deg`, `(theta + 5) deg`).
//!
//! An expression is parsed once into a tree whose names are resolved to slots, then evaluated
//! generically: with `f64`, or with dual numbers where derivatives are needed.
//!
//! ```
//! use virtwork::expr::Expr;
//! let names = ["F", "theta"];
//! let e = Expr::parse("F/(2*tan(theta))", &|n| names.iter().position(|m| *m == n)).unwrap();
//! let r = e.eval(&[100.0, 30f64.to_radians()]).unwrap();
//! assert!((r - 86.60254037844388).abs() < 1e-12);
//! ```

use crate::scalar::Scalar;
use std::fmt;

/// Longest expression accepted, in bytes.
pub const MAX_LENGTH: usize = 4096;
/// Deepest tree accepted (nesting of parentheses, calls and operator chains together).
pub const MAX_DEPTH: usize = 64;

/// A function the expression language knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Cot,
    Sec,
    Csc,
    Asin,
    Acos,
    Atan,
    Atan2,
    Sqrt,
    Exp,
    Ln,
    Abs,
}

impl Func {
    const ALL: [(&'static str, Func); 14] = [
        ("sin", Func::Sin),
        ("cos", Func::Cos),
        ("tan", Func::Tan),
        ("cot", Func::Cot),
        ("sec", Func::Sec),
        ("csc", Func::Csc),
        ("asin", Func::Asin),
        ("acos", Func::Acos),
        ("atan", Func::Atan),
        ("atan2", Func::Atan2),
        ("sqrt", Func::Sqrt),
        ("exp", Func::Exp),
        ("ln", Func::Ln),
        ("abs", Func::Abs),
    ];

    fn from_name(name: &str) -> Option<Func> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|(_, f)| *f)
    }

    /// The name as written in files.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, f)| *f == self)
            .map(|(n, _)| *n)
            .unwrap_or("?")
    }

    fn arity(self) -> usize {
        if self == Func::Atan2 {
            2
        } else {
            1
        }
    }
}

/// A parsed expression; names are resolved to slot indices.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A literal number.
    Num(f64),
    /// The value in slot `i`.
    Var(usize),
    /// `-a`
    Neg(Box<Expr>),
    /// `a + b`
    Add(Box<Expr>, Box<Expr>),
    /// `a - b`
    Sub(Box<Expr>, Box<Expr>),
    /// `a * b`
    Mul(Box<Expr>, Box<Expr>),
    /// `a / b`
    Div(Box<Expr>, Box<Expr>),
    /// `a ^ b`
    Pow(Box<Expr>, Box<Expr>),
    /// `f(a)` or `atan2(a, b)`
    Call(Func, Vec<Expr>),
}

/// A parse error: where (a byte offset into the text) and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    /// Byte offset of the trouble.
    pub position: usize,
    /// What is wrong, lowercase, e.g. `expected ')' to close '(' at 4`.
    pub message: String,
    /// The name, when the trouble is a name that is neither a variable nor a function (so that
    /// callers can list the names there are).
    pub unknown_name: Option<String>,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at position {}: {}", self.position + 1, self.message)
    }
}

impl std::error::Error for ParseError {}

/// An evaluation error: the expression is undefined at these values.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalError {
    /// What went wrong, e.g. `division by zero`, `sqrt of a negative number`.
    pub message: String,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for EvalError {}

fn undefined(message: &str) -> EvalError {
    EvalError {
        message: message.to_string(),
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok<'a> {
    Num(f64),
    Ident(&'a str),
    Op(u8),
    End,
}

struct Lexer<'a> {
    src: &'a str,
    pos: usize,
}

impl<'a> Lexer<'a> {
    fn skip_ws(&mut self) {
        while let Some(c) = self.src.as_bytes().get(self.pos) {
            if c.is_ascii_whitespace() {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    /// The next token and its start.
    fn next(&mut self) -> Result<(Tok<'a>, usize), ParseError> {
        self.skip_ws();
        let start = self.pos;
        let bytes = self.src.as_bytes();
        let Some(&c) = bytes.get(start) else {
            return Ok((Tok::End, start));
        };
        if c.is_ascii_digit() || c == b'.' {
            let mut end = start;
            while end < bytes.len() && (bytes[end].is_ascii_digit() || bytes[end] == b'.') {
                end += 1;
            }
            // exponent: 1e-3, 2E5 (but not the start of a name like `1 exp`)
            if end < bytes.len() && (bytes[end] == b'e' || bytes[end] == b'E') {
                let mut k = end + 1;
                if k < bytes.len() && (bytes[k] == b'+' || bytes[k] == b'-') {
                    k += 1;
                }
                if k < bytes.len() && bytes[k].is_ascii_digit() {
                    while k < bytes.len() && bytes[k].is_ascii_digit() {
                        k += 1;
                    }
                    end = k;
                }
            }
            let text = &self.src[start..end];
            let value: f64 = text.parse().map_err(|_| ParseError {
                position: start,
                message: format!("'{text}' is not a number"),
                unknown_name: None,
            })?;
            self.pos = end;
            return Ok((Tok::Num(value), start));
        }
        if c.is_ascii_alphabetic() || c == b'_' {
            let mut end = start;
            while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_') {
                end += 1;
            }
            self.pos = end;
            return Ok((Tok::Ident(&self.src[start..end]), start));
        }
        if b"+-*/^(),".contains(&c) {
            self.pos += 1;
            return Ok((Tok::Op(c), start));
        }
        let ch = self.src[start..].chars().next().unwrap_or('?');
        Err(ParseError {
            position: start,
            message: format!(
                "unexpected character '{ch}'; expected a number, a name, an operator or a parenthesis"
            ),
            unknown_name: None,
        })
    }
}

struct Parser<'a, 'r> {
    lex: Lexer<'a>,
    tok: Tok<'a>,
    at: usize,
    resolve: &'r dyn Fn(&str) -> Option<usize>,
    depth: usize,
}

impl<'a> Parser<'a, '_> {
    fn bump(&mut self) -> Result<(), ParseError> {
        let (t, at) = self.lex.next()?;
        self.tok = t;
        self.at = at;
        Ok(())
    }

    fn enter(&mut self) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(ParseError {
                position: self.at,
                message: format!("expression nested deeper than {MAX_DEPTH} levels"),
                unknown_name: None,
            });
        }
        Ok(())
    }

    fn expr(&mut self) -> Result<Expr, ParseError> {
        self.enter()?;
        let mut lhs = self.term()?;
        let mut chain = 0;
        while let Tok::Op(op @ (b'+' | b'-')) = self.tok {
            chain += 1;
            self.check_chain(chain)?;
            self.bump()?;
            let rhs = self.term()?;
            lhs = if op == b'+' {
                Expr::Add(Box::new(lhs), Box::new(rhs))
            } else {
                Expr::Sub(Box::new(lhs), Box::new(rhs))
            };
        }
        self.depth -= 1;
        Ok(lhs)
    }

    /// Operator chains build left-deep trees; bound them like nesting so evaluation stays shallow.
    fn check_chain(&self, chain: usize) -> Result<(), ParseError> {
        if self.depth + chain > MAX_DEPTH * 4 {
            return Err(ParseError {
                position: self.at,
                message: format!(
                    "expression too long a chain of operators (more than {})",
                    MAX_DEPTH * 4
                ),
                unknown_name: None,
            });
        }
        Ok(())
    }

    fn term(&mut self) -> Result<Expr, ParseError> {
        let mut lhs = self.unary()?;
        let mut chain = 0;
        while let Tok::Op(op @ (b'*' | b'/')) = self.tok {
            chain += 1;
            self.check_chain(chain)?;
            self.bump()?;
            let rhs = self.unary()?;
            lhs = if op == b'*' {
                Expr::Mul(Box::new(lhs), Box::new(rhs))
            } else {
                Expr::Div(Box::new(lhs), Box::new(rhs))
            };
        }
        Ok(lhs)
    }

    fn unary(&mut self) -> Result<Expr, ParseError> {
        match self.tok {
            Tok::Op(b'-') => {
                self.enter()?;
                self.bump()?;
                let e = self.unary()?;
                self.depth -= 1;
                Ok(match e {
                    Expr::Num(v) => Expr::Num(-v),
                    e => Expr::Neg(Box::new(e)),
                })
            }
            Tok::Op(b'+') => {
                self.enter()?;
                self.bump()?;
                let e = self.unary()?;
                self.depth -= 1;
                Ok(e)
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Expr, ParseError> {
        let base = self.postfix()?;
        if self.tok == Tok::Op(b'^') {
            self.enter()?;
            self.bump()?;
            let exp = self.unary()?;
            self.depth -= 1;
            return Ok(Expr::Pow(Box::new(base), Box::new(exp)));
        }
        Ok(base)
    }

    fn postfix(&mut self) -> Result<Expr, ParseError> {
        let e = self.primary()?;
        if self.tok == Tok::Ident("deg") {
            self.bump()?;
            return Ok(match e {
                Expr::Num(v) => Expr::Num(v.to_radians()),
                e => Expr::Mul(
                    Box::new(e),
                    Box::new(Expr::Num(std::f64::consts::PI / 180.0)),
                ),
            });
        }
        Ok(e)
    }

    fn primary(&mut self) -> Result<Expr, ParseError> {
        let at = self.at;
        match self.tok {
            Tok::Num(v) => {
                self.bump()?;
                Ok(Expr::Num(v))
            }
            Tok::Op(b'(') => {
                self.enter()?;
                self.bump()?;
                let e = self.expr()?;
                self.expect_close(at)?;
                self.depth -= 1;
                Ok(e)
            }
            Tok::Ident(name) => {
                self.bump()?;
                if self.tok == Tok::Op(b'(') {
                    let Some(func) = Func::from_name(name) else {
                        return Err(ParseError {
                            position: at,
                            message: format!(
                                "unknown function '{name}'; known functions are {}",
                                Func::ALL.map(|(n, _)| n).join(", ")
                            ),
                            unknown_name: None,
                        });
                    };
                    self.enter()?;
                    let open = self.at;
                    self.bump()?;
                    let mut args = vec![self.expr()?];
                    while self.tok == Tok::Op(b',') {
                        self.bump()?;
                        args.push(self.expr()?);
                    }
                    self.expect_close(open)?;
                    self.depth -= 1;
                    if args.len() != func.arity() {
                        return Err(ParseError {
                            position: at,
                            message: format!(
                                "{name} takes {} argument{}, got {}",
                                func.arity(),
                                if func.arity() == 1 { "" } else { "s" },
                                args.len()
                            ),
                            unknown_name: None,
                        });
                    }
                    return Ok(Expr::Call(func, args));
                }
                if let Some(slot) = (self.resolve)(name) {
                    return Ok(Expr::Var(slot));
                }
                if name == "pi" {
                    return Ok(Expr::Num(std::f64::consts::PI));
                }
                if Func::from_name(name).is_some() {
                    return Err(ParseError {
                        position: at,
                        message: format!("'{name}' is a function: write {name}(...)"),
                        unknown_name: None,
                    });
                }
                Err(ParseError {
                    position: at,
                    message: format!("unknown name '{name}'"),
                    unknown_name: Some(name.to_string()),
                })
            }
            Tok::End => Err(ParseError {
                position: at,
                message: "unexpected end of expression; expected a number, a name or '('"
                    .to_string(),
                unknown_name: None,
            }),
            Tok::Op(c) => Err(ParseError {
                position: at,
                message: format!(
                    "unexpected '{}'; expected a number, a name or '('",
                    c as char
                ),
                unknown_name: None,
            }),
        }
    }

    fn expect_close(&mut self, open: usize) -> Result<(), ParseError> {
        if self.tok == Tok::Op(b')') {
            self.bump()
        } else {
            Err(ParseError {
                position: self.at,
                message: format!("expected ')' to close the '(' at position {}", open + 1),
                unknown_name: None,
            })
        }
    }
}

impl Expr {
    /// Parses `src`, resolving each name with `resolve` (name → slot index).
    ///
    /// `pi` is a constant unless `resolve` claims the name.
    ///
    /// # Errors
    /// A [`ParseError`] with the position and what was expected: a syntax error, an unknown name
    /// or function, a wrong number of arguments, or an expression longer than [`MAX_LENGTH`] or
    /// nested deeper than [`MAX_DEPTH`].
    pub fn parse(src: &str, resolve: &dyn Fn(&str) -> Option<usize>) -> Result<Expr, ParseError> {
        if src.len() > MAX_LENGTH {
            return Err(ParseError {
                position: MAX_LENGTH,
                message: format!("expression longer than {MAX_LENGTH} characters"),
                unknown_name: None,
            });
        }
        let mut p = Parser {
            lex: Lexer { src, pos: 0 },
            tok: Tok::End,
            at: 0,
            resolve,
            depth: 0,
        };
        p.bump()?;
        let e = p.expr()?;
        if p.tok != Tok::End {
            return Err(ParseError {
                position: p.at,
                message: "unexpected text after the end of the expression; expected an operator"
                    .to_string(),
                unknown_name: None,
            });
        }
        Ok(e)
    }

    /// The names an expression uses, in order of first use (for messages), without resolving.
    pub fn names_in(src: &str) -> Vec<String> {
        let mut lex = Lexer { src, pos: 0 };
        let mut toks = Vec::new();
        while let Ok((t, _)) = lex.next() {
            if t == Tok::End {
                break;
            }
            toks.push(t);
        }
        let mut out: Vec<String> = Vec::new();
        for (i, t) in toks.iter().enumerate() {
            if let Tok::Ident(n) = t {
                if toks.get(i + 1) != Some(&Tok::Op(b'(')) {
                    push_name(&mut out, n);
                }
            }
        }
        out
    }

    /// Evaluates with the slot values `vars`.
    ///
    /// # Errors
    /// An [`EvalError`] where the expression is undefined: division by zero, the square root or
    /// logarithm of a negative number, `asin`/`acos` outside [-1, 1], a non-finite result.
    pub fn eval<S: Scalar>(&self, vars: &[S]) -> Result<S, EvalError> {
        let v = self.eval_inner(vars)?;
        if !v.re().is_finite() {
            return Err(undefined("the value is not a finite number"));
        }
        Ok(v)
    }

    fn eval_inner<S: Scalar>(&self, vars: &[S]) -> Result<S, EvalError> {
        Ok(match self {
            Expr::Num(v) => S::from(*v),
            Expr::Var(i) => *vars
                .get(*i)
                .ok_or_else(|| undefined("a name has no value here"))?,
            Expr::Neg(a) => -a.eval_inner(vars)?,
            Expr::Add(a, b) => a.eval_inner(vars)? + b.eval_inner(vars)?,
            Expr::Sub(a, b) => a.eval_inner(vars)? - b.eval_inner(vars)?,
            Expr::Mul(a, b) => a.eval_inner(vars)? * b.eval_inner(vars)?,
            Expr::Div(a, b) => {
                let d = b.eval_inner(vars)?;
                if d.re() == 0.0 {
                    return Err(undefined("division by zero"));
                }
                a.eval_inner(vars)? / d
            }
            Expr::Pow(a, b) => {
                let base = a.eval_inner(vars)?;
                if let Expr::Num(n) = **b {
                    if n.fract() == 0.0 && n.abs() <= 1024.0 {
                        if n < 0.0 && base.re() == 0.0 {
                            return Err(undefined("division by zero (zero to a negative power)"));
                        }
                        return Ok(base.powi(n as i32));
                    }
                }
                let exp = b.eval_inner(vars)?;
                if base.re() > 0.0 {
                    base.powd(exp)
                } else if base.re() == 0.0 && exp.re() > 0.0 {
                    S::from(0.0)
                } else if exp.re().fract() == 0.0 && exp.re().abs() <= 1024.0 {
                    if base.re() == 0.0 {
                        return Err(undefined("division by zero (zero to a negative power)"));
                    }
                    base.powi(exp.re() as i32)
                } else {
                    return Err(undefined("a negative number raised to a fractional power"));
                }
            }
            Expr::Call(f, args) => {
                let x = args[0].eval_inner(vars)?;
                match f {
                    Func::Sin => x.sin(),
                    Func::Cos => x.cos(),
                    Func::Tan => {
                        if x.cos().re() == 0.0 {
                            return Err(undefined("tan is undefined here"));
                        }
                        x.tan()
                    }
                    Func::Cot => {
                        if x.sin().re() == 0.0 {
                            return Err(undefined("division by zero (cot of a multiple of pi)"));
                        }
                        x.cos() / x.sin()
                    }
                    Func::Sec => {
                        if x.cos().re() == 0.0 {
                            return Err(undefined("division by zero (sec)"));
                        }
                        x.cos().recip()
                    }
                    Func::Csc => {
                        if x.sin().re() == 0.0 {
                            return Err(undefined("division by zero (csc)"));
                        }
                        x.sin().recip()
                    }
                    Func::Asin | Func::Acos => {
                        if x.re().abs() > 1.0 {
                            return Err(undefined(&format!(
                                "{} of a number outside [-1, 1]",
                                f.name()
                            )));
                        }
                        if *f == Func::Asin {
                            x.asin()
                        } else {
                            x.acos()
                        }
                    }
                    Func::Atan => x.atan(),
                    Func::Atan2 => {
                        let y = x;
                        let xx = args[1].eval_inner(vars)?;
                        if y.re() == 0.0 && xx.re() == 0.0 {
                            return Err(undefined("atan2(0, 0) is undefined"));
                        }
                        y.atan2(xx)
                    }
                    Func::Sqrt => {
                        if x.re() < 0.0 {
                            return Err(undefined("sqrt of a negative number"));
                        }
                        if x.re() == 0.0 {
                            S::from(0.0)
                        } else {
                            x.sqrt()
                        }
                    }
                    Func::Exp => x.exp(),
                    Func::Ln => {
                        if x.re() <= 0.0 {
                            return Err(undefined("ln of a number that is not positive"));
                        }
                        x.ln()
                    }
                    Func::Abs => x.abs(),
                }
            }
        })
    }

    /// Evaluates at `n` points at once: `cols[i]` holds slot i's value at every point (a slot
    /// without a column is undefined). Where [`Expr::eval`] would fail the value is not finite
    /// (NaN or infinite), so one pass over the points replaces n tree walks; [`Expr::eval`] at a
    /// point whose value is not finite gives the reason.
    pub fn eval_many(&self, cols: &[&[f64]], n: usize) -> Vec<f64> {
        fn un(mut v: Vec<f64>, f: impl Fn(f64) -> f64) -> Vec<f64> {
            v.iter_mut().for_each(|x| *x = f(*x));
            v
        }
        fn bin(mut x: Vec<f64>, y: Vec<f64>, f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
            x.iter_mut().zip(&y).for_each(|(x, y)| *x = f(*x, *y));
            x
        }
        let many = |e: &Expr| e.eval_many(cols, n);
        match self {
            Expr::Num(v) => vec![*v; n],
            Expr::Var(i) => match cols.get(*i) {
                Some(c) if c.len() == n => c.to_vec(),
                _ => vec![f64::NAN; n],
            },
            Expr::Neg(a) => un(many(a), |x| -x),
            Expr::Add(a, b) => bin(many(a), many(b), |x, y| x + y),
            Expr::Sub(a, b) => bin(many(a), many(b), |x, y| x - y),
            Expr::Mul(a, b) => bin(many(a), many(b), |x, y| x * y),
            Expr::Div(a, b) => bin(
                many(a),
                many(b),
                |x, y| if y == 0.0 { f64::NAN } else { x / y },
            ),
            // as eval: a literal integer exponent is a power (0^0 = 1); any other exponent
            // needs a positive base, or zero to a positive power, or an integer exponent
            Expr::Pow(a, b) => match **b {
                Expr::Num(k) if k.fract() == 0.0 && k.abs() <= 1024.0 => un(many(a), |x| {
                    if k < 0.0 && x == 0.0 {
                        f64::NAN
                    } else {
                        x.powi(k as i32)
                    }
                }),
                _ => bin(many(a), many(b), |x, y| {
                    if x > 0.0 {
                        x.powf(y)
                    } else if x == 0.0 && y > 0.0 {
                        0.0
                    } else if y.fract() == 0.0 && y.abs() <= 1024.0 && x != 0.0 {
                        x.powi(y as i32)
                    } else {
                        f64::NAN
                    }
                }),
            },
            Expr::Call(f, args) => {
                let Some(first) = args.first() else {
                    return vec![f64::NAN; n];
                };
                let x = many(first);
                match f {
                    Func::Sin => un(x, f64::sin),
                    Func::Cos => un(x, f64::cos),
                    Func::Tan => un(x, f64::tan),
                    Func::Cot => un(x, |x| x.cos() / x.sin()),
                    Func::Sec => un(x, |x| x.cos().recip()),
                    Func::Csc => un(x, |x| x.sin().recip()),
                    Func::Asin => un(x, f64::asin),
                    Func::Acos => un(x, f64::acos),
                    Func::Atan => un(x, f64::atan),
                    Func::Sqrt => un(x, f64::sqrt),
                    Func::Exp => un(x, f64::exp),
                    Func::Ln => un(x, |x| if x <= 0.0 { f64::NAN } else { x.ln() }),
                    Func::Abs => un(x, f64::abs),
                    Func::Atan2 => match args.get(1) {
                        Some(second) => bin(x, many(second), |y, x| {
                            if y == 0.0 && x == 0.0 {
                                f64::NAN
                            } else {
                                y.atan2(x)
                            }
                        }),
                        None => vec![f64::NAN; n],
                    },
                }
            }
        }
    }

    /// True when the expression uses no slot (a constant).
    pub fn is_constant(&self) -> bool {
        match self {
            Expr::Num(_) => true,
            Expr::Var(_) => false,
            Expr::Neg(a) => a.is_constant(),
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
                a.is_constant() && b.is_constant()
            }
            Expr::Pow(a, b) => a.is_constant() && b.is_constant(),
            Expr::Call(_, args) => args.iter().all(Expr::is_constant),
        }
    }
}

fn push_name(out: &mut Vec<String>, n: &str) {
    if n != "deg" && n != "pi" && !out.iter().any(|m| m == n) {
        out.push(n.to_string());
    }
}

/// Parses and evaluates an expression that uses no names (e.g. a `--set` value like `45 deg`).
///
/// # Errors
/// A message with the position when it does not parse or is undefined.
pub fn eval_constant(src: &str) -> Result<f64, String> {
    let e = Expr::parse(src, &|_| None).map_err(|e| e.to_string())?;
    e.eval::<f64>(&[]).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    #[test]
    fn eval_many_is_eval_at_every_point() {
        // finite where eval succeeds and equal to it; not finite where eval fails
        let names = ["a", "b"];
        let resolve = |n: &str| names.iter().position(|m| *m == n);
        let a: Vec<f64> = (0..41).map(|i| -2.0 + 0.1 * i as f64).collect();
        let b: Vec<f64> = (0..41).map(|i| 1.5 - 0.075 * i as f64).collect();
        for src in [
            "a/b",
            "sqrt(a)",
            "ln(b)",
            "asin(a)",
            "acos(b/2)",
            "atan2(a, b)",
            "a^b",
            "b^0.5",
            "tan(a)*cot(b)",
            "sec(a) + csc(b)",
            "(a - 1)^-2",
            "abs(a)^(1/3)",
            "exp(a)/b",
            "-a^2",
        ] {
            let e = Expr::parse(src, &resolve).unwrap();
            let many = e.eval_many(&[&a, &b], a.len());
            for k in 0..a.len() {
                match e.eval::<f64>(&[a[k], b[k]]) {
                    Ok(v) => assert!(
                        many[k].is_finite() && (many[k] - v).abs() <= 1e-12 * v.abs().max(1.0),
                        "{src} at {k}: {} vs {v}",
                        many[k]
                    ),
                    Err(_) => assert!(
                        !many[k].is_finite(),
                        "{src} at {k}: {} but eval fails",
                        many[k]
                    ),
                }
            }
        }
    }

    use super::*;

    fn ev(src: &str) -> Result<f64, String> {
        let names = ["a", "b", "x"];
        let e =
            Expr::parse(src, &|n| names.iter().position(|m| *m == n)).map_err(|e| e.to_string())?;
        e.eval(&[2.0, 3.0, 0.5]).map_err(|e| e.to_string())
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(ev("1 + 2 * 3").unwrap(), 7.0);
        assert_eq!(ev("2 ^ 3 ^ 2").unwrap(), 512.0);
        assert_eq!(ev("-2 ^ 2").unwrap(), -4.0);
        assert_eq!(ev("2 ^ -1").unwrap(), 0.5);
        assert_eq!(ev("a - b - 1").unwrap(), -2.0);
        assert_eq!(ev("a / b * 3").unwrap(), 2.0);
        assert_eq!(ev("(a + b) * 2").unwrap(), 10.0);
        assert_eq!(ev("1e-3 * 1E3").unwrap(), 1.0);
    }

    #[test]
    fn degrees_and_functions() {
        assert!((ev("30 deg").unwrap() - std::f64::consts::PI / 6.0).abs() < 1e-15);
        assert!((ev("sin(30 deg)").unwrap() - 0.5).abs() < 1e-15);
        assert!((ev("(a + 28) deg").unwrap() - 30f64.to_radians()).abs() < 1e-15);
        assert!((ev("atan2(1, 1)").unwrap() - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        assert!((ev("cot(pi/4)").unwrap() - 1.0).abs() < 1e-15);
        assert!((ev("ln(exp(b))").unwrap() - 3.0).abs() < 1e-15);
        assert_eq!(ev("abs(-a) + sqrt(16)").unwrap(), 6.0);
    }

    #[test]
    fn errors_say_where_and_what() {
        let e = ev("1 + * 2").unwrap_err();
        assert!(
            e.contains("position 5") && e.contains("expected a number"),
            "{e}"
        );
        let e = ev("(a + b").unwrap_err();
        assert!(e.contains("expected ')'"), "{e}");
        let e = ev("a + zz").unwrap_err();
        assert!(
            e.contains("unknown name 'zz'") && e.contains("position 5"),
            "{e}"
        );
        let e = ev("foo(1)").unwrap_err();
        assert!(e.contains("unknown function 'foo'"), "{e}");
        let e = ev("atan2(1)").unwrap_err();
        assert!(e.contains("takes 2 arguments"), "{e}");
        assert!(ev("a / (b - 3)").unwrap_err().contains("division by zero"));
        assert!(ev("sqrt(-a)").unwrap_err().contains("sqrt of a negative"));
        assert!(ev("asin(a)").unwrap_err().contains("outside [-1, 1]"));
        assert!(ev("1 2").unwrap_err().contains("after the end"));
        assert!(ev("").unwrap_err().contains("unexpected end"));
        assert!(ev("a $ b")
            .unwrap_err()
            .contains("unexpected character '$'"));
    }

    #[test]
    fn deep_nesting_is_refused_not_overflowed() {
        let deep = "(".repeat(10_000) + "1" + &")".repeat(10_000);
        assert!(ev(&deep).unwrap_err().contains("longer than"));
        let deep = "(".repeat(1000) + "1" + &")".repeat(1000);
        assert!(ev(&deep).unwrap_err().contains("nested deeper"));
        let minus = "-".repeat(1000) + "1";
        assert!(ev(&minus).unwrap_err().contains("nested deeper"));
        let chain = vec!["a"; 1500].join("+");
        assert!(ev(&chain).unwrap_err().contains("chain"));
    }

    #[test]
    fn dual_numbers_give_exact_derivatives() {
        use num_dual::Dual64;
        let e = Expr::parse("c*x^2 + sin(x)", &|n| match n {
            "c" => Some(0),
            "x" => Some(1),
            _ => None,
        })
        .unwrap();
        let x = 0.7;
        let v = e.eval(&[Dual64::from(0.5), Dual64::new(x, 1.0)]).unwrap();
        assert!((v.eps - (2.0 * 0.5 * x + x.cos())).abs() < 1e-15);
    }

    #[test]
    fn names_are_listed() {
        assert_eq!(
            Expr::names_in("F/(2*tan(theta)) + 3 deg"),
            vec!["F".to_string(), "theta".to_string()]
        );
    }
}
