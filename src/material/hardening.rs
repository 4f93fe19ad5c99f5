//! Isotropic hardening laws σ_y(p), p the accumulated (equivalent) plastic strain.

use super::{MaterialError, check};

/// A yield stress as a function of the accumulated plastic strain p ≥ 0.
pub trait HardeningLaw {
    /// σ_y(p).
    fn yield_stress(&self, p: f64) -> f64;

    /// (σ_y(p), dσ_y/dp) together: the return mapping needs both at every iteration, and laws
    /// with a `powf` share it between the two.
    fn eval(&self, p: f64) -> (f64, f64);

    /// dσ_y/dp.
    fn slope(&self, p: f64) -> f64 {
        self.eval(p).1
    }
}

/// σ_y = σ_y0 + H p.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    yield_stress: f64,
    modulus: f64,
}

impl Linear {
    /// Initial yield stress σ_y0 > 0 and hardening modulus H ≥ 0 (H = 0: perfect plasticity;
    /// softening, which would drive σ_y below zero, belongs to the damage law).
    pub fn new(yield_stress: f64, modulus: f64) -> Result<Self, MaterialError> {
        check(
            "yield",
            yield_stress,
            yield_stress > 0.0,
            "a positive stress (Pa)",
        )?;
        check(
            "modulus",
            modulus,
            modulus >= 0.0,
            "a non-negative hardening modulus (Pa)",
        )?;
        Ok(Self {
            yield_stress,
            modulus,
        })
    }

    pub fn initial_yield(&self) -> f64 {
        self.yield_stress
    }

    pub fn modulus(&self) -> f64 {
        self.modulus
    }
}

impl HardeningLaw for Linear {
    #[inline]
    fn yield_stress(&self, p: f64) -> f64 {
        self.yield_stress + self.modulus * p
    }

    #[inline]
    fn eval(&self, p: f64) -> (f64, f64) {
        (self.yield_stress(p), self.modulus)
    }
}

/// Swift's law σ_y = K (ε_0 + p)^n, with ε_0 = (σ_y0/K)^(1/n) so that σ_y(0) = σ_y0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swift {
    yield_stress: f64,
    k: f64,
    n: f64,
    eps0: f64,
}

impl Swift {
    /// Initial yield σ_y0 > 0, strength coefficient K > 0, exponent n > 0.
    pub fn new(yield_stress: f64, k: f64, n: f64) -> Result<Self, MaterialError> {
        check(
            "yield",
            yield_stress,
            yield_stress > 0.0,
            "a positive stress (Pa)",
        )?;
        check("k", k, k > 0.0, "a positive strength coefficient (Pa)")?;
        check("n", n, n > 0.0, "a positive hardening exponent")?;
        let eps0 = (yield_stress / k).powf(1.0 / n);
        // A tiny n with σ_y0 < K underflows ε_0, and σ_y(0) would be 0 instead of σ_y0.
        check(
            "n",
            n,
            eps0.is_normal(),
            "an exponent for which ε_0 = (σ_y0/K)^(1/n) is representable",
        )?;
        Ok(Self {
            yield_stress,
            k,
            n,
            eps0,
        })
    }

    pub fn initial_yield(&self) -> f64 {
        self.yield_stress
    }

    pub fn k(&self) -> f64 {
        self.k
    }

    pub fn n(&self) -> f64 {
        self.n
    }

    /// ε_0 = (σ_y0/K)^(1/n).
    pub fn eps0(&self) -> f64 {
        self.eps0
    }
}

impl HardeningLaw for Swift {
    #[inline]
    fn yield_stress(&self, p: f64) -> f64 {
        self.k * (self.eps0 + p).powf(self.n)
    }

    #[inline]
    fn eval(&self, p: f64) -> (f64, f64) {
        let s = self.yield_stress(p);
        // dσ_y/dp = n K (ε_0 + p)^(n−1) = n σ_y / (ε_0 + p): one powf for both.
        (s, self.n * s / (self.eps0 + p))
    }
}

/// Piecewise-linear σ_y(p) through measured points.
///
/// Beyond the last point the curve stays flat at its last value (perfect plasticity, the
/// Abaqus convention): extrapolating the last slope would turn a noisy or softening last segment
/// into an unbounded or negative yield stress. Give points up to the largest strain a run
/// reaches (for a damage model, at least ε_R).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    points: Vec<(f64, f64)>,
}

impl Table {
    /// `points` are (p, σ_y): the first at p = 0, p strictly increasing, every σ_y > 0 and all
    /// values finite. Softening segments are allowed (σ_y stays positive between positive
    /// points).
    pub fn new(points: Vec<(f64, f64)>) -> Result<Self, MaterialError> {
        let err = |index, reason| Err(MaterialError::Table { index, reason });
        if points.is_empty() {
            return err(
                0,
                "the table is empty: give at least the initial yield point (0, σ_y0)",
            );
        }
        if points[0].0 != 0.0 {
            return err(
                0,
                "the first plastic strain must be 0 (the initial yield point)",
            );
        }
        for (i, &(p, s)) in points.iter().enumerate() {
            if !p.is_finite() || !s.is_finite() {
                return err(i, "values must be finite");
            }
            if s <= 0.0 {
                return err(i, "the yield stress must be positive");
            }
            if i > 0 && p <= points[i - 1].0 {
                return err(i, "plastic strains must be strictly increasing");
            }
        }
        Ok(Self { points })
    }

    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }
}

impl HardeningLaw for Table {
    #[inline]
    fn yield_stress(&self, p: f64) -> f64 {
        self.eval(p).0
    }

    /// At a breakpoint the slope is that of the segment to the right, the one the next plastic
    /// increment follows.
    #[inline]
    fn eval(&self, p: f64) -> (f64, f64) {
        let pts = &self.points;
        let last = pts[pts.len() - 1];
        if p >= last.0 {
            return (last.1, 0.0);
        }
        // First index with p_i > p, so segment i−1 holds p (p < 0 falls on the first one).
        let i = pts.partition_point(|q| q.0 <= p).max(1);
        let (p0, s0) = pts[i - 1];
        let (p1, s1) = pts[i];
        let h = (s1 - s0) / (p1 - p0);
        (s0 + h * (p - p0), h)
    }
}

/// The hardening laws a scene can name, dispatched by one predictable match.
#[derive(Debug, Clone, PartialEq)]
pub enum Hardening {
    Linear(Linear),
    Swift(Swift),
    Table(Table),
}

impl HardeningLaw for Hardening {
    #[inline]
    fn yield_stress(&self, p: f64) -> f64 {
        match self {
            Hardening::Linear(h) => h.yield_stress(p),
            Hardening::Swift(h) => h.yield_stress(p),
            Hardening::Table(h) => h.yield_stress(p),
        }
    }

    #[inline]
    fn eval(&self, p: f64) -> (f64, f64) {
        match self {
            Hardening::Linear(h) => h.eval(p),
            Hardening::Swift(h) => h.eval(p),
            Hardening::Table(h) => h.eval(p),
        }
    }
}

impl From<Linear> for Hardening {
    fn from(h: Linear) -> Self {
        Hardening::Linear(h)
    }
}

impl From<Swift> for Hardening {
    fn from(h: Swift) -> Self {
        Hardening::Swift(h)
    }
}

impl From<Table> for Hardening {
    fn from(h: Table) -> Self {
        Hardening::Table(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central difference of σ_y; its truncation error is O(δ²σ_y''') and its rounding
    /// O(ε σ_y/δ), both ≲ 1e-7 relative for δ = 1e-6 at p ≳ 1e-3.
    fn fd_slope(h: &impl HardeningLaw, p: f64) -> f64 {
        let d = 1e-6;
        (h.yield_stress(p + d) - h.yield_stress(p - d)) / (2.0 * d)
    }

    #[test]
    fn swift_starts_at_its_yield_stress() {
        let h = Swift::new(166.5e6, 1186.4e6, 0.219).unwrap();
        // σ_y(0) = K ((σ_y0/K)^(1/n))^n: two powf roundings, amplified by 1/n in the first.
        let s0 = h.yield_stress(0.0);
        assert!((s0 / 166.5e6 - 1.0).abs() < 1e-14, "{s0}");
        for p in [1e-3, 0.01, 0.1, 0.56] {
            let (_, slope) = h.eval(p);
            assert!((slope / fd_slope(&h, p) - 1.0).abs() < 1e-6, "p {p}");
        }
    }

    #[test]
    fn table_interpolates_and_stays_flat() {
        let t = Table::new(vec![(0.0, 100.0), (0.1, 120.0), (0.3, 130.0)]).unwrap();
        assert_eq!(t.eval(0.0), (100.0, 200.0));
        let (s, h) = t.eval(0.05);
        assert!((s - 110.0).abs() < 1e-12 && (h - 200.0).abs() < 1e-12);
        // At a breakpoint: the right-hand segment's slope.
        let (s, h) = t.eval(0.1);
        assert!((s - 120.0).abs() < 1e-12 && (h - 50.0).abs() < 1e-12);
        assert_eq!(t.eval(0.3), (130.0, 0.0));
        assert_eq!(t.eval(5.0), (130.0, 0.0));
        let single = Table::new(vec![(0.0, 100.0)]).unwrap();
        assert_eq!(single.eval(0.2), (100.0, 0.0));
    }

    #[test]
    fn table_validation() {
        assert!(Table::new(vec![]).is_err());
        assert!(Table::new(vec![(0.01, 100.0)]).is_err());
        assert!(Table::new(vec![(0.0, 100.0), (0.0, 110.0)]).is_err());
        assert!(Table::new(vec![(0.0, 100.0), (0.2, 110.0), (0.1, 120.0)]).is_err());
        assert!(Table::new(vec![(0.0, 100.0), (0.1, -1.0)]).is_err());
        assert!(Table::new(vec![(0.0, 100.0), (f64::NAN, 110.0)]).is_err());
        assert_eq!(
            Table::new(vec![(0.0, 100.0), (0.2, 110.0), (0.1, 120.0)]),
            Err(MaterialError::Table {
                index: 2,
                reason: "plastic strains must be strictly increasing"
            })
        );
    }

    #[test]
    fn linear_and_swift_validation() {
        assert!(Linear::new(0.0, 1.0).is_err());
        assert!(Linear::new(1.0, -1.0).is_err());
        assert!(Linear::new(1.0, 0.0).is_ok());
        assert!(Swift::new(1.0, -1.0, 0.2).is_err());
        assert!(Swift::new(1.0, 2.0, 0.0).is_err());
        assert!(Swift::new(1.0, 2.0, 1e-5).is_err());
    }
}
