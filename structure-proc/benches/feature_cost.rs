//! Cost of optional features (issue #7, "pay only for what the scene has"): the step time of one
//! 102-member frame (4 ASI-Gauss members each, 4644 DOFs, seed material, self-weight and lateral loads,
//! dt = 5e-4 s) with each optional feature absent, present but switched off, and on, where "on" is set up
//! so that the feature is evaluated every step but never acts (the frame stays elastic, nothing
//! fractures, no contact force):
//!
//! * plasticity: elastic material vs yield stress 1e12 Pa (yield function checked at every element end);
//! * fracture: off vs on with eq. (17) critical values of 1e3 (criterion evaluated every step);
//! * contact: off vs on with a floor far below (spheres placed and the neighbour list checked every
//!   step; the pairs of neighbouring members at the joints are exempt), and on with the exemption gap
//!   set to 0 (the behaviour before `exemption_gap_over_radius`: spheres of members meeting at a joint
//!   come into contact with each other);
//! * energy check: off vs on (default).
//!
//! The repetitions are interleaved (variant A, B, C, ... then again) so that a change of the machine's
//! load hits all variants alike; every step is timed (`STEPS` per run after two warm-up steps, `REPS`
//! runs per variant), and the table gives the 10th percentile (the least disturbed steps on a shared
//! machine) and the median of the pooled step times, each with its ratio to the baseline of the same
//! invocation. No timing assertions anywhere.
//!
//! Run: `cargo bench -p structure-proc --bench feature_cost`

mod common;

use common::{frame, grid_for};
use std::time::Instant;
use structure_proc::*;

const STEPS: usize = 100;
const REPS: usize = 9;

struct Variant {
    name: &'static str,
    apply: fn(&mut StructureSetup),
}

fn baseline(s: &mut StructureSetup) {
    s.params.energy_check = false;
}

fn with_yield_stress(s: &mut StructureSetup) {
    for m in &mut s.members {
        m.material.yield_stress_pa = Some(1e12);
    }
}

fn with_fracture_values(s: &mut StructureSetup) {
    for m in &mut s.members {
        m.material.fracture = Some(FractureCriticalValues {
            curvature_x_per_m: Some(1e3),
            curvature_y_per_m: Some(1e3),
            axial_strain: Some(1e3),
            shear_strain_xz: Some(1e3),
            shear_strain_yz: Some(1e3),
        });
    }
}

fn with_far_floor(s: &mut StructureSetup) {
    s.walls = vec![ContactWall::Plane {
        point_m: [0.0, 0.0, -10.0],
        normal: [0.0, 0.0, 1.0],
    }];
}

fn plasticity_switched_off(s: &mut StructureSetup) {
    baseline(s);
    with_yield_stress(s);
    s.params.plasticity = false;
}

fn plasticity_on(s: &mut StructureSetup) {
    baseline(s);
    with_yield_stress(s);
}

fn fracture_switched_off(s: &mut StructureSetup) {
    baseline(s);
    with_fracture_values(s);
}

fn fracture_on(s: &mut StructureSetup) {
    fracture_switched_off(s);
    s.params.fracture = true;
}

fn contact_switched_off(s: &mut StructureSetup) {
    baseline(s);
    with_far_floor(s);
}

fn contact_on(s: &mut StructureSetup) {
    contact_switched_off(s);
    s.params.contact.enabled = true;
}

fn contact_on_without_exemption_gap(s: &mut StructureSetup) {
    contact_on(s);
    s.params.contact.exemption_gap_over_radius = 0.0;
}

fn energy_check_on(s: &mut StructureSetup) {
    s.params.energy_check = true;
}

fn all_on(s: &mut StructureSetup) {
    with_yield_stress(s);
    with_fracture_values(s);
    s.params.fracture = true;
    with_far_floor(s);
    s.params.contact.enabled = true;
    s.params.energy_check = true;
}

/// Wall times of every step (ms) and the summed contact time (ms) of one run, and the count of
/// hinges + fractures + active contacts at the end (0: the feature never acted).
fn run(v: &Variant, grid: (usize, usize, usize), dt: f64) -> (Vec<f64>, f64, usize) {
    let mut setup = frame(grid.0, grid.1, grid.2, false, 4);
    (v.apply)(&mut setup);
    let mut s = Structure::new(setup).expect("valid frame");
    for _ in 0..2 {
        s.step(dt, &[]).expect("step");
    }
    let mut contact = 0.0;
    let mut acted = 0;
    let mut walls = Vec::with_capacity(STEPS);
    for _ in 0..STEPS {
        let t = Instant::now();
        let st = s.step(dt, &[]).expect("step");
        walls.push(t.elapsed().as_secs_f64() * 1e3);
        contact += st.contact_s * 1e3;
        acted = st.plastic_hinges + st.fractures + st.active_contacts;
    }
    (walls, contact, acted)
}

/// The `q`-quantile (0..1) of `v`.
fn quantile(v: &[f64], q: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let dt = 5e-4;
    let grid = grid_for(100);
    let variants = [
        Variant {
            name: "baseline: elastic, no fracture values, no walls, energy check off",
            apply: baseline,
        },
        Variant {
            name: "plasticity switched off (sigma_y given, params.plasticity = false)",
            apply: plasticity_switched_off,
        },
        Variant {
            name: "plasticity on (sigma_y = 1e12 Pa, stays elastic)",
            apply: plasticity_on,
        },
        Variant {
            name: "fracture switched off (critical values given, params.fracture = false)",
            apply: fracture_switched_off,
        },
        Variant {
            name: "fracture on (critical values 1e3, never met)",
            apply: fracture_on,
        },
        Variant {
            name: "contact switched off (floor given, contact.enabled = false)",
            apply: contact_switched_off,
        },
        Variant {
            name: "contact on (floor 10 m below, no contact)",
            apply: contact_on,
        },
        Variant {
            name: "contact on, exemption gap 0 (the earlier behaviour: joint neighbours touch)",
            apply: contact_on_without_exemption_gap,
        },
        Variant {
            name: "energy check on (the default)",
            apply: energy_check_on,
        },
        Variant {
            name: "all four on",
            apply: all_on,
        },
    ];
    let members = frame(grid.0, grid.1, grid.2, false, 4).members.len();
    println!(
        "Cost of optional features: {members}-member frame, 4 ASI-Gauss members each, dt = {dt} s, {} rayon threads; \
         {STEPS} steps x {REPS} interleaved repetitions per variant",
        rayon::current_num_threads()
    );
    let mut times = vec![Vec::new(); variants.len()];
    let mut contacts = vec![Vec::new(); variants.len()];
    let mut acted = vec![0; variants.len()];
    for _ in 0..REPS {
        for (k, v) in variants.iter().enumerate() {
            let (w, c, a) = run(v, grid, dt);
            times[k].extend(w);
            contacts[k].push(c / STEPS as f64);
            acted[k] = a;
        }
    }
    println!(
        "| variant | p10 step ms | median step ms | ratio of p10 | ratio of medians | contact ms (median) | hinges + fractures + contacts at end |"
    );
    println!("|---|---|---|---|---|---|---|");
    let base_p10 = quantile(&times[0], 0.1);
    let base_med = quantile(&times[0], 0.5);
    for (k, v) in variants.iter().enumerate() {
        let p10 = quantile(&times[k], 0.1);
        let med = quantile(&times[k], 0.5);
        println!(
            "| {} | {p10:.3} | {med:.3} | {:.3} | {:.3} | {:.3} | {} |",
            v.name,
            p10 / base_p10,
            med / base_med,
            median(contacts[k].clone()),
            acted[k]
        );
    }
}
