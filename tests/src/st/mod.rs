//! An interpreter of exactly the IEC 61131-3 Structured Text subset that icgen emits
//! (`runtime-st/`, `templates/st/`), written against the standard's semantics so that
//! the emitted function blocks can be executed in the tests (no ST compiler or runtime
//! installs from the registries available here):
//!
//! - POUs: `FUNCTION_BLOCK name ... END_FUNCTION_BLOCK` with `VAR_INPUT`, `VAR_OUTPUT`,
//!   `VAR CONSTANT` and `VAR` blocks; an instance keeps its variables between calls, as
//!   an FB instance does;
//! - types: `BOOL`, `INT`, `DINT`, `USINT`, `UINT`, `UDINT`, `REAL` (f32 arithmetic),
//!   `LREAL` (f64 arithmetic), and `ARRAY[lo..hi, ...] OF` those, initialised from a
//!   bracketed list in row-major order (the last index varies fastest) whose length must
//!   equal the element count;
//! - statements: `:=`, `IF/ELSIF/ELSE`, `FOR ... TO ... [BY ...] DO` (both bounds
//!   inclusive, evaluated once, bounds that are constant expressions, a control
//!   variable the body does not assign), `EXIT`; no `WHILE`, `REPEAT`, calls, pointers;
//! - expressions: literals, variables, array elements, unary `-` and `NOT`, `* /`,
//!   `+ -`, comparisons, `AND`, `XOR`, `OR` (both operands always evaluated: IEC
//!   61131-3 has no short-circuit `AND`/`OR`).
//!
//! Everything outside the subset is a parse error, and every dynamic error the standard
//! defines for it is a run error: an array index out of bounds, an integer value out of
//! its type's range, a type mismatch (REAL with LREAL, integer with real), an assignment
//! to a constant or an input. A real literal takes the real type of its context and is
//! read in that type directly (REAL literals as f32, correctly rounded).

mod parse;
mod run;

pub use parse::{parse, FunctionBlock, ParseError};
pub use run::{Instance, RunError};
