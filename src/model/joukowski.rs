//! Exact symmetric Joukowski sections (MODEL.md §3).
//!
//! Circle plane: centre −ε on the real axis, radius a = 1 + ε; map Z = ζ + 1/ζ. The cusp
//! (trailing edge) is at Z = 2 (ζ = 1, φ = 0), the leading edge at φ = π, and the chord is
//! 2 + (1+2ε) + 1/(1+2ε). The top surface is ζ(φ) = −ε + a e^{iφ}, φ ∈ (0, π).
//!
//! With the Kutta condition at the cusp and the stream at angle α_e, the surface speed is
//! (u/U)² = 4 (sin(φ − α_e) + sin α_e)² / |1 − ζ⁻²|². Writing sin(φ−α)+sin α =
//! 2 sin(φ/2) cos(φ/2 − α) and 1 − ζ⁻² = (ζ−1)(ζ+1)/ζ² with ζ − 1 = 2ia sin(φ/2) e^{iφ/2}
//! cancels the 0/0 at the cusp exactly:
//!
//! (u/U)² = 4 cos²(φ/2 − α_e) |ζ|⁴ / (a² |ζ+1|²),
//!
//! which is what is evaluated here, with analytic φ-derivatives.

use super::error::GeometryError;

/// One exact Joukowski profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// ε: the circle centre is at −ε, its radius 1 + ε.
    pub eps: f64,
    a: f64,
    x_le: f64,
    chord: f64,
}

/// The surface flow at one point of the top surface, chordwise coordinates scaled by the
/// chord (x̂ = x/c from the geometric leading edge).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// x/c from the leading edge.
    pub x: f64,
    /// C_p = 1 − (u/U)².
    pub cp: f64,
    /// dC_p/d(x/c).
    pub dcp_dx: f64,
    /// (u/U)².
    pub q: f64,
}

/// One top-surface point's geometry ([`Section::fixed_point`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedPoint {
    /// φ of the point.
    pub phi: f64,
    a: f64,
    r2: f64,
    p2: f64,
    dr2: f64,
    dp2: f64,
    /// x/c of the point.
    pub x: f64,
    dxh: f64,
}

impl FixedPoint {
    /// [`Section::surface`] at this point for a stream at angle α_e.
    #[inline]
    pub fn surface(&self, alpha_e: f64) -> SurfacePoint {
        let (a, r2, p2) = (self.a, self.r2, self.p2);
        let half = 0.5 * self.phi - alpha_e;
        let (hs, hc) = half.sin_cos();
        let q = 4.0 * hc * hc * r2 * r2 / (a * a * p2);
        // d ln q / dφ = −tan(φ/2 − α) + 2 r2'/r2 − p2'/p2, written without the tan pole:
        // q' = q (2 r2'/r2 − p2'/p2) − 4 hs hc r2²/(a² p2)
        let dq = q * (2.0 * self.dr2 / r2 - self.dp2 / p2) - 4.0 * hs * hc * r2 * r2 / (a * a * p2);
        SurfacePoint {
            x: self.x,
            cp: 1.0 - q,
            dcp_dx: -dq / self.dxh,
            q,
        }
    }
}

impl Section {
    /// The profile with circle offset ε > 0.
    pub fn new(eps: f64) -> Self {
        let a = 1.0 + eps;
        let r = 1.0 + 2.0 * eps;
        let x_le = -(r + 1.0 / r);
        Section {
            eps,
            a,
            x_le,
            chord: 2.0 - x_le,
        }
    }

    /// The profile whose exact max thickness over exact chord is `tc` (0 < tc < 0.5...;
    /// a Joukowski profile reaches about 0.77 at most).
    pub fn with_thickness_ratio(tc: f64) -> Result<Self, GeometryError> {
        if !(tc.is_finite() && tc > 0.0 && tc < 0.7) {
            return Err(GeometryError::OutOfRange {
                name: "thickness_ratio",
                value: tc,
                bound: "a Joukowski section needs 0 < t/c < 0.7",
            });
        }
        // t/c(ε) increases monotonically; bracket and bisect (60 halvings: ε to 1e-16).
        let (mut lo, mut hi) = (0.0_f64, 0.05_f64);
        while Section::new(hi).thickness_ratio() < tc {
            lo = hi;
            hi *= 2.0;
            if hi > 1e4 {
                return Err(GeometryError::Numerical {
                    what: format!("no Joukowski profile has t/c = {tc}"),
                });
            }
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if Section::new(mid).thickness_ratio() < tc {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(Section::new(0.5 * (lo + hi)))
    }

    /// Chord in the Z plane: 2 + (1+2ε) + 1/(1+2ε).
    pub fn chord_map(&self) -> f64 {
        self.chord
    }

    /// ζ(φ) on the top surface, as (re, im).
    #[inline]
    fn zeta(&self, phi: f64) -> (f64, f64) {
        let (s, c) = phi.sin_cos();
        (self.a * c - self.eps, self.a * s)
    }

    /// The profile point (x/c, y/c) of the top surface at φ.
    pub fn point(&self, phi: f64) -> (f64, f64) {
        let (re, im) = self.zeta(phi);
        let r2 = re * re + im * im;
        let x = re * (1.0 + 1.0 / r2);
        let y = im * (1.0 - 1.0 / r2);
        ((x - self.x_le) / self.chord, y / self.chord)
    }

    /// Exact max thickness over exact chord: 2 max_φ y(φ) / chord, in closed form.
    ///
    /// On the circle ζ = a e^{iφ} − ε (a = 1 + ε) the top surface is
    /// y(φ) = a sin φ (1 − 1/D), D = |ζ|² = 1 + B (1 − cos φ) with B = 2aε, so
    /// y = a sin φ · B(1 − c)/(1 + B(1 − c)), c = cos φ. Setting dy/dφ = 0 and multiplying
    /// by D² gives the cubic (c − 1)(B c² − (2 + B) c − 1) = 0 in c: the root c = 1 is the
    /// trailing-edge cusp, and of the quadratic's two roots (product −1/B) the negative one,
    /// c* = −2 / ((2 + B) + √((2 + B)² + 4B)), is the one in (−1, 1): the maximum
    /// thickness. Written so that nothing cancels (1 − 1/D as B(1 − c)/D) it is exact to
    /// rounding for every ε; a golden-section search over φ, which this replaced (the same
    /// value to ~1e-16 relative, 60 evaluations with a sine and cosine each, most of a
    /// geometry build's time), is the test's reference (tests/model_sections.rs).
    pub fn thickness_ratio(&self) -> f64 {
        let b = 2.0 * self.a * self.eps;
        let k = 2.0 + b;
        let c = -2.0 / (k + (k * k + 4.0 * b).sqrt());
        // D − 1 on the circle at c*
        let d_minus_1 = b * (1.0 - c);
        let y = self.a * ((1.0 - c) * (1.0 + c)).sqrt() * d_minus_1 / (1.0 + d_minus_1);
        2.0 * y / self.chord
    }

    /// (u/U)² at φ for a stream at angle α_e (Kutta condition at the cusp).
    #[inline]
    pub fn speed_squared(&self, phi: f64, alpha_e: f64) -> f64 {
        let (re, im) = self.zeta(phi);
        let r2 = re * re + im * im;
        let p2 = (re + 1.0) * (re + 1.0) + im * im;
        let c = (0.5 * phi - alpha_e).cos();
        4.0 * c * c * r2 * r2 / (self.a * self.a * p2)
    }

    /// d ln(u/U)² / dφ.
    #[inline]
    pub fn dlnq_dphi(&self, phi: f64, alpha_e: f64) -> f64 {
        let (s, c) = phi.sin_cos();
        let re = self.a * c - self.eps;
        let im = self.a * s;
        let r2 = re * re + im * im;
        let p2 = (re + 1.0) * (re + 1.0) + im * im;
        let dr2 = 2.0 * self.a * self.eps * s;
        let dp2 = -2.0 * (1.0 - self.eps) * self.a * s;
        -(0.5 * phi - alpha_e).tan() + 2.0 * dr2 / r2 - dp2 / p2
    }

    /// Everything the separation criterion needs at φ, with analytic derivatives.
    #[inline]
    pub fn surface(&self, phi: f64, alpha_e: f64) -> SurfacePoint {
        self.fixed_point(phi).surface(alpha_e)
    }

    /// The α_e-independent part of [`Section::surface`] at φ, for evaluating the flow at one
    /// point for many α_e (the threshold-point search of the stall angle).
    #[inline]
    pub fn fixed_point(&self, phi: f64) -> FixedPoint {
        let (s, c) = phi.sin_cos();
        let a = self.a;
        let re = a * c - self.eps;
        let im = a * s;
        let r2 = re * re + im * im;
        let p2 = (re + 1.0) * (re + 1.0) + im * im;
        let dr2 = 2.0 * a * self.eps * s;
        let dp2 = -2.0 * (1.0 - self.eps) * a * s;
        // x = Re ζ (1 + 1/r2)
        let x = re * (1.0 + 1.0 / r2);
        let dx = -a * s * (1.0 + 1.0 / r2) - re * dr2 / (r2 * r2);
        FixedPoint {
            phi,
            a,
            r2,
            p2,
            dr2,
            dp2,
            x: (x - self.x_le) / self.chord,
            dxh: dx / self.chord,
        }
    }

    /// φ ∈ (0, π) of the top-surface point at x/c = `x_hat` (x/c falls monotonically from the
    /// trailing edge, φ = 0, to the leading edge, φ = π), to 1e-15 in φ by Brent's method on
    /// the exact x(φ); `None` outside the open interval (0, 1) or if the search fails.
    pub fn phi_at_x(&self, x_hat: f64) -> Option<f64> {
        if !(x_hat > 0.0 && x_hat < 1.0) {
            return None;
        }
        let f = |phi: f64| self.point(phi).0 - x_hat;
        let (lo, hi) = (0.0, std::f64::consts::PI);
        super::roots::brent(f, lo, hi, f(lo), f(hi), 1e-15, 200)
            .ok()
            .map(|r| r.x)
    }

    /// φ of the suction peak (the maximum of u on the top surface) for α_e ≥ 0: a coarse
    /// scan of (u/U)² on 32 points of φ ∈ [0.25π, π) (the peak lies upstream of the maximum
    /// thickness for α_e ≥ 0), then Brent's method on the analytic d ln(u/U)²/dφ.
    pub fn suction_peak(&self, alpha_e: f64) -> f64 {
        let n = 32;
        let pi = std::f64::consts::PI;
        let start = 0.25 * pi;
        let h = (pi - start) / n as f64;
        let mut best = (0usize, f64::MIN);
        for i in 1..n {
            let phi = start + h * i as f64;
            let q = self.speed_squared(phi, alpha_e);
            if q > best.1 {
                best = (i, q);
            }
        }
        let lo = start + (best.0 as f64 - 1.0) * h;
        let hi = (start + (best.0 + 1) as f64 * h).min(pi);
        // the maximum is where d ln q/dφ changes sign from + to −: Brent on the analytic
        // derivative, golden section if the coarse bracket does not hold a sign change
        let (dlo, dhi) = (self.dlnq_dphi(lo.max(1e-12), alpha_e), self.dlnq_dphi(hi, alpha_e));
        if dlo > 0.0 && dhi < 0.0 {
            if let Ok(r) = super::roots::brent(|p| self.dlnq_dphi(p, alpha_e), lo.max(1e-12), hi, dlo, dhi, 1e-12, 100)
            {
                return r.x;
            }
        }
        super::roots::golden_max(|p| self.speed_squared(p, alpha_e), lo, hi, 1e-10)
    }

    /// Lift coefficient (on the chord) from integrating the exact surface pressure around
    /// the whole profile: F = −∮ C_p n ds (½ρU² units), lift its component normal to the
    /// stream. The integrand is smooth and periodic in φ, so the midpoint rule with the
    /// analytic dZ/dφ converges spectrally.
    pub fn pressure_lift_coefficient(&self, alpha_e: f64, n: usize) -> f64 {
        let pi2 = 2.0 * std::f64::consts::PI;
        let h = pi2 / n as f64;
        let a = self.a;
        let (mut fx, mut fy) = (0.0, 0.0);
        for i in 0..n {
            let phi = (i as f64 + 0.5) * h;
            let (s, c) = phi.sin_cos();
            let re = a * c - self.eps;
            let im = a * s;
            let r2 = re * re + im * im;
            let dr2 = 2.0 * a * self.eps * s;
            let dx = -a * s * (1.0 + 1.0 / r2) - re * dr2 / (r2 * r2);
            let dy = a * c * (1.0 - 1.0 / r2) + im * dr2 / (r2 * r2);
            let cp = 1.0 - self.speed_squared(phi, alpha_e);
            // counter-clockwise contour: outward normal × ds = (dy, −dx) dφ
            fx += -cp * dy * h;
            fy += cp * dx * h;
        }
        let lift = -fx * alpha_e.sin() + fy * alpha_e.cos();
        lift / self.chord
    }

    /// The exact Kutta–Joukowski lift coefficient of this profile: with the cusp at ζ = 1
    /// on a circle of radius a centred on the real axis, Γ = 4π U a sin α_e, and
    /// C_l = ρUΓ/(½ρU² c) = 8π a sin α_e / c.
    pub fn kutta_lift_coefficient(&self, alpha_e: f64) -> f64 {
        8.0 * std::f64::consts::PI * self.a * alpha_e.sin() / self.chord
    }
}
