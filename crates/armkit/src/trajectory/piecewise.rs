//! Piecewise polynomials in joint space: the common representation of polynomial point-to-point motions
//! with boundary conditions, cubic and quintic splines, and LSPB through via points.
//!
//! Coordinate `j` has its own breakpoints `t_0 < t_1 < ... < t_m` and, on `[t_k, t_{k+1}]`, the polynomial
//! `q_j(t) = sum_i c_{k,i} (t - t_k)^i`, `i = 0..=5`. Every coordinate starts at the same `t_0` and ends at
//! the same `t_m` (the duration). On the closed interval `[t_0, t_m]` it is the polynomial (at `t_m` the last
//! piece's end position, velocity and acceleration); outside it the trajectory is held at `q(t_0)` / `q(t_m)`
//! with zero velocity and acceleration.

use crate::error::{Error, Result};
use crate::math::Real;
use crate::trajectory::JointTrajectory;

/// The pieces of one coordinate: breakpoints and one coefficient row per interval.
#[derive(Clone, Debug, PartialEq)]
pub struct Pieces {
    /// Breakpoints `t_0 < ... < t_m` (s), `m >= 1`.
    pub breaks: Vec<Real>,
    /// `coeffs[k][i]`: the coefficient of `(t - t_k)^i` on `[t_k, t_{k+1}]` (`m` rows).
    pub coeffs: Vec<[Real; 6]>,
}

impl Pieces {
    /// `(q, qd, qdd)` at `t`: the polynomial on `[t_0, t_m]` (both ends included), the held end (zero velocity
    /// and acceleration) outside.
    #[inline]
    pub fn eval(&self, t: Real) -> (Real, Real, Real) {
        let m = self.coeffs.len();
        let (t0, tm) = (self.breaks[0], self.breaks[m]);
        if t < t0 {
            return (self.coeffs[0][0], 0.0, 0.0);
        }
        if t > tm {
            let (q, _, _) = horner(&self.coeffs[m - 1], tm - self.breaks[m - 1]);
            return (q, 0.0, 0.0);
        }
        // The interval k with t_k <= t < t_{k+1}.
        let k = self.breaks[1..m].partition_point(|b| *b <= t);
        horner(&self.coeffs[k], t - self.breaks[k])
    }
}

/// `(p, p', p'')` of `sum c_i x^i` at `x`.
#[inline]
fn horner(c: &[Real; 6], x: Real) -> (Real, Real, Real) {
    let mut p = c[5];
    let mut d = 0.0;
    let mut dd = 0.0;
    for i in (0..5).rev() {
        dd = dd * x + 2.0 * d;
        d = d * x + p;
        p = p * x + c[i];
    }
    (p, d, dd)
}

/// A joint trajectory made of one [`Pieces`] per coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewisePolynomial {
    pieces: Vec<Pieces>,
    start: Real,
    end: Real,
}

impl PiecewisePolynomial {
    /// Builds it from one [`Pieces`] per coordinate.
    ///
    /// Errors: [`Error::Invalid`] (no coordinate, a coordinate without a piece, breakpoints not strictly
    /// increasing, different start or end times, a non-finite coefficient), [`Error::Shape`] (the number of
    /// rows differs from the number of intervals).
    pub fn new(pieces: Vec<Pieces>) -> Result<Self> {
        let first = pieces.first().ok_or_else(|| Error::invalid("trajectory", "has no coordinate"))?;
        let (start, end) = match (first.breaks.first(), first.breaks.last()) {
            (Some(a), Some(b)) if first.breaks.len() >= 2 => (*a, *b),
            _ => return Err(Error::invalid("breaks", "need at least two breakpoints")),
        };
        for (j, p) in pieces.iter().enumerate() {
            if p.breaks.len() < 2 || p.coeffs.len() + 1 != p.breaks.len() {
                return Err(Error::Shape {
                    what: format!("coefficients of coordinate {j}"),
                    expected: format!("{} rows", p.breaks.len().saturating_sub(1)),
                    got: format!("{} rows", p.coeffs.len()),
                });
            }
            if p.breaks.windows(2).any(|w| !(w[1] > w[0])) || p.breaks.iter().any(|b| !b.is_finite()) {
                return Err(Error::invalid("breaks", format!("coordinate {j}: not strictly increasing")));
            }
            if p.breaks[0] != start || *p.breaks.last().unwrap_or(&end) != end {
                return Err(Error::invalid("breaks", format!("coordinate {j}: other start or end time")));
            }
            if p.coeffs.iter().flatten().any(|c| !c.is_finite()) {
                return Err(Error::invalid("coefficients", format!("coordinate {j}: not finite")));
            }
        }
        Ok(PiecewisePolynomial { pieces, start, end })
    }

    /// The pieces of each coordinate.
    pub fn pieces(&self) -> &[Pieces] {
        &self.pieces
    }

    /// The start time `t_0` (s).
    pub fn start(&self) -> Real {
        self.start
    }
}

impl JointTrajectory for PiecewisePolynomial {
    fn dof(&self) -> usize {
        self.pieces.len()
    }

    fn duration(&self) -> Real {
        self.end
    }

    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        for (j, p) in self.pieces.iter().enumerate() {
            let (a, b, c) = p.eval(t);
            q[j] = a;
            qd[j] = b;
            qdd[j] = c;
        }
    }
}
