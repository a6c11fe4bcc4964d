//! Vertex control over the stored vertices of C_N in the LP form (3.46) that the
//! emitted kernels solve online (see [`crate::opt::vertex_lp`] for the method): the
//! vertices and values in normalised units, the kernels' rules, the cold basis and the
//! iteration cap. No triangulation: the kernels need only the vertices, their values
//! and one feasible basis.
//!
//! The cold basis is, of a facet basis and the optimal bases at the first sampled
//! states, the one with the fewest pivots over a fixed sample of C_N (states along
//! random rays); the cap is a multiple of the worst pivot count of that sample.

use serde::Serialize;

use super::{ray_samples, LawError, VertexControl};
use crate::opt::embedded_lp::KernelRules;
use crate::opt::vertex_lp::{VertexLp, VertexOutcome};
use crate::tol::{
    EMBEDDED_LP_CAP_FACTOR, EMBEDDED_LP_CAP_MIN, EMBEDDED_LP_DEGENERATE_RUN, EMBEDDED_LP_SAMPLES,
    EMBEDDED_LP_START_CANDIDATES,
};
use crate::Tol;

/// Pivots allowed to the runs that explore bases.
const EXPLORATION_CAP: usize = 10_000;

/// Seed of the sample of states (fixed: the tables depend only on the input).
const SAMPLE_SEED: u64 = 0x7e47_3a46;

/// (3.46) in the kernels' form, with its cold basis and cap.
#[derive(Clone, Debug, Serialize)]
pub struct VertexControlLp {
    /// The vertices and values.
    pub lp: VertexLp,
    /// The kernels' tolerances and cap.
    pub rules: KernelRules,
    /// The cold basis (vertex indices).
    pub cold_basis: Vec<usize>,
    /// States sampled to choose the cold basis and the cap.
    pub sample_states: usize,
    /// The most pivots of a cold run over them.
    pub sample_max_pivots: usize,
    /// The mean.
    pub sample_mean_pivots: f64,
}

impl VertexControlLp {
    /// The LP form of `vc` (in normalised units).
    pub fn try_new(vc: &VertexControl, tol: &Tol) -> Result<VertexControlLp, LawError> {
        let nx = vc.set.dim();
        let nu = vc.values.first().map_or(0, |v| v.len());
        if vc.vertices.len() < nx + 1 || nu == 0 {
            return Err(LawError::Internal(format!(
                "vertex control over {} vertices in R^{nx} has no LP form",
                vc.vertices.len()
            )));
        }
        let lp = VertexLp {
            nx,
            nu,
            vertices: vc.vertices.iter().flat_map(|v| v.iter().copied()).collect(),
            values: vc.values.iter().flat_map(|v| v.iter().copied()).collect(),
        };
        if lp.vertices.iter().chain(&lp.values).any(|v| !v.is_finite()) {
            return Err(LawError::Internal(
                "vertex control has a non-finite vertex or value".into(),
            ));
        }
        let rules = KernelRules {
            primal: tol.feasibility() * crate::tol::EMBEDDED_LP_PRIMAL_FACTOR,
            dual: tol.feasibility() * crate::tol::EMBEDDED_LP_PRIMAL_FACTOR,
            pivot: tol.zero_pivot() * crate::tol::EMBEDDED_LP_PIVOT_FACTOR,
            singular: tol.zero_pivot(),
            degenerate_run: EMBEDDED_LP_DEGENERATE_RUN,
            iteration_cap: EXPLORATION_CAP,
        };
        let rows: Vec<(Vec<f64>, f64)> = vc
            .set
            .rows()
            .iter()
            .map(|(f, g)| (f.iter().copied().collect(), *g))
            .collect();
        let start = lp.facet_basis(&rows, rules.singular).ok_or_else(|| {
            LawError::Internal("no facet of C_N has nx linearly independent vertices".into())
        })?;
        let states: Vec<Vec<f64>> = ray_samples(&vc.set, EMBEDDED_LP_SAMPLES, SAMPLE_SEED)
            .into_iter()
            .map(|x| x.iter().copied().collect())
            .collect();
        let mut candidates: Vec<Vec<usize>> = Vec::new();
        for r in &states {
            if candidates.len() >= EMBEDDED_LP_START_CANDIDATES {
                break;
            }
            if let VertexOutcome::Optimal { basis, .. } = lp.run(r, &start, &rules) {
                if !candidates.contains(&basis) {
                    candidates.push(basis);
                }
            }
        }
        candidates.push(start);
        let mut best: Option<(usize, Vec<usize>, usize)> = None;
        for cand in candidates {
            let mut total = 0usize;
            let mut worst = 0usize;
            for r in &states {
                let p = match lp.run(r, &cand, &rules) {
                    VertexOutcome::Optimal { pivots, .. } => pivots,
                    _ => EXPLORATION_CAP,
                };
                total += p;
                worst = worst.max(p);
            }
            if best.as_ref().is_none_or(|(t, _, _)| total < *t) {
                best = Some((total, cand, worst));
            }
        }
        let Some((total, cold_basis, worst)) = best else {
            return Err(LawError::Internal(
                "no feasible basis for vertex control's LP".into(),
            ));
        };
        if worst >= EXPLORATION_CAP {
            return Err(LawError::Internal(format!(
                "the embedded LP method failed on a sampled state of vertex control's LP \
                 ({} vertices in R^{nx})",
                lp.n_vertices()
            )));
        }
        let mut rules = rules;
        rules.iteration_cap = (EMBEDDED_LP_CAP_FACTOR * worst).max(EMBEDDED_LP_CAP_MIN);
        Ok(VertexControlLp {
            lp,
            rules,
            cold_basis,
            sample_states: states.len(),
            sample_max_pivots: worst,
            sample_mean_pivots: total as f64 / states.len().max(1) as f64,
        })
    }

    /// The kernels' answer at `r` (normalised) from `warm` (or the cold basis), with the
    /// cold restart after a bad warm start.
    pub fn solve(&self, r: &[f64], warm: Option<&[usize]>) -> VertexOutcome {
        let first = self
            .lp
            .run(r, warm.unwrap_or(&self.cold_basis), &self.rules);
        match (first, warm) {
            (VertexOutcome::BadStart, Some(_)) => self.lp.run(r, &self.cold_basis, &self.rules),
            (outcome, _) => outcome,
        }
    }

    /// The implicit vertex control law's answer at `r` (normalised), as the emitted
    /// kernels compute it: [`VertexControlLp::solve`] from `warm`, and after a failure
    /// from a warm start once more from the cold basis. The pivots reported are those of
    /// the run that answered (the kernels add those of a failed warm run).
    pub fn solve_law(&self, r: &[f64], warm: Option<&[usize]>) -> VertexOutcome {
        match (self.solve(r, warm), warm) {
            (VertexOutcome::Failed | VertexOutcome::BadStart, Some(_)) => self.solve(r, None),
            (outcome, _) => outcome,
        }
    }
}
