//! Size guards: a memory estimate for a rotor model and for each analysis, checked against
//! the memory the machine has free *before* anything large is allocated, so that a model too
//! big for a method is refused with an error that names the method, the size and the way out
//! (the sparse path) instead of failing in the allocator.
//!
//! The estimates count the large arrays each method holds at once (f = coordinates, nnz =
//! stored entries of the sparse pattern, t = worker threads), with the working copies that
//! the LU and eigen-decompositions make; they are upper bounds within a factor of about 1.5
//! of the peak RSS measured (docs/rotor.md).

use crate::error::{Error, Result};

/// An analysis whose memory is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Analysis {
    /// Holding the model only.
    Model,
    /// Modes at one speed (`n_modes` for the sparse path).
    Modal {
        /// Modes requested.
        n_modes: usize,
    },
    /// Unbalance response, one solve per speed on `threads` workers.
    Unbalance {
        /// Worker threads.
        threads: usize,
    },
    /// Campbell diagram, one modal analysis per speed on `threads` workers.
    Campbell {
        /// Modes requested.
        n_modes: usize,
        /// Worker threads.
        threads: usize,
    },
}

/// Which implementation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverPath {
    /// Dense f×f matrices, dense LU and eigen-decomposition of the 2f×2f companion matrix.
    Dense,
    /// Sparse pattern, sparse LU per speed, shift-invert Krylov–Schur for modes.
    Sparse,
}

impl SolverPath {
    /// `dense` or `sparse`.
    pub fn as_str(&self) -> &'static str {
        match self {
            SolverPath::Dense => "dense",
            SolverPath::Sparse => "sparse",
        }
    }
}

/// Modal analyses and Campbell diagrams of models with more coordinates than this run on the
/// sparse path when the caller lets the size choose. Measured (this 2-core machine, shared with
/// two other builds) with the banded LU, 50-speed Campbell of 12 modes on uniform rotors: at 64
/// coordinates dense 1.3 s, sparse 2.4 s; at 224 coordinates dense 32 s, sparse 2.8 s.
pub const DENSE_MAX_DOF_MODAL: usize = 100;

/// Unbalance responses of models with more coordinates than this run sparse (1000 speeds at
/// 64 coordinates: dense 0.11 s, banded 0.02 s; at 224: dense 2.0 s, banded 0.08 s).
pub const DENSE_MAX_DOF_UNBALANCE: usize = 16;

/// The path chosen automatically for `analysis` on `n_dof` coordinates.
pub fn auto_path(n_dof: usize, analysis: Analysis) -> SolverPath {
    let limit = match analysis {
        Analysis::Unbalance { .. } => DENSE_MAX_DOF_UNBALANCE,
        _ => DENSE_MAX_DOF_MODAL,
    };
    if n_dof <= limit {
        SolverPath::Dense
    } else {
        SolverPath::Sparse
    }
}

/// Bytes of the dense model: M, D, G, Q (f×f, f64).
pub fn dense_model_bytes(n_dof: usize) -> u64 {
    let f = n_dof as u64;
    4 * 8 * f * f
}

/// Estimated peak bytes of `analysis` on `path` for a model of `n_dof` coordinates whose
/// sparse pattern has `nnz` entries (ignored on the dense path).
pub fn estimate_bytes(n_dof: usize, nnz: usize, path: SolverPath, analysis: Analysis) -> u64 {
    let f = n_dof as u64;
    let nnz = nnz as u64;
    match path {
        SolverPath::Dense => {
            let model = dense_model_bytes(n_dof);
            // companion A (2f)² real, Q/P copies and M⁻¹[Q P], eigenvectors (2f)² complex and
            // the eigen-solver's Schur/Hessenberg workspace
            let modal = 8 * 4 * f * f + 3 * 8 * f * f + 16 * 4 * f * f + 2 * 16 * 4 * f * f;
            // Q(Ω), P(Ω), Z (complex) and its LU copy per worker
            let per_solve = 2 * 8 * f * f + 2 * 16 * f * f;
            model
                + match analysis {
                    Analysis::Model => 0,
                    Analysis::Modal { .. } => modal,
                    Analysis::Unbalance { threads } => threads.max(1) as u64 * per_solve,
                    Analysis::Campbell { threads, .. } => threads.max(1) as u64 * modal,
                }
        }
        SolverPath::Sparse => {
            // values of M, D, G, Q and the pattern
            let model = nnz * (4 * 8 + 8) + f * (8 + 16 + 48) + 2 * 8 * f;
            // Z (complex) and its LU: fill of a banded matrix with pivoting ≤ 3× the band,
            // values and indices
            let lu = nnz * 16 + 3 * nnz * (16 + 8) + 64 * f;
            let krylov = |n_modes: usize| {
                let o = super::sparse_modal::options_for(n_modes, super::sparse_modal::ModeTarget::Lowest);
                super::krylov::basis_bytes(2 * n_dof, &o) + 4 * 16 * f
            };
            model
                + match analysis {
                    Analysis::Model => 0,
                    Analysis::Modal { n_modes } => lu + krylov(n_modes),
                    Analysis::Unbalance { threads } => threads.max(1) as u64 * (lu + 2 * 16 * f),
                    Analysis::Campbell { n_modes, threads } => threads.max(1) as u64 * (lu + krylov(n_modes)),
                }
        }
    }
}

/// Bytes of memory available to this process: `MemAvailable` of /proc/meminfo (Linux), or
/// 16 GiB where that cannot be read.
pub fn available_bytes() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map(|kb| kb * 1024)
        .unwrap_or(16 << 30)
}

/// Refuse `what` needing `bytes` when that exceeds the memory available or the planning
/// budget of [`crate::limits::MEMORY_BUDGET_BYTES`], whichever is smaller (the one memory
/// limit of the crate; this module only adds the rotor estimates).
pub fn check(what: &str, bytes: u64) -> Result<()> {
    use crate::limits::{fmt_bytes, MEMORY_BUDGET_BYTES};
    let avail = available_bytes() as f64;
    let allowed = avail.min(MEMORY_BUDGET_BYTES);
    if bytes as f64 > allowed {
        return Err(Error::invalid(
            what,
            format!(
                "needs about {} of memory, more than the {} allowed ({} available, budget {}): too large for this machine{}",
                fmt_bytes(bytes as f64),
                fmt_bytes(allowed),
                fmt_bytes(avail),
                fmt_bytes(MEMORY_BUDGET_BYTES),
                if what.contains("dense") {
                    " (use the sparse path: an FE rotor file or `--solver sparse`)"
                } else {
                    ""
                }
            ),
        ));
    }
    Ok(())
}

/// Estimate and check `analysis` on `path` (see [`estimate_bytes`] and [`check`]).
pub fn check_analysis(n_dof: usize, nnz: usize, path: SolverPath, analysis: Analysis) -> Result<u64> {
    let bytes = estimate_bytes(n_dof, nnz, path, analysis);
    let name = match analysis {
        Analysis::Model => "rotor model",
        Analysis::Modal { .. } => "modal analysis",
        Analysis::Unbalance { .. } => "unbalance response",
        Analysis::Campbell { .. } => "Campbell diagram",
    };
    check(&format!("{name} ({}, {n_dof} coordinates)", path.as_str()), bytes)?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dense path of a 20 004-coordinate model needs tens of GB and is refused on any
    /// machine this runs on (< 1 TB); the sparse path of the same model is below 300 MB.
    #[test]
    fn dense_refused_sparse_fits() {
        let f = 20_004;
        let dense = estimate_bytes(f, 0, SolverPath::Dense, Analysis::Modal { n_modes: 12 });
        assert!(dense > 100 << 30);
        let sparse = estimate_bytes(f, 48 * f, SolverPath::Sparse, Analysis::Modal { n_modes: 12 });
        assert!(sparse < 300 << 20, "{sparse}");
        assert!(check("dense modal analysis", 1 << 50).is_err());
    }
}
