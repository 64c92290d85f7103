//! # structure-proc: the ASI-Gauss beam solver
//!
//! The structural half of the unresolved fluid-structure coupling of Ohinata, Omura, Asai & Isobe (seed
//! paper section 3), as a library: 3D linear Timoshenko beam elements (6 DOF per node) with the
//! ASI-Gauss placement of their single integration point, plastic hinges in section forces, updated-
//! Lagrangian geometric nonlinearity, Newmark's method with beta = 4/9, delta = 5/6 in the incremental
//! form of eq. (14), fracture by the strain criterion eq. (17) with node splitting, and penalty-sphere
//! contact. Loads arrive as point forces at (element, xi) and are applied by eqs. (22)–(23).
//!
//! The library knows nothing about processes, protocols or case files (it borrows only the
//! protocol's codec, to encode its checkpoint state): [`Structure::new`] takes a
//! [`StructureSetup`], [`Structure::step`] advances one window, [`Structure::segments`] reports the
//! geometry the coupling needs. Design notes and sources: `shared/design/structure-asigauss.md`;
//! validation record: `docs/asigauss.md`.
//!
//! ```
//! use structure_proc::*;
//! let setup = StructureSetup {
//!     gravity_m_s2: [0.0, 0.0, -9.8],
//!     members: vec![MemberDef {
//!         name: "prism".into(),
//!         start_m: [0.4, 0.1, 0.0],
//!         end_m: [0.4, 0.1, 0.3],
//!         section: RectSection { width_m: 0.05, depth_m: 0.05, shear_correction: None },
//!         orientation: None,
//!         material: Material::seed_table2(),
//!         support_start: Support::Fixed,
//!         support_end: Support::Free,
//!         asi_members: None,
//!         initial_velocity_m_s: [0.0; 3],
//!     }],
//!     ..Default::default()
//! };
//! let mut s = Structure::new(setup).unwrap();
//! let id = s.segments().last().unwrap().element_id;
//! let stats = s.step(5e-4, &[PointLoad { element_id: id, xi: 0.0, force_n: [1.0, 0.0, 0.0] }]).unwrap();
//! assert_eq!(stats.step, 1);
//! ```
//!
//! Dependencies: nalgebra for the 12 x 12 element algebra and small dense eigenproblems, faer for the
//! sparse global system (supernodal/simplicial Cholesky with the symbolic analysis reused while the
//! topology is unchanged), rayon for element-parallel loops, serde/toml for the setup structs.
//!
//! ## Where things are
//!
//! | module | what it holds |
//! |---|---|
//! | [`structure`] | [`Structure`]: the model, its state and the Newmark step in the order of `structure-asigauss.md` §2.7 |
//! | [`setup`], [`params`], [`error`] | what a structure is made of (plain data, validated), the numerical parameters with their sources, the typed errors |
//! | [`model`] | nodes, elements and members built from a setup; the mutable state |
//! | [`element`] | the Timoshenko element with one integration point, the ASI-Gauss placement, the co-rotational increment, section constants, finite rotations |
//! | [`material`] | plastic hinges (yield function, D_ep, return) and fracture (eq. (17), node splitting) |
//! | [`integration`] | Newmark coefficients (eq. (14)), the state update, time-step limits, sub-stepping, energy and health checks |
//! | [`solve`] | element matrices and global assembly, the sparse Cholesky system, statics and collapse search, modal and buckling analysis |
//! | [`contact`] | penalty-sphere contact, member–member and member–wall |
//! | [`loads`] | point loads at (element, xi) by eqs. (22)–(23), prescribed load histories, self-weight |
//! | [`checkpoint`] | [`Structure::save_state`] and [`Structure::restore`]: the state a restart needs, what is saved and what rebuilt |
//! | [`views`] | plain-data views for the coupling and the outputs: segments, elements, events, statistics |

#![warn(missing_docs)]

pub mod checkpoint;
pub mod contact;
pub mod element;
pub mod error;
pub mod integration;
pub mod loads;
pub mod material;
pub mod model;
pub mod params;
pub mod setup;
pub mod solve;
pub mod structure;
pub mod views;

pub use element::asi_gauss::HingeEnd;
pub use error::StructureError;
pub use integration::substep::WindowStats;
pub use integration::time_step::TimeStepLimits;
pub use params::{
    AsiGaussParams, CollapseSearchParams, ContactParams, RayleighDamping, StaticSolveParams,
};
pub use setup::{
    ContactWall, FractureCriticalValues, LoadHistory, Material, MemberDef, PointLoad,
    PrescribedLoad, RectSection, StructureSetup, Support,
};
pub use solve::statics::{CollapseReport, HingeEvent, StaticReport};
pub use structure::Structure;
pub use views::{
    ElementView, Energies, FractureEvent, Segment, SplitBalance, StepStats, StructureEvent,
};
