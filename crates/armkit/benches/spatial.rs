//! Timings of the spatial algebra's conversions, logs and Jacobians (one fixed generic input each).

use armkit::math::{Mat3, Vec3, Vec6};
use armkit::spatial::pose_error::{orientation_error_quat, pose_error_local, pose_error_local_jacobian};
use armkit::spatial::rotation::{self, log_so3, matrix_to_quat, matrix_to_rpy, nearest_rotation, quat_to_matrix};
use armkit::spatial::{Inertia, Se3};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn spatial(c: &mut Criterion) {
    let r = rotation::rpy_to_matrix(0.3, -0.7, 2.1);
    let rd = rotation::rpy_to_matrix(-0.2, 0.4, 1.0);
    let a = Se3::new(r, Vec3::new(0.1, -0.4, 0.9));
    let b = Se3::new(rd, Vec3::new(-0.3, 0.2, 0.5));
    let noisy = r + Mat3::new(1e-3, -2e-3, 0.0, 5e-4, 0.0, 1e-3, -1e-3, 0.0, 2e-3);
    let q = matrix_to_quat(&r);
    c.bench_function("matrix_to_quat", |bch| bch.iter(|| matrix_to_quat(black_box(&r))));
    c.bench_function("quat_to_matrix", |bch| bch.iter(|| quat_to_matrix(black_box(q))));
    c.bench_function("log_so3", |bch| bch.iter(|| log_so3(black_box(&r))));
    c.bench_function("matrix_to_rpy", |bch| bch.iter(|| matrix_to_rpy(black_box(&r))));
    c.bench_function("nearest_rotation", |bch| bch.iter(|| nearest_rotation(black_box(&noisy))));
    c.bench_function("se3_log", |bch| bch.iter(|| black_box(&a).log()));
    c.bench_function("se3_exp", |bch| {
        let xi = Vec6::new(0.1, 0.2, -0.3, 0.4, -0.5, 0.6);
        bch.iter(|| Se3::exp(black_box(&xi)))
    });
    c.bench_function("se3_jlog6", |bch| bch.iter(|| black_box(&a).jlog6()));
    c.bench_function("orientation_error_quat", |bch| {
        bch.iter(|| orientation_error_quat(black_box(&rd), black_box(&r)))
    });
    c.bench_function("pose_error_local", |bch| bch.iter(|| pose_error_local(black_box(&a), black_box(&b))));
    c.bench_function("pose_error_local_jacobian", |bch| {
        bch.iter(|| pose_error_local_jacobian(black_box(&a), black_box(&b)))
    });
    let inertia = Inertia::from_com(2.0, Vec3::new(0.1, 0.0, 0.2), Mat3::from_diagonal(&Vec3::new(0.1, 0.2, 0.25)));
    c.bench_function("inertia_transform", |bch| bch.iter(|| black_box(&inertia).transform(black_box(&a))));
    c.bench_function("inertia_is_physical", |bch| bch.iter(|| black_box(&inertia).is_physical()));
}

criterion_group!(benches, spatial);
criterion_main!(benches);
