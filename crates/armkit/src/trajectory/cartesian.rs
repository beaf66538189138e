//! Cartesian trajectories: a frame moved along a straight line or a circular arc in position while its
//! orientation follows the SO(3) geodesic between the end orientations, both at one path parameter `s(t)`
//! given by a [`TimeLaw`]; and sequences of such segments through via poses.
//!
//! Orientation (every segment): `R(s) = R0 exp(s w_b)`, `w_b = log(R0^T R1)` (the geodesic, SLERP), so the
//! angular velocity in world axes is `w = R0 w_b sd` (the direction `R0 w_b` is constant along the
//! geodesic, since `exp(s w_b) w_b = w_b`) and the angular acceleration `alpha = R0 w_b sdd`.
//!
//! Position: a line `p(s) = p0 + s (p1 - p0)` (`v = (p1 - p0) sd`, `a = (p1 - p0) sdd`), or an arc of
//! centre `c`, unit axis `n` and angle `phi`: `p(s) = c + Rot(n, s phi) (p0 - c)`, `v = phi sd n x r`,
//! `a = phi sdd n x r + (phi sd)^2 n x (n x r)` with `r = p - c`.
//!
//! Twists are `[v; w]` in world axes with `v` the velocity of the frame's origin (the `world` Jacobian's
//! convention); accelerations are their time derivatives.

use crate::error::{check_finite, Error, Result};
use crate::math::{Mat3, Real, Vec3, Vec6};
use crate::spatial::rotation::{axis_angle_to_matrix, exp_so3, log_so3};
use crate::spatial::Se3;
use crate::trajectory::time_law::{NormalisedLimits, TimeLaw};
use crate::trajectory::{CartesianSample, CartesianTrajectory};

/// The position part of a segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PositionPath {
    /// `p(s) = p0 + s delta`.
    Line {
        /// Start point (m, world).
        p0: Vec3,
        /// `p1 - p0` (m, world).
        delta: Vec3,
    },
    /// `p(s) = centre + Rot(axis, s angle) radius0`.
    Arc {
        /// Centre (m, world).
        centre: Vec3,
        /// `p0 - centre` (m, world), perpendicular to `axis`.
        radius0: Vec3,
        /// Unit rotation axis (world); the motion turns positively about it.
        axis: Vec3,
        /// Total angle (rad), in `(0, 2 pi]`.
        angle: Real,
    },
}

impl PositionPath {
    /// The path's length (m).
    pub fn length(&self) -> Real {
        match self {
            PositionPath::Line { delta, .. } => delta.norm(),
            PositionPath::Arc { radius0, angle, .. } => radius0.norm() * angle,
        }
    }

    /// `(p, dp/ds, d2p/ds2)` at `s`.
    #[inline]
    fn eval(&self, s: Real) -> (Vec3, Vec3, Vec3) {
        match *self {
            PositionPath::Line { p0, delta } => (p0 + delta * s, delta, Vec3::zeros()),
            PositionPath::Arc { centre, radius0, axis, angle } => {
                let r = axis_angle_to_matrix(&axis, s * angle) * radius0;
                let t = axis.cross(&r);
                (centre + r, t * angle, axis.cross(&t) * (angle * angle))
            }
        }
    }
}

/// One segment: a position path and the orientation geodesic from `end_pose`'s start to it, along `law`,
/// starting at time `start`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Where the position goes.
    pub position: PositionPath,
    /// Start orientation `R0`.
    pub r0: Mat3,
    /// `w_b = log(R0^T R1)` (rad, start frame's axes).
    pub w_body: Vec3,
    /// The time law of the path parameter.
    pub law: TimeLaw,
    /// Start time (s).
    pub start: Real,
    /// The pose at `s = 1` (returned exactly at and after the segment's end).
    pub end_pose: Se3,
}

impl Segment {
    /// The sample at `t` (s, absolute time).
    #[inline]
    fn eval(&self, t: Real) -> CartesianSample {
        let local = t - self.start;
        let [s, sd, sdd] = self.law.eval(local);
        if local > self.law.duration() {
            return CartesianSample { pose: self.end_pose, twist: Vec6::zeros(), acc: Vec6::zeros() };
        }
        let (p, dp, ddp) = self.position.eval(s);
        let w_dir = self.r0 * self.w_body;
        let v = dp * sd;
        let a = dp * sdd + ddp * (sd * sd);
        let w = w_dir * sd;
        let alpha = w_dir * sdd;
        // At the segment's end (s = 1) the exact end pose, with the law's end rates (a trapezoid ends with
        // sdd = -a: the twist is zero, the acceleration is not).
        let pose = if local >= self.law.duration() {
            self.end_pose
        } else {
            Se3::new(self.r0 * exp_so3(&(self.w_body * s)), p)
        };
        CartesianSample {
            pose,
            twist: Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z),
            acc: Vec6::new(a.x, a.y, a.z, alpha.x, alpha.y, alpha.z),
        }
    }
}

/// Limits of a Cartesian motion (`+inf` where absent): linear speed (m/s), acceleration (m/s^2) and jerk
/// (m/s^3) along the path, angular speed (rad/s) and acceleration (rad/s^2) of the geodesic.
///
/// For an arc, `a_max` bounds the tangential acceleration `|dp/ds| sdd`; the centripetal part
/// `r (phi sd)^2` is not limited (it is at most `v_max^2 / r`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianLimits {
    /// Linear speed (m/s).
    pub v_max: Real,
    /// Linear acceleration (m/s^2).
    pub a_max: Real,
    /// Linear jerk (m/s^3), for the double-S law.
    pub j_max: Real,
    /// Angular speed (rad/s).
    pub w_max: Real,
    /// Angular acceleration (rad/s^2).
    pub dw_max: Real,
}

impl Default for CartesianLimits {
    fn default() -> Self {
        let inf = Real::INFINITY;
        CartesianLimits { v_max: inf, a_max: inf, j_max: inf, w_max: inf, dw_max: inf }
    }
}

/// Builds a segment from its path, orientations and law options, starting at `start`.
fn segment(
    position: PositionPath,
    r0: Mat3,
    pose1: &Se3,
    end_p: Vec3,
    profile: &str,
    duration: Option<Real>,
    lim: &CartesianLimits,
    start: Real,
) -> Result<Segment> {
    let w_body = log_so3(&(r0.transpose() * pose1.rot));
    let (len, ang) = (position.length(), w_body.norm());
    if !(len.is_finite() && ang.is_finite()) {
        return Err(Error::invalid("poses", format!("the path length {len} m overflows")));
    }
    let inf = Real::INFINITY;
    let norm = NormalisedLimits::synchronised(
        &[len, ang],
        &[lim.v_max, lim.w_max],
        &[lim.a_max, lim.dw_max],
        &[lim.j_max, inf],
    )?;
    let law = if duration.is_none() && len == 0.0 && ang == 0.0 {
        TimeLaw::check_profile(profile)?;
        TimeLaw::Cubic { duration: 0.0 }
    } else {
        TimeLaw::named(profile, duration, &norm)?
    };
    crate::trajectory::time_law::check_motion(&law, len.max(ang))?;
    Ok(Segment { position, r0, w_body, law, start, end_pose: Se3::new(pose1.rot, end_p) })
}

fn check_pose(what: &str, x: &Se3) -> Result<()> {
    check_finite(what, x.trans.as_slice())?;
    if !crate::spatial::rotation::is_rotation(&x.rot, 1e-6) {
        return Err(Error::invalid(what, "the rotation block is not a rotation (|R^T R - I| or |det R - 1| > 1e-6)"));
    }
    Ok(())
}

/// A Cartesian trajectory made of consecutive segments (one for a line or an arc).
#[derive(Clone, Debug, PartialEq)]
pub struct PathTrajectory {
    segments: Vec<Segment>,
    start_pose: Se3,
}

impl PathTrajectory {
    /// The straight line from `pose0` to `pose1` (position on the segment, orientation on the geodesic)
    /// along the law `profile` ([`TimeLaw::named`]), of the given duration or the shortest one within
    /// `lim` (the stricter of the linear and angular limits sets it).
    ///
    /// Errors: [`Error::Invalid`] (a pose not rigid, a duration `<= 0` or too short, a limit `<= 0`, no
    /// duration and no limit, unknown profile).
    pub fn line(
        pose0: &Se3,
        pose1: &Se3,
        profile: &str,
        duration: Option<Real>,
        lim: &CartesianLimits,
    ) -> Result<Self> {
        check_pose("T0", pose0)?;
        check_pose("T1", pose1)?;
        let position = PositionPath::Line { p0: pose0.trans, delta: pose1.trans - pose0.trans };
        let seg = segment(position, pose0.rot, pose1, pose1.trans, profile, duration, lim, 0.0)?;
        Ok(PathTrajectory { segments: vec![seg], start_pose: *pose0 })
    }

    /// The circular arc from `pose0`'s position to `pose1`'s about `centre`: the short way round in the
    /// plane of the two radii when `axis` is `None` (an angle in `(0, pi)`), or turning positively about
    /// the unit `axis` by the angle in `(0, 2 pi]` that reaches `pose1` (a full turn when the positions
    /// coincide). The orientation follows the geodesic from `pose0` to `pose1`. The two radii must agree
    /// to `1e-6` of the radius (and be perpendicular to `axis`, to `1e-6` of the radius); the end position
    /// is the arc's own end point.
    ///
    /// Errors: as [`PathTrajectory::line`], and [`Error::Invalid`] (a zero radius, unequal radii, radii
    /// along `axis`, or opposite / equal radii without an axis).
    #[allow(clippy::too_many_arguments)]
    pub fn arc_about(
        pose0: &Se3,
        pose1: &Se3,
        centre: Vec3,
        axis: Option<Vec3>,
        profile: &str,
        duration: Option<Real>,
        lim: &CartesianLimits,
    ) -> Result<Self> {
        check_pose("T0", pose0)?;
        check_pose("T1", pose1)?;
        check_finite("centre", centre.as_slice())?;
        let (r0, r1) = (pose0.trans - centre, pose1.trans - centre);
        let rad = r0.norm();
        if rad < 1e-12 {
            return Err(Error::invalid("centre", "coincides with the start position"));
        }
        if (r1.norm() - rad).abs() > 1e-6 * rad {
            return Err(Error::invalid(
                "centre",
                format!("not equidistant: |p0 - c| = {rad}, |p1 - c| = {}", r1.norm()),
            ));
        }
        let (axis, angle) = match axis {
            Some(a) => {
                check_finite("axis", a.as_slice())?;
                let na = a.norm();
                if na < 1e-12 {
                    return Err(Error::invalid("axis", "has zero length"));
                }
                let n = a / na;
                if r0.dot(&n).abs() > 1e-6 * rad || r1.dot(&n).abs() > 1e-6 * rad {
                    return Err(Error::invalid("axis", "the radii are not perpendicular to it"));
                }
                let mut ang = n.dot(&r0.cross(&r1)).atan2(r0.dot(&r1));
                if ang <= 1e-12 {
                    ang += std::f64::consts::TAU;
                }
                (n, ang)
            }
            None => {
                let c = r0.cross(&r1);
                if c.norm() < 1e-9 * rad * rad {
                    return Err(Error::invalid("arc", "the radii are parallel: give an axis (or a via point)"));
                }
                (c / c.norm(), c.norm().atan2(r0.dot(&r1)))
            }
        };
        let position = PositionPath::Arc { centre, radius0: r0, axis, angle };
        let end = position.eval(1.0).0;
        let seg = segment(position, pose0.rot, pose1, end, profile, duration, lim, 0.0)?;
        Ok(PathTrajectory { segments: vec![seg], start_pose: *pose0 })
    }

    /// The circular arc through `pose0`'s position, then `via`, then `pose1`'s (the circle through the three
    /// points; centre `c = p0 + ((|u|^2 w - |w|^2 u) x (u x w)) / (2 |u x w|^2)` with `u = via - p0`,
    /// `w = p1 - p0`), turning about `n = (u x w) / |u x w|`; orientation on the geodesic.
    ///
    /// Errors: as [`PathTrajectory::arc_about`], and [`Error::Invalid`] when the points are collinear.
    pub fn arc_through(
        pose0: &Se3,
        via: Vec3,
        pose1: &Se3,
        profile: &str,
        duration: Option<Real>,
        lim: &CartesianLimits,
    ) -> Result<Self> {
        check_pose("T0", pose0)?;
        check_pose("T1", pose1)?;
        check_finite("via", via.as_slice())?;
        let (u, w) = (via - pose0.trans, pose1.trans - pose0.trans);
        let uxw = u.cross(&w);
        let n2 = uxw.norm_squared();
        if n2.sqrt() < 1e-9 * u.norm() * w.norm() || n2 == 0.0 {
            return Err(Error::invalid("via", "the three points are collinear (or coincide)"));
        }
        let centre = pose0.trans + (u * w.norm_squared() * -1.0 + w * u.norm_squared()).cross(&uxw) / (2.0 * n2);
        Self::arc_about(pose0, pose1, centre, Some(uxw), profile, duration, lim)
    }

    /// Straight-line segments through `poses` (each one a [`PathTrajectory::line`], rest to rest at every
    /// via pose): with `times` (`t_0 >= 0`, strictly increasing, one per pose) segment `k` runs on
    /// `[t_k, t_{k+1}]`; without, each takes the shortest time within `lim`, one after the other from 0.
    ///
    /// Errors: as [`PathTrajectory::line`], and [`Error::Invalid`] (fewer than 2 poses, bad times),
    /// [`Error::Shape`] (times not one per pose).
    pub fn via_poses(poses: &[Se3], times: Option<&[Real]>, profile: &str, lim: &CartesianLimits) -> Result<Self> {
        if poses.len() < 2 {
            return Err(Error::invalid("poses", format!("need at least 2 poses, got {}", poses.len())));
        }
        if let Some(ts) = times {
            if ts.len() != poses.len() {
                return Err(Error::length("times", poses.len(), ts.len()));
            }
            check_finite("times", ts)?;
            if ts[0] < 0.0 || ts.windows(2).any(|w| !(w[1] > w[0])) {
                return Err(Error::invalid("times", "must start at >= 0 and be strictly increasing"));
            }
        }
        for (k, p) in poses.iter().enumerate() {
            check_pose(&format!("poses[{k}]"), p)?;
        }
        let mut segments = Vec::with_capacity(poses.len() - 1);
        let mut start = times.map(|t| t[0]).unwrap_or(0.0);
        for k in 0..poses.len() - 1 {
            let (a, b) = (&poses[k], &poses[k + 1]);
            let duration = times.map(|t| t[k + 1] - t[k]);
            let position = PositionPath::Line { p0: a.trans, delta: b.trans - a.trans };
            let seg = segment(position, a.rot, b, b.trans, profile, duration, lim, start)?;
            start = times.map(|t| t[k + 1]).unwrap_or(start + seg.law.duration());
            segments.push(seg);
        }
        Ok(PathTrajectory { segments, start_pose: poses[0] })
    }

    /// The segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }
}

impl CartesianTrajectory for PathTrajectory {
    fn duration(&self) -> Real {
        let last = self.segments.last().expect("at least one segment");
        last.start + last.law.duration()
    }

    fn eval(&self, t: Real) -> CartesianSample {
        let first = &self.segments[0];
        if t < first.start {
            return CartesianSample { pose: self.start_pose, twist: Vec6::zeros(), acc: Vec6::zeros() };
        }
        // The last segment that has started.
        let k = self.segments.partition_point(|s| s.start <= t).saturating_sub(1);
        self.segments[k].eval(t)
    }
}
