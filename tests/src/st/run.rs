//! Name resolution, static checks and execution of a parsed function block.

use std::collections::HashMap;
use std::fmt;

use super::parse::{BinOp, Elem, Expr, FunctionBlock, Literal, Section, Stmt};

/// A static or dynamic error of the emitted ST (a test failure).
#[derive(Debug, Clone, PartialEq)]
pub struct RunError(pub String);

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RunError {}

type RResult<T> = Result<T, RunError>;

fn fail<T>(msg: String) -> RResult<T> {
    Err(RunError(msg))
}

/// A value of an elementary type: integers of every type as i64 (range-checked on every
/// store), REAL as f32, LREAL as f64.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Val {
    B(bool),
    I(i64),
    R(f32),
    L(f64),
}

/// The static type of an expression; a literal without context is `AnyReal`/`AnyInt`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ty {
    Bool,
    Int,
    Real,
    Lreal,
    AnyInt,
    AnyReal,
}

fn ty_of(elem: Elem) -> Ty {
    match elem {
        Elem::Bool => Ty::Bool,
        Elem::Real => Ty::Real,
        Elem::Lreal => Ty::Lreal,
        _ => Ty::Int,
    }
}

struct Slot {
    name: String,
    section: Section,
    elem: Elem,
    dims: Vec<(i64, i64)>,
    data: Vec<Val>,
}

impl Slot {
    fn len(&self) -> usize {
        self.dims
            .iter()
            .map(|(lo, hi)| (hi - lo + 1) as usize)
            .product()
    }
}

#[derive(Debug)]
enum CExpr {
    Const(Val),
    Load(usize),
    LoadIdx(usize, Vec<CExpr>, usize),
    Neg(Box<CExpr>),
    Not(Box<CExpr>),
    Bin(BinOp, Box<CExpr>, Box<CExpr>),
}

#[derive(Debug)]
enum CStmt {
    Assign {
        slot: usize,
        index: Vec<CExpr>,
        value: CExpr,
        line: usize,
    },
    If {
        branches: Vec<(CExpr, Vec<CStmt>)>,
        otherwise: Vec<CStmt>,
    },
    For {
        slot: usize,
        from: CExpr,
        to: CExpr,
        by: CExpr,
        body: Vec<CStmt>,
        line: usize,
    },
    Exit,
}

enum Flow {
    Normal,
    Exit,
}

/// An instance of a function block: its variables, kept between calls.
pub struct Instance {
    pub name: String,
    slots: Vec<Slot>,
    names: HashMap<String, usize>,
    body: Vec<CStmt>,
    /// Statements executed by the last call.
    pub executed: u64,
}

/// The literal `lit` stored as `elem`, exactly as written (a REAL literal read as f32).
fn literal_value(lit: &Literal, elem: Elem, what: &str) -> RResult<Val> {
    match (lit, ty_of(elem)) {
        (Literal::Bool(b), Ty::Bool) => Ok(Val::B(*b)),
        (Literal::Int(v), Ty::Int) => {
            let (lo, hi) = elem.int_range().expect("an integer type");
            if *v < lo || *v > hi {
                return fail(format!("{what}: {v} is outside {elem:?}"));
            }
            Ok(Val::I(*v))
        }
        (Literal::Real(s), Ty::Real) => s
            .parse::<f32>()
            .map(Val::R)
            .map_err(|e| RunError(format!("{what}: {s}: {e}"))),
        (Literal::Real(s), Ty::Lreal) => s
            .parse::<f64>()
            .map(Val::L)
            .map_err(|e| RunError(format!("{what}: {s}: {e}"))),
        _ => fail(format!("{what}: literal {lit:?} does not fit {elem:?}")),
    }
}

fn zero(elem: Elem) -> Val {
    match ty_of(elem) {
        Ty::Bool => Val::B(false),
        Ty::Real => Val::R(0.0),
        Ty::Lreal => Val::L(0.0),
        _ => Val::I(0),
    }
}

/// Compilation context: the slots, and the FOR control variables in scope.
struct Ctx<'a> {
    slots: &'a [Slot],
    names: &'a HashMap<String, usize>,
    loop_vars: Vec<usize>,
}

impl Ctx<'_> {
    fn slot(&self, name: &str, line: usize) -> RResult<usize> {
        self.names
            .get(name)
            .copied()
            .ok_or_else(|| RunError(format!("line {line}: {name} is not declared")))
    }

    /// `e` compiled, with its type.
    fn expr(&self, e: &Expr) -> RResult<(CExpr, Ty)> {
        Ok(match e {
            Expr::Lit(Literal::Bool(b)) => (CExpr::Const(Val::B(*b)), Ty::Bool),
            Expr::Lit(Literal::Int(v)) => (CExpr::Const(Val::I(*v)), Ty::AnyInt),
            Expr::Lit(Literal::Real(s)) => {
                // Kept as f64 until the context gives its type (see `coerce`).
                let v = s
                    .parse::<f64>()
                    .map_err(|e| RunError(format!("{s}: {e}")))?;
                (CExpr::Const(Val::L(v)), Ty::AnyReal)
            }
            Expr::Var { name, index, line } => {
                let slot = self.slot(name, *line)?;
                let s = &self.slots[slot];
                let ty = ty_of(s.elem);
                if index.is_empty() {
                    if !s.dims.is_empty() {
                        return fail(format!("line {line}: array {name} used as a scalar"));
                    }
                    (CExpr::Load(slot), ty)
                } else {
                    if index.len() != s.dims.len() {
                        return fail(format!(
                            "line {line}: {name} has {} dimensions, indexed with {}",
                            s.dims.len(),
                            index.len()
                        ));
                    }
                    let mut idx = Vec::new();
                    for i in index {
                        let (c, t) = self.expr(i)?;
                        if !matches!(t, Ty::Int | Ty::AnyInt) {
                            return fail(format!("line {line}: index of {name} is not an integer"));
                        }
                        idx.push(c);
                    }
                    (CExpr::LoadIdx(slot, idx, *line), ty)
                }
            }
            Expr::Neg(x) => {
                let (c, t) = self.expr(x)?;
                if t == Ty::Bool {
                    return fail("negation of a BOOL".into());
                }
                if let CExpr::Const(v) = c {
                    // A negative literal keeps its literal type.
                    let v = match v {
                        Val::I(i) => Val::I(-i),
                        Val::L(f) => Val::L(-f),
                        other => other,
                    };
                    return Ok((CExpr::Const(v), t));
                }
                (CExpr::Neg(Box::new(c)), t)
            }
            Expr::Not(x) => {
                let (c, t) = self.expr(x)?;
                if t != Ty::Bool {
                    return fail("NOT of a non-BOOL".into());
                }
                (CExpr::Not(Box::new(c)), Ty::Bool)
            }
            Expr::Bin(op, l, r) => {
                let (cl, tl) = self.expr(l)?;
                let (cr, tr) = self.expr(r)?;
                let t = unify(tl, tr)
                    .ok_or_else(|| RunError(format!("{op:?} of {tl:?} and {tr:?}")))?;
                let (cl, cr) = (coerce(cl, tl, t)?, coerce(cr, tr, t)?);
                let logical = matches!(op, BinOp::And | BinOp::Or | BinOp::Xor);
                let comparison = matches!(
                    op,
                    BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge
                );
                if logical != (t == Ty::Bool) && !(comparison && t == Ty::Bool) {
                    return fail(format!("{op:?} of {t:?}"));
                }
                let out = if logical || comparison { Ty::Bool } else { t };
                (CExpr::Bin(*op, Box::new(cl), Box::new(cr)), out)
            }
        })
    }

    /// Whether `e` is a constant expression (literals and CONSTANT scalars).
    fn is_constant(&self, e: &Expr) -> bool {
        match e {
            Expr::Lit(_) => true,
            Expr::Var { name, index, .. } => {
                index.is_empty()
                    && self
                        .names
                        .get(name)
                        .is_some_and(|&s| self.slots[s].section == Section::Constant)
            }
            Expr::Neg(x) | Expr::Not(x) => self.is_constant(x),
            Expr::Bin(_, l, r) => self.is_constant(l) && self.is_constant(r),
        }
    }

    fn stmts(&mut self, body: &[Stmt], in_loop: bool) -> RResult<Vec<CStmt>> {
        body.iter().map(|s| self.stmt(s, in_loop)).collect()
    }

    fn stmt(&mut self, s: &Stmt, in_loop: bool) -> RResult<CStmt> {
        Ok(match s {
            Stmt::Assign {
                name,
                index,
                value,
                line,
            } => {
                let slot = self.slot(name, *line)?;
                let target = &self.slots[slot];
                match target.section {
                    Section::Constant => {
                        return fail(format!("line {line}: assignment to the constant {name}"))
                    }
                    Section::Input => {
                        return fail(format!("line {line}: assignment to the input {name}"))
                    }
                    _ => {}
                }
                if self.loop_vars.contains(&slot) {
                    return fail(format!(
                        "line {line}: assignment to the FOR control variable {name}"
                    ));
                }
                if index.len() != target.dims.len() {
                    return fail(format!(
                        "line {line}: {name} needs {} indices",
                        target.dims.len()
                    ));
                }
                let want = ty_of(target.elem);
                let mut idx = Vec::new();
                for i in index {
                    let (c, t) = self.expr(i)?;
                    if !matches!(t, Ty::Int | Ty::AnyInt) {
                        return fail(format!("line {line}: index of {name} is not an integer"));
                    }
                    idx.push(c);
                }
                let (c, t) = self.expr(value)?;
                if unify(want, t) != Some(want) {
                    return fail(format!("line {line}: {t:?} assigned to {name} ({want:?})"));
                }
                CStmt::Assign {
                    slot,
                    index: idx,
                    value: coerce(c, t, want)?,
                    line: *line,
                }
            }
            Stmt::If {
                branches,
                otherwise,
            } => {
                let mut out = Vec::new();
                for (cond, body) in branches {
                    let (c, t) = self.expr(cond)?;
                    if t != Ty::Bool {
                        return fail("IF condition is not BOOL".into());
                    }
                    out.push((c, self.stmts(body, in_loop)?));
                }
                CStmt::If {
                    branches: out,
                    otherwise: self.stmts(otherwise, in_loop)?,
                }
            }
            Stmt::For {
                var,
                from,
                to,
                by,
                body,
                line,
            } => {
                let slot = self.slot(var, *line)?;
                let v = &self.slots[slot];
                if v.section != Section::Var || !v.dims.is_empty() || ty_of(v.elem) != Ty::Int {
                    return fail(format!(
                        "line {line}: FOR control variable {var} must be a local integer"
                    ));
                }
                if !self.is_constant(to) || by.as_ref().is_some_and(|b| !self.is_constant(b)) {
                    return fail(format!(
                        "line {line}: FOR bounds must be constant expressions (a bounded loop)"
                    ));
                }
                let int = |ctx: &Self, e: &Expr| -> RResult<CExpr> {
                    let (c, t) = ctx.expr(e)?;
                    if !matches!(t, Ty::Int | Ty::AnyInt) {
                        return fail(format!("line {line}: FOR bound is not an integer"));
                    }
                    Ok(c)
                };
                let from = int(self, from)?;
                let to = int(self, to)?;
                let by = match by {
                    Some(b) => int(self, b)?,
                    None => CExpr::Const(Val::I(1)),
                };
                self.loop_vars.push(slot);
                let body = self.stmts(body, true)?;
                self.loop_vars.pop();
                CStmt::For {
                    slot,
                    from,
                    to,
                    by,
                    body,
                    line: *line,
                }
            }
            Stmt::Exit => {
                if !in_loop {
                    return fail("EXIT outside a loop".into());
                }
                CStmt::Exit
            }
        })
    }
}

/// The common type of two operands (a literal takes the other's type).
fn unify(a: Ty, b: Ty) -> Option<Ty> {
    use Ty::*;
    match (a, b) {
        _ if a == b => Some(a),
        (AnyInt, Int) | (Int, AnyInt) => Some(Int),
        (AnyReal, Real) | (Real, AnyReal) => Some(Real),
        (AnyReal, Lreal) | (Lreal, AnyReal) => Some(Lreal),
        _ => None,
    }
}

/// `c` of type `from` in the type `to`: a real literal is re-read in `to` (a REAL
/// literal correctly rounded to f32 from its decimal digits, via the exact f64 only
/// when that is the same; see `literal_value` for the tables).
fn coerce(c: CExpr, from: Ty, to: Ty) -> RResult<CExpr> {
    match (c, from, to) {
        (CExpr::Const(Val::L(v)), Ty::AnyReal, Ty::Real) => {
            let f = v as f32;
            if f as f64 != v {
                // The kernels' literals (0.0, 1.0) are exact; a rounded literal in code
                // would need the decimal text, which is not kept.
                return fail(format!("real literal {v} in REAL code is not exact"));
            }
            Ok(CExpr::Const(Val::R(f)))
        }
        (c, Ty::AnyReal, Ty::Lreal | Ty::AnyReal) => Ok(c),
        (c, f, t) if f == t || (f == Ty::AnyInt && t == Ty::Int) => Ok(c),
        (_, f, t) => fail(format!("{f:?} used as {t:?}")),
    }
}

impl Instance {
    /// A new instance of `fb`: variables initialised (declared values, else 0 / FALSE),
    /// the body checked.
    pub fn new(fb: &FunctionBlock) -> RResult<Instance> {
        let mut slots = Vec::new();
        let mut names = HashMap::new();
        for d in &fb.vars {
            if names.contains_key(&d.name) || d.name == fb.name {
                return fail(format!("line {}: {} declared twice", d.line, d.name));
            }
            let mut slot = Slot {
                name: d.name.clone(),
                section: d.section,
                elem: d.elem,
                dims: d.dims.clone(),
                data: Vec::new(),
            };
            let n = slot.len();
            let what = format!("line {}: {}", d.line, d.name);
            slot.data = match &d.init {
                None => {
                    if d.section == Section::Constant {
                        return fail(format!("{what}: a constant without a value"));
                    }
                    vec![zero(d.elem); n]
                }
                Some(list) => {
                    if list.len() != n {
                        return fail(format!(
                            "{what}: {} initial values for {n} elements",
                            list.len()
                        ));
                    }
                    list.iter()
                        .map(|l| literal_value(l, d.elem, &what))
                        .collect::<RResult<Vec<Val>>>()?
                }
            };
            names.insert(d.name.clone(), slots.len());
            slots.push(slot);
        }
        let mut ctx = Ctx {
            slots: &slots,
            names: &names,
            loop_vars: Vec::new(),
        };
        let body = ctx.stmts(&fb.body, false)?;
        Ok(Instance {
            name: fb.name.clone(),
            slots,
            names,
            body,
            executed: 0,
        })
    }

    fn slot_named(&self, name: &str) -> RResult<&Slot> {
        let name = name.to_ascii_uppercase();
        self.names
            .get(&name)
            .map(|&s| &self.slots[s])
            .ok_or_else(|| RunError(format!("{}: no variable {name}", self.name)))
    }

    /// Whether the function block declares `name`.
    pub fn has(&self, name: &str) -> bool {
        self.names.contains_key(&name.to_ascii_uppercase())
    }

    /// Sets the real input `name` (all its elements): each value rounded to the
    /// variable's type, as a caller's conversion would.
    pub fn set_reals(&mut self, name: &str, values: &[f64]) -> RResult<()> {
        let key = name.to_ascii_uppercase();
        let &s = self
            .names
            .get(&key)
            .ok_or_else(|| RunError(format!("no input {key}")))?;
        let slot = &mut self.slots[s];
        if slot.section != Section::Input || values.len() != slot.len() {
            return fail(format!(
                "{key} is not a real input of {} entries",
                values.len()
            ));
        }
        for (d, &v) in slot.data.iter_mut().zip(values) {
            *d = match slot.elem {
                Elem::Real => Val::R(v as f32),
                Elem::Lreal => Val::L(v),
                _ => return fail(format!("{key} is not real")),
            };
        }
        Ok(())
    }

    /// Copies the variable `name` (a `VAR` of the body, every element) from `other`, an
    /// instance of a function block that declares it alike. A harness operation, not an
    /// ST statement: the tests use it to continue one instance's kept state (an implicit
    /// law's workspace) in an instance of a variant of the same function block, as the
    /// C tests pass one workspace to two builds of a law.
    pub fn copy_var(&mut self, other: &Instance, name: &str) -> RResult<()> {
        let key = name.to_ascii_uppercase();
        let from = other.slot_named(&key)?;
        let &s = self
            .names
            .get(&key)
            .ok_or_else(|| RunError(format!("{}: no variable {key}", self.name)))?;
        let to = &mut self.slots[s];
        if to.section != Section::Var
            || from.section != Section::Var
            || to.elem != from.elem
            || to.dims != from.dims
        {
            return fail(format!(
                "{key} is not a VAR declared alike in both instances"
            ));
        }
        to.data.clone_from(&from.data);
        Ok(())
    }

    /// Sets the BOOL input `name`.
    pub fn set_bool(&mut self, name: &str, value: bool) -> RResult<()> {
        let key = name.to_ascii_uppercase();
        let &s = self
            .names
            .get(&key)
            .ok_or_else(|| RunError(format!("no input {key}")))?;
        let slot = &mut self.slots[s];
        if slot.section != Section::Input || slot.elem != Elem::Bool || !slot.dims.is_empty() {
            return fail(format!("{key} is not a BOOL input"));
        }
        slot.data[0] = Val::B(value);
        Ok(())
    }

    /// The real variable `name`, all its elements, as f64 (REAL widened exactly).
    pub fn reals(&self, name: &str) -> RResult<Vec<f64>> {
        let slot = self.slot_named(name)?;
        slot.data
            .iter()
            .map(|v| match v {
                Val::R(f) => Ok(*f as f64),
                Val::L(f) => Ok(*f),
                _ => fail(format!("{} is not real", slot.name)),
            })
            .collect()
    }

    /// The integer scalar `name`.
    pub fn int(&self, name: &str) -> RResult<i64> {
        let slot = self.slot_named(name)?;
        match slot.data.as_slice() {
            [Val::I(v)] => Ok(*v),
            _ => fail(format!("{} is not an integer scalar", slot.name)),
        }
    }

    /// The integer variable `name`, all its elements.
    pub fn ints(&self, name: &str) -> RResult<Vec<i64>> {
        let slot = self.slot_named(name)?;
        slot.data
            .iter()
            .map(|v| match v {
                Val::I(i) => Ok(*i),
                _ => fail(format!("{} is not an integer", slot.name)),
            })
            .collect()
    }

    /// One call of the function block.
    pub fn call(&mut self) -> RResult<()> {
        self.executed = 0;
        let body = std::mem::take(&mut self.body);
        let r = self.exec(&body);
        self.body = body;
        r.map(|_| ())
    }

    fn exec(&mut self, body: &[CStmt]) -> RResult<Flow> {
        for s in body {
            self.executed += 1;
            match s {
                CStmt::Assign {
                    slot,
                    index,
                    value,
                    line,
                } => {
                    let v = self.eval(value)?;
                    let at = self.offset(*slot, index, *line)?;
                    self.store(*slot, at, v, *line)?;
                }
                CStmt::If {
                    branches,
                    otherwise,
                } => {
                    let mut taken = false;
                    for (cond, b) in branches {
                        if self.eval(cond)? == Val::B(true) {
                            taken = true;
                            if let Flow::Exit = self.exec(b)? {
                                return Ok(Flow::Exit);
                            }
                            break;
                        }
                    }
                    if !taken {
                        if let Flow::Exit = self.exec(otherwise)? {
                            return Ok(Flow::Exit);
                        }
                    }
                }
                CStmt::For {
                    slot,
                    from,
                    to,
                    by,
                    body,
                    line,
                } => {
                    let (Val::I(from), Val::I(to), Val::I(by)) =
                        (self.eval(from)?, self.eval(to)?, self.eval(by)?)
                    else {
                        return fail(format!("line {line}: FOR bounds are not integers"));
                    };
                    if by == 0 {
                        return fail(format!("line {line}: FOR with BY 0"));
                    }
                    let mut i = from;
                    self.store(*slot, 0, Val::I(i), *line)?;
                    while (by > 0 && i <= to) || (by < 0 && i >= to) {
                        if let Flow::Exit = self.exec(body)? {
                            break;
                        }
                        i += by;
                        self.store(*slot, 0, Val::I(i), *line)?;
                    }
                }
                CStmt::Exit => return Ok(Flow::Exit),
            }
        }
        Ok(Flow::Normal)
    }

    /// The flat offset of `slot[index]`, every index checked against its bounds.
    fn offset(&self, slot: usize, index: &[CExpr], line: usize) -> RResult<usize> {
        let s = &self.slots[slot];
        let mut at = 0usize;
        for (k, e) in index.iter().enumerate() {
            let Val::I(i) = self.eval(e)? else {
                return fail(format!("line {line}: index is not an integer"));
            };
            let (lo, hi) = self.slots[slot].dims[k];
            if i < lo || i > hi {
                return fail(format!(
                    "line {line}: index {i} of {} is outside {lo}..{hi}",
                    s.name
                ));
            }
            at = at * (hi - lo + 1) as usize + (i - lo) as usize;
        }
        Ok(at)
    }

    fn store(&mut self, slot: usize, at: usize, v: Val, line: usize) -> RResult<()> {
        let s = &mut self.slots[slot];
        if let (Val::I(i), Some((lo, hi))) = (v, s.elem.int_range()) {
            if i < lo || i > hi {
                return fail(format!(
                    "line {line}: {i} stored in {} overflows {:?}",
                    s.name, s.elem
                ));
            }
        }
        s.data[at] = v;
        Ok(())
    }

    fn eval(&self, e: &CExpr) -> RResult<Val> {
        Ok(match e {
            CExpr::Const(v) => *v,
            CExpr::Load(s) => self.slots[*s].data[0],
            CExpr::LoadIdx(s, index, line) => {
                let at = self.offset(*s, index, *line)?;
                self.slots[*s].data[at]
            }
            CExpr::Neg(x) => match self.eval(x)? {
                Val::I(i) => Val::I(-i),
                Val::R(f) => Val::R(-f),
                Val::L(f) => Val::L(-f),
                Val::B(_) => return fail("negation of a BOOL".into()),
            },
            CExpr::Not(x) => match self.eval(x)? {
                Val::B(b) => Val::B(!b),
                _ => return fail("NOT of a non-BOOL".into()),
            },
            CExpr::Bin(op, l, r) => {
                // Both operands are evaluated, always (no short circuit in IEC 61131-3).
                let a = self.eval(l)?;
                let b = self.eval(r)?;
                binary(*op, a, b)?
            }
        })
    }
}

fn binary(op: BinOp, a: Val, b: Val) -> RResult<Val> {
    use BinOp::*;
    macro_rules! arith {
        ($x:expr, $y:expr, $wrap:path) => {
            match op {
                Add => $wrap($x + $y),
                Sub => $wrap($x - $y),
                Mul => $wrap($x * $y),
                Div => $wrap($x / $y),
                Eq => Val::B($x == $y),
                Ne => Val::B($x != $y),
                Lt => Val::B($x < $y),
                Le => Val::B($x <= $y),
                Gt => Val::B($x > $y),
                Ge => Val::B($x >= $y),
                And | Or | Xor => return fail(format!("{op:?} of numbers")),
            }
        };
    }
    Ok(match (a, b) {
        (Val::R(x), Val::R(y)) => arith!(x, y, Val::R),
        (Val::L(x), Val::L(y)) => arith!(x, y, Val::L),
        (Val::I(x), Val::I(y)) => {
            if op == Div {
                return fail("integer division is outside the subset".into());
            }
            arith!(x, y, Val::I)
        }
        (Val::B(x), Val::B(y)) => match op {
            And => Val::B(x & y),
            Or => Val::B(x | y),
            Xor => Val::B(x ^ y),
            Eq => Val::B(x == y),
            Ne => Val::B(x != y),
            _ => return fail(format!("{op:?} of BOOLs")),
        },
        _ => return fail(format!("{op:?} of {a:?} and {b:?}")),
    })
}
