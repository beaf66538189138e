use armkit::algo::{self, Reference};
use armkit::Data;

#[test]
fn planar2r_closed_form() {
    let model = armkit::models::load("planar2r").unwrap();
    let mut data = Data::new(&model);
    let tool = model.frame_index("tool").unwrap();
    for &(q1, q2) in &[(0.3, -0.7), (1.2, 2.0), (-2.5, 0.1)] {
        let x = algo::frame_jacobian(&model, &mut data, &[q1, q2], tool, Reference::World);
        let (l1, l2) = (1.0, 0.8);
        let px = l1 * f64::cos(q1) + l2 * f64::cos(q1 + q2);
        let py = l1 * f64::sin(q1) + l2 * f64::sin(q1 + q2);
        assert!((x.trans.x - px).abs() < 1e-12 && (x.trans.y - py).abs() < 1e-12);
        let j = &data.jacobian;
        assert!((j[(0, 0)] + py).abs() < 1e-12);
        assert!((j[(0, 1)] + l2 * f64::sin(q1 + q2)).abs() < 1e-12);
        assert!((j[(1, 0)] - px).abs() < 1e-12);
        assert!((j[(5, 0)] - 1.0).abs() < 1e-12 && (j[(5, 1)] - 1.0).abs() < 1e-12);
    }
}
