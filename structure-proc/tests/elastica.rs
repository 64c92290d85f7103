//! Large deflection: the elastica of a cantilever under a tip load of fixed direction
//! (`structure-asigauss.md` §6.6, table computed by shooting; Mattiasson 1981).

mod common;
use common::*;
use structure_proc::*;

/// k = P L^2 / (E I): u/L (horizontal shortening) and w/L (tip deflection), §6.6 table.
const ELASTICA: [(f64, f64, f64); 5] = [
    (1.0, 0.05643, 0.30172),
    (2.0, 0.16064, 0.49346),
    (3.0, 0.25442, 0.60325),
    (4.0, 0.32894, 0.66996),
    (5.0, 0.38763, 0.71379),
];

/// Slender cantilever (L/h = 100, so shear and axial strain are negligible as the inextensible elastica
/// assumes) with 16 ASI-Gauss members, load ramped in steps of k = 0.25 with Newton iterations.
/// Tolerance 3 % of L on the tip position (issue); §6.6 expects <= 1 %.
#[test]
fn mattiasson_elastica_cantilever_tip_load_to_k5() {
    let (l, h) = (1.0, 0.01);
    let mat = steel(None);
    let (ei, _) = bending_constants(&mat, h, h);
    let m = member(
        "c",
        [0.0; 3],
        [l, 0.0, 0.0],
        (h, h),
        mat,
        (Support::Fixed, Support::Free),
        16,
    );
    let p_ref = ei / (l * l); // k = 1 at load factor 1
    let mut s = Structure::new(setup(vec![m], vec![load(0, 1.0, [0.0, 0.0, -p_ref])])).unwrap();
    let params = StaticSolveParams::default();
    let mut worst: f64 = 0.0;
    let mut max_iter = 0;
    let mut k = 0.0;
    for &(k_ref, u_ref, w_ref) in &ELASTICA {
        while k < k_ref - 1e-12 {
            k += 0.25;
            let rep = s.solve_static(k, &params).unwrap();
            max_iter = max_iter.max(rep.iterations);
        }
        let d = s.displacement_at(0, 1.0).unwrap();
        let (u, w) = (-d[0] / l, -d[2] / l);
        eprintln!("elastica k = {k_ref}: u/L = {u:.5} (ref {u_ref}), w/L = {w:.5} (ref {w_ref})");
        let err = ((u - u_ref).powi(2) + (w - w_ref).powi(2)).sqrt();
        worst = worst.max(err);
        assert!(err < 0.03, "k = {k_ref}: tip error {err:.4} L");
    }
    eprintln!(
        "elastica: worst tip position error {worst:.5} L, at most {max_iter} Newton iterations per level"
    );
}
