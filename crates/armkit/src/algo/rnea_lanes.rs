//! Inverse dynamics of a batch of states, [`LANES`] states at a time: the recursive Newton-Euler
//! algorithm of [`crate::algo::rnea`] written over structure-of-arrays "lanes" (each scalar of the
//! scalar algorithm becomes `[f64; LANES]`, one entry per state), so that one pass over the model's joints
//! evaluates `LANES` states with vector instructions.
//!
//! The equations are those of [`crate::algo::inverse_dynamics`] (Featherstone, *Rigid Body Dynamics
//! Algorithms*, 2008, ch. 5.3), in the joints' own frames, gravity entering as the base acceleration
//! `a_0 = [-g; 0]`:
//!
//! - forward, `i = 1..n`: `X_i = parent_from_joint_i * motion_i(q_i)` (with the axis-aligned fast path of
//!   [`JointKind::placed_transform`]), `v_i = X_i^-1 v_p + S_i qd_i`,
//!   `a_i = X_i^-1 a_p + S_i qdd_i + v_i x (S_i qd_i)`, `f_i = I_i a_i + v_i x* I_i v_i`;
//! - backward, `i = n-1..1`: `tau_i = S_i^T f_i`, `f_p += X_i f_i`;
//! - `tau_k += armature_k qdd_k`.
//!
//! Every lane operation performs the same IEEE operations, in the same order, as the scalar code on
//! nalgebra (`R v = (c0 v0 + c1 v1) + c2 v2`, `R^T v = (r0 . v)...`, the same cross products), and uses no
//! fused multiply-add, so each state's torques are bit for bit those of the scalar
//! [`crate::algo::inverse_dynamics`], whichever instruction set runs.
//!
//! The kernel is compiled twice: a generic version (the target's baseline, SSE2 on x86_64) and, on x86_64,
//! one with AVX2 enabled, chosen at run time by [`RneaLanes::inverse_dynamics`] when the CPU has AVX2.
//! Models with mimic joints fall back to the scalar algorithm, state by state.

use crate::algo::rnea::inverse_dynamics;
use crate::data::Data;
use crate::math::Real;
use crate::model::{JointKind, Model};
use crate::spatial::Se3;

/// The number of states a lane kernel evaluates at once.
pub const LANES: usize = 4;

/// One scalar per state: `LANES` `f64`s operated on elementwise (written so that LLVM vectorises it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct Lanes(pub [Real; LANES]);

impl Lanes {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: Real) -> Self {
        Lanes([x; LANES])
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                Lanes(std::array::from_fn(|k| self.0[k] $op o.0[k]))
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

impl std::ops::Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        Lanes(self.0.map(|x| -x))
    }
}

/// A 3-vector of lanes (one 3-vector per state).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LVec3 {
    /// x components.
    pub x: Lanes,
    /// y components.
    pub y: Lanes,
    /// z components.
    pub z: Lanes,
}

impl LVec3 {
    #[inline(always)]
    fn splat(v: &crate::math::Vec3) -> Self {
        LVec3 { x: Lanes::splat(v.x), y: Lanes::splat(v.y), z: Lanes::splat(v.z) }
    }
    #[inline(always)]
    fn scale(self, s: Lanes) -> Self {
        LVec3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// `(a0 b0 + a1 b1) + a2 b2`, nalgebra's order.
    #[inline(always)]
    fn dot(self, o: LVec3) -> Lanes {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// `[a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0]`.
    #[inline(always)]
    fn cross(self, o: LVec3) -> LVec3 {
        LVec3 { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }
}

impl std::ops::Add for LVec3 {
    type Output = LVec3;
    #[inline(always)]
    fn add(self, o: LVec3) -> LVec3 {
        LVec3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl std::ops::Sub for LVec3 {
    type Output = LVec3;
    #[inline(always)]
    fn sub(self, o: LVec3) -> LVec3 {
        LVec3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

/// A 3x3 matrix of lanes, by columns (one rotation or inertia per state).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LMat3 {
    /// The columns.
    pub c: [LVec3; 3],
}

impl LMat3 {
    #[inline(always)]
    fn splat(m: &crate::math::Mat3) -> Self {
        LMat3 { c: std::array::from_fn(|j| LVec3::splat(&m.column(j).into_owned())) }
    }
    /// `M v = (c0 v0 + c1 v1) + c2 v2` (nalgebra's gemv order).
    #[inline(always)]
    fn mul(&self, v: LVec3) -> LVec3 {
        self.c[0].scale(v.x) + self.c[1].scale(v.y) + self.c[2].scale(v.z)
    }
    /// `M^T v = [c0 . v, c1 . v, c2 . v]`.
    #[inline(always)]
    fn tr_mul(&self, v: LVec3) -> LVec3 {
        LVec3 { x: self.c[0].dot(v), y: self.c[1].dot(v), z: self.c[2].dot(v) }
    }
}

/// A spatial 6-vector of lanes, `[linear; angular]` (a twist or a wrench per state).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LSpatial {
    /// Linear part (`v` or `f`).
    pub lin: LVec3,
    /// Angular part (`w` or `n`).
    pub ang: LVec3,
}

/// A rigid transform of lanes, `a_from_b = (rot, trans)` per state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LSe3 {
    /// Rotation `R`.
    pub rot: LMat3,
    /// Translation `t`.
    pub trans: LVec3,
}

impl LSe3 {
    /// Stores `x` as lane `l`.
    #[inline(always)]
    fn set_lane(&mut self, l: usize, x: &Se3) {
        for j in 0..3 {
            self.rot.c[j].x.0[l] = x.rot[(0, j)];
            self.rot.c[j].y.0[l] = x.rot[(1, j)];
            self.rot.c[j].z.0[l] = x.rot[(2, j)];
        }
        self.trans.x.0[l] = x.trans.x;
        self.trans.y.0[l] = x.trans.y;
        self.trans.z.0[l] = x.trans.z;
    }
    /// `X^-1 m`: `[R^T (v - t x w); R^T w]` (as [`Se3::inv_act_motion`]).
    #[inline(always)]
    fn inv_act_motion(&self, m: &LSpatial) -> LSpatial {
        LSpatial { lin: self.rot.tr_mul(m.lin - self.trans.cross(m.ang)), ang: self.rot.tr_mul(m.ang) }
    }
    /// `X f`: `[R f; R n + t x (R f)]` (as [`Se3::act_force`]).
    #[inline(always)]
    fn act_force(&self, f: &LSpatial) -> LSpatial {
        let lin = self.rot.mul(f.lin);
        LSpatial { lin, ang: self.rot.mul(f.ang) + self.trans.cross(lin) }
    }
}

/// The per-thread workspace of the lane kernel, sized once from a model (nothing is allocated per call):
/// per joint the transform `X_i`, twist `v_i`, acceleration `a_i`, wrench `f_i` and joint torques, each
/// for [`LANES`] states, plus a scalar [`Data`] for the fallback (models with mimic joints).
#[derive(Clone, Debug)]
pub struct RneaLanes {
    x: Vec<LSe3>,
    v: Vec<LSpatial>,
    a: Vec<LSpatial>,
    f: Vec<LSpatial>,
    tau_joint: Vec<Lanes>,
    data: Data,
}

/// [`JointKind::placed_transform`] for each lane's `q`: for a revolute joint about a frame axis `+-e_k`
/// the two columns `a, b` of the placement rotate in lanes (`col_a = c r_a + s r_b`, `col_b = c r_b - s r_a`,
/// `s = +-sin q`), with `sin`/`cos` per lane (the scalar library functions); any other joint is the scalar
/// transform per lane.
#[inline(always)]
fn placed_transform(kind: &JointKind, parent_from_joint: &Se3, q: Lanes) -> LSe3 {
    if let JointKind::Revolute { axis } = kind {
        let abk = if axis.y == 0.0 && axis.z == 0.0 {
            Some((1, 2, axis.x))
        } else if axis.x == 0.0 && axis.z == 0.0 {
            Some((2, 0, axis.y))
        } else if axis.x == 0.0 && axis.y == 0.0 {
            Some((0, 1, axis.z))
        } else {
            None
        };
        if let Some((a, b, k)) = abk {
            let (mut s, mut c) = (Lanes::default(), Lanes::default());
            for l in 0..LANES {
                let (sl, cl) = q.0[l].sin_cos();
                s.0[l] = sl * k;
                c.0[l] = cl;
            }
            let mut rot = LMat3::splat(&parent_from_joint.rot);
            let (ca, cb) = (rot.c[a], rot.c[b]);
            rot.c[a] = ca.scale(c) + cb.scale(s);
            rot.c[b] = cb.scale(c) - ca.scale(s);
            return LSe3 { rot, trans: LVec3::splat(&parent_from_joint.trans) };
        }
    }
    let mut x = LSe3::default();
    for l in 0..LANES {
        x.set_lane(l, &kind.placed_transform(parent_from_joint, q.0[l]));
    }
    x
}

/// The gravity-and-motion pass and the backward pass for one group of [`LANES`] states, the items
/// `q[l * nq..(l + 1) * nq]` (`l < lanes`, the rest padded with the last state) of the row-major
/// `q`, `qd`, `qdd`, writing `tau` likewise. Inlined into each dispatch variant.
#[inline(always)]
fn group(ws: &mut RneaLanes, model: &Model, q: &[Real], qd: &[Real], qdd: &[Real], tau: &mut [Real], lanes: usize) {
    let n = model.njoints();
    let nq = model.nq;
    let item = |l: usize| l.min(lanes - 1) * nq;
    ws.v[0] = LSpatial::default();
    ws.a[0] = LSpatial { lin: LVec3::splat(&(-model.gravity)), ang: LVec3::default() };
    for i in 1..n {
        let p = model.parents[i];
        let (k, mult, off) = (model.coord[i], model.coord_mult[i], model.coord_offset[i]);
        let kind = &model.kinds[i];
        let mut qj = Lanes::default();
        let mut qdj = Lanes::default();
        let mut qddj = Lanes::default();
        for l in 0..LANES {
            let s = item(l) + k;
            qj.0[l] = mult * q[s] + off;
            qdj.0[l] = mult * qd[s];
            qddj.0[l] = mult * qdd[s];
        }
        let x = placed_transform(kind, &model.parent_from_joint[i], qj);
        // S = [0; axis] (revolute) or [axis; 0] (prismatic); vj = S qd_j
        let (s_lin, s_ang) = match kind {
            JointKind::Revolute { axis } => (LVec3::default(), LVec3::splat(axis)),
            JointKind::Prismatic { axis } => (LVec3::splat(axis), LVec3::default()),
            JointKind::Base => (LVec3::default(), LVec3::default()),
        };
        let vj = LSpatial { lin: s_lin.scale(qdj), ang: s_ang.scale(qdj) };
        let vx = x.inv_act_motion(&ws.v[p]);
        let v = LSpatial { lin: vx.lin + vj.lin, ang: vx.ang + vj.ang };
        let ax = x.inv_act_motion(&ws.a[p]);
        // v x vj = [w x vj_lin + v x vj_ang; w x vj_ang]
        let cm = LSpatial { lin: v.ang.cross(vj.lin) + v.lin.cross(vj.ang), ang: v.ang.cross(vj.ang) };
        let a = LSpatial { lin: ax.lin + s_lin.scale(qddj) + cm.lin, ang: ax.ang + s_ang.scale(qddj) + cm.ang };
        // I m = [m v - h x w; I_o w + h x v]
        let inertia = &model.inertias[i];
        let (mass, h, i_o) = (Lanes::splat(inertia.mass), LVec3::splat(&inertia.h), LMat3::splat(&inertia.i_o));
        let mul_i =
            |m: &LSpatial| LSpatial { lin: m.lin.scale(mass) - h.cross(m.ang), ang: i_o.mul(m.ang) + h.cross(m.lin) };
        let ia = mul_i(&a);
        let iv = mul_i(&v);
        // v x* (I v) = [w x f; w x n + v x f]
        let cf = LSpatial { lin: v.ang.cross(iv.lin), ang: v.ang.cross(iv.ang) + v.lin.cross(iv.lin) };
        ws.f[i] = LSpatial { lin: ia.lin + cf.lin, ang: ia.ang + cf.ang };
        ws.x[i] = x;
        ws.v[i] = v;
        ws.a[i] = a;
    }
    for i in (1..n).rev() {
        let fi = ws.f[i];
        ws.tau_joint[i] = match &model.kinds[i] {
            JointKind::Revolute { axis } => LVec3::splat(axis).dot(fi.ang),
            JointKind::Prismatic { axis } => LVec3::splat(axis).dot(fi.lin),
            JointKind::Base => Lanes::default(),
        };
        let p = model.parents[i];
        if p > 0 {
            let fp = ws.x[i].act_force(&fi);
            let f = &mut ws.f[p];
            f.lin = f.lin + fp.lin;
            f.ang = f.ang + fp.ang;
        }
    }
    // tau = G^T tau_joint + armature qdd (no mimic: G is a permutation with unit multipliers)
    for l in 0..lanes {
        let o = l * nq;
        for i in 1..n {
            tau[o + model.coord[i]] = model.coord_mult[i] * ws.tau_joint[i].0[l];
        }
        for k in 0..nq {
            tau[o + k] += model.armature[k] * qdd[o + k];
        }
    }
}

/// The whole batch, group by group (the tail group padded).
#[inline(always)]
fn batch(ws: &mut RneaLanes, model: &Model, q: &[Real], qd: &[Real], qdd: &[Real], tau: &mut [Real]) {
    let nq = model.nq;
    let n = tau.len() / nq.max(1);
    let mut s = 0;
    while s < n {
        let lanes = (n - s).min(LANES);
        let r = s * nq..(s + lanes) * nq;
        group(ws, model, &q[r.clone()], &qd[r.clone()], &qdd[r.clone()], &mut tau[r], lanes);
        s += lanes;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn batch_avx2(ws: &mut RneaLanes, model: &Model, q: &[Real], qd: &[Real], qdd: &[Real], tau: &mut [Real]) {
    batch(ws, model, q, qd, qdd, tau)
}

impl RneaLanes {
    /// A workspace for `model` (per joint: [`LANES`] transforms, twists, accelerations and wrenches).
    pub fn new(model: &Model) -> Self {
        let n = model.njoints();
        RneaLanes {
            x: vec![LSe3::default(); n],
            v: vec![LSpatial::default(); n],
            a: vec![LSpatial::default(); n],
            f: vec![LSpatial::default(); n],
            tau_joint: vec![Lanes::default(); n],
            data: Data::new(model),
        }
    }

    /// True when the CPU runs the AVX2 variant (x86_64 with AVX2); false elsewhere.
    pub fn has_avx2() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// Inverse dynamics of `n` states, [`crate::algo::inverse_dynamics`] without external wrenches:
    /// `q`, `qd`, `qdd` and `tau` are row-major `n x nq` (state `s` is `[s * nq..(s + 1) * nq]`), `n` any
    /// size (the last group of [`LANES`] is padded). Each row of `tau` equals, bit for bit, the scalar
    /// algorithm's `tau = H(q) qdd + C(q, qd) qd + g(q)` (armature included). Uses the AVX2 variant when the
    /// CPU has it; models with mimic joints fall back to the scalar algorithm.
    ///
    /// Panics when the slices are not all `n * nq` long, or `self` was sized for a smaller model.
    pub fn inverse_dynamics(&mut self, model: &Model, q: &[Real], qd: &[Real], qdd: &[Real], tau: &mut [Real]) {
        self.check(model, q, qd, qdd, tau);
        if model.has_mimic() {
            return self.scalar(model, q, qd, qdd, tau);
        }
        #[cfg(target_arch = "x86_64")]
        if Self::has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked above).
            return unsafe { batch_avx2(self, model, q, qd, qdd, tau) };
        }
        batch(self, model, q, qd, qdd, tau)
    }

    /// [`RneaLanes::inverse_dynamics`] with the generic (baseline instruction set) kernel, whatever the CPU.
    pub fn inverse_dynamics_generic(&mut self, model: &Model, q: &[Real], qd: &[Real], qdd: &[Real], tau: &mut [Real]) {
        self.check(model, q, qd, qdd, tau);
        if model.has_mimic() {
            return self.scalar(model, q, qd, qdd, tau);
        }
        batch(self, model, q, qd, qdd, tau)
    }

    fn check(&self, model: &Model, q: &[Real], qd: &[Real], qdd: &[Real], tau: &[Real]) {
        let len = tau.len();
        assert!(self.v.len() >= model.njoints(), "RneaLanes sized for a smaller model");
        assert!(q.len() == len && qd.len() == len && qdd.len() == len, "q, qd, qdd, tau lengths differ");
        assert!(len.is_multiple_of(model.nq), "batch length not a multiple of nq");
    }

    fn scalar(&mut self, model: &Model, q: &[Real], qd: &[Real], qdd: &[Real], tau: &mut [Real]) {
        let nq = model.nq.max(1);
        for (s, t) in tau.chunks_mut(nq).enumerate() {
            let r = s * nq..(s + 1) * nq;
            t.copy_from_slice(
                inverse_dynamics(model, &mut self.data, &q[r.clone()], &qd[r.clone()], &qdd[r], &[]).as_slice(),
            );
        }
    }
}
