//! Step cost of the ASI-Gauss solver for 3D moment frames of about 10, 100 and 1000 members, elastic and
//! plastic, at the seed's dt = 5e-4 s. Prints a table (no timing assertions anywhere).
//!
//! Run: `cargo bench -p structure-proc --bench step_cost`

mod common;

use common::{frame, grid_for};
use std::time::Instant;
use structure_proc::*;

fn main() {
    let dt = 5e-4;
    println!(
        "ASI-Gauss step cost (release, {} rayon threads), dt = {dt} s; ASI = ASI-Gauss members (2 elements each) per member",
        rayon::current_num_threads()
    );
    println!(
        "| members | ASI | elements | DOFs | nnz(K_eff) | variant | first step ms (symbolic) | mean step ms | assembly | factor | solve | update | hinges at end |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for target in [10usize, 100, 1000] {
        let (nx, ny, nz) = grid_for(target);
        for (plastic, asi) in [(false, 4), (true, 4), (false, 1)] {
            let setup = frame(nx, ny, nz, plastic, asi);
            let members = setup.members.len();
            let mut s = Structure::new(setup).expect("valid frame");
            let first = Instant::now();
            let st0 = s.step(dt, &[]).expect("step");
            let first_ms = first.elapsed().as_secs_f64() * 1e3;
            let steps = if target >= 1000 { 60 } else { 300 };
            let mut sum = StepStats::default();
            let mut last = st0;
            let t = Instant::now();
            for _ in 0..steps {
                last = s.step(dt, &[]).expect("step");
                sum.assembly_s += last.assembly_s;
                sum.factorization_s += last.factorization_s;
                sum.solve_s += last.solve_s;
                sum.update_s += last.update_s;
            }
            let per = |x: f64| x / steps as f64 * 1e3;
            println!(
                "| {members} | {asi} | {} | {} | {} | {} | {first_ms:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {} |",
                last.elements,
                last.dofs,
                last.nnz,
                if plastic { "plastic" } else { "elastic" },
                t.elapsed().as_secs_f64() / steps as f64 * 1e3,
                per(sum.assembly_s),
                per(sum.factorization_s),
                per(sum.solve_s),
                per(sum.update_s),
                last.plastic_hinges,
            );
        }
    }
}
