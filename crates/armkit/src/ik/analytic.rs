//! Closed-form inverse kinematics of two 6R families, detected from the model's geometry:
//!
//! - [`Geometry::ThreeParallel`] (the Universal Robots family): axes 2, 3 and 4 parallel, axes 5 and 6
//!   intersecting; up to 8 branches (shoulder, elbow, wrist);
//! - [`Geometry::SphericalWrist`] (PUMA, KUKA KR, ABB IRB): axes 4, 5 and 6 through one point, axes 2 and 3
//!   parallel; up to 8 branches.
//!
//! The solver works on the product-of-exponentials form read from the model at `q = 0`: joint `i` has
//! the unit axis `h_i` (world) through the point `P_i`, and the frame's home pose is `M`, so that
//! `world_from_frame(q) = exp(xi_1 q_1) ... exp(xi_6 q_6) M`. With `R_i = rot(h_i, q_i)` and
//! `p_{i,i+1} = P_{i+1} - P_i` (`p_{01} = P_1`, `p_{6T} = p_M - P_6`) the position is
//! `p = p_{01} + R_1 p_{12} + R_1 R_2 p_{23} + ... + R_1 ... R_6 p_{6T}`.
//! The unknowns are found one or two at a time with the Paden-Kahan subproblems as stated by Elias and
//! Wen ("IK-Geo: unified robot inverse kinematics using subproblem decomposition", 2022): subproblem 1
//! (one rotation taking a vector to another), 3 (one rotation at a given distance) and 4 (one rotation
//! with a given projection), each closed form.
//!
//! No flags are entered by hand: [`AnalyticIk::new`] measures parallelism and intersection of the axes
//! (to `1e-7`) and returns [`Error::Unsupported`] for any other geometry.

use crate::algo::forward_kinematics;
use crate::data::Data;
use crate::math::{Mat3, Real, Vec3};
use crate::model::Model;
use crate::spatial::rotation::axis_angle_to_matrix;
use crate::spatial::Se3;
use crate::{Error, Result};
use std::f64::consts::TAU;

/// Geometric tolerance of the detection (m for distances, rad-like for parallelism).
const GEOMETRY_TOL: Real = 1e-7;
/// A branch is kept when its forward kinematics reproduces the target to this (m and rad).
const VERIFY_TOL: Real = 1e-6;

/// The closed-form family of a 6R arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Geometry {
    /// Axes 2, 3, 4 parallel and axes 5, 6 intersecting (Universal Robots).
    ThreeParallel,
    /// Axes 4, 5, 6 intersecting in one point and axes 2, 3 parallel (PUMA, KUKA KR).
    SphericalWrist,
}

/// A closed-form solver for one frame of one model. Build it once ([`AnalyticIk::new`]), call
/// [`AnalyticIk::solve`] per target.
#[derive(Clone, Debug)]
pub struct AnalyticIk {
    geometry: Geometry,
    /// Joint axes `h_1..h_6` in world axes at `q = 0`.
    h: [Vec3; 6],
    /// Chosen points `P_1..P_6` on the axes.
    p: [Vec3; 6],
    /// The frame's home pose `M`.
    home: Se3,
    lower: [Real; 6],
    upper: [Real; 6],
}

fn parallel(a: &Vec3, b: &Vec3) -> bool {
    a.cross(b).norm() < GEOMETRY_TOL
}

/// The intersection of the lines `(pa, ha)` and `(pb, hb)` when they meet (not parallel, distance below
/// the tolerance): the midpoint of their closest points.
fn intersection(pa: &Vec3, ha: &Vec3, pb: &Vec3, hb: &Vec3) -> Option<Vec3> {
    let n = ha.cross(hb);
    let nn = n.norm_squared();
    if nn < GEOMETRY_TOL * GEOMETRY_TOL {
        return None;
    }
    let w = pb - pa;
    if (w.dot(&n)).abs() / nn.sqrt() > GEOMETRY_TOL {
        return None;
    }
    // pa + s ha = pb + t hb in the least-squares sense
    let s = w.cross(hb).dot(&n) / nn;
    let t = w.cross(ha).dot(&n) / nn;
    Some(0.5 * ((pa + ha * s) + (pb + hb * t)))
}

/// Subproblem 1: the angle `t` with `rot(k, t) p = q` (least squares on the parts orthogonal to `k`);
/// `None` when `p` is parallel to `k` (every angle works).
fn sp1(p: &Vec3, q: &Vec3, k: &Vec3) -> Option<Real> {
    let pp = p - k * k.dot(p);
    let qp = q - k * k.dot(q);
    if pp.norm() < 1e-9 || qp.norm() < 1e-9 {
        return None;
    }
    Some(k.dot(&pp.cross(&qp)).atan2(pp.dot(&qp)))
}

/// Subproblem 4: the angles `t` with `a^T rot(k, t) p = d` (0, 1 or 2 of them). When the equation does
/// not depend on `t` and holds, returns `[0]`.
fn sp4(a: &Vec3, k: &Vec3, p: &Vec3, d: Real, out: &mut Vec<Real>) {
    out.clear();
    // rot(k, t) p = k k^T p + cos t (p - k k^T p) + sin t (k x p)
    let kp = k.dot(p);
    let aa = a.dot(&(p - k * kp));
    let bb = a.dot(&k.cross(p));
    let cc = a.dot(k) * kp;
    let r = aa.hypot(bb);
    let rhs = d - cc;
    if r < 1e-12 {
        if rhs.abs() < 1e-9 {
            out.push(0.0);
        }
        return;
    }
    let phi = bb.atan2(aa);
    let x = rhs / r;
    if x.abs() > 1.0 + 1e-9 {
        return;
    }
    let g = x.clamp(-1.0, 1.0).acos();
    out.push(phi + g);
    if g > 1e-12 {
        out.push(phi - g);
    }
}

/// The angle of a rotation `r` known to be about the unit axis `k`.
fn angle_about(r: &Mat3, k: &Vec3) -> Real {
    // a unit vector orthogonal to k
    let trial = if k.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
    let u = (trial - k * k.dot(&trial)).normalize();
    let w = r * u;
    k.dot(&u.cross(&w)).atan2(u.dot(&w))
}

#[inline]
fn rot(k: &Vec3, t: Real) -> Mat3 {
    axis_angle_to_matrix(k, t)
}

impl AnalyticIk {
    /// Detects the geometry of the 6R chain from the base to `frame` and prepares the solver.
    ///
    /// Errors: an unknown frame; [`Error::Unsupported`] when the chain is not six independent revolute
    /// joints in coordinate order (no mimic), or its axes fit neither family.
    pub fn new(model: &Model, frame: usize) -> Result<Self> {
        if frame >= model.frames.len() {
            return Err(Error::UnknownName {
                kind: "frame",
                name: format!("#{frame}"),
                hint: format!(" (the model has {} frames)", model.frames.len()),
            });
        }
        let mut support = Vec::new();
        model.support(model.frames[frame].joint, &mut support);
        let plain = support.len() == 6
            && model.nq == 6
            && support.iter().enumerate().all(|(i, &j)| {
                model.kinds[j].is_revolute()
                    && model.coord[j] == i
                    && model.coord_mult[j] == 1.0
                    && model.coord_offset[j] == 0.0
            });
        if !plain {
            return Err(Error::Unsupported(format!(
                "closed-form IK needs a chain of 6 independent revolute joints to the frame (found {} joints, nq = {})",
                support.len(),
                model.nq
            )));
        }
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, &[0.0; 6]);
        let home = crate::algo::frame_placement(model, &data, frame);
        let mut h = [Vec3::zeros(); 6];
        let mut p = [Vec3::zeros(); 6];
        for (i, &j) in support.iter().enumerate() {
            let x = &data.world_from_joint[j];
            h[i] = (x.rot * model.kinds[j].axis()).normalize();
            p[i] = x.trans;
        }
        let mut lower = [0.0; 6];
        let mut upper = [0.0; 6];
        lower.copy_from_slice(&model.lower);
        upper.copy_from_slice(&model.upper);
        let geometry;
        let w456 = intersection(&p[3], &h[3], &p[4], &h[4])
            .filter(|w| intersection(&p[4], &h[4], &p[5], &h[5]).is_some_and(|w2| (w - w2).norm() < GEOMETRY_TOL));
        if let (Some(w), true) = (w456, parallel(&h[1], &h[2])) {
            geometry = Geometry::SphericalWrist;
            p[3] = w;
            p[4] = w;
            p[5] = w;
        } else if parallel(&h[1], &h[2]) && parallel(&h[2], &h[3]) {
            let w56 = intersection(&p[4], &h[4], &p[5], &h[5]).ok_or_else(|| {
                Error::Unsupported("axes 2, 3, 4 are parallel but axes 5 and 6 do not intersect".into())
            })?;
            geometry = Geometry::ThreeParallel;
            p[4] = w56;
            p[5] = w56;
        } else {
            return Err(Error::Unsupported(
                "closed-form IK covers 6R arms with axes 2, 3, 4 parallel (UR) or a spherical wrist with axes 2, 3 \
                 parallel (PUMA, KUKA KR)"
                    .into(),
            ));
        }
        if parallel(&h[0], &h[1]) {
            return Err(Error::Unsupported("axis 1 is parallel to axis 2".into()));
        }
        Ok(AnalyticIk { geometry, h, p, home, lower, upper })
    }

    /// The detected family.
    pub fn geometry(&self) -> Geometry {
        self.geometry
    }

    /// The forward kinematics of the product-of-exponentials form: `exp(xi_1 q_1) ... exp(xi_6 q_6) M`,
    /// with `exp(xi_i t) = (R_i, P_i - R_i P_i)`.
    pub fn forward(&self, q: &[Real; 6]) -> Se3 {
        let mut x = Se3::identity();
        for i in 0..6 {
            let r = rot(&self.h[i], q[i]);
            x = x * Se3::new(r, self.p[i] - r * self.p[i]);
        }
        x * self.home
    }

    /// Every closed-form branch (up to 8) for `target = world_from_frame`, each angle wrapped to
    /// `(-pi, pi]`, each checked against [`AnalyticIk::forward`] to `1e-6` (m and rad); not filtered by the
    /// limits. An unreachable target gives an empty list.
    pub fn branches(&self, target: &Se3) -> Vec<[Real; 6]> {
        let (h, p) = (&self.h, &self.p);
        let r06 = target.rot * self.home.rot.transpose();
        let p6t = self.home.trans - p[5];
        let p16 = target.trans - p[0] - r06 * p6t;
        let d = |i: usize| p[i + 1] - p[i];
        let (p12, p23, p34, p45) = (d(0), d(1), d(2), d(3));
        let mut out = Vec::new();
        let (mut t1s, mut t3s, mut t5s) = (Vec::new(), Vec::new(), Vec::new());
        match self.geometry {
            Geometry::ThreeParallel => {
                let hp = h[1];
                // h^T R1^T p16 = h^T (p12 + p23 + p34 + p45)  (p56 = 0)
                sp4(&p16, &h[0], &hp, hp.dot(&(p12 + p23 + p34 + p45)), &mut t1s);
                for &t1 in &t1s {
                    let r1 = rot(&h[0], t1);
                    // h^T R5 h6 = h^T R1^T R06 h6
                    sp4(&hp, &h[4], &h[5], hp.dot(&(r1.transpose() * r06 * h[5])), &mut t5s);
                    for &t5 in &t5s {
                        let r5 = rot(&h[4], t5);
                        // R6 (R06^T R1 h) = R5^T h
                        let t6 = sp1(&(r06.transpose() * r1 * hp), &(r5.transpose() * hp), &h[5]).unwrap_or(0.0);
                        let r6 = rot(&h[5], t6);
                        let r234 = r1.transpose() * r06 * r6.transpose() * r5.transpose();
                        let t234 = angle_about(&r234, &hp);
                        // R2 (p23 + R3 p34) = R1^T p16 - p12 - R234 p45
                        let dd = r1.transpose() * p16 - p12 - r234 * p45;
                        self.planar_pair(&hp, &p23, &p34, &dd, &mut t3s, |t2, t3| {
                            out.push([t1, t2, t3, t234 - t2 - t3, t5, t6]);
                        });
                    }
                }
            }
            Geometry::SphericalWrist => {
                let hp = h[1];
                // wrist centre: h^T R1^T p16 = h^T (p12 + p23 + p34)
                sp4(&p16, &h[0], &hp, hp.dot(&(p12 + p23 + p34)), &mut t1s);
                let mut arm = Vec::new();
                for &t1 in &t1s {
                    let r1 = rot(&h[0], t1);
                    let dd = r1.transpose() * p16 - p12;
                    self.planar_pair(&hp, &p23, &p34, &dd, &mut t3s, |t2, t3| arm.push((t1, t2, t3)));
                }
                for (t1, t2, t3) in arm {
                    let r03 = rot(&h[0], t1) * rot(&h[1], t2) * rot(&h[2], t3);
                    let r36 = r03.transpose() * r06;
                    // h4^T R5 h6 = h4^T R36 h6
                    sp4(&h[3], &h[4], &h[5], h[3].dot(&(r36 * h[5])), &mut t5s);
                    for &t5 in &t5s {
                        let r5 = rot(&h[4], t5);
                        // R4 (R5 h6) = R36 h6; at the wrist singularity q4 = 0
                        let t4 = sp1(&(r5 * h[5]), &(r36 * h[5]), &h[3]).unwrap_or(0.0);
                        let r6 = (rot(&h[3], t4) * r5).transpose() * r36;
                        out.push([t1, t2, t3, t4, t5, angle_about(&r6, &h[5])]);
                    }
                }
            }
        }
        for s in out.iter_mut() {
            for t in s.iter_mut() {
                *t = super::wrap_angle(*t);
            }
        }
        out.retain(|s| {
            let x = self.forward(s);
            (x.trans - target.trans).norm() <= VERIFY_TOL
                && crate::spatial::rotation::log_so3(&(x.rot.transpose() * target.rot)).norm() <= VERIFY_TOL
        });
        let mut unique: Vec<[Real; 6]> = Vec::with_capacity(out.len());
        for s in out {
            if !unique.iter().any(|u| (0..6).all(|i| super::wrap_angle(u[i] - s[i]).abs() < 1e-9)) {
                unique.push(s);
            }
        }
        unique
    }

    /// The two-link planar pair about `k`: the angles with `R2 (p23 + R3 p34) = dd`.
    fn planar_pair(
        &self,
        k: &Vec3,
        p23: &Vec3,
        p34: &Vec3,
        dd: &Vec3,
        t3s: &mut Vec<Real>,
        mut push: impl FnMut(Real, Real),
    ) {
        // |p23 + R3 p34| = |dd|  <=>  p23^T R3 p34 = (|dd|^2 - |p23|^2 - |p34|^2) / 2  (subproblem 3 as 4)
        let rhs = 0.5 * (dd.norm_squared() - p23.norm_squared() - p34.norm_squared());
        sp4(p23, k, p34, rhs, t3s);
        for &t3 in t3s.iter() {
            let v = p23 + rot(k, t3) * p34;
            let t2 = sp1(&v, dd, k).unwrap_or(0.0);
            push(t2, t3);
        }
    }

    /// Every solution within the joint limits: each branch of [`AnalyticIk::branches`] with every
    /// `+-2 pi` copy of each angle that the limits admit (a joint with limits `[-2 pi, 2 pi]` doubles the
    /// count). Each solution has `6` entries, in coordinate order.
    pub fn solve(&self, target: &Se3) -> Result<Vec<Vec<Real>>> {
        super::numerical::check_target(target)?;
        let mut all = Vec::new();
        for b in self.branches(target) {
            let mut choices: [Vec<Real>; 6] = Default::default();
            for i in 0..6 {
                if !(self.lower[i].is_finite() && self.upper[i].is_finite()) {
                    choices[i].push(b[i]);
                    continue;
                }
                for m in -3..=3 {
                    let t = b[i] + TAU * m as Real;
                    // a solution within rounding of a bound is clamped onto it
                    if t >= self.lower[i] - 1e-12 && t <= self.upper[i] + 1e-12 {
                        choices[i].push(t.clamp(self.lower[i], self.upper[i]));
                    }
                }
            }
            let mut idx = [0usize; 6];
            if choices.iter().any(|c| c.is_empty()) {
                continue;
            }
            loop {
                all.push((0..6).map(|i| choices[i][idx[i]]).collect());
                let mut i = 0;
                while i < 6 {
                    idx[i] += 1;
                    if idx[i] < choices[i].len() {
                        break;
                    }
                    idx[i] = 0;
                    i += 1;
                }
                if i == 6 {
                    break;
                }
            }
        }
        Ok(all)
    }
}

impl AnalyticIk {
    /// One solution per distinct branch that the joint limits admit: each joint of a branch (wrapped to
    /// `(-pi, pi]`) at its in-limit `b + 2 pi m` nearest `b`, clamped onto a bound within rounding as in
    /// [`AnalyticIk::solve`]. Branches that coincide within 1e-9 rad (at singular configurations) are kept
    /// once; a branch with a joint that has no in-limit alias is dropped. Each row has 6 entries.
    ///
    /// Errors: a target that is not a finite rigid transform (as [`AnalyticIk::solve`]).
    pub fn solve_distinct(&self, target: &Se3) -> Result<Vec<Vec<Real>>> {
        super::numerical::check_target(target)?;
        let mut out: Vec<Vec<Real>> = Vec::new();
        'branch: for b in self.branches(target) {
            let mut row = Vec::with_capacity(6);
            for (i, &bi) in b.iter().enumerate() {
                let (lo, hi) = (self.lower[i], self.upper[i]);
                if !(lo.is_finite() && hi.is_finite()) {
                    row.push(bi);
                    continue;
                }
                // the alias b + 2 pi m within [lo, hi] (up to rounding) nearest b
                let best = (-3..=3)
                    .map(|m| bi + TAU * m as Real)
                    .filter(|t| *t >= lo - 1e-12 && *t <= hi + 1e-12)
                    .min_by(|a, c| (a - bi).abs().total_cmp(&(c - bi).abs()));
                match best {
                    Some(t) => row.push(t.clamp(lo, hi)),
                    None => continue 'branch,
                }
            }
            if !out.iter().any(|r| r.iter().zip(&row).all(|(a, c)| (a - c).abs() < 1e-9)) {
                out.push(row);
            }
        }
        Ok(out)
    }
}

/// Convenience: [`AnalyticIk::new`] then [`AnalyticIk::solve`].
pub fn solve(model: &Model, target: &Se3, frame: usize) -> Result<Vec<Vec<Real>>> {
    AnalyticIk::new(model, frame)?.solve(target)
}
