//! Invariant-set procedures of the book (Chapter 2).

pub mod ellipsoid;
mod error;

pub use error::SetError;
