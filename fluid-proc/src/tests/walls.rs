//! Wall-image tests (fluid-isph.md §4.3): on a resting lattice the images reproduce Harada's
//! wall-weight table, so wall-adjacent particles see interior ρ̂ and λ; corners via image
//! products; obstacles; thin-wall blocking.

use super::fixture::{find, water_in_tank};
use super::*;
use crate::params::KernelKind;
use crate::setup::{BoxFaces, BoxObstacle, WaterBlock};

/// A 12 × 12 × 10 block of unit spacing at rest in a 12 × 12 × 14 tank with the walls `faces`.
fn resting_lattice(faces: BoxFaces) -> FluidSetup {
    let mut setup = water_in_tank(1.0, 1e-3, [12.0, 12.0, 14.0], [12.0, 12.0, 10.0]);
    setup.tank.faces = faces;
    setup
}

/// The floor the only wall.
const FLOOR_ONLY: BoxFaces = BoxFaces {
    x_min: false,
    x_max: false,
    y_min: false,
    y_max: false,
    z_min: true,
    z_max: false,
};

/// Particle `i` sees what an interior particle sees: ρ̂ = ρ0 and the λ of `reference` (to
/// 1e-9), and is not flagged free surface.
fn assert_interior(f: &Fluid, i: usize, reference: usize) {
    let x = f.parts.x[i];
    assert!((f.parts.rho_hat[i] - 1000.0).abs() < 1e-9, "{x:?}");
    assert!(
        (f.parts.lambda[i] - f.parts.lambda[reference]).abs() < 1e-9,
        "{x:?}: {} vs {}",
        f.parts.lambda[i],
        f.parts.lambda[reference]
    );
    assert!(!f.parts.free_surface[i], "{x:?}");
}

fn tank(kernel: KernelKind, faces: BoxFaces, obstacles: Vec<BoxObstacle>) -> Fluid {
    tank_with(
        faces,
        obstacles,
        IsphParams {
            kernel,
            ..Default::default()
        },
    )
}

fn tank_with(faces: BoxFaces, obstacles: Vec<BoxObstacle>, params: IsphParams) -> Fluid {
    tank_with_water(faces, obstacles, vec![], params)
}

/// [`tank_with`] plus the water blocks `extra` (e.g. a droplet above the resting lattice).
fn tank_with_water(
    faces: BoxFaces,
    obstacles: Vec<BoxObstacle>,
    extra: Vec<WaterBlock>,
    params: IsphParams,
) -> Fluid {
    let mut setup = FluidSetup {
        obstacles,
        params,
        ..resting_lattice(faces)
    };
    setup.water.extend(extra);
    let mut f = Fluid::new(setup).unwrap();
    f.update_diagnostics();
    f
}

fn wall_share(f: &Fluid, i: usize) -> f64 {
    f.nb.img[f.nb.img_row(i)]
        .iter()
        .map(|e| f.volume * f.kernel.w(norm2(e.rel).sqrt()))
        .sum()
}

/// fluid-isph.md §4.3 table (cubic spline, virtual lattice behind a flat wall): wall share of
/// Σ V W = 0.2088 at d_w = 0.5 d, 0.0022 at 1.5 d; with it the total is the interior 1.0008 and
/// λ the interior 0.9817 (tolerance 1e-4, the note's digits).
#[test]
fn cubic_spline_floor_images_reproduce_wall_weight_table_fluid_isph_4_3() {
    let f = tank(KernelKind::CubicSpline, FLOOR_ONLY, vec![]);
    let a = find(&f, [6.5, 6.5, 0.5]);
    let b = find(&f, [6.5, 6.5, 1.5]);
    assert!(
        (wall_share(&f, a) - 0.2088).abs() < 1e-4,
        "{}",
        wall_share(&f, a)
    );
    assert!(
        (wall_share(&f, b) - 0.0022).abs() < 1e-4,
        "{}",
        wall_share(&f, b)
    );
    for i in [a, b] {
        assert!((f.parts.rho_hat[i] - 1000.0).abs() < 1e-9);
        assert!((f.parts.lambda[i] - 0.9817).abs() < 1e-4);
        assert!(!f.parts.free_surface[i]);
    }
}

/// Corners: a particle in the corner of three walls (single, double and triple images) sees
/// the interior density and λ exactly; no wall-adjacent particle is flagged free surface, the
/// top layer is (all of it).
#[test]
fn tank_corner_images_give_interior_values_and_no_wall_flags() {
    let f = tank(KernelKind::WendlandC2, BoxFaces::default(), vec![]);
    let corner = find(&f, [0.5, 0.5, 0.5]);
    let centre = find(&f, [6.5, 6.5, 5.5]);
    assert_interior(&f, corner, centre);
    for i in 0..f.parts.len() {
        let top = f.parts.x[i][2] > 9.0;
        assert_eq!(
            f.parts.free_surface[i], top,
            "particle at {:?}",
            f.parts.x[i]
        );
    }
}

/// Box obstacle on the lattice inside the water: particles next to its faces see interior ρ̂
/// and λ (images across the faces fill it), and are never flagged free surface.
#[test]
fn obstacle_faces_fill_the_kernel_support() {
    // Faces far (> r_e) from the obstacle's convex edges, where the image method is exact.
    let obs = BoxObstacle {
        min_m: [3.0, 2.0, 0.0],
        max_m: [10.0, 10.0, 5.0],
    };
    let f = tank(KernelKind::WendlandC2, BoxFaces::default(), vec![obs]);
    let centre = find(&f, [0.5, 0.5, 5.5]);
    let side = find(&f, [2.5, 6.5, 2.5]);
    let above = find(&f, [6.5, 6.5, 5.5]);
    for i in [side, above] {
        assert_interior(&f, i, centre);
    }
    // No particle was created inside the obstacle.
    assert!(f.parts.x.iter().all(|x| !(x[0] > 3.0
        && x[0] < 10.0
        && x[1] > 2.0
        && x[1] < 10.0
        && x[2] < 5.0)));
}

/// A box obstacle standing free in the water (3 d from every tank wall and from the free
/// surface), faces on the lattice's half planes: with the images through its convex edges and
/// corners (`convex_edge_support`), every particle within r_e of the box, also the ones
/// diagonally off an edge or a corner, sees interior ρ̂ and λ to 1e-9 (the point images fill
/// exactly the solid quadrant or octant behind the faces, fluid-isph.md §4.3 item 1, and no
/// region twice). Without them the particles off the edges miss that quadrant: their ρ̂ reads
/// low, which the test also checks, so the option is what makes the difference.
#[test]
fn convex_obstacle_edges_and_corners_fill_the_kernel_support() {
    let obs = BoxObstacle {
        min_m: [3.0, 3.0, 3.0],
        max_m: [9.0, 8.0, 6.0],
    };
    let near_box = |f: &Fluid, i: usize| {
        let x = f.parts.x[i];
        let e: f64 = (0..3)
            .map(|k| {
                (obs.min_m[k] - x[k])
                    .max(0.0)
                    .max(x[k] - obs.max_m[k])
                    .powi(2)
            })
            .sum();
        e.sqrt() < f.re
    };
    let f = tank(
        KernelKind::WendlandC2,
        BoxFaces::default(),
        vec![obs.clone()],
    );
    let centre = find(&f, [0.5, 0.5, 5.5]);
    let mut checked = 0;
    for i in 0..f.parts.len() {
        if near_box(&f, i) {
            assert_interior(&f, i, centre);
            checked += 1;
        }
    }
    assert!(checked > 300, "{checked} particles checked");
    let single = tank_with(
        BoxFaces::default(),
        vec![obs],
        IsphParams {
            convex_edge_support: false,
            ..Default::default()
        },
    );
    let off_edge = find(&single, [9.5, 8.5, 4.5]);
    let off_corner = find(&single, [9.5, 8.5, 6.5]);
    for i in [off_edge, off_corner] {
        assert!(
            single.parts.rho_hat[i] < 999.0,
            "{:?}: {}",
            single.parts.x[i],
            single.parts.rho_hat[i]
        );
    }
}

/// A thin plate (obstacle 0.2 d thick) between two lattice planes blocks every pair across it.
#[test]
fn thin_obstacle_blocks_interaction_across_it() {
    let plate = BoxObstacle {
        min_m: [5.9, 0.0, 0.0],
        max_m: [6.1, 12.0, 10.0],
    };
    let f = tank(KernelKind::WendlandC2, BoxFaces::default(), vec![plate]);
    for i in 0..f.parts.len() {
        let left = f.parts.x[i][0] < 6.0;
        for &j in &f.nb.col[f.nb.row(i)] {
            assert_eq!(f.parts.x[j as usize][0] < 6.0, left);
        }
    }
}

/// A planar polygon can replace a tank face: with the floor given as a polygon (tank floor
/// open), the floor-adjacent particles again see interior ρ̂ and λ, also in the corners it
/// forms with the tank walls (polygon × tank-face double images).
#[test]
fn polygon_floor_acts_like_the_tank_floor() {
    let faces = BoxFaces {
        z_min: false,
        ..Default::default()
    };
    let setup = FluidSetup {
        polygons: vec![crate::setup::WallPolygon {
            vertices_m: vec![
                [0.0, 0.0, 0.0],
                [12.0, 0.0, 0.0],
                [12.0, 12.0, 0.0],
                [0.0, 12.0, 0.0],
            ],
            normal: [0.0, 0.0, 1.0],
        }],
        ..resting_lattice(faces)
    };
    let mut f = Fluid::new(setup).unwrap();
    f.update_diagnostics();
    let reference = find(&f, [6.5, 6.5, 5.5]);
    for x in [[6.5, 6.5, 0.5], [0.5, 6.5, 0.5], [0.5, 0.5, 0.5]] {
        assert_interior(&f, find(&f, x), reference);
    }
}

/// fluid-isph.md §4.3 items 5–6: the divergence of v* mirrors the wall-normal velocity only,
/// whatever the slip ratio. A sheet accelerating along a no-slip floor, v* = (c x, 0, 0), has
/// ∇·v* = c everywhere; with the slip map in the divergence (the defect of docs/isph.md §10) the
/// floor images reversed v_x and the first layer read a spurious source of the order of c
/// itself. Checked: the PPE right-hand side of the first three layers above the floor is the
/// same with s = 0 as with s = 1 (to round-off, 1e-12 relative) and equals that of an interior
/// particle (z = 5.5 d) within 5e-4 relative (measured 1.9e-4 in the first layer: the images
/// complete the lattice support up to the admission rule's edge at r_e from the wall).
#[test]
fn divergence_images_ignore_slip_ratio_fluid_isph_4_3() {
    let c = 50.0;
    let mut rhs = Vec::new();
    for slip_ratio in [0.0, 1.0] {
        let f = tank_with(
            FLOOR_ONLY,
            vec![],
            IsphParams {
                slip_ratio,
                ..Default::default()
            },
        );
        let n = f.parts.len();
        let vstar: Vec<[f64; 3]> = f.parts.x.iter().map(|x| [c * x[0], 0.0, 0.0]).collect();
        let dirichlet: Vec<bool> = f.parts.free_surface.clone();
        let ctx = OpContext {
            kernel: &f.kernel,
            walls: &f.walls,
            volume: f.volume,
            rho0: f.rho0,
        };
        let inp = AssemblyInput {
            dt: 1e-3,
            alpha: 0.0,
            gdt: [0.0; 3],
            relax_min_lambda: 0.9,
        };
        let mut sys = PpeSystem::default();
        sys.assemble(&ctx, &inp, &f.nb, &f.parts, &vstar, &dirichlet);
        assert_eq!(sys.rhs.len(), n);
        let at = |z: f64| sys.rhs[find(&f, [6.5, 6.5, z])];
        let interior = at(5.5);
        assert!(interior.abs() > 1.0, "{interior}");
        rhs.push((interior, [at(0.5), at(1.5), at(2.5)]));
    }
    let (interior, free_slip) = rhs[1];
    let no_slip = rhs[0].1;
    for (a, b) in no_slip.iter().zip(&free_slip) {
        assert!((a - b).abs() < 1e-12 * interior.abs(), "{a} vs {b}");
        assert!(
            (a - interior).abs() < 5e-4 * interior.abs(),
            "{a} vs {interior}"
        );
    }
}

/// A detached droplet does not hide the free surface below it (stage-2 scan with
/// `scan_ignores_splash`, docs/isph.md §2.7). A 12 × 12 × 10 lattice in the tank corner
/// (walls x = 0, y = 0) and one particle 1.6 d above the corner column's top particle: the
/// droplet's λ is below λ_splash (its only neighbours are the top layer, 1.6 d or more away;
/// at 1.5 d it reads 0.202, at 1.3 d 0.247, the corner images included), and it lies in the
/// umbrellas (√2 h = 1.7 d, 45°) of the corner particle and of its neighbours one d off. With
/// Marrone's scan as written 3 of them become interior (PPE unknowns with a one-sided support,
/// which ran away in the sloshing tank); with the splash particle left out of the scan every
/// top-layer particle stays free surface, as without the droplet.
#[test]
fn splash_droplet_does_not_hide_the_free_surface_at_a_corner() {
    let run = |scan_ignores_splash: bool| {
        let droplet = WaterBlock {
            min_m: [0.0, 0.0, 10.6],
            max_m: [1.0, 1.0, 11.6],
            initial_velocity_m_s: [0.0; 3],
        };
        let f = tank_with_water(
            BoxFaces::default(),
            vec![],
            vec![droplet],
            IsphParams {
                scan_ignores_splash,
                ..Default::default()
            },
        );
        let drop = find(&f, [0.5, 0.5, 11.1]);
        assert!(f.parts.lambda[drop] <= f.params.lambda_splash);
        assert!(f.parts.free_surface[drop]);
        let top: Vec<usize> = (0..f.parts.len())
            .filter(|&i| (f.parts.x[i][2] - 9.5).abs() < 1e-9)
            .collect();
        assert_eq!(top.len(), 144);
        let hidden = top.iter().filter(|&&i| !f.parts.free_surface[i]).count();
        // Below the top layer nothing changes: the droplet is outside every other umbrella.
        let below = (0..f.parts.len())
            .filter(|&i| f.parts.x[i][2] < 9.0 && f.parts.free_surface[i])
            .count();
        assert_eq!(below, 0);
        (hidden, f.parts.free_surface[find(&f, [0.5, 0.5, 9.5])])
    };
    let (hidden, corner_fs) = run(true);
    assert_eq!(hidden, 0, "top-layer particles hidden by the droplet");
    assert!(corner_fs);
    // Marrone's scan as written: the corner particle is hidden (the failure mode).
    let (hidden_old, corner_old) = run(false);
    assert!(hidden_old >= 1 && !corner_old, "hidden {hidden_old}");
    eprintln!(
        "top-layer particles hidden: {hidden} (splash left out), {hidden_old} (Marrone's scan)"
    );
}

/// A rough free surface can hide a particle with less support than a flat surface's top layer
/// (`surface_below_flat_lambda`, `marrone2010::flat_surface_lambda`). State: the 500 particles
/// nearest to particle 1776 of the stability suite's jittered tank (d = 20 mm, 0.4 × 0.2 ×
/// 0.3 m tank, `initial_jitter_over_d` = 0.2, seed 2026; positions after step 4522,
/// t = 2.2610 s, of a run with Marrone's rule), first line that particle, at the wall
/// y = 0.2 m in the top layer. With Marrone's stage 2 it is interior (its umbrella is filled by
/// two particles of its own surface layer), and in the run it then ran away as a PPE unknown
/// (p 2.4 → 12 kPa in 14 steps, |v| → 1.99 m/s); with the flat-surface bound it is free
/// surface. Particles farther than 2 r_e from it have a truncated neighbourhood here (the
/// state is cut out of the tank), so only flags within r_e of it are compared.
#[test]
fn rough_surface_particle_below_flat_lambda_is_free_surface_jittered_tank() {
    let pts: Vec<[f64; 3]> = include_str!("data/jittered_tank_hidden_surface.txt")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    assert_eq!(pts.len(), 500);
    let run = |surface_below_flat_lambda: bool| {
        // 10 × 10 × 5 = 500 lattice particles, moved to the stored state below.
        let setup = FluidSetup {
            kinematic_viscosity_m2_s: 1e-6,
            params: IsphParams {
                surface_below_flat_lambda,
                ..Default::default()
            },
            ..water_in_tank(0.02, 5e-4, [0.4, 0.2, 0.3], [0.2, 0.2, 0.1])
        };
        let mut f = Fluid::new(setup).unwrap();
        for k in 0..f.parts.len() {
            f.parts.x[k] = pts[f.parts.id[k] as usize];
        }
        f.cells.rebuild(&f.grid, &mut f.parts);
        f.update_near_planes();
        f.update_diagnostics();
        let i = f.parts.id.iter().position(|&id| id == 0).unwrap();
        let re = f.influence_radius_m();
        let near: Vec<(u64, bool)> = (0..f.parts.len())
            .filter(|&k| norm2(crate::linalg3::sub(f.parts.x[k], pts[0])) < re * re)
            .map(|k| (f.parts.id[k], f.parts.free_surface[k]))
            .collect();
        (
            f.parts.lambda[i],
            f.lambda_flat,
            f.parts.free_surface[i],
            near,
        )
    };
    let (lam, lam_flat, fs_new, near_new) = run(true);
    let (_, _, fs_old, near_old) = run(false);
    eprintln!(
        "lambda {lam:.3} (flat surface {lam_flat:.4}): free surface {fs_new} (Marrone's rule: {fs_old})"
    );
    // The stored particle has less support than a flat surface's top layer ...
    assert!(lam < lam_flat, "{lam} {lam_flat}");
    // ... Marrone's scan hides it (the failure mode), the bound does not.
    assert!(!fs_old);
    assert!(fs_new);
    // Its neighbours keep their flags.
    for ((id, a), (id2, b)) in near_new.iter().zip(&near_old) {
        assert_eq!(id, id2);
        if *id != 0 && a != b {
            let k = pts[*id as usize];
            panic!("flag of particle {id} at {k:?} changed");
        }
    }
}

/// The neighbour lists hold exactly the pairs closer than r_e (self included, rows increasing,
/// `self_slot` at i), against an all-pairs search: a jittered tank (jitter 0.3 d, so pairs lie
/// at every distance around r_e) and a droplet high above it, with and without a Verlet skin.
/// This pins the cell search's run pruning and its branch-free filter (docs/isph-performance.md
/// §8.4).
#[test]
fn neighbour_and_image_lists_match_an_all_pairs_search() {
    for skin in [0.0, 0.3] {
        let params = IsphParams {
            initial_jitter_over_d: 0.3,
            neighbour_skin_over_d: skin,
            ..Default::default()
        };
        let drop = WaterBlock {
            min_m: [5.0, 5.0, 12.0],
            max_m: [7.0, 7.0, 14.0],
            initial_velocity_m_s: [0.0; 3],
        };
        let f = tank_with_water(BoxFaces::default(), vec![], vec![drop], params);
        let (x, re2) = (&f.parts.x, f.re * f.re);
        let (mut pairs, mut images) = (0, 0);
        for i in 0..x.len() {
            let all: Vec<u32> = (0..x.len() as u32)
                .filter(|&j| norm2(crate::linalg3::sub(x[i], x[j as usize])) < re2)
                .collect();
            let row = &f.nb.col[f.nb.row(i)];
            assert_eq!(row, &all[..], "skin {skin}: row {i}");
            assert_eq!(f.nb.col[f.nb.self_slot[i] as usize] as usize, i);
            pairs += row.len();
            // Images: every admissible transform of every neighbour across faces near both,
            // tested directly (no distance bound), in list order.
            let (ni, mut want) = (&f.parts.near[i], Vec::new());
            for (k, &j) in row.iter().enumerate() {
                let nj = &f.parts.near[j as usize];
                for mask in 1..1u8 << ni.n {
                    let faces_near_j = (0..ni.n as usize)
                        .filter(|b| mask & (1 << b) != 0)
                        .all(|b| nj.ids[..nj.n as usize].contains(&ni.ids[b]));
                    if ni.ok_masks & (1 << mask) == 0 || !faces_near_j {
                        continue;
                    }
                    let img = f.walls.transform_point(ni, mask, x[j as usize]);
                    let rel = crate::linalg3::sub(x[i], img);
                    if norm2(rel) < re2 && f.walls.in_solid(img) {
                        want.push((f.nb.row(i).start + k, mask, rel.map(f64::to_bits)));
                    }
                }
            }
            let got: Vec<_> = f.nb.img[f.nb.img_row(i)]
                .iter()
                .map(|e| (e.slot as usize, e.mask, e.rel.map(f64::to_bits)))
                .collect();
            assert_eq!(got, want, "skin {skin}: images of row {i}");
            images += got.len();
        }
        // Enough pairs that the comparison means something (about 50 per particle inside).
        assert!(
            pairs > 30 * x.len(),
            "{pairs} pairs for {} particles",
            x.len()
        );
        // The walls' images are about a fifth of the pairs in this tank (floor, sides, edges,
        // corners).
        assert!(images > pairs / 10, "{images} images for {pairs} pairs");
    }
}
