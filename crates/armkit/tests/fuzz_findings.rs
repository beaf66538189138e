//! Regression tests of the findings of the cargo-fuzz targets (fuzz/; each reproducer is also a seed in
//! fuzz/seeds/TARGET, replayed by the fuzz crate's stable driver).

use std::sync::Arc;

use armkit::control::{ControlInput, Controller, Lqr, Sensors};
use armkit::math::DMat;
use armkit::Error;

/// control: an LQR about a finite but huge reference (1.8e308 rad) returned Ok with torques of +-inf.
#[test]
fn lqr_about_a_huge_reference_reports_the_overflow() {
    let model = Arc::new(armkit::models::load("planar3r").unwrap());
    let q_ref = vec![-0.1, f64::MAX, 0.0];
    let mut lqr = Lqr::new(model, q_ref, &DMat::identity(6, 6), &DMat::identity(3, 3), None).unwrap();
    let mut tau = [0.0; 3];
    let input = ControlInput { t: 0.0, q: &[0.3, -1.5, 0.3], qd: &[0.1, 0.2, 0.3], sensors: &Sensors::default() };
    let out = lqr.compute(&input, &mut tau);
    assert!(matches!(out, Err(Error::NonFinite { .. })), "{out:?}, tau {tau:?}");
}

/// control: a discrete LQR with a finite but huge sampling period (the CI run of the stable driver met one)
/// never returned: `exp([[A, B], [0, 0]] dt)` with an infinite norm scaled and squared without end. A period
/// whose `||[A B]|| dt` exceeds 700 (exp overflows f64 beyond it) is now an `Error::Invalid` naming `dt`;
/// an ordinary period still designs.
#[test]
fn lqr_with_a_huge_sampling_period_is_refused_at_once() {
    let model = Arc::new(armkit::models::load("planar3r").unwrap());
    for dt in [1e300, f64::MAX, 1e6] {
        let t0 = std::time::Instant::now();
        let out = Lqr::new(model.clone(), vec![0.1, 0.2, 0.3], &DMat::identity(6, 6), &DMat::identity(3, 3), Some(dt));
        assert!(matches!(out, Err(Error::Invalid { ref what, .. }) if what == "dt"), "dt {dt}: {:?}", out.err());
        assert!(t0.elapsed().as_secs_f64() < 1.0);
    }
    assert!(Lqr::new(model, vec![0.1, 0.2, 0.3], &DMat::identity(6, 6), &DMat::identity(3, 3), Some(1e-3)).is_ok());
}
