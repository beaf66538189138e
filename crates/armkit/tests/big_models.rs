//! Huge and hostile models: memory stays linear in the model size, and big chains still compute.
//!
//! Regression for "a 20,000-link chain URDF takes gigabytes": `Data::new` allocated several dense
//! `nq x nq` matrices up front (4,000 links: 640 MB). A byte-counting global allocator measures the peak
//! heap of parsing, building, `Data::new`, FK and RNEA (deterministic, unlike the process RSS); the time
//! bound is only a generous guard against a quadratic step (the target is 2 s in release, the bound 20 s
//! in the test profile). Oracles: the closed-form FK and static gravity torques of a planar chain.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use armkit::algo;
use armkit::io::urdf::model_from_urdf;
use armkit::{Data, Model};

struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

fn grow(n: usize) {
    let now = CURRENT.fetch_add(n, Ordering::SeqCst) + n;
    PEAK.fetch_max(now, Ordering::SeqCst);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        grow(layout.size());
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        CURRENT.fetch_sub(layout.size(), Ordering::SeqCst);
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        CURRENT.fetch_sub(layout.size(), Ordering::SeqCst);
        grow(new_size);
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The tests of this file measure the process-wide heap: one at a time.
static SERIAL: Mutex<()> = Mutex::new(());

/// Runs `f` and returns its result and the peak heap growth (bytes) above the heap at the start.
fn peak_during<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let base = CURRENT.load(Ordering::SeqCst);
    PEAK.store(base, Ordering::SeqCst);
    let r = f();
    (r, PEAK.load(Ordering::SeqCst).saturating_sub(base))
}

const LINK: f64 = 0.01; // m, along x in each joint frame
const MASS: f64 = 0.1; // kg, at the link's midpoint

/// A planar chain of `n` revolute z joints, link `i` of length `LINK` along x with a point-like mass at
/// its midpoint, as a URDF document (about 100 bytes per link; 20,000 links: 2 MB).
fn chain_urdf(n: usize) -> String {
    let mut s = String::with_capacity(200 * n + 200);
    s.push_str("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"{h} 0 0\"/><mass value=\"{MASS}\"/>\
             <inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{p}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{o} 0 0\"/><axis xyz=\"0 0 1\"/></joint>\n",
            h = LINK / 2.0,
            p = i - 1,
            o = if i == 1 { 0.0 } else { LINK },
        ));
    }
    s.push_str("</robot>\n");
    s
}

/// Parse, build, `Data::new`, one FK and one RNEA: the peak heap growth (bytes) and the time (s).
fn load_and_evaluate(xml: &str) -> (Model, usize, f64) {
    let t0 = Instant::now();
    let ((model, _), peak) = peak_during(|| {
        let model = model_from_urdf(xml, None, None).expect("a valid chain");
        let mut data = Data::new(&model);
        let q: Vec<f64> = (0..model.nq).map(|k| 1e-3 * (k % 7) as f64).collect();
        algo::forward_kinematics_frames(&model, &mut data, &q);
        let z = vec![0.0; model.nq];
        algo::inverse_dynamics(&model, &mut data, &q, &z, &z, &[]);
        (model, data)
    });
    (model, peak, t0.elapsed().as_secs_f64())
}

#[test]
fn chain_of_20000_links_loads_in_linear_memory() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let small = chain_urdf(5_000);
    let big = chain_urdf(20_000);
    assert!(big.len() > 2_000_000, "the regression file is 2 MB ({} bytes)", big.len());
    let (m_small, peak_small, _) = load_and_evaluate(&small);
    let (m_big, peak_big, seconds) = load_and_evaluate(&big);
    assert_eq!((m_small.nq, m_big.nq), (5_000, 20_000));
    eprintln!(
        "20,000 links: {:.1} MB peak heap, {seconds:.2} s; 5,000 links: {:.1} MB",
        peak_big as f64 / 1e6,
        peak_small as f64 / 1e6
    );
    // one dense 20,000 x 20,000 matrix alone is 3.2 GB; the linear budget is far below
    assert!(peak_big < 300_000_000, "peak heap {} MB for 20,000 links", peak_big / 1_000_000);
    // linear growth: 4x the links, about 4x the memory (quadratic would be 16x)
    let ratio = peak_big as f64 / peak_small as f64;
    assert!(ratio < 6.0, "memory grows {ratio:.1}x for 4x the links");
    // a generous guard against a quadratic step (about 0.3 s here)
    assert!(seconds < 20.0, "parse + build + FK + RNEA of 20,000 links took {seconds:.1} s");
}

/// The planar chain's joint positions `p_i` (x, y) and link midpoints `c_i`, in closed form.
fn planar_points(q: &[f64]) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let (mut p, mut c) = (Vec::with_capacity(q.len()), Vec::with_capacity(q.len()));
    let (mut x, mut y, mut th) = (0.0f64, 0.0f64, 0.0f64);
    for (i, qi) in q.iter().enumerate() {
        if i > 0 {
            x += LINK * th.cos();
            y += LINK * th.sin();
        }
        th += qi;
        p.push([x, y]);
        c.push([x + 0.5 * LINK * th.cos(), y + 0.5 * LINK * th.sin()]);
    }
    (p, c)
}

#[test]
fn chain_of_1000_links_computes_fk_and_rnea() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let n = 1_000;
    let mut model = model_from_urdf(&chain_urdf(n), None, None).unwrap();
    // gravity in the plane of motion, along -y: static torques are a closed form
    let g = 9.81;
    model.gravity = armkit::math::Vec3::new(0.0, -g, 0.0);
    let mut data = Data::new(&model);
    let q: Vec<f64> = (0..n).map(|k| 0.01 * ((k * 37 % 11) as f64 - 5.0)).collect();
    let (p, c) = planar_points(&q);

    // FK of the last link frame: its origin is the last joint's position p_n
    algo::forward_kinematics_frames(&model, &mut data, &q);
    let tip = data.world_from_frame[model.frame_index(&format!("l{n}")).unwrap()];
    let pn = p[n - 1];
    assert!((tip.trans.x - pn[0]).abs() < 1e-9 && (tip.trans.y - pn[1]).abs() < 1e-9, "{:?} vs {pn:?}", tip.trans);

    // RNEA at rest: tau_i = m g sum_{k >= i} (c_k - p_i)_x (holding every link against gravity -y)
    let z = vec![0.0; n];
    let tau = algo::inverse_dynamics(&model, &mut data, &q, &z, &z, &[]).clone();
    let mut suffix_cx = 0.0;
    let mut expected = vec![0.0; n];
    for i in (0..n).rev() {
        suffix_cx += c[i][0];
        expected[i] = MASS * g * (suffix_cx - (n - i) as f64 * p[i][0]);
    }
    let scale = expected[0].abs().max(1.0);
    for i in 0..n {
        assert!((tau[i] - expected[i]).abs() < 1e-9 * scale, "tau[{i}] = {} vs {}", tau[i], expected[i]);
    }
}

#[test]
fn dense_buffers_are_sized_on_first_use_then_reused() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let model = model_from_urdf(&chain_urdf(300), None, None).unwrap();
    let nq = model.nq;
    assert!(nq > armkit::data::EAGER_DENSE_MAX_NQ);
    let mut data = Data::new(&model);
    assert_eq!(data.mass_matrix.len(), 0, "no dense matrix up front for nq = {nq}");
    let q: Vec<f64> = (0..nq).map(|k| 0.02 * (k % 5) as f64).collect();
    let qd: Vec<f64> = (0..nq).map(|k| 0.1 - 0.03 * (k % 3) as f64).collect();
    let frame = model.end_effector;
    let run = |data: &mut Data| {
        algo::mass_matrix(&model, data, &q);
        algo::inverse_mass_matrix(&model, data, &q);
        algo::coriolis_matrix(&model, data, &q, &qd);
        algo::task_space_inertia(&model, data, &q, frame, algo::Reference::World, algo::TaskSelection::POSITION, 1e-6);
    };
    run(&mut data);
    assert_eq!((data.mass_matrix.nrows(), data.mass_matrix.ncols()), (nq, nq));
    // the lazily sized buffers give the same results as eagerly sized ones would: H H^-1 = I
    let h = data.mass_matrix.clone();
    let err = (&h * &data.mass_matrix_inv - armkit::math::DMat::identity(nq, nq)).amax();
    assert!(err < 1e-6, "H H^-1 - I = {err:e}");
    // H columns are RNEA differences: H e_k = rnea(q, 0, e_k) - rnea(q, 0, 0)
    let z = vec![0.0; nq];
    let g = algo::inverse_dynamics(&model, &mut data, &q, &z, &z, &[]).clone();
    for k in [0, nq / 2, nq - 1] {
        let mut e = z.clone();
        e[k] = 1.0;
        let col = algo::inverse_dynamics(&model, &mut data, &q, &z, &e, &[]).clone() - &g;
        assert!((col - h.column(k)).amax() < 1e-9, "column {k}");
    }
    // second round: no allocation
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    run(&mut data);
    assert_eq!(ALLOCATIONS.load(Ordering::SeqCst) - before, 0, "the dense buffers are reused");
}

#[test]
fn small_models_keep_their_dense_buffers_up_front() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let model = armkit::models::load("panda").unwrap();
    let data = Data::new(&model);
    assert_eq!(data.mass_matrix.shape(), (model.nq, model.nq));
    assert_eq!(data.scratch_qq.shape(), (model.nq, model.nq));
}

#[test]
fn documents_and_models_above_the_limits_are_refused() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // a document over MAX_URDF_BYTES is refused before any parsing (no XML tree is built)
    let mut huge = String::from("<robot name=\"r\"><link name=\"a\"/>");
    huge.push_str(&" ".repeat(armkit::io::urdf::MAX_URDF_BYTES));
    huge.push_str("</robot>");
    let t0 = Instant::now();
    let (r, peak) = peak_during(|| model_from_urdf(&huge, None, None));
    match r {
        Err(armkit::Error::Urdf { element, message }) => {
            assert_eq!(element, "the document");
            assert!(message.contains("limit of 16 MiB"), "{message}");
        }
        other => panic!("expected a URDF error, got {other:?}"),
    }
    assert!(peak < 1_000_000, "refusing took {peak} bytes");
    assert!(t0.elapsed().as_secs_f64() < 5.0);
    // a model with more than MAX_LINKS links is a model error
    let n = armkit::model::builder::MAX_LINKS + 1;
    let mut b = armkit::model::ModelBuilder::new("wide");
    for i in 0..n {
        b.add_link(armkit::model::LinkSpec { name: format!("l{i}"), inertial: None, meshes: vec![] });
    }
    match b.build() {
        Err(armkit::Error::Model { message, .. }) => {
            assert!(message.contains(&format!("{n} links")) && message.contains("100000"), "{message}")
        }
        other => panic!("expected a model error, got {other:?}"),
    }
    // the XML tree costs a bounded multiple of the text: what the byte limit bounds
    let xml = chain_urdf(20_000);
    let (parsed, parse_peak) = peak_during(|| armkit::io::urdf::parse_urdf(&xml).map(|b| b.links.len()));
    assert_eq!(parsed.unwrap(), 20_001);
    let per_byte = parse_peak as f64 / xml.len() as f64;
    eprintln!(
        "parse of {:.1} MB: {:.0} MB peak ({per_byte:.1} bytes per byte)",
        xml.len() as f64 / 1e6,
        parse_peak as f64 / 1e6
    );
    assert!(per_byte < 40.0, "{per_byte:.1} bytes of heap per byte of URDF");
}
