//! Rigid-body inertia, stored by its moments about the expressing frame's origin.

use crate::math::{skew, Mat3, Mat4, Mat6, Real, Vec3};
use crate::spatial::{Force, Motion, Se3};

/// The spatial inertia of a rigid body, expressed in some frame `F`.
///
/// Stored as the mass `m`, the first moment `h = m c` (`c` the centre of mass in `F`) and the rotational
/// inertia about `F`'s origin `I_o = I_c - m [c]x^2`. In this form composite bodies are plain sums.
/// As a 6x6 matrix acting on `[v; w]`: `[[m 1, -[h]x], [[h]x, I_o]]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: Real,
    /// First moment of mass `m c` (kg m), in `F`.
    pub h: Vec3,
    /// Rotational inertia about `F`'s origin, in `F`'s axes (kg m^2), symmetric.
    pub i_o: Mat3,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// The inertia of nothing.
    #[inline]
    pub fn zero() -> Self {
        Inertia { mass: 0.0, h: Vec3::zeros(), i_o: Mat3::zeros() }
    }

    /// From the mass, the centre of mass `c` and the rotational inertia `i_c` about the centre of mass
    /// (all in `F`).
    pub fn from_com(mass: Real, c: Vec3, i_c: Mat3) -> Self {
        let sc = skew(&c);
        Inertia { mass, h: c * mass, i_o: i_c - sc * sc * mass }
    }

    /// The centre of mass in `F` (the origin for a massless body).
    pub fn com(&self) -> Vec3 {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vec3::zeros()
        }
    }

    /// The rotational inertia about the centre of mass, in `F`'s axes.
    pub fn inertia_about_com(&self) -> Mat3 {
        if self.mass > 0.0 {
            let sh = skew(&self.h);
            self.i_o + sh * sh / self.mass
        } else {
            self.i_o
        }
    }

    /// The momentum `I v` of a body moving with twist `v` (both in `F`):
    /// `[m v - h x w; I_o w + h x v]`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force { lin: v.lin * self.mass - self.h.cross(&v.ang), ang: self.i_o * v.ang + self.h.cross(&v.lin) }
    }

    /// The same inertia expressed in `a`, for `self` in `b` and `a_from_b`.
    #[inline]
    pub fn transform(&self, a_from_b: &Se3) -> Inertia {
        let r = &a_from_b.rot;
        let t = &a_from_b.trans;
        // Rotate into a's axes (about b's origin), then shift the reference point from b's origin to a's.
        let h_rot = r * self.h;
        let i_rot = r * self.i_o * r.transpose();
        let h = h_rot + t * self.mass;
        // I_a = I_rot - [t]x[h_rot]x - [h_rot + m t]x [t]x  (parallel-axis theorem for a shifted point)
        let st = skew(t);
        let sh = skew(&h_rot);
        let i_o = i_rot - st * sh - skew(&h) * st;
        Inertia { mass: self.mass, h, i_o }
    }

    /// The 6x6 matrix `[[m 1, -[h]x], [[h]x, I_o]]` acting on `[v; w]`.
    pub fn to_matrix(&self) -> Mat6 {
        let mut m = Mat6::zeros();
        let sh = skew(&self.h);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Mat3::identity() * self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sh));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&sh);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.i_o);
        m
    }

    /// The pseudo-inertia `J = [[S, h], [h^T, m]]` (4x4, in `F`), `S = tr(I_o)/2 1 - I_o` the second moment
    /// of mass `int p p^T dm` about `F`'s origin: `J = int [p; 1][p; 1]^T dm`. Linear in the inertia and
    /// positive semidefinite exactly for a physically realisable body (Wensing, Kim and Slotine, "Linear
    /// matrix inequalities for physically consistent inertial parameter identification", RA-L 2017).
    pub fn pseudo_inertia(&self) -> Mat4 {
        let s = Mat3::identity() * (0.5 * self.i_o.trace()) - self.i_o;
        let mut j = Mat4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&s);
        j.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.h);
        j.fixed_view_mut::<1, 3>(3, 0).copy_from(&self.h.transpose());
        j[(3, 3)] = self.mass;
        j
    }

    /// Whether some mass distribution with non-negative density has this inertia: finite, `m >= 0`, and the
    /// rotational inertia about the centre of mass positive semidefinite with principal moments obeying the
    /// triangle inequality (`I1 + I2 >= I3`). Equivalently, [`Inertia::pseudo_inertia`] is positive
    /// semidefinite (and `I_o` symmetric), which is what is checked, to a relative tolerance of `1e-9` of its largest entry (so a
    /// point mass or a thin rod, on the boundary, is physical). A massless body is physical only if it
    /// is all zero. A query for diagnostics: model loading does not reject non-physical inertias.
    pub fn is_physical(&self) -> bool {
        let j = self.pseudo_inertia();
        if j.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let scale = j.abs().max();
        if scale == 0.0 {
            return true;
        }
        if self.mass <= 0.0 {
            // a massless (or negative-mass) body with any first or second moment
            return false;
        }
        let tol = 1e-9 * scale;
        let symmetric = (self.i_o - self.i_o.transpose()).abs().max() <= tol;
        symmetric && crate::checked::symmetric_eigenvalues("pseudo-inertia", j).is_ok_and(|e| e.min() >= -tol)
    }

    /// The kinetic energy `1/2 v^T I v` of a body moving with twist `v` (in `F`).
    #[inline]
    pub fn kinetic_energy(&self, v: &Motion) -> Real {
        0.5 * v.dot(&self.mul_motion(v))
    }
}

impl std::ops::Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia { mass: self.mass + o.mass, h: self.h + o.h, i_o: self.i_o + o.i_o }
    }
}

impl std::ops::AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.i_o += o.i_o;
    }
}
