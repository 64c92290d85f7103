//! The global sparse system: a node-block sparsity pattern (upper triangle, CSC), precomputed scatter
//! slots for every element, and faer's sparse Cholesky (LL^T or LDL^T) whose symbolic analysis (AMD
//! ordering, elimination tree, supernodes) is computed once per pattern and reused every step while the
//! topology is unchanged (brief: "symbolic factorisation reused while the topology is unchanged").
//!
//! Fixed DOFs stay in the pattern; their rows and columns are left out of the assembly and their
//! diagonal is 1 (zero increment), so fixing or freeing a DOF never changes the pattern.

use crate::element::timoshenko::Mat12;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LdltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Sentinel for "entry in the lower triangle or on a fixed DOF: not assembled".
const SKIP: u32 = u32::MAX;

/// Systems with more DOFs than this use the supernodal factorisation on the rayon pool; smaller ones let
/// faer choose (it picks simplicial for beam chains). Measured with `benches/step_cost.rs` on the
/// 1004-member frame (44 868 DOFs, 2 cores): simplicial 25–28 ms, supernodal 18 ms per factorisation.
const PARALLEL_DOFS: usize = 10_000;

/// Global matrix with a fixed node-block pattern and a reusable factorisation.
pub struct SparseSystem {
    n_nodes: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Values of the upper triangle, in pattern order.
    pub values: Vec<f64>,
    /// For node j: sorted neighbour nodes i <= j whose block (i, j) is in the pattern.
    nbrs: Vec<Vec<usize>>,
    elem_slots: Vec<[u32; 144]>,
    /// Per node: slots of its diagonal 6 x 6 block (row-major, SKIP below the diagonal or on fixed DOFs).
    node_slots: Vec<[u32; 36]>,
    fixed: Vec<bool>,
    symbolic: Option<SymbolicCholesky<usize>>,
    l_values: Vec<f64>,
    mem: MemBuffer,
    factorized: bool,
    symbolic_count: u64,
    par: Par,
}

impl SparseSystem {
    /// Builds the pattern from element node pairs and extra node pairs (contact), with a diagonal block
    /// for every node. `fixed` has one flag per DOF (6 per node).
    pub fn new(
        n_nodes: usize,
        elements: &[[usize; 2]],
        extra_pairs: &[(usize, usize)],
        fixed: &[bool],
    ) -> SparseSystem {
        let mut nbrs: Vec<Vec<usize>> = (0..n_nodes).map(|j| vec![j]).collect();
        let mut add = |a: usize, b: usize| {
            let (i, j) = if a <= b { (a, b) } else { (b, a) };
            nbrs[j].push(i);
        };
        for e in elements {
            add(e[0], e[1]);
        }
        for &(a, b) in extra_pairs {
            add(a, b);
        }
        for list in nbrs.iter_mut() {
            list.sort_unstable();
            list.dedup();
        }
        let n = 6 * n_nodes;
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for (j, list) in nbrs.iter().enumerate() {
            for cb in 0..6 {
                for &i in list {
                    let rows = if i < j { 6 } else { cb + 1 };
                    for rb in 0..rows {
                        row_idx.push(6 * i + rb);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        let nnz = row_idx.len();
        let mut sys = SparseSystem {
            n_nodes,
            col_ptr,
            row_idx,
            values: vec![0.0; nnz],
            nbrs,
            elem_slots: Vec::with_capacity(elements.len()),
            node_slots: Vec::with_capacity(n_nodes),
            fixed: fixed.to_vec(),
            symbolic: None,
            l_values: Vec::new(),
            mem: MemBuffer::new(StackReq::EMPTY),
            factorized: false,
            symbolic_count: 0,
            par: if n > PARALLEL_DOFS {
                Par::rayon(0)
            } else {
                Par::Seq
            },
        };
        for e in elements {
            let slots = sys.element_slots(e);
            sys.elem_slots.push(slots);
        }
        for k in 0..n_nodes {
            let mut slots = [SKIP; 36];
            for a in 0..6 {
                for b in a..6 {
                    let (r, c) = (6 * k + a, 6 * k + b);
                    if !sys.fixed[r] && !sys.fixed[c] {
                        slots[6 * a + b] = sys.slot(r, c).map_or(SKIP, |s| s as u32);
                    }
                }
            }
            sys.node_slots.push(slots);
        }
        sys
    }

    /// Adds the upper triangle of a symmetric 6 x 6 node block (`block[a][b]`, a <= b used) to node `k`'s
    /// diagonal block; fixed DOFs are skipped.
    pub fn add_node_block(&mut self, k: usize, block: &[[f64; 6]; 6]) {
        let slots = &self.node_slots[k];
        for a in 0..6 {
            for b in a..6 {
                let s = slots[6 * a + b];
                if s != SKIP {
                    self.values[s as usize] += block[a][b];
                }
            }
        }
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        6 * self.n_nodes
    }

    /// Number of stored entries (upper triangle).
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// How many symbolic factorisations this pattern has needed (1 after the first factorisation).
    pub fn symbolic_count(&self) -> u64 {
        self.symbolic_count
    }

    /// Whether DOF `k` is fixed.
    pub fn is_fixed(&self, k: usize) -> bool {
        self.fixed[k]
    }

    /// Slot of entry (r, c) with r <= c, if it is in the pattern.
    pub fn slot(&self, r: usize, c: usize) -> Option<usize> {
        debug_assert!(r <= c);
        let (ni, nj) = (r / 6, c / 6);
        let (rb, cb) = (r % 6, c % 6);
        let list = &self.nbrs[nj];
        let pos = list.binary_search(&ni).ok()?;
        let start = self.col_ptr[c];
        // all neighbours before `pos` are < nj and contribute 6 rows each
        Some(start + 6 * pos + rb).filter(|_| ni < nj || rb <= cb)
    }

    fn element_slots(&self, e: &[usize; 2]) -> [u32; 144] {
        let mut slots = [SKIP; 144];
        for a in 0..12 {
            for b in 0..12 {
                let r = 6 * e[a / 6] + a % 6;
                let c = 6 * e[b / 6] + b % 6;
                if r > c || self.fixed[r] || self.fixed[c] {
                    continue;
                }
                slots[a * 12 + b] = self.slot(r, c).map_or(SKIP, |s| s as u32);
            }
        }
        slots
    }

    /// Zeroes the values.
    pub fn clear(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Adds `scale * k` of element `e` (global axes, 12 x 12) into the matrix.
    pub fn add_element(&mut self, e: usize, k: &Mat12, scale: f64) {
        let slots = &self.elem_slots[e];
        for a in 0..12 {
            for b in 0..12 {
                let s = slots[a * 12 + b];
                if s != SKIP {
                    self.values[s as usize] += scale * k[(a, b)];
                }
            }
        }
    }

    /// Adds `v` to entry (r, c) and its symmetric twin (only the upper one is stored); ignores fixed DOFs.
    /// Returns false when the entry is not in the pattern.
    pub fn add_entry(&mut self, r: usize, c: usize, v: f64) -> bool {
        let (r, c) = if r <= c { (r, c) } else { (c, r) };
        if self.fixed[r] || self.fixed[c] {
            return true;
        }
        match self.slot(r, c) {
            Some(s) => {
                self.values[s] += v;
                true
            }
            None => false,
        }
    }

    /// Sets the diagonal of every fixed DOF to 1.
    pub fn set_fixed_diagonal(&mut self) {
        for k in 0..self.n_dofs() {
            if self.fixed[k]
                && let Some(s) = self.slot(k, k)
            {
                self.values[s] = 1.0;
            }
        }
    }

    fn matrix(&self) -> SparseColMatRef<'_, usize, f64> {
        let n = self.n_dofs();
        // SAFETY-free constructor: the invariants (sorted, in-bounds, monotone col_ptr) hold by
        // construction and are checked here once more in debug builds by `new_checked`.
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        SparseColMatRef::new(sym, &self.values)
    }

    /// Numeric L D L^T factorisation of the current values (L D L^T rather than L L^T: the static tangent
    /// with compressive geometric stiffness, or a Newton iterate far from equilibrium, may be indefinite).
    /// The symbolic analysis is computed on first use and reused afterwards. Returns whether a symbolic
    /// analysis was (re)computed.
    pub fn factorize(&mut self) -> Result<bool, String> {
        let mut new_symbolic = false;
        if self.symbolic.is_none() {
            let sym = factorize_symbolic_cholesky(
                self.matrix().symbolic(),
                Side::Upper,
                SymmetricOrdering::Amd,
                CholeskySymbolicParams {
                    supernodal_flop_ratio_threshold: if self.n_dofs() > PARALLEL_DOFS {
                        SupernodalThreshold::FORCE_SUPERNODAL
                    } else {
                        SupernodalThreshold::AUTO
                    },
                    ..Default::default()
                },
            )
            .map_err(|e| format!("symbolic analysis: {e:?}"))?;
            let req = StackReq::any_of(&[
                sym.factorize_numeric_ldlt_scratch::<f64>(self.par, Default::default()),
                sym.solve_in_place_scratch::<f64>(1, self.par),
            ]);
            self.l_values = vec![0.0; sym.len_val()];
            self.mem = MemBuffer::new(req);
            self.symbolic = Some(sym);
            self.symbolic_count += 1;
            new_symbolic = true;
        }
        self.factorized = false;
        let n = self.n_dofs();
        let sym_mat =
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let a = SparseColMatRef::new(sym_mat, &self.values);
        let symbolic = self.symbolic.as_ref().expect("symbolic analysis present");
        let stack = MemStack::new(&mut self.mem);
        symbolic
            .factorize_numeric_ldlt::<f64>(
                &mut self.l_values,
                a,
                Side::Upper,
                LdltRegularization::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .map_err(|e| format!("zero pivot ({e:?})"))?;
        self.factorized = true;
        Ok(new_symbolic)
    }

    /// Solves in place with the last factorisation.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let n = self.n_dofs();
        let symbolic = self.symbolic.as_ref().expect("factorize before solve");
        let stack = MemStack::new(&mut self.mem);
        assert!(self.factorized, "factorize before solve");
        let x = MatMut::from_column_major_slice_mut(rhs, n, 1);
        LdltRef::<'_, usize, f64>::new(symbolic, &self.l_values).solve_in_place_with_conj(
            Conj::No,
            x,
            Par::Seq,
            stack,
        );
    }

    /// y += A x using the stored upper triangle (symmetric product), for residual checks.
    pub fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        for c in 0..self.n_dofs() {
            for p in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[p];
                let v = self.values[p];
                y[r] += v * x[c];
                if r != c {
                    y[c] += v * x[r];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of "elements" with SPD blocks: factorise and solve, compare A x with b; refactorise with new
    /// values reusing the symbolic analysis.
    #[test]
    fn solve_and_reuse_symbolic() {
        let elems = [[0usize, 1], [1, 2], [2, 3]];
        let fixed: Vec<bool> = (0..24).map(|k| k < 6).collect();
        let mut sys = SparseSystem::new(4, &elems, &[], &fixed);
        for round in 0..2 {
            sys.clear();
            for e in 0..3 {
                let mut k = Mat12::zeros();
                for a in 0..12 {
                    k[(a, a)] = 4.0 + round as f64;
                }
                for a in 0..6 {
                    k[(a, a + 6)] = -1.0;
                    k[(a + 6, a)] = -1.0;
                }
                sys.add_element(e, &k, 1.0);
            }
            sys.set_fixed_diagonal();
            let fresh = sys.factorize().unwrap();
            assert_eq!(fresh, round == 0);
            let b: Vec<f64> = (0..24)
                .map(|k| if k < 6 { 0.0 } else { (k as f64).sin() })
                .collect();
            let mut x = b.clone();
            sys.solve_in_place(&mut x);
            let mut ax = vec![0.0; 24];
            sys.mul_add(&x, &mut ax);
            for k in 0..24 {
                assert!((ax[k] - b[k]).abs() < 1e-12, "{k}: {} vs {}", ax[k], b[k]);
            }
        }
        assert_eq!(sys.symbolic_count(), 1);
    }
}
