//! The hostile-plant harness of `hostile_plants.rs` (issue 19): the plant generator and
//! the runner that judges icgen's answers.

pub mod harness;
pub mod plants;
