//! The lane kernel (`RneaLanes`) against the scalar `inverse_dynamics`, state by state: every embedded
//! model and a URDF with prismatic joints, non-axis-aligned axes and armature; batch sizes around the lane
//! width (padding of the tail); both dispatch variants; the mimic fallback; no allocation per call.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use armkit::algo::{self, RneaLanes};
use armkit::io::urdf::model_from_urdf;
use armkit::{Data, Model};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Counts this thread's allocations (other tests run on other threads).
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const URDF: &str = r#"<robot name="mixed">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.1 0.02 0.05" rpy="0.3 0.2 0.1"/><mass value="2.0"/>
    <inertia ixx="0.05" ixy="0.001" ixz="0.002" iyy="0.04" iyz="0.003" izz="0.03"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.0 0.1 0.0" rpy="0 0 0"/><mass value="1.5"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.025"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.05 0.0 0.1" rpy="0.5 -0.4 0.2"/><mass value="1.0"/>
    <inertia ixx="0.01" ixy="0.0005" ixz="0" iyy="0.012" iyz="0.001" izz="0.009"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0.02 0.03 0.04" rpy="0 0 0"/><mass value="0.7"/>
    <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0.3 0.5 0.81"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/><dynamics damping="0.1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0.1" rpy="0 0.5 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.2 0" rpy="-0.4 0 0.7"/><axis xyz="0 -1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.1 0.1 0.1" rpy="0.2 0.3 -0.1"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint>
</robot>"#;

fn models() -> Vec<Model> {
    let mut ms: Vec<Model> =
        ["panda", "ur5", "iiwa14", "planar2r", "planar3r"].iter().map(|n| armkit::models::load(n).unwrap()).collect();
    let mut mixed = model_from_urdf(URDF, None, None).unwrap();
    mixed.armature = (0..mixed.nq).map(|k| 0.05 * (k + 1) as f64).collect();
    ms.push(mixed);
    ms
}

/// Row-major `n x nq` random states.
fn states(rng: &mut StdRng, n: usize, nq: usize, s: f64) -> Vec<f64> {
    (0..n * nq).map(|_| rng.gen_range(-s..s)).collect()
}

/// The largest `|lane - scalar| / max(1, |scalar|)` over a batch, for both variants.
fn worst(model: &Model, ws: &mut RneaLanes, data: &mut Data, n: usize, seed: u64) -> (f64, f64) {
    let nq = model.nq;
    let mut rng = StdRng::seed_from_u64(seed);
    let (q, qd, qdd) = (states(&mut rng, n, nq, 3.0), states(&mut rng, n, nq, 2.0), states(&mut rng, n, nq, 5.0));
    let (mut t_disp, mut t_gen) = (vec![f64::NAN; n * nq], vec![f64::NAN; n * nq]);
    ws.inverse_dynamics(model, &q, &qd, &qdd, &mut t_disp);
    ws.inverse_dynamics_generic(model, &q, &qd, &qdd, &mut t_gen);
    let (mut e_disp, mut e_gen) = (0.0f64, 0.0f64);
    for s in 0..n {
        let r = s * nq..(s + 1) * nq;
        let tau = algo::inverse_dynamics(model, data, &q[r.clone()], &qd[r.clone()], &qdd[r.clone()], &[]);
        for k in 0..nq {
            let scale = tau[k].abs().max(1.0);
            e_disp = e_disp.max((t_disp[s * nq + k] - tau[k]).abs() / scale);
            e_gen = e_gen.max((t_gen[s * nq + k] - tau[k]).abs() / scale);
        }
    }
    (e_disp, e_gen)
}

#[test]
fn lanes_equal_scalar_rnea() {
    for model in models() {
        let mut ws = RneaLanes::new(&model);
        let mut data = Data::new(&model);
        for (n, seed) in [(1, 11), (3, 12), (4, 13), (5, 14), (17, 15)] {
            let (e_disp, e_gen) = worst(&model, &mut ws, &mut data, n, seed);
            assert!(e_disp <= 1e-12 && e_gen <= 1e-12, "{} n={n}: {e_disp:e} {e_gen:e}", model.name);
        }
    }
}

/// The kernel repeats the scalar code's operations in its order without fused multiply-adds, so the
/// agreement is in fact exact (the Python layer's batched == per-call check relies on it).
#[test]
fn lanes_are_bit_for_bit() {
    for model in models() {
        let mut ws = RneaLanes::new(&model);
        let mut data = Data::new(&model);
        let (e_disp, e_gen) = worst(&model, &mut ws, &mut data, 17, 21);
        assert!(e_disp == 0.0 && e_gen == 0.0, "{}: {e_disp:e} {e_gen:e}", model.name);
    }
}

#[test]
fn empty_batch_and_reused_workspace() {
    let model = armkit::models::load("panda").unwrap();
    let mut ws = RneaLanes::new(&model);
    let mut none: Vec<f64> = Vec::new();
    ws.inverse_dynamics(&model, &[], &[], &[], &mut none);
    let mut data = Data::new(&model);
    for seed in 0..3 {
        let (e, _) = worst(&model, &mut ws, &mut data, 6, 100 + seed);
        assert!(e == 0.0);
    }
}

#[test]
fn mimic_model_falls_back_to_scalar() {
    let urdf = URDF
        .replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 1"/><mimic joint="j2" multiplier="0.7" offset="0.1"/>"#);
    let model = model_from_urdf(&urdf, None, None).unwrap();
    assert!(model.has_mimic());
    let mut ws = RneaLanes::new(&model);
    let mut data = Data::new(&model);
    let (e_disp, e_gen) = worst(&model, &mut ws, &mut data, 5, 7);
    assert!(e_disp == 0.0 && e_gen == 0.0);
}

#[test]
fn no_allocation_per_call() {
    let mut mimic = URDF
        .replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 1"/><mimic joint="j2" multiplier="0.7" offset="0.1"/>"#);
    mimic = mimic.replace("mixed", "mixed_mimic");
    let mut ms = models();
    ms.push(model_from_urdf(&mimic, None, None).unwrap());
    for model in ms {
        let mut ws = RneaLanes::new(&model);
        let mut rng = StdRng::seed_from_u64(3);
        let n = 9;
        let (q, qd, qdd) = (
            states(&mut rng, n, model.nq, 2.0),
            states(&mut rng, n, model.nq, 2.0),
            states(&mut rng, n, model.nq, 2.0),
        );
        let mut tau = vec![0.0; n * model.nq];
        let before = ALLOCATIONS.with(|c| c.get());
        ws.inverse_dynamics(&model, &q, &qd, &qdd, &mut tau);
        ws.inverse_dynamics_generic(&model, &q, &qd, &qdd, &mut tau);
        assert_eq!(ALLOCATIONS.with(|c| c.get()), before, "{}", model.name);
    }
}
