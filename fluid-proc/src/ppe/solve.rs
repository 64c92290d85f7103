//! Preconditioned conjugate gradient on the assembled PPE with faer:
//! [`faer::matrix_free::conjugate_gradient::conjugate_gradient`] drives the iteration (its
//! workspace is a `MemBuffer` allocated once, so no allocation per step), the matrix is a
//! [`faer::sparse::SparseRowMatRef`] over the neighbour pattern, and the matrix–vector product
//! is our own row-parallel loop because faer's sparse × dense product is sequential
//! (`sparse_dense_csc_matmul` ignores `par` in faer 0.24). Warm start: the initial guess is the
//! previous pressure.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::conjugate_gradient::{
    CgError, CgParams, conjugate_gradient, conjugate_gradient_scratch,
};
use faer::matrix_free::{InitialGuessStatus, LinOp, Precond};
use faer::sparse::{SparseRowMatRef, SymbolicSparseRowMatRef};
use faer::{ColMut, ColRef, MatMut, MatRef, Par};
use rayon::prelude::*;

use super::assemble::MatVal;
use super::multigrid::Multigrid;
use crate::error::FluidError;
use crate::params::PreconditionerKind;

/// Rows per parallel chunk of the matrix–vector product.
const CHUNK: usize = 2048;

/// The PPE matrix K as a faer sparse row matrix (f32 values, see [`MatVal`]) with a parallel
/// mixed-precision product (f64 vectors).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PpeOperator<'a> {
    pub mat: SparseRowMatRef<'a, u32, MatVal>,
}

impl<'a> PpeOperator<'a> {
    /// Wraps CSR arrays (columns sorted within each row, which the cell-ordered neighbour
    /// search guarantees; checked in debug builds).
    pub fn new(row_ptr: &'a [u32], col: &'a [u32], val: &'a [MatVal]) -> Self {
        let n = row_ptr.len() - 1;
        let sym = if cfg!(debug_assertions) {
            SymbolicSparseRowMatRef::new_checked(n, n, row_ptr, None, col)
        } else {
            // SAFETY: row_ptr is a non-decreasing prefix sum ending at col.len(), every column
            // index is a particle index < n, and rows are sorted (cell-ordered search).
            unsafe { SymbolicSparseRowMatRef::new_unchecked(n, n, row_ptr, None, col) }
        };
        PpeOperator {
            mat: SparseRowMatRef::new(sym, val),
        }
    }

    /// y = K x, rows in parallel.
    pub fn apply_slices(&self, y: &mut [f64], x: &[f64]) {
        let (sym, val) = self.mat.parts();
        let row_ptr = sym.row_ptr();
        let col = sym.col_idx();
        y.par_chunks_mut(CHUNK).enumerate().for_each(|(c, yc)| {
            let i0 = c * CHUNK;
            for (k, yi) in yc.iter_mut().enumerate() {
                let i = i0 + k;
                let (a, b) = (row_ptr[i] as usize, row_ptr[i + 1] as usize);
                let mut s = 0.0;
                for (v, &j) in val[a..b].iter().zip(&col[a..b]) {
                    s += *v as f64 * x[j as usize];
                }
                *yi = s;
            }
        });
    }
}

fn col_slice<'b>(m: MatRef<'b, f64>) -> &'b [f64] {
    m.col(0)
        .try_as_col_major()
        .expect("contiguous column")
        .as_slice()
}
fn col_slice_mut<'b>(m: MatMut<'b, f64>) -> &'b mut [f64] {
    m.col_mut(0)
        .try_as_col_major_mut()
        .expect("contiguous column")
        .as_slice_mut()
}

impl LinOp<f64> for PpeOperator<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.mat.nrows()
    }
    fn ncols(&self) -> usize {
        self.mat.ncols()
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _s: &mut MemStack) {
        assert_eq!(rhs.ncols(), 1);
        self.apply_slices(col_slice_mut(out), col_slice(rhs));
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, p: Par, s: &mut MemStack) {
        self.apply(out, rhs, p, s)
    }
}

/// The preconditioner of one solve.
#[derive(Debug)]
pub(crate) enum PpePrecond<'a> {
    /// z = D⁻¹ r.
    Jacobi(&'a [f64]),
    /// One multigrid V-cycle.
    Multigrid(&'a Multigrid, PpeOperator<'a>),
}

impl LinOp<f64> for PpePrecond<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        match self {
            PpePrecond::Jacobi(d) => d.len(),
            PpePrecond::Multigrid(_, op) => op.nrows(),
        }
    }
    fn ncols(&self) -> usize {
        self.nrows()
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _s: &mut MemStack) {
        let z = col_slice_mut(out);
        let r = col_slice(rhs);
        match self {
            PpePrecond::Jacobi(inv_diag) => {
                z.par_iter_mut()
                    .zip(r.par_iter().zip(inv_diag.par_iter()))
                    .for_each(|(z, (r, d))| *z = r * d);
            }
            PpePrecond::Multigrid(mg, op) => mg.vcycle(op, r, z),
        }
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, p: Par, s: &mut MemStack) {
        self.apply(out, rhs, p, s)
    }
}
impl Precond<f64> for PpePrecond<'_> {}

/// Result of one PPE solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PpeReport {
    /// CG iterations.
    pub iterations: usize,
    /// Final relative residual ‖r − K p‖/‖r‖ (CG's recurrence residual).
    pub relative_residual: f64,
}

/// Persistent solver state: workspace and preconditioner data.
/// faer's CG workspace (MemBuffer has no Debug).
struct CgBuffer(usize, MemBuffer);
impl std::fmt::Debug for CgBuffer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CgBuffer(n = {})", self.0)
    }
}

#[derive(Debug, Default)]
pub(crate) struct PpeSolver {
    buffer: Option<CgBuffer>,
    inv_diag: Vec<f64>,
    pub multigrid: Multigrid,
}

impl PpeSolver {
    /// Solves K p = rhs in place (p holds the warm start on entry).
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        op: PpeOperator<'_>,
        diag: &[f64],
        rhs: &[f64],
        p: &mut [f64],
        kind: PreconditionerKind,
        tolerance: f64,
        max_iterations: usize,
        step: u64,
    ) -> Result<PpeReport, FluidError> {
        let n = rhs.len();
        self.inv_diag.resize(n, 0.0);
        self.inv_diag
            .par_iter_mut()
            .zip(diag.par_iter())
            .for_each(|(o, d)| *o = 1.0 / d);
        if !matches!(self.buffer, Some(CgBuffer(m, _)) if m == n) {
            let req =
                conjugate_gradient_scratch(PpePrecond::Jacobi(&self.inv_diag), op, 1, Par::Seq);
            self.buffer = Some(CgBuffer(n, MemBuffer::new(req)));
        }
        let precond = match kind {
            PreconditionerKind::Jacobi => PpePrecond::Jacobi(&self.inv_diag),
            PreconditionerKind::Multigrid => PpePrecond::Multigrid(&self.multigrid, op),
        };
        let params = CgParams {
            initial_guess: InitialGuessStatus::MaybeNonZero,
            abs_tolerance: 0.0,
            rel_tolerance: tolerance,
            max_iters: max_iterations,
            ..Default::default()
        };
        let CgBuffer(_, buf) = self.buffer.as_mut().expect("allocated above");
        let stack = MemStack::new(buf);
        let out = ColMut::from_slice_mut(p).as_mat_mut();
        let b = ColRef::from_slice(rhs).as_mat();
        // Par::Seq for faer's own vector updates and dot products: the matrix product and the
        // preconditioner are parallel on their own (rayon), and faer's parallel vector kernels
        // cost more in barrier waits than they save at 16 000–128 000 unknowns on 2 cores
        // (PPE solve 0.40 → 0.30 s per step at 128 000 particles; docs/isph.md §8.3).
        match conjugate_gradient(out, precond, op, b, params, |_| {}, Par::Seq, stack) {
            Ok(info) => Ok(PpeReport {
                iterations: info.iter_count,
                relative_residual: info.rel_residual,
            }),
            Err(CgError::NoConvergence { rel_residual, .. }) => Err(FluidError::PpeNotConverged {
                step,
                iterations: max_iterations,
                relative_residual: rel_residual,
                tolerance,
            }),
            Err(CgError::NonPositiveDefiniteOperator) => Err(FluidError::PpeNotPositiveDefinite {
                step,
                which: "matrix",
            }),
            Err(CgError::NonPositiveDefinitePreconditioner) => {
                Err(FluidError::PpeNotPositiveDefinite {
                    step,
                    which: "preconditioner",
                })
            }
        }
    }
}
