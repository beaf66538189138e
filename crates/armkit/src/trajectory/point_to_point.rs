//! Point-to-point joint motions: a whole configuration from `q0` to `q1`.
//!
//! - [`PointToPoint`]: rest to rest along one scalar [`TimeLaw`], `q(t) = q0 + (q1 - q0) s(t)`. All
//!   coordinates start and finish together (synchronised) and the path is a straight line in joint space;
//!   with limits, the slowest coordinate sets the duration (see [`NormalisedLimits::synchronised`]).
//! - [`cubic_boundary`] / [`quintic_boundary`]: one polynomial per coordinate meeting given boundary
//!   velocities (and accelerations), as a [`PiecewisePolynomial`] of one piece.

use crate::error::{check_finite, Error, Result};
use crate::math::Real;
use crate::trajectory::piecewise::{Pieces, PiecewisePolynomial};
use crate::trajectory::time_law::{NormalisedLimits, TimeLaw};
use crate::trajectory::JointTrajectory;

/// A synchronised rest-to-rest motion `q(t) = q0 + (q1 - q0) s(t)`, `qd = (q1 - q0) sd`,
/// `qdd = (q1 - q0) sdd`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointToPoint {
    q0: Vec<Real>,
    q1: Vec<Real>,
    delta: Vec<Real>,
    law: TimeLaw,
}

/// Checks two configurations: same length (>= 1), finite.
pub fn check_endpoints(q0: &[Real], q1: &[Real]) -> Result<()> {
    if q0.is_empty() {
        return Err(Error::invalid("q0", "is empty"));
    }
    if q0.len() != q1.len() {
        return Err(Error::Shape {
            what: "q1".into(),
            expected: format!("length {} (as q0)", q0.len()),
            got: format!("length {}", q1.len()),
        });
    }
    check_finite("q0", q0)?;
    check_finite("q1", q1)
}

/// The largest `|q1 - q0|`.
fn amplitude(delta: &[Real]) -> Real {
    delta.iter().fold(0.0, |m, d| m.max(d.abs()))
}

/// `q1 - q0` must be finite (two finite endpoints of opposite sign near `f64::MAX` overflow).
fn check_delta(delta: &[Real]) -> Result<()> {
    match delta.iter().position(|d| !d.is_finite()) {
        Some(k) => Err(Error::invalid("q1", format!("q1 - q0 overflows at coordinate {k}"))),
        None => Ok(()),
    }
}

impl PointToPoint {
    /// The motion from `q0` to `q1` along `law`. Errors: [`Error::Shape`] (lengths), [`Error::NonFinite`].
    pub fn new(q0: &[Real], q1: &[Real], law: TimeLaw) -> Result<Self> {
        check_endpoints(q0, q1)?;
        let delta: Vec<Real> = q0.iter().zip(q1).map(|(a, b)| b - a).collect();
        check_delta(&delta)?;
        super::time_law::check_motion(&law, amplitude(&delta))?;
        Ok(PointToPoint { q0: q0.to_vec(), q1: q1.to_vec(), delta, law })
    }

    /// The motion from `q0` to `q1` with the law `profile` (see [`TimeLaw::named`]), of the given
    /// duration or, without one, the shortest one within the per-coordinate limits `v_max`, `a_max`,
    /// `j_max` (each empty, one value, or one per coordinate; `+inf` = no limit). Every coordinate reaches
    /// `q1` at the same time; the coordinate with the smallest `limit / |q1 - q0|` sets the duration.
    /// A motion with `q0 == q1` has duration 0 when no duration is given.
    ///
    /// Errors: those of [`PointToPoint::new`], [`NormalisedLimits::synchronised`] and the law.
    pub fn with_profile(
        q0: &[Real],
        q1: &[Real],
        profile: &str,
        duration: Option<Real>,
        v_max: &[Real],
        a_max: &[Real],
        j_max: &[Real],
    ) -> Result<Self> {
        check_endpoints(q0, q1)?;
        let delta: Vec<Real> = q0.iter().zip(q1).map(|(a, b)| b - a).collect();
        check_delta(&delta)?;
        let lim = NormalisedLimits::synchronised(&delta, v_max, a_max, j_max)?;
        let law = if duration.is_none() && delta.iter().all(|d| *d == 0.0) {
            // Validate the name, then stand still.
            TimeLaw::check_profile(profile)?;
            TimeLaw::Cubic { duration: 0.0 }
        } else {
            TimeLaw::named(profile, duration, &lim)?
        };
        super::time_law::check_motion(&law, amplitude(&delta))?;
        Ok(PointToPoint { q0: q0.to_vec(), q1: q1.to_vec(), delta, law })
    }

    /// The scalar law `s(t)`.
    pub fn law(&self) -> &TimeLaw {
        &self.law
    }
}

impl JointTrajectory for PointToPoint {
    fn dof(&self) -> usize {
        self.q0.len()
    }

    fn duration(&self) -> Real {
        self.law.duration()
    }

    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        let [s, sd, sdd] = self.law.eval(t);
        for j in 0..self.q0.len() {
            let h = self.delta[j];
            q[j] = self.q0[j] + h * s;
            qd[j] = h * sd;
            qdd[j] = h * sdd;
        }
        if t >= self.law.duration() {
            // Exactly q1 at and after the end (q0 + (q1 - q0) may round); qd, qdd are the law's.
            q[..self.q1.len()].copy_from_slice(&self.q1);
        }
    }
}

/// Reads an optional boundary vector (`None` or empty = zeros) of length `n`.
fn boundary(what: &str, x: Option<&[Real]>, n: usize) -> Result<Vec<Real>> {
    match x {
        None => Ok(vec![0.0; n]),
        Some([]) => Ok(vec![0.0; n]),
        Some(v) => {
            crate::error::check_vector(what, v, n)?;
            Ok(v.to_vec())
        }
    }
}

fn check_time(duration: Real) -> Result<()> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Error::invalid("duration", format!("must be finite and > 0, got {duration}")));
    }
    Ok(())
}

/// The cubic `q(t) = a0 + a1 t + a2 t^2 + a3 t^3` per coordinate with `q(0) = q0`, `q(T) = q1`,
/// `qd(0) = qd0`, `qd(T) = qd1` (zeros when `None`): with `h = q1 - q0`,
/// `a2 = (3 h - (2 qd0 + qd1) T) / T^2`, `a3 = (-2 h + (qd0 + qd1) T) / T^3`.
/// Held at `q1` with zero velocity after `T`.
///
/// Errors: [`Error::Shape`] (lengths), [`Error::NonFinite`], [`Error::Invalid`] (`T` not `> 0`).
pub fn cubic_boundary(
    q0: &[Real],
    q1: &[Real],
    duration: Real,
    qd0: Option<&[Real]>,
    qd1: Option<&[Real]>,
) -> Result<PiecewisePolynomial> {
    check_endpoints(q0, q1)?;
    check_time(duration)?;
    let n = q0.len();
    let (v0, v1) = (boundary("qd0", qd0, n)?, boundary("qd1", qd1, n)?);
    let t = duration;
    let pieces = (0..n)
        .map(|j| {
            let h = q1[j] - q0[j];
            let a2 = (3.0 * h - (2.0 * v0[j] + v1[j]) * t) / (t * t);
            let a3 = (-2.0 * h + (v0[j] + v1[j]) * t) / (t * t * t);
            Pieces { breaks: vec![0.0, t], coeffs: vec![[q0[j], v0[j], a2, a3, 0.0, 0.0]] }
        })
        .collect();
    PiecewisePolynomial::new(pieces)
}

/// The quintic per coordinate meeting `q`, `qd`, `qdd` at both ends (zeros when `None`)
/// (Biagiotti & Melchiorri 2008, eq. 2.5): with `h = q1 - q0`,
/// `a3 = (20 h - (8 v1 + 12 v0) T - (3 acc0 - acc1) T^2) / (2 T^3)`,
/// `a4 = (-30 h + (14 v1 + 16 v0) T + (3 acc0 - 2 acc1) T^2) / (2 T^4)`,
/// `a5 = (12 h - 6 (v1 + v0) T + (acc1 - acc0) T^2) / (2 T^5)`.
/// Held at `q1` with zero velocity and acceleration after `T`.
///
/// Errors as [`cubic_boundary`].
pub fn quintic_boundary(
    q0: &[Real],
    q1: &[Real],
    duration: Real,
    qd: (Option<&[Real]>, Option<&[Real]>),
    qdd: (Option<&[Real]>, Option<&[Real]>),
) -> Result<PiecewisePolynomial> {
    check_endpoints(q0, q1)?;
    check_time(duration)?;
    let n = q0.len();
    let (v0, v1) = (boundary("qd0", qd.0, n)?, boundary("qd1", qd.1, n)?);
    let (c0, c1) = (boundary("qdd0", qdd.0, n)?, boundary("qdd1", qdd.1, n)?);
    let pieces = (0..n)
        .map(|j| Pieces {
            breaks: vec![0.0, duration],
            coeffs: vec![quintic_coeffs(q0[j], q1[j], duration, v0[j], v1[j], c0[j], c1[j])],
        })
        .collect();
    PiecewisePolynomial::new(pieces)
}

/// The coefficients of the quintic on `[0, t]` from `(p0, v0, a0)` to `(p1, v1, a1)` (see
/// [`quintic_boundary`]).
pub(crate) fn quintic_coeffs(p0: Real, p1: Real, t: Real, v0: Real, v1: Real, a0: Real, a1: Real) -> [Real; 6] {
    let h = p1 - p0;
    let (t2, t3) = (t * t, t * t * t);
    let a3 = (20.0 * h - (8.0 * v1 + 12.0 * v0) * t - (3.0 * a0 - a1) * t2) / (2.0 * t3);
    let a4 = (-30.0 * h + (14.0 * v1 + 16.0 * v0) * t + (3.0 * a0 - 2.0 * a1) * t2) / (2.0 * t3 * t);
    let a5 = (12.0 * h - 6.0 * (v1 + v0) * t + (a1 - a0) * t2) / (2.0 * t3 * t2);
    [p0, v0, 0.5 * a0, a3, a4, a5]
}
