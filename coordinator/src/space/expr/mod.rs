//! The subset of R expressions that irace parameter files use in conditions, forbidden
//! expressions and dependent domains: the syntax tree, its R printer and its referenced names.
//!
//! # The language
//!
//! * Literals: numbers (`3`, `0.5`, `.5`, `1e-3`, `2L`, `Inf`), strings in single or double
//!   quotes (with the escapes `\\ \" \' \n \t \r`), `TRUE`, `FALSE` and `NA`.
//! * Parameter names: `[A-Za-z._][A-Za-z0-9._]*` (not starting with `.` and a digit), or any
//!   name in backticks (`` `9lives` ``). The printer backticks names that R would not read bare
//!   (a leading digit or `_`, a reserved word such as `TRUE` or `in`).
//! * Operators, from the loosest to the tightest binding, as in R: `|` `||`; `&` `&&`; `!`
//!   (prefix); `== != < <= > >=` (which do not chain: `a == b == c` is an error, as in R);
//!   `+ -`; `* /`; `%%` `%in%`; unary `-` and `+`. Binary operators group to the left. As in R,
//!   `!a == b` means `!(a == b)`, and a `!` in operand position takes everything up to the next
//!   `&` or `|` (`1 + !a == b` is `1 + !(a == b)`).
//! * `x %in% c(v1, v2, ...)` (a single right operand that is not `c(...)` is a one-element set).
//! * Functions: `as.numeric(x)`, `as.integer(x)`, `is.na(x)`, `min(...)`, `max(...)`,
//!   `round(x)`, `round(x, digits)`, `floor(x)`, `ceiling(x)`, `trunc(x)`.
//!
//! `&&` and `||` mean the same as `&` and `|` on the single values used here (irace 4.x rewrites
//! them), so the tree has one node for each pair and prints `&` and `|`.
//!
//! The parser ([`parse_expr`]) folds a minus sign written directly before a number into a
//! negative literal. The printer ([`Expr`]'s `Display`) writes the fewest parentheses that make
//! the parser rebuild the same tree, for every tree without NaN literals (within the parser's
//! limits [`MAX_NESTING`] and [`MAX_DEPTH`]).

mod eval;
mod lex;
mod parse;
mod print;

pub use eval::EvalValue;
pub use parse::parse_expr;
pub use print::fmt_number;

/// Deepest expression tree that the parser accepts (levels of nodes).
pub const MAX_DEPTH: usize = 200;
/// Most nested parentheses, calls and prefix operators that the parser accepts.
pub const MAX_NESTING: usize = 64;

/// An expression tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number (R's integer and double literals are both numbers here).
    Num(f64),
    /// A string literal.
    Str(String),
    /// `TRUE` or `FALSE`.
    Bool(bool),
    /// `NA`.
    Na,
    /// A parameter's value (NA when the parameter is inactive or not yet set).
    Param(String),
    /// `!x`.
    Not(Box<Expr>),
    /// `-x` (a minus before a number literal is parsed as a negative [`Expr::Num`] instead).
    Neg(Box<Expr>),
    /// A binary operation.
    Binary {
        /// The operator.
        op: BinOp,
        /// The left operand.
        lhs: Box<Expr>,
        /// The right operand.
        rhs: Box<Expr>,
    },
    /// `value %in% c(set...)`.
    In {
        /// The value looked up.
        value: Box<Expr>,
        /// The elements of the set.
        set: Vec<Expr>,
    },
    /// A function call.
    Call {
        /// The function.
        func: Func,
        /// Its arguments (their number is checked by the parser).
        args: Vec<Expr>,
    },
}

/// A binary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `|` (and `||`).
    Or,
    /// `&` (and `&&`).
    And,
    /// `==`.
    Eq,
    /// `!=`.
    Ne,
    /// `<`.
    Lt,
    /// `<=`.
    Le,
    /// `>`.
    Gt,
    /// `>=`.
    Ge,
    /// `+`.
    Add,
    /// `-`.
    Sub,
    /// `*`.
    Mul,
    /// `/`.
    Div,
    /// `%%` (R's modulo: the result has the sign of the divisor).
    Mod,
}

impl BinOp {
    /// Every operator, for generators and tables.
    pub const ALL: [BinOp; 13] = [
        BinOp::Or,
        BinOp::And,
        BinOp::Eq,
        BinOp::Ne,
        BinOp::Lt,
        BinOp::Le,
        BinOp::Gt,
        BinOp::Ge,
        BinOp::Add,
        BinOp::Sub,
        BinOp::Mul,
        BinOp::Div,
        BinOp::Mod,
    ];

    /// The operator as R writes it.
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Or => "|",
            BinOp::And => "&",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Mod => "%%",
        }
    }

    /// Whether this is one of the six comparisons.
    pub fn is_comparison(self) -> bool {
        matches!(
            self,
            BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge
        )
    }

    /// Whether this is one of the five arithmetic operators.
    pub fn is_arithmetic(self) -> bool {
        matches!(
            self,
            BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div | BinOp::Mod
        )
    }

    /// Binding strength (higher binds tighter), see [`Expr::precedence`].
    fn precedence(self) -> u8 {
        match self {
            BinOp::Or => 1,
            BinOp::And => 2,
            BinOp::Add | BinOp::Sub => 5,
            BinOp::Mul | BinOp::Div => 6,
            BinOp::Mod => 7,
            _ => 4,
        }
    }
}

/// A function that expressions may call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    /// `as.numeric(x)`: strings are parsed as numbers (NA when they are not), TRUE is 1.
    AsNumeric,
    /// `as.integer(x)`: as `as.numeric`, then truncated toward zero.
    AsInteger,
    /// `is.na(x)`.
    IsNa,
    /// `min(a, ...)`, one argument or more.
    Min,
    /// `max(a, ...)`, one argument or more.
    Max,
    /// `round(x)` or `round(x, digits)`, halves to even as R does.
    Round,
    /// `floor(x)`.
    Floor,
    /// `ceiling(x)`.
    Ceiling,
    /// `trunc(x)`.
    Trunc,
}

impl Func {
    /// Every function, for generators and messages.
    pub const ALL: [Func; 9] = [
        Func::AsNumeric,
        Func::AsInteger,
        Func::IsNa,
        Func::Min,
        Func::Max,
        Func::Round,
        Func::Floor,
        Func::Ceiling,
        Func::Trunc,
    ];

    /// The R name.
    pub fn name(self) -> &'static str {
        match self {
            Func::AsNumeric => "as.numeric",
            Func::AsInteger => "as.integer",
            Func::IsNa => "is.na",
            Func::Min => "min",
            Func::Max => "max",
            Func::Round => "round",
            Func::Floor => "floor",
            Func::Ceiling => "ceiling",
            Func::Trunc => "trunc",
        }
    }

    /// The function with this R name.
    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The allowed numbers of arguments, inclusive (`usize::MAX` for "any").
    pub fn arity(self) -> (usize, usize) {
        match self {
            Func::Min | Func::Max => (1, usize::MAX),
            Func::Round => (1, 2),
            _ => (1, 1),
        }
    }

    /// Whether the function may appear in a dependent domain (it maps numbers to numbers).
    pub fn is_arithmetic(self) -> bool {
        self != Func::IsNa
    }
}

impl Expr {
    /// A parameter reference.
    pub fn param(name: &str) -> Expr {
        Expr::Param(name.to_owned())
    }

    /// A binary operation.
    pub fn binary(op: BinOp, lhs: Expr, rhs: Expr) -> Expr {
        Expr::Binary {
            op,
            lhs: Box::new(lhs),
            rhs: Box::new(rhs),
        }
    }

    /// The referenced parameter names, each once, in order of first appearance.
    pub fn names(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.visit(&mut |e| {
            if let Expr::Param(n) = e
                && !out.contains(n)
            {
                out.push(n.clone());
            }
        });
        out
    }

    /// Whether the expression uses only numbers, parameters, unary minus, the arithmetic
    /// operators and the arithmetic functions (what a dependent domain may use).
    pub fn is_arithmetic(&self) -> bool {
        let mut ok = true;
        self.visit(&mut |e| {
            ok &= match e {
                Expr::Num(_) | Expr::Param(_) | Expr::Neg(_) => true,
                Expr::Binary { op, .. } => op.is_arithmetic(),
                Expr::Call { func, .. } => func.is_arithmetic(),
                _ => false,
            }
        });
        ok
    }

    /// Calls `f` on this node and every node below it, parents first.
    pub fn visit(&self, f: &mut impl FnMut(&Expr)) {
        f(self);
        match self {
            Expr::Not(x) | Expr::Neg(x) => x.visit(f),
            Expr::Binary { lhs, rhs, .. } => {
                lhs.visit(f);
                rhs.visit(f);
            }
            Expr::In { value, set } => {
                value.visit(f);
                set.iter().for_each(|e| e.visit(f));
            }
            Expr::Call { args, .. } => args.iter().for_each(|e| e.visit(f)),
            Expr::Num(_) | Expr::Str(_) | Expr::Bool(_) | Expr::Na | Expr::Param(_) => {}
        }
    }
}
