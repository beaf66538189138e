//! Gain design for the joint-space laws: the second-order error dynamics `e_ddot + Kd e_dot + Kp e = 0`
//! has the characteristic polynomial `s^2 + 2 zeta omega_n s + omega_n^2`, so `Kp = omega_n^2`,
//! `Kd = 2 zeta omega_n` (acceleration level: computed torque). Torque-level laws (PD, PID, independent
//! joint control) act on a joint of inertia `J`: `J e_ddot + Kd e_dot + Kp e = 0` gives
//! `Kp = J omega_n^2`, `Kd = 2 J zeta omega_n` (Siciliano et al., *Robotics*, sec. 8.3-8.4).

use crate::algo;
use crate::math::Real;
use crate::{Data, Error, Model, Result};

/// `(Kp, Kd) = (J omega_n^2, 2 J zeta omega_n)` for one joint of inertia `inertia` (kg m^2; 1 for
/// acceleration-level gains), natural frequency `omega_n` (rad/s) and damping ratio `zeta`.
#[inline]
pub fn second_order_gains(omega_n: Real, zeta: Real, inertia: Real) -> (Real, Real) {
    (inertia * omega_n * omega_n, 2.0 * inertia * zeta * omega_n)
}

/// The inertia each joint's motor sees at `q`: the diagonal `H_kk(q)` of the mass matrix, which
/// includes the rotor armature (kg m^2 or kg, `nq`). Errors: `Error::Shape` / `NonFinite` for a bad `q`.
pub fn reflected_inertia(model: &Model, q: &[Real]) -> Result<Vec<Real>> {
    crate::error::check_vector("q_nominal", q, model.nq)?;
    let mut data = Data::new(model);
    let h = algo::mass_matrix(model, &mut data, q);
    let j: Vec<Real> = (0..model.nq).map(|k| h[(k, k)]).collect();
    if let Some(k) = j.iter().position(|&v| !(v > 0.0)) {
        return Err(Error::invalid(
            "q_nominal",
            format!("joint {k} has no reflected inertia (a massless subtree without armature)"),
        ));
    }
    Ok(j)
}
