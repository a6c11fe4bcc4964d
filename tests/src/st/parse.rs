//! Lexer and recursive-descent parser of the emitted ST subset (see the module docs).

use std::fmt;

/// Where and why the source is not in the subset.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    pub line: usize,
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ParseError {}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    /// An identifier or keyword, in upper case (ST is case-insensitive).
    Word(String),
    Int(i64),
    /// A real literal as written (`digits.digits[E[+-]digits]`).
    Real(String),
    /// `:= .. <= >= <>` or one punctuation character.
    Sym(&'static str),
    End,
}

/// Tokens with their line numbers. Comments `(* ... *)` (not nested) and `// ...` are
/// skipped; anything else outside the subset is an error.
fn lex(src: &str) -> Result<Vec<(Tok, usize)>, ParseError> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line = 1;
    let err = |line, message: String| Err(ParseError { line, message });
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line += 1;
            i += 1;
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if b[i..].starts_with(b"(*") {
            let start = line;
            i += 2;
            loop {
                if i + 1 >= b.len() {
                    return err(start, "unterminated comment".into());
                }
                if b[i..].starts_with(b"(*") {
                    return err(line, "nested comment".into());
                }
                if b[i..].starts_with(b"*)") {
                    i += 2;
                    break;
                }
                if b[i] == b'\n' {
                    line += 1;
                }
                i += 1;
            }
        } else if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            let word = &src[start..i];
            if word.contains("__") || word.ends_with('_') {
                return err(line, format!("{word} is not an IEC 61131-3 identifier"));
            }
            out.push((Tok::Word(word.to_ascii_uppercase()), line));
        } else if c.is_ascii_digit() {
            let start = i;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            // A real literal has a point followed by a digit (`0..3` is a range).
            if i + 1 < b.len() && b[i] == b'.' && b[i + 1].is_ascii_digit() {
                i += 1;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
                if i < b.len() && (b[i] == b'E' || b[i] == b'e') {
                    i += 1;
                    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
                        i += 1;
                    }
                    let digits = i;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                    if digits == i {
                        return err(line, "exponent without digits".into());
                    }
                }
                out.push((Tok::Real(src[start..i].to_string()), line));
            } else {
                if i < b.len() && (b[i].is_ascii_alphabetic() || b[i] == b'_' || b[i] == b'#') {
                    return err(line, format!("unsupported literal at {}", &src[start..=i]));
                }
                let v = src[start..i].parse::<i64>().map_err(|e| ParseError {
                    line,
                    message: format!("integer literal: {e}"),
                })?;
                out.push((Tok::Int(v), line));
            }
        } else {
            let two = if i + 1 < b.len() { &src[i..i + 2] } else { "" };
            let sym: &'static str = match two {
                ":=" => ":=",
                ".." => "..",
                "<=" => "<=",
                ">=" => ">=",
                "<>" => "<>",
                _ => match c {
                    b':' => ":",
                    b';' => ";",
                    b',' => ",",
                    b'[' => "[",
                    b']' => "]",
                    b'(' => "(",
                    b')' => ")",
                    b'+' => "+",
                    b'-' => "-",
                    b'*' => "*",
                    b'/' => "/",
                    b'<' => "<",
                    b'>' => ">",
                    b'=' => "=",
                    _ => {
                        return err(
                            line,
                            format!("character {:?} outside the subset", c as char),
                        )
                    }
                },
            };
            i += sym.len();
            out.push((Tok::Sym(sym), line));
        }
    }
    out.push((Tok::End, line));
    Ok(out)
}

/// An elementary type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elem {
    Bool,
    Int,
    Dint,
    Usint,
    Uint,
    Udint,
    Real,
    Lreal,
}

impl Elem {
    fn of(word: &str) -> Option<Elem> {
        Some(match word {
            "BOOL" => Elem::Bool,
            "INT" => Elem::Int,
            "DINT" => Elem::Dint,
            "USINT" => Elem::Usint,
            "UINT" => Elem::Uint,
            "UDINT" => Elem::Udint,
            "REAL" => Elem::Real,
            "LREAL" => Elem::Lreal,
            _ => return None,
        })
    }

    /// The value range of an integer type.
    pub fn int_range(self) -> Option<(i64, i64)> {
        Some(match self {
            Elem::Int => (i16::MIN as i64, i16::MAX as i64),
            Elem::Dint => (i32::MIN as i64, i32::MAX as i64),
            Elem::Usint => (0, u8::MAX as i64),
            Elem::Uint => (0, u16::MAX as i64),
            Elem::Udint => (0, u32::MAX as i64),
            _ => return None,
        })
    }
}

/// Where a variable is declared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    Input,
    Output,
    Constant,
    Var,
}

/// A literal, possibly negated (initial values).
#[derive(Debug, Clone, PartialEq)]
pub enum Literal {
    Int(i64),
    /// The text as written, with its sign.
    Real(String),
    Bool(bool),
}

/// One declared variable.
#[derive(Debug, Clone)]
pub struct VarDecl {
    pub name: String,
    pub section: Section,
    pub elem: Elem,
    /// Inclusive bounds per dimension; empty for a scalar.
    pub dims: Vec<(i64, i64)>,
    /// The initial value(s): one for a scalar, the element list for an array.
    pub init: Option<Vec<Literal>>,
    pub line: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    And,
    Xor,
    Or,
}

#[derive(Debug, Clone)]
pub enum Expr {
    Lit(Literal),
    /// A variable or an array element (no indices: the whole variable).
    Var {
        name: String,
        index: Vec<Expr>,
        line: usize,
    },
    Neg(Box<Expr>),
    Not(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
}

#[derive(Debug, Clone)]
pub enum Stmt {
    Assign {
        name: String,
        index: Vec<Expr>,
        value: Expr,
        line: usize,
    },
    If {
        branches: Vec<(Expr, Vec<Stmt>)>,
        otherwise: Vec<Stmt>,
    },
    For {
        var: String,
        from: Expr,
        to: Expr,
        by: Option<Expr>,
        body: Vec<Stmt>,
        line: usize,
    },
    Exit,
}

/// A parsed function block.
#[derive(Debug, Clone)]
pub struct FunctionBlock {
    pub name: String,
    pub vars: Vec<VarDecl>,
    pub body: Vec<Stmt>,
}

struct Parser {
    toks: Vec<(Tok, usize)>,
    pos: usize,
}

type PResult<T> = Result<T, ParseError>;

impl Parser {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].0
    }

    fn line(&self) -> usize {
        self.toks[self.pos].1
    }

    fn fail<T>(&self, what: &str) -> PResult<T> {
        Err(ParseError {
            line: self.line(),
            message: format!("expected {what}, found {:?}", self.peek()),
        })
    }

    fn next(&mut self) -> Tok {
        let t = self.toks[self.pos].0.clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn is_word(&self, w: &str) -> bool {
        matches!(self.peek(), Tok::Word(x) if x == w)
    }

    fn is_sym(&self, s: &str) -> bool {
        matches!(self.peek(), Tok::Sym(x) if *x == s)
    }

    fn word(&mut self, w: &str) -> PResult<()> {
        if self.is_word(w) {
            self.next();
            Ok(())
        } else {
            self.fail(w)
        }
    }

    fn sym(&mut self, s: &str) -> PResult<()> {
        if self.is_sym(s) {
            self.next();
            Ok(())
        } else {
            self.fail(s)
        }
    }

    /// An identifier that is not a keyword of the subset.
    fn ident(&mut self) -> PResult<String> {
        match self.peek().clone() {
            Tok::Word(w) if !is_keyword(&w) => {
                self.next();
                Ok(w)
            }
            _ => self.fail("an identifier"),
        }
    }

    fn int(&mut self) -> PResult<i64> {
        let neg = if self.is_sym("-") {
            self.next();
            true
        } else {
            false
        };
        match self.next() {
            Tok::Int(v) => Ok(if neg { -v } else { v }),
            _ => {
                self.pos -= 1;
                self.fail("an integer")
            }
        }
    }

    fn literal(&mut self) -> PResult<Literal> {
        let neg = if self.is_sym("-") {
            self.next();
            true
        } else {
            false
        };
        let lit = match self.next() {
            Tok::Int(v) => Literal::Int(if neg { -v } else { v }),
            Tok::Real(s) => Literal::Real(if neg { format!("-{s}") } else { s }),
            Tok::Word(w) if !neg && (w == "TRUE" || w == "FALSE") => Literal::Bool(w == "TRUE"),
            _ => {
                self.pos -= 1;
                return self.fail("a literal");
            }
        };
        Ok(lit)
    }

    fn function_block(&mut self) -> PResult<FunctionBlock> {
        self.word("FUNCTION_BLOCK")?;
        let name = self.ident()?;
        let mut vars = Vec::new();
        loop {
            let section = if self.is_word("VAR_INPUT") {
                Section::Input
            } else if self.is_word("VAR_OUTPUT") {
                Section::Output
            } else if self.is_word("VAR") {
                Section::Var
            } else {
                break;
            };
            self.next();
            let section = if section == Section::Var && self.is_word("CONSTANT") {
                self.next();
                Section::Constant
            } else {
                section
            };
            while !self.is_word("END_VAR") {
                vars.push(self.var_decl(section)?);
            }
            self.next();
        }
        let body = self.statements(&["END_FUNCTION_BLOCK"])?;
        self.word("END_FUNCTION_BLOCK")?;
        Ok(FunctionBlock { name, vars, body })
    }

    fn var_decl(&mut self, section: Section) -> PResult<VarDecl> {
        let line = self.line();
        let name = self.ident()?;
        self.sym(":")?;
        let mut dims = Vec::new();
        if self.is_word("ARRAY") {
            self.next();
            self.sym("[")?;
            loop {
                let lo = self.int()?;
                self.sym("..")?;
                let hi = self.int()?;
                if hi < lo {
                    return self.fail("a non-empty subrange");
                }
                dims.push((lo, hi));
                if self.is_sym(",") {
                    self.next();
                } else {
                    break;
                }
            }
            self.sym("]")?;
            self.word("OF")?;
        }
        let elem = match self.next() {
            Tok::Word(w) => Elem::of(&w),
            _ => None,
        };
        let Some(elem) = elem else {
            self.pos -= 1;
            return self.fail("an elementary type of the subset");
        };
        let init = if self.is_sym(":=") {
            self.next();
            if dims.is_empty() {
                Some(vec![self.literal()?])
            } else {
                self.sym("[")?;
                let mut list = vec![self.literal()?];
                while self.is_sym(",") {
                    self.next();
                    list.push(self.literal()?);
                }
                self.sym("]")?;
                Some(list)
            }
        } else {
            None
        };
        self.sym(";")?;
        Ok(VarDecl {
            name,
            section,
            elem,
            dims,
            init,
            line,
        })
    }

    /// Statements up to one of the `ends` keywords (not consumed).
    fn statements(&mut self, ends: &[&str]) -> PResult<Vec<Stmt>> {
        let mut out = Vec::new();
        while !ends.iter().any(|e| self.is_word(e)) {
            out.push(self.statement()?);
            self.sym(";")?;
        }
        Ok(out)
    }

    fn statement(&mut self) -> PResult<Stmt> {
        let line = self.line();
        if self.is_word("IF") {
            self.next();
            let mut branches = Vec::new();
            let cond = self.expr()?;
            self.word("THEN")?;
            let body = self.statements(&["ELSIF", "ELSE", "END_IF"])?;
            branches.push((cond, body));
            let mut otherwise = Vec::new();
            loop {
                if self.is_word("ELSIF") {
                    self.next();
                    let cond = self.expr()?;
                    self.word("THEN")?;
                    let body = self.statements(&["ELSIF", "ELSE", "END_IF"])?;
                    branches.push((cond, body));
                } else if self.is_word("ELSE") {
                    self.next();
                    otherwise = self.statements(&["END_IF"])?;
                } else {
                    break;
                }
            }
            self.word("END_IF")?;
            return Ok(Stmt::If {
                branches,
                otherwise,
            });
        }
        if self.is_word("FOR") {
            self.next();
            let var = self.ident()?;
            self.sym(":=")?;
            let from = self.expr()?;
            self.word("TO")?;
            let to = self.expr()?;
            let by = if self.is_word("BY") {
                self.next();
                Some(self.expr()?)
            } else {
                None
            };
            self.word("DO")?;
            let body = self.statements(&["END_FOR"])?;
            self.word("END_FOR")?;
            return Ok(Stmt::For {
                var,
                from,
                to,
                by,
                body,
                line,
            });
        }
        if self.is_word("EXIT") {
            self.next();
            return Ok(Stmt::Exit);
        }
        let name = self.ident()?;
        let index = self.index()?;
        self.sym(":=")?;
        let value = self.expr()?;
        Ok(Stmt::Assign {
            name,
            index,
            value,
            line,
        })
    }

    fn index(&mut self) -> PResult<Vec<Expr>> {
        let mut index = Vec::new();
        if self.is_sym("[") {
            self.next();
            index.push(self.expr()?);
            while self.is_sym(",") {
                self.next();
                index.push(self.expr()?);
            }
            self.sym("]")?;
        }
        Ok(index)
    }

    /// Precedence, lowest first (IEC 61131-3 Table 71): OR, XOR, AND, comparison
    /// (`= <>` below `< > <= >=`), `+ -`, `* /`, unary `-`/`NOT`, primary.
    fn expr(&mut self) -> PResult<Expr> {
        self.binary(0)
    }

    fn binary(&mut self, level: usize) -> PResult<Expr> {
        const LEVELS: &[&[(&str, BinOp)]] = &[
            &[("OR", BinOp::Or)],
            &[("XOR", BinOp::Xor)],
            &[("AND", BinOp::And)],
            &[("=", BinOp::Eq), ("<>", BinOp::Ne)],
            &[
                ("<", BinOp::Lt),
                (">", BinOp::Gt),
                ("<=", BinOp::Le),
                (">=", BinOp::Ge),
            ],
            &[("+", BinOp::Add), ("-", BinOp::Sub)],
            &[("*", BinOp::Mul), ("/", BinOp::Div)],
        ];
        if level == LEVELS.len() {
            return self.unary();
        }
        let mut left = self.binary(level + 1)?;
        loop {
            let op = LEVELS[level]
                .iter()
                .find(|(s, _)| self.is_word(s) || self.is_sym(s))
                .map(|&(_, op)| op);
            let Some(op) = op else {
                return Ok(left);
            };
            self.next();
            let right = self.binary(level + 1)?;
            left = Expr::Bin(op, Box::new(left), Box::new(right));
        }
    }

    fn unary(&mut self) -> PResult<Expr> {
        if self.is_sym("-") {
            self.next();
            return Ok(Expr::Neg(Box::new(self.unary()?)));
        }
        if self.is_word("NOT") {
            self.next();
            return Ok(Expr::Not(Box::new(self.unary()?)));
        }
        let line = self.line();
        match self.peek().clone() {
            Tok::Int(v) => {
                self.next();
                Ok(Expr::Lit(Literal::Int(v)))
            }
            Tok::Real(s) => {
                self.next();
                Ok(Expr::Lit(Literal::Real(s)))
            }
            Tok::Word(w) if w == "TRUE" || w == "FALSE" => {
                self.next();
                Ok(Expr::Lit(Literal::Bool(w == "TRUE")))
            }
            Tok::Sym("(") => {
                self.next();
                let e = self.expr()?;
                self.sym(")")?;
                Ok(e)
            }
            Tok::Word(_) => {
                let name = self.ident()?;
                let index = self.index()?;
                Ok(Expr::Var { name, index, line })
            }
            _ => self.fail("an operand"),
        }
    }
}

/// The keywords of the subset and those it refuses (a name that is one of them is not
/// an identifier).
fn is_keyword(w: &str) -> bool {
    matches!(
        w,
        "FUNCTION_BLOCK"
            | "END_FUNCTION_BLOCK"
            | "FUNCTION"
            | "END_FUNCTION"
            | "PROGRAM"
            | "VAR"
            | "VAR_INPUT"
            | "VAR_OUTPUT"
            | "VAR_IN_OUT"
            | "VAR_TEMP"
            | "VAR_GLOBAL"
            | "CONSTANT"
            | "END_VAR"
            | "ARRAY"
            | "OF"
            | "IF"
            | "THEN"
            | "ELSIF"
            | "ELSE"
            | "END_IF"
            | "FOR"
            | "TO"
            | "BY"
            | "DO"
            | "END_FOR"
            | "WHILE"
            | "REPEAT"
            | "EXIT"
            | "RETURN"
            | "AND"
            | "OR"
            | "XOR"
            | "NOT"
            | "MOD"
            | "TRUE"
            | "FALSE"
            | "STEP"
            | "BOOL"
            | "INT"
            | "DINT"
            | "USINT"
            | "UINT"
            | "UDINT"
            | "REAL"
            | "LREAL"
    )
}

/// The function blocks of `src`, which must hold nothing else.
pub fn parse(src: &str) -> Result<Vec<super::parse::FunctionBlock>, ParseError> {
    let mut p = Parser {
        toks: lex(src)?,
        pos: 0,
    };
    let mut out = Vec::new();
    while *p.peek() != Tok::End {
        out.push(p.function_block()?);
    }
    if out.is_empty() {
        return p.fail("a FUNCTION_BLOCK");
    }
    Ok(out)
}
