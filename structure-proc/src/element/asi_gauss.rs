//! ASI-Gauss integration-point placement and shifting (`structure-asigauss.md` §2.2–2.3, after Lynn &
//! Isobe 2007 and Isobe 2017 ch. 2.3).
//!
//! A member is two linear Timoshenko elements. The one-point element integrated at s is equivalent to a
//! rigid-bodies-spring model whose springs sit at r = -s (§2.2), so the section forces computed at the
//! integration point are the forces at the stress-evaluation point r. In the elastic range the two
//! elements of a member place r at the member's Gauss points (eta = -/+ 1/sqrt(3)), which reproduces a
//! cubic element's bending (s1 = +a, s2 = -a, a = 2/sqrt(3) - 1, §2.3). After yielding, the
//! integration point moves to the end opposite to the plastic hinge so that r sits at the hinge; the
//! elastic partner moves to its midpoint (§2.3 note, tag K: recollection, unverified); on unloading the points return.

/// a = 2/sqrt(3) - 1: elastic ASI-Gauss shift (`structure-asigauss.md` §2.3).
pub const ASI_GAUSS_SHIFT: f64 = 0.154_700_538_379_251_5;

/// Which half of its ASI-Gauss member an element is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Role {
    /// Member-start side (element 1; its node 2 is the member mid-node).
    First,
    /// Member-end side (element 2; its node 1 is the member mid-node).
    Second,
}

/// Element end at which a plastic hinge sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum HingeEnd {
    /// At the element's node 1 (r = -1).
    Node1,
    /// At the element's node 2 (r = +1).
    Node2,
}

impl HingeEnd {
    /// Stress-evaluation coordinate r of the hinge.
    pub fn r(self) -> f64 {
        match self {
            HingeEnd::Node1 => -1.0,
            HingeEnd::Node2 => 1.0,
        }
    }
    /// Index (0 or 1) of the element node.
    pub fn node_slot(self) -> usize {
        match self {
            HingeEnd::Node1 => 0,
            HingeEnd::Node2 => 1,
        }
    }
}

/// Integration point s of an element from its role and the plastic state of the pair
/// (`structure-asigauss.md` §2.3 table).
pub fn integration_point(role: Role, own_hinge: Option<HingeEnd>, partner_plastic: bool) -> f64 {
    match own_hinge {
        // r at the hinge, s = -r
        Some(h) => -h.r(),
        None if partner_plastic => 0.0,
        None => match role {
            Role::First => ASI_GAUSS_SHIFT,
            Role::Second => -ASI_GAUSS_SHIFT,
        },
    }
}

/// Section forces at element coordinate `xi` from the forces `sigma` stored at r (§2.2):
/// N, Q, M_z constant; M_x(xi) = M_x + Q_y (l/2)(xi - r), M_y(xi) = M_y - Q_x (l/2)(xi - r).
/// (The signs follow from f_int = l B^T sigma; checked in the tests below.)
pub fn forces_at(sigma: &[f64; 6], r: f64, l: f64, xi: f64) -> [f64; 6] {
    let h = 0.5 * l * (xi - r);
    let mut out = *sigma;
    out[3] += sigma[2] * h;
    out[4] -= sigma[1] * h;
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::timoshenko::local_internal_force;

    /// The stress-evaluation points of the elastic placement sit at the member Gauss points
    /// eta = -/+ 1/sqrt(3) (§2.3: "0.211325 L_m from each member end").
    #[test]
    fn elastic_placement_puts_r_at_member_gauss_points() {
        let s1 = integration_point(Role::First, None, false);
        let s2 = integration_point(Role::Second, None, false);
        // element 1 covers eta in [-1, 0]: eta = (xi - 1)/2 at xi = r = -s
        let eta1 = (-s1 - 1.0) / 2.0;
        let eta2 = (-s2 + 1.0) / 2.0;
        assert!((eta1 + 1.0 / 3f64.sqrt()).abs() < 1e-15);
        assert!((eta2 - 1.0 / 3f64.sqrt()).abs() < 1e-15);
        assert!(((1.0 + eta1) / 2.0 - 0.211325).abs() < 1e-6);
        assert_eq!(
            integration_point(Role::First, Some(HingeEnd::Node1), false),
            1.0
        );
        assert_eq!(
            integration_point(Role::Second, Some(HingeEnd::Node2), false),
            -1.0
        );
        assert_eq!(integration_point(Role::Second, None, true), 0.0);
    }

    /// End moments from the linear distribution agree with the convention-free rule of §2.2:
    /// M(end1) = -f_int[theta at node 1], M(end2) = +f_int[theta at node 2].
    #[test]
    fn end_moments_match_internal_force_rule() {
        let l = 0.8;
        let sigma = [0.3, 1.7, -2.2, 0.9, -0.4, 0.1];
        for s in [-1.0, -ASI_GAUSS_SHIFT, 0.0, 0.5, 1.0] {
            let r = -s;
            let f = local_internal_force(s, l, &sigma);
            let e1 = forces_at(&sigma, r, l, -1.0);
            let e2 = forces_at(&sigma, r, l, 1.0);
            assert!((e1[3] + f[3]).abs() < 1e-14 && (e1[4] + f[4]).abs() < 1e-14);
            assert!((e2[3] - f[9]).abs() < 1e-14 && (e2[4] - f[10]).abs() < 1e-14);
            // transferring the forces to a new r and computing f_int with s_new = -r_new leaves f_int
            // unchanged (equilibrium preserved at a shift, §2.3).
            let r_new = 0.37;
            let moved = forces_at(&sigma, r, l, r_new);
            let f_new = local_internal_force(-r_new, l, &moved);
            assert!((f_new - f).norm() < 1e-14);
        }
    }
}
