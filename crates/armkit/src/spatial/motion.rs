//! Twists ([`Motion`]) and wrenches ([`Force`]) as pairs of 3-vectors, with the spatial cross products.

use crate::math::{skew, Mat6, Real, Vec3, Vec6};

/// A spatial motion vector (twist) `[v; w]`: `v` the linear velocity of the point at the expressing
/// frame's origin, `w` the angular velocity. Also used for spatial accelerations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Linear part `v` (m/s, or m/s^2 for an acceleration).
    pub lin: Vec3,
    /// Angular part `w` (rad/s, or rad/s^2).
    pub ang: Vec3,
}

/// A spatial force vector (wrench) `[f; n]`: the force `f` and the moment `n` about the expressing
/// frame's origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Force `f` (N).
    pub lin: Vec3,
    /// Moment `n` about the frame's origin (N m).
    pub ang: Vec3,
}

macro_rules! six_vector_ops {
    ($t:ident) => {
        impl $t {
            /// The zero vector.
            #[inline]
            pub fn zero() -> Self {
                $t { lin: Vec3::zeros(), ang: Vec3::zeros() }
            }
            /// From the linear and angular parts.
            #[inline]
            pub fn new(lin: Vec3, ang: Vec3) -> Self {
                $t { lin, ang }
            }
            /// As a 6-vector `[lin; ang]`.
            #[inline]
            pub fn to_vec(&self) -> Vec6 {
                Vec6::new(self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z)
            }
            /// From a 6-vector `[lin; ang]`.
            #[inline]
            pub fn from_vec(x: &Vec6) -> Self {
                $t { lin: Vec3::new(x[0], x[1], x[2]), ang: Vec3::new(x[3], x[4], x[5]) }
            }
        }
        impl std::ops::Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t { lin: self.lin + o.lin, ang: self.ang + o.ang }
            }
        }
        impl std::ops::Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t { lin: self.lin - o.lin, ang: self.ang - o.ang }
            }
        }
        impl std::ops::Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t { lin: -self.lin, ang: -self.ang }
            }
        }
        impl std::ops::Mul<Real> for $t {
            type Output = $t;
            #[inline]
            fn mul(self, s: Real) -> $t {
                $t { lin: self.lin * s, ang: self.ang * s }
            }
        }
        impl std::ops::AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.lin += o.lin;
                self.ang += o.ang;
            }
        }
        impl std::ops::SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.lin -= o.lin;
                self.ang -= o.ang;
            }
        }
    };
}
six_vector_ops!(Motion);
six_vector_ops!(Force);

impl Motion {
    /// The motion cross product `self x m` (Featherstone's `crm(self) m`):
    /// `[w x v_m + v x w_m; w x w_m]`. The time derivative of a motion vector fixed in a body moving
    /// with twist `self`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion { lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang), ang: self.ang.cross(&m.ang) }
    }

    /// The force cross product `self x* f` (Featherstone's `crf(self) f`): `[w x f; w x n + v x f]`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { lin: self.ang.cross(&f.lin), ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin) }
    }

    /// The 6x6 matrix of [`Motion::cross_motion`] (Featherstone's `crm`): `[[w]x, [v]x; 0, [w]x]`, so that
    /// `self.cross_motion(m).to_vec() == self.cross_motion_matrix() * m.to_vec()`. It is `ad_xi`, the
    /// derivative of the adjoint: `d/dt Ad(exp(t xi)) = Ad(exp(t xi)) ad_xi`.
    pub fn cross_motion_matrix(&self) -> Mat6 {
        let sw = skew(&self.ang);
        let mut m = Mat6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&sw);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&sw);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&self.lin));
        m
    }

    /// The 6x6 matrix of [`Motion::cross_force`] (Featherstone's `crf`): `[[w]x, 0; [v]x, [w]x] = -crm^T`.
    pub fn cross_force_matrix(&self) -> Mat6 {
        let sw = skew(&self.ang);
        let mut m = Mat6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&sw);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&sw);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&self.lin));
        m
    }

    /// The pairing `<self, f> = v . f + w . n` (power, in W).
    #[inline]
    pub fn dot(&self, f: &Force) -> Real {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }
}

impl Force {
    /// The pairing `<v, self> = v . f + w . n` (power, in W), the same as [`Motion::dot`].
    #[inline]
    pub fn dot(&self, v: &Motion) -> Real {
        v.dot(self)
    }
}
