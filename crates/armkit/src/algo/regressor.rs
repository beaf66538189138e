//! The joint-torque regressor: inverse dynamics is linear in the inertial parameters,
//! `tau = Y(q, qd, qdd) pi`, with `pi` ten numbers per body (Atkeson, An and Hollerbach, "Estimation of
//! inertial parameters of manipulator loads and links", IJRR 1986; Khalil and Dombre, *Modeling,
//! Identification and Control of Robots*, 2002, ch. 9).
//!
//! Parameter order per body, Pinocchio's (`Inertia::toDynamicParameters`):
//! `[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]`, with `c` the centre of mass and `I` the
//! rotational inertia about the joint frame's origin (`Inertia::i_o`), both in the joint frame's axes.
//! Body `b` (block `10 (b-1) .. 10 b`) is the body moved by joint `b` (`1..njoints`, the model's joint
//! order, fixed children merged in); without mimic joints that is the order of the coordinates.

use nalgebra::SMatrix;

use crate::algo::kinematics::{joint_positions, joint_rates};
use crate::data::Data;
use crate::math::{skew, DMat, Mat3, Real, Vec3};
use crate::model::Model;
use crate::spatial::{Inertia, Motion};
use crate::{Error, Result};

/// Number of inertial parameters per body.
pub const PARAMS_PER_BODY: usize = 10;

/// A body's 6 x 10 regressor: the columns of its wrench `[f; n]` for each of its ten parameters.
pub type BodyRegressor = SMatrix<Real, 6, 10>;

/// The buffers of [`joint_torque_regressor`], sized once from a model.
#[derive(Clone, Debug)]
pub struct RegressorWorkspace {
    /// The regressor `Y`, `nq x 10 (njoints - 1)` (filled by [`joint_torque_regressor`]; its structural
    /// zeros, the entries of bodies outside a coordinate's subtree, are written once here).
    y: DMat,
    /// Whether every moving joint drives its own coordinate with multiplier 1 (no mimic joints), so the
    /// nonzero entries of `Y` are assigned rather than accumulated.
    one_to_one: bool,
    /// The model's tree (`parents`) and coordinate map (`coord`) the zero pattern of `y` belongs to.
    parents: Vec<usize>,
    coord: Vec<usize>,
}

impl RegressorWorkspace {
    /// Buffers for `model` (`Y` is `nq x 10 (njoints - 1)`, zero).
    pub fn new(model: &Model) -> Self {
        let n = model.njoints();
        let mut seen = vec![false; model.nq];
        let mut one_to_one = true;
        for j in 1..n {
            one_to_one &= model.coord_mult[j] == 1.0 && !seen[model.coord[j]];
            seen[model.coord[j]] = true;
        }
        RegressorWorkspace {
            y: DMat::zeros(model.nq, PARAMS_PER_BODY * (n - 1)),
            one_to_one,
            parents: model.parents.clone(),
            coord: model.coord.clone(),
        }
    }

    /// Whether these buffers belong to `model`'s structure (same tree, coordinates and `Y` shape: the
    /// structural zeros of `Y` depend on them). Allocates nothing.
    pub fn fits(&self, model: &Model) -> bool {
        self.parents == model.parents
            && self.coord == model.coord
            && self.y.shape() == (model.nq, PARAMS_PER_BODY * (model.njoints() - 1))
    }

    /// The last regressor written by [`joint_torque_regressor`], `nq x 10 (njoints - 1)`.
    #[inline]
    pub fn y(&self) -> &DMat {
        &self.y
    }
}

/// The 3 x 6 matrix `L(u)` with `I u = L(u) [I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]` for a symmetric `I`.
#[inline]
fn inertia_product(u: &Vec3) -> SMatrix<Real, 3, 6> {
    SMatrix::<Real, 3, 6>::new(
        u.x, u.y, 0.0, u.z, 0.0, 0.0, //
        0.0, u.x, u.y, 0.0, u.z, 0.0, //
        0.0, 0.0, 0.0, u.x, u.y, u.z,
    )
}

/// The nonzero blocks of a body's 6 x 10 regressor [`body_regressor`] (in the body's frame):
///
/// `[f_lin; f_ang] = [[g, K, 0], [0, -[g]x, M]] [m; h; I]`, with `g = a_l + w x v_l`,
/// `K = [a_w]x + [w]x^2` (3 x 3), `M = L(a_w) + [w]x L(w)` (3 x 6), `h = m c`.
#[derive(Clone, Copy, Debug)]
struct BodyTerms {
    g: Vec3,
    k: Mat3,
    m: SMatrix<Real, 3, 6>,
}

impl BodyTerms {
    #[inline]
    fn new(v: &Motion, a: &Motion) -> Self {
        let (vl, w) = (v.lin, v.ang);
        let g = a.lin + w.cross(&vl);
        let sw = skew(&w);
        // [w]x^2 = w w^T - |w|^2 1
        let k = skew(&a.ang) + w * w.transpose() - Mat3::from_diagonal_element(w.norm_squared());
        let m = inertia_product(&a.ang) + sw * inertia_product(&w);
        BodyTerms { g, k, m }
    }

    /// The row `s^T A` (10 entries) for a motion `s = [s_l; s_w]` in the body's frame:
    /// `[s_l . g, K^T s_l + g x s_w, M^T s_w]`.
    #[inline]
    fn project(&self, s_l: &Vec3, s_w: &Vec3) -> [Real; 10] {
        let h = self.k.tr_mul(s_l) + self.g.cross(s_w);
        let i = self.m.tr_mul(s_w);
        [self.g.dot(s_l), h.x, h.y, h.z, i[0], i[1], i[2], i[3], i[4], i[5]]
    }
}

/// The regressor of one body's wrench `f = I a + v x* I v` (in the body's frame) for its twist
/// `v = [v_l; w]` and acceleration `a = [a_l; a_w]` (gravity included as `-g` in `a`):
///
/// `f_lin = m (a_l + w x v_l) + ([a_w]x + [w]x^2) h`,
/// `f_ang = -[a_l + w x v_l]x h + L(a_w) + [w]x L(w)` (on `I_o`), with `h = m c`.
pub fn body_regressor(v: &Motion, a: &Motion) -> BodyRegressor {
    let t = BodyTerms::new(v, a);
    let mut y = BodyRegressor::zeros();
    y.fixed_view_mut::<3, 1>(0, 0).copy_from(&t.g);
    y.fixed_view_mut::<3, 3>(0, 1).copy_from(&t.k);
    y.fixed_view_mut::<3, 3>(3, 1).copy_from(&(-skew(&t.g)));
    y.fixed_view_mut::<3, 6>(3, 4).copy_from(&t.m);
    y
}

/// The joint-torque regressor `Y(q, qd, qdd)`, `nq x 10 (njoints - 1)`, written into the workspace
/// (read it back with [`RegressorWorkspace::y`]):
///
/// `tau = Y pi + armature .* qdd` equals [`crate::algo::inverse_dynamics`] (no external wrench) for
/// `pi = inertial_parameters(model)` (see [`inertial_parameters`] for the order).
///
/// One forward pass computes each body's twist `v_i` and acceleration `a_i` (joint frame, `-g` at the
/// base, exactly RNEA's) and the nonzero blocks of its 6 x 10 body regressor `A_i` ([`body_regressor`]);
/// the torque of joint `j` on the path from the base to body `i` is `S_j^T X_{j<-i}^* A_i pi_i`, so
/// `Y[coord_j, block i] = mult_j (X_i^-1 S_j)^T A_i`, with `S_j` kept in world spatial coordinates and
/// brought into body `i`'s frame (`s_w = R_i^T S_w`, `s_l = R_i^T (S_l - p_i x S_w)`): one 6-vector
/// transform and 36 multiply-adds per (joint, body) pair instead of transforming the 6 x 10 block.
/// O(n d) with `d` the depth (O(n^2) for a chain). Only the entries of `j` on body `i`'s support are
/// written: the others are zero from [`RegressorWorkspace::new`]. Allocates nothing. Also fills
/// `data.world_from_joint`, `data.parent_from_joint`, `data.v`, `data.a`, `data.s_world`. `q`, `qd`, `qdd` have `nq`
/// entries and `ws` was made for `model` ([`RegressorWorkspace::fits`]; neither re-checked in release
/// builds).
pub fn joint_torque_regressor<'a>(
    model: &Model,
    data: &mut Data,
    ws: &'a mut RegressorWorkspace,
    q: &[Real],
    qd: &[Real],
    qdd: &[Real],
) -> &'a DMat {
    debug_assert!(q.len() == model.nq && qd.len() == model.nq && qdd.len() == model.nq && data.fits(model));
    debug_assert!(ws.fits(model));
    let n = model.njoints();
    let nq = model.nq;
    joint_positions(model, data, q);
    joint_rates(model, qd, &mut data.qd_joint);
    joint_rates(model, qdd, &mut data.qdd_joint);
    data.v[0] = Motion::zero();
    data.a[0] = Motion::new(-model.gravity, Vec3::zeros());
    let y = ws.y.as_mut_slice();
    for i in 1..n {
        // v_i = X_i^-1 v_p + S_i qd_i, a_i = X_i^-1 a_p + S_i qdd_i + v_i x S_i qd_i
        let p = model.parents[i];
        let x = model.kinds[i].placed_transform(&model.parent_from_joint[i], data.q_joint[i]);
        data.parent_from_joint[i] = x;
        data.world_from_joint[i] = data.world_from_joint[p] * x;
        let s = model.kinds[i].motion_subspace();
        let vj = s * data.qd_joint[i];
        let v = x.inv_act_motion(&data.v[p]) + vj;
        let a = x.inv_act_motion(&data.a[p]) + s * data.qdd_joint[i] + v.cross_motion(&vj);
        data.v[i] = v;
        data.a[i] = a;
        let terms = BodyTerms::new(&v, &a);
        // S_i in world spatial coordinates: [R s_l + p x R s_w; R s_w]
        let (r, o) = (data.world_from_joint[i].rot, data.world_from_joint[i].trans);
        let s_ang = r * s.ang;
        data.s_world[i] = Motion::new(r * s.lin + o.cross(&s_ang), s_ang);
        // columns 10 (i-1) .. 10 i of the column-major Y
        let block = &mut y[PARAMS_PER_BODY * (i - 1) * nq..PARAMS_PER_BODY * i * nq];
        if !ws.one_to_one {
            let mut j = i;
            while j > 0 {
                for c in 0..PARAMS_PER_BODY {
                    block[c * nq + model.coord[j]] = 0.0;
                }
                j = model.parents[j];
            }
        }
        // Y[coord_j, block i] (+)= mult_j (X_i^-1 S_j)^T A_i along the support of i
        let mut j = i;
        while j > 0 {
            let sj = &data.s_world[j];
            let row = terms.project(&r.tr_mul(&(sj.lin - o.cross(&sj.ang))), &r.tr_mul(&sj.ang));
            let out = &mut block[model.coord[j]..];
            if ws.one_to_one {
                for (c, value) in row.iter().enumerate() {
                    out[c * nq] = *value;
                }
            } else {
                let mult = model.coord_mult[j];
                for (c, value) in row.iter().enumerate() {
                    out[c * nq] += mult * value;
                }
            }
            j = model.parents[j];
        }
    }
    &ws.y
}

/// The ten parameters of one inertia (see the module docs for the order).
pub fn inertia_to_parameters(inertia: &Inertia) -> [Real; 10] {
    let (h, i) = (&inertia.h, &inertia.i_o);
    [inertia.mass, h.x, h.y, h.z, i[(0, 0)], i[(0, 1)], i[(1, 1)], i[(0, 2)], i[(1, 2)], i[(2, 2)]]
}

/// The inertia of ten parameters (the inverse of [`inertia_to_parameters`]; not checked for physical
/// consistency, see [`Inertia::is_physical`]).
pub fn parameters_to_inertia(p: &[Real]) -> Inertia {
    let i_o = Mat3::new(p[4], p[5], p[7], p[5], p[6], p[8], p[7], p[8], p[9]);
    Inertia { mass: p[0], h: Vec3::new(p[1], p[2], p[3]), i_o }
}

/// The inertial parameters `pi` of every body, `10 (njoints - 1)` entries, block `b - 1` for the body of
/// joint `b` (see the module docs), so that `joint_torque_regressor(..) * pi + armature .* qdd` is the
/// inverse dynamics.
pub fn inertial_parameters(model: &Model) -> Vec<Real> {
    model.inertias.iter().skip(1).flat_map(inertia_to_parameters).collect()
}

/// A copy of `model` with the inertial parameters `pi` (`10 (njoints - 1)` entries, as
/// [`inertial_parameters`]). Each body must be physically consistent: mass > 0 and the pseudo-inertia
/// positive semidefinite ([`Inertia::is_physical`]); otherwise an `Error::Model` naming the body (the
/// name of its joint's first frame, i.e. its URDF link).
pub fn with_inertial_parameters(model: &Model, pi: &[Real]) -> Result<Model> {
    let nb = model.njoints() - 1;
    crate::error::check_vector("inertial parameters", pi, PARAMS_PER_BODY * nb)?;
    let mut out = model.clone();
    for b in 1..=nb {
        let inertia = parameters_to_inertia(&pi[PARAMS_PER_BODY * (b - 1)..PARAMS_PER_BODY * b]);
        if !(inertia.mass > 0.0) || !inertia.is_physical() {
            return Err(Error::Model {
                element: format!("body '{}' (block {}, joint '{}')", body_name(model, b), b - 1, model.joint_names[b]),
                message: format!(
                    "not physically consistent (mass {} kg; needs mass > 0 and a positive semidefinite pseudo-inertia)",
                    inertia.mass
                ),
            });
        }
        out.inertias[b] = inertia;
    }
    Ok(out)
}

/// The name of body `b` (the body moved by joint `b`): its first frame's name (the URDF link), or the
/// joint's name when it carries no frame.
pub fn body_name(model: &Model, b: usize) -> &str {
    model.frames.iter().find(|f| f.joint == b).map(|f| f.name.as_str()).unwrap_or(&model.joint_names[b])
}
