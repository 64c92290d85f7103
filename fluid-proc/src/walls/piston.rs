//! Piston wave makers: the displacement X(t) of a tank face moving along its inward normal
//! (docs/isph.md, "Piston wave maker"), from a table or generated for a solitary wave by
//! Goring's method. The walls ([`super::Walls`]) move the face to X(t) and give its images the
//! wall's velocity and acceleration.
//!
//! X(t) is a piecewise cubic Hermite curve through nodes (t_k, X_k) with slopes X'_k: C¹, so
//! the wall velocity is continuous and its acceleration bounded. The monotone slopes of Fritsch
//! & Carlson (1980, SIAM J. Numer. Anal. 17: 238–246, in the harmonic-mean form of Fritsch &
//! Butland 1984) keep the curve between neighbouring nodes, so a table that starts at 0 and
//! never goes negative gives a piston that never leaves the tank. Written here: the few lines
//! of a one-dimensional interpolant and ODE integration need no crate.

/// A prescribed displacement X(t) ≥ 0 of a piston, m, along the face's inward normal.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PistonMotion {
    /// Node times, s (strictly increasing, at least two).
    t: Vec<f64>,
    /// Displacements at the nodes, m.
    x: Vec<f64>,
    /// Slopes dX/dt at the nodes, m/s.
    slope: Vec<f64>,
}

/// Goring's (1978) solitary-wave paddle: the wave's constants (first-order Boussinesq
/// solitary wave, Goring 1978 eqs. 3.1–3.4; also Dean & Dalrymple, *Water Wave Mechanics for
/// Engineers and Scientists*, §11.4).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Solitary {
    /// Wave height H, m.
    pub height: f64,
    /// Still-water depth h, m.
    pub depth: f64,
    /// |g|, m/s².
    pub gravity: f64,
    /// Paddle start, s.
    pub start: f64,
}

impl Solitary {
    /// Decay constant k = √(3H / (4h³)), 1/m.
    pub fn k(&self) -> f64 {
        (3.0 * self.height / (4.0 * self.depth.powi(3))).sqrt()
    }

    /// Celerity c = √(g (h + H)), m/s.
    pub fn celerity(&self) -> f64 {
        (self.gravity * (self.depth + self.height)).sqrt()
    }

    /// The paddle's run time T = 2 (3.8 + H/h) / (k c), s (Goring 1978 eq. 3.10: the wave
    /// is generated between the points where η = 0.002 H on either side of the crest).
    pub fn duration(&self) -> f64 {
        2.0 * (3.8 + self.height / self.depth) / (self.k() * self.celerity())
    }

    /// Surface elevation η = H sech²(k (c (t − t_s − T/2) − x)) of the wave the paddle makes:
    /// its crest passes the paddle's rest position at t_s + T/2.
    pub fn elevation(&self, t: f64, x: f64) -> f64 {
        let theta = self.k() * (self.celerity() * (t - self.start - 0.5 * self.duration()) - x);
        self.height / theta.cosh().powi(2)
    }

    /// The paddle velocity dX/dt = c η(X, t) / (h + η(X, t)) (Goring 1978 eq. 3.8: the
    /// paddle moves with the depth-averaged velocity of the wave at its face).
    pub fn paddle_velocity(&self, t: f64, x: f64) -> f64 {
        let eta = self.elevation(t, x);
        self.celerity() * eta / (self.depth + eta)
    }
}

/// Steps of the RK4 integration of the paddle ODE over the paddle's run time.
const SOLITARY_STEPS: usize = 4000;

impl PistonMotion {
    /// The motion of a case's wave maker (a validated one: `FluidSetup::validate`), |g| the
    /// gravity for a solitary wave.
    pub fn of(w: &crate::setup::WaveMaker, gravity: f64) -> PistonMotion {
        match &w.solitary {
            Some(s) => PistonMotion::solitary(&Solitary {
                height: s.height_m,
                depth: s.depth_m,
                gravity,
                start: s.start_s,
            }),
            None => PistonMotion::from_table(&w.time_s, &w.displacement_m),
        }
    }

    /// The monotone cubic through a table (times strictly increasing, at least two nodes);
    /// the slopes at the two ends are 0 (a piston starts and ends at rest).
    pub fn from_table(t: &[f64], x: &[f64]) -> PistonMotion {
        let n = t.len();
        let secant: Vec<f64> = (0..n - 1)
            .map(|k| (x[k + 1] - x[k]) / (t[k + 1] - t[k]))
            .collect();
        let mut slope = vec![0.0; n];
        for k in 1..n - 1 {
            let (d0, d1) = (secant[k - 1], secant[k]);
            if d0 * d1 > 0.0 {
                let (h0, h1) = (t[k] - t[k - 1], t[k + 1] - t[k]);
                slope[k] = 3.0 * (h0 + h1) / ((2.0 * h1 + h0) / d0 + (h1 + 2.0 * h0) / d1);
            }
        }
        PistonMotion {
            t: t.to_vec(),
            x: x.to_vec(),
            slope,
        }
    }

    /// Goring's paddle for `wave`: dX/dt = c η(X, t)/(h + η(X, t)) integrated by RK4 over
    /// [t_s, t_s + T] from X = 0, kept as Hermite nodes with the ODE's own slopes (so the
    /// curve's velocity is the ODE's at every node); at rest before and after.
    pub fn solitary(wave: &Solitary) -> PistonMotion {
        let n = SOLITARY_STEPS;
        let h = wave.duration() / n as f64;
        let f = |t: f64, x: f64| wave.paddle_velocity(t, x);
        let mut t = Vec::with_capacity(n + 1);
        let mut x = Vec::with_capacity(n + 1);
        let mut slope = Vec::with_capacity(n + 1);
        let (mut tk, mut xk) = (wave.start, 0.0);
        for _ in 0..=n {
            t.push(tk);
            x.push(xk);
            slope.push(f(tk, xk));
            let k1 = f(tk, xk);
            let k2 = f(tk + 0.5 * h, xk + 0.5 * h * k1);
            let k3 = f(tk + 0.5 * h, xk + 0.5 * h * k2);
            let k4 = f(tk + h, xk + h * k3);
            xk += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            tk += h;
        }
        PistonMotion { t, x, slope }
    }

    /// Displacement X(t), m, and velocity X'(t), m/s. Before the first node the piston rests
    /// at X_0, after the last at X_n.
    pub fn at(&self, time: f64) -> (f64, f64) {
        let n = self.t.len();
        if time <= self.t[0] {
            return (self.x[0], 0.0);
        }
        if time >= self.t[n - 1] {
            return (self.x[n - 1], 0.0);
        }
        let k = self.t.partition_point(|&tk| tk <= time) - 1;
        let dt = self.t[k + 1] - self.t[k];
        let s = (time - self.t[k]) / dt;
        let (x0, x1) = (self.x[k], self.x[k + 1]);
        let (m0, m1) = (self.slope[k] * dt, self.slope[k + 1] * dt);
        // Cubic Hermite basis on s ∈ [0, 1] and its derivative.
        let (s2, s3) = (s * s, s * s * s);
        let x = (2.0 * s3 - 3.0 * s2 + 1.0) * x0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * x1
            + (s3 - s2) * m1;
        let dxds = (6.0 * s2 - 6.0 * s) * x0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * x1
            + (3.0 * s2 - 2.0 * s) * m1;
        (x, dxds / dt)
    }

    /// The largest speed |X'|, m/s, over 32 points of each interval (a cubic's derivative is a
    /// parabola: its extreme lies in an interval's interior or at a node).
    pub fn max_speed(&self) -> f64 {
        let mut top: f64 = 0.0;
        for k in 0..self.t.len() - 1 {
            for s in 0..=32 {
                let t = self.t[k] + (self.t[k + 1] - self.t[k]) * s as f64 / 32.0;
                top = top.max(self.at(t).1.abs());
            }
        }
        top
    }

    /// The largest displacement, m (the curve stays between neighbouring nodes).
    pub fn max_displacement(&self) -> f64 {
        self.x.iter().fold(0.0, |a: f64, &b| a.max(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The monotone table keeps its values, is C¹ (velocity continuous across a node) and
    /// stays inside [min, max] of neighbouring nodes where plain cubic slopes would undershoot
    /// (0, 0, 1: the three-point slope at the middle node would dip below 0).
    #[test]
    fn table_interpolant_is_monotone_and_c1() {
        let m = PistonMotion::from_table(&[0.0, 1.0, 2.0, 4.0], &[0.0, 0.0, 1.0, 1.5]);
        assert_eq!(m.at(1.0).0, 0.0);
        assert_eq!(m.at(2.0).0, 1.0);
        assert_eq!(m.at(-1.0), (0.0, 0.0));
        assert_eq!(m.at(5.0), (1.5, 0.0));
        let mut prev = 0.0;
        for i in 0..=400 {
            let (x, v) = m.at(i as f64 * 0.01);
            assert!(
                x >= prev - 1e-15 && v >= -1e-12,
                "t = {}: x {x}, v {v}",
                i as f64 * 0.01
            );
            prev = x;
        }
        let (_, vl) = m.at(2.0 - 1e-9);
        let (_, vr) = m.at(2.0 + 1e-9);
        assert!(
            (vl - vr).abs() < 1e-6,
            "velocity jumps at a node: {vl} vs {vr}"
        );
        // Velocity is the derivative of the displacement (central difference, 1e-7 s).
        let (xa, _) = m.at(2.5 - 1e-7);
        let (xb, _) = m.at(2.5 + 1e-7);
        assert!(((xb - xa) / 2e-7 - m.at(2.5).1).abs() < 1e-6);
    }

    /// Goring's paddle against two facts that are not the code's: (1) water volume: the
    /// paddle sweeps h S below the still level and the wave carries ∫ η dx = 2H/k above it, so
    /// S = 2H/(k h) (Goring 1978 eq. 3.9), to 0.5 % and from below (the paddle stops at the
    /// η = 0.002 H tails, which hold 0.2 % of the wave); (2) at the crest the paddle moves with
    /// the crest's depth-averaged velocity c H/(h + H), to 0.5 %.
    #[test]
    fn solitary_paddle_sweeps_the_wave_volume() {
        let w = Solitary {
            height: 0.04,
            depth: 0.2,
            gravity: 9.81,
            start: 0.1,
        };
        let m = PistonMotion::solitary(&w);
        let s = m.max_displacement();
        let limit = 2.0 * w.height / (w.k() * w.depth);
        assert!(
            s < limit && s > 0.995 * limit,
            "stroke {s} m, 2H/(kh) = {limit} m"
        );
        assert_eq!(m.at(0.0), (0.0, 0.0));
        assert_eq!(m.at(w.start + w.duration() + 1.0), (s, 0.0));
        let fastest = (0..=10_000)
            .map(|i| m.at(w.start + i as f64 * 1e-4 * w.duration()).1)
            .fold(0.0, f64::max);
        let crest = w.celerity() * w.height / (w.depth + w.height);
        assert!(
            (fastest / crest - 1.0).abs() < 5e-3,
            "fastest {fastest} m/s, crest {crest} m/s"
        );
    }
}
