//! `[plant]`: the polytopic model, its vertex pairing, D and C.

use nalgebra::DMatrix;

use super::check::{shape, to_matrix};
use super::error::{dimension, SpecError};
use super::raw::{RawMatrixList, RawPlant};
use crate::model::ModelVertex;

pub(crate) struct Plant {
    pub nx: usize,
    pub nu: usize,
    pub model: Vec<ModelVertex>,
    pub d: Option<DMatrix<f64>>,
    pub c: Option<DMatrix<f64>>,
}

/// The matrices of `plant.A` or `plant.B` with their key paths.
fn matrix_list(name: &str, raw: &RawMatrixList) -> Result<Vec<(String, DMatrix<f64>)>, SpecError> {
    let list: Vec<(String, &Vec<Vec<f64>>)> = match raw {
        RawMatrixList::One(m) => vec![(format!("plant.{name}"), m)],
        RawMatrixList::Many(ms) => ms
            .iter()
            .enumerate()
            .map(|(j, m)| (format!("plant.{name}[{j}]"), m))
            .collect(),
    };
    if list.is_empty() {
        return Err(dimension(
            format!("plant.{name}"),
            "expected at least one matrix (one per vertex of the polytopic model), found an empty list",
        ));
    }
    list.into_iter()
        .map(|(key, m)| to_matrix(&key, m).map(|m| (key, m)))
        .collect()
}

pub(crate) fn plant(raw: &RawPlant) -> Result<Plant, SpecError> {
    let a = matrix_list("A", &raw.a)?;
    let b = matrix_list("B", &raw.b)?;
    let (a0_key, a0) = &a[0];
    let nx = a0.nrows();
    if a0.ncols() != nx {
        return Err(dimension(
            a0_key,
            format!("is {} but a state matrix must be square (n×n)", shape(a0)),
        ));
    }
    for (key, aj) in &a[1..] {
        if aj.nrows() != nx || aj.ncols() != nx {
            return Err(dimension(
                key,
                format!(
                    "is {} but {a0_key} is {nx}×{nx}; every model vertex needs the same state dimension",
                    shape(aj)
                ),
            ));
        }
    }
    let (b0_key, b0) = &b[0];
    let nu = b0.ncols();
    for (key, bj) in &b {
        if bj.nrows() != nx {
            return Err(dimension(
                key,
                format!(
                    "has {} rows but {a0_key} is {nx}×{nx}, so B needs {nx} rows",
                    bj.nrows()
                ),
            ));
        }
        if bj.ncols() != nu {
            return Err(dimension(
                key,
                format!(
                    "has {} columns but {b0_key} has {nu}; every model vertex needs the same number of inputs",
                    bj.ncols()
                ),
            ));
        }
    }
    let (qa, qb) = (a.len(), b.len());
    let model: Vec<ModelVertex> = if qa == qb {
        a.iter()
            .zip(&b)
            .map(|((_, a), (_, b))| ModelVertex {
                a: a.clone(),
                b: b.clone(),
            })
            .collect()
    } else if qb == 1 {
        a.iter()
            .map(|(_, a)| ModelVertex {
                a: a.clone(),
                b: b[0].1.clone(),
            })
            .collect()
    } else if qa == 1 {
        b.iter()
            .map(|(_, b)| ModelVertex {
                a: a[0].1.clone(),
                b: b.clone(),
            })
            .collect()
    } else {
        return Err(dimension(
            "plant.B",
            format!(
                "has {qb} matrices but plant.A has {qa}; give one B (shared by every A), \
                 one A (shared by every B), or equally many of each (paired as (A_j, B_j))"
            ),
        ));
    };
    let d = raw
        .d
        .as_ref()
        .map(|d| {
            let d = to_matrix("plant.D", d)?;
            if d.nrows() != nx {
                return Err(dimension(
                    "plant.D",
                    format!(
                        "has {} rows but {a0_key} is {nx}×{nx}, so D needs {nx} rows",
                        d.nrows()
                    ),
                ));
            }
            Ok(d)
        })
        .transpose()?;
    let c = raw
        .c
        .as_ref()
        .map(|c| {
            let c = to_matrix("plant.C", c)?;
            if c.ncols() != nx {
                return Err(dimension(
                    "plant.C",
                    format!(
                        "has {} columns but {a0_key} is {nx}×{nx}, so C (y = C x) needs {nx} columns",
                        c.ncols()
                    ),
                ));
            }
            Ok(c)
        })
        .transpose()?;
    Ok(Plant {
        nx,
        nu,
        model,
        d,
        c,
    })
}
