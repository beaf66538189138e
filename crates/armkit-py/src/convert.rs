//! The one place where numpy arrays and Python values become core inputs, and core results become numpy
//! arrays.
//!
//! Inputs: any array-like convertible to float64 is accepted. A C-contiguous float64 ndarray is read in
//! place (no copy, no dynamic borrow tracking: these reads are on the hot path); anything else goes
//! through `numpy.asarray(x, dtype=float64, order="C")` once. Every input is checked for shape (an item
//! shape, optionally preceded by one batch axis) and for NaN/infinity, with a message naming the
//! argument, the expected shape and the shape given.
//!
//! Outputs: one freshly allocated C-ordered float64 array per result, written in place.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyDict;

use armkit::math::{Mat6X, Real};
use armkit::spatial::{Motion, Se3};

use crate::errors::shape_err;

/// A float64 input with an item shape and an optional leading batch axis, read in place.
///
/// The slice stays valid while `array` is alive (it is owned here). Reading it without numpy's borrow
/// tracker means a concurrent mutation of the same array from another Python thread during a batched
/// call (which releases the GIL) reads torn values, exactly as with numpy's own ufuncs.
pub struct Batch<'py> {
    array: Bound<'py, PyArrayDyn<f64>>,
    ptr: *const f64,
    len: usize,
    /// Number of items: the batch axis' length, 1 when unbatched.
    pub n: usize,
    /// True when the input had a leading batch axis.
    pub batched: bool,
    /// Number of scalars per item (the product of the item shape).
    pub item_len: usize,
}

impl<'py> Batch<'py> {
    /// All the scalars, items one after the other.
    #[inline]
    pub fn as_slice(&self) -> &[f64] {
        // SAFETY: ptr/len describe the C-contiguous buffer of `self.array`, which `self` keeps alive.
        unsafe { std::slice::from_raw_parts(self.ptr, self.len) }
    }

    /// Item `i` (`i < n`).
    #[inline]
    pub fn item(&self, i: usize) -> &[f64] {
        &self.as_slice()[i * self.item_len..(i + 1) * self.item_len]
    }

    /// The batch length as a leading output axis: `Some(n)` when batched.
    #[inline]
    pub fn lead(&self) -> Option<usize> {
        self.batched.then_some(self.n)
    }

    /// The underlying float64 array.
    pub fn array(&self) -> &Bound<'py, PyArrayDyn<f64>> {
        &self.array
    }
}

/// `numpy.asarray` (cached).
fn asarray(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static F: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    Ok(F.get_or_try_init(py, || -> PyResult<Py<PyAny>> { Ok(py.import("numpy")?.getattr("asarray")?.unbind()) })?
        .bind(py))
}

/// `obj` as a C-contiguous float64 array: itself when it already is one, else a converted copy.
pub fn f64_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        if a.is_c_contiguous() {
            return Ok(a.clone());
        }
    }
    let py = obj.py();
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    kwargs.set_item("order", "C")?;
    let converted = asarray(py)?
        .call((obj,), Some(&kwargs))
        .map_err(|e| shape_err(format!("{what}: cannot be read as a float64 array ({e})")))?;
    converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| shape_err(format!("{what}: cannot be read as a float64 array")))
}

/// A shape as Python writes it: `(7,)`, `(n, 4, 4)`.
pub fn shape_str(dims: &[String]) -> String {
    if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    }
}

fn item_shape_str(lead: Option<&str>, item: &[usize]) -> String {
    let mut d: Vec<String> = lead.map(|s| vec![s.to_string()]).unwrap_or_default();
    d.extend(item.iter().map(|x| x.to_string()));
    shape_str(&d)
}

/// Reads `obj` as items of shape `item_shape`, with or without one leading batch axis, all finite.
///
/// Errors (`armkit.ShapeError`): not convertible to float64, a wrong shape (the message gives the
/// expected `(..)` or `(n, ..)` and the shape given), or a NaN/infinite entry (the message gives its index).
pub fn batch<'py>(obj: &Bound<'py, PyAny>, what: &str, item_shape: &[usize]) -> PyResult<Batch<'py>> {
    let array = f64_array(obj, what)?;
    let shape = array.shape();
    let k = item_shape.len();
    let batched = if shape.len() == k && shape == item_shape {
        false
    } else if shape.len() == k + 1 && &shape[1..] == item_shape {
        true
    } else {
        let got = shape_str(&shape.iter().map(|x| x.to_string()).collect::<Vec<_>>());
        return Err(shape_err(format!(
            "{what}: expected shape {} or {}, got {got}",
            item_shape_str(None, item_shape),
            item_shape_str(Some("n"), item_shape)
        )));
    };
    let n = if batched { shape[0] } else { 1 };
    let item_len: usize = item_shape.iter().product();
    // SAFETY: the array is C-contiguous float64 (checked, or produced by asarray); the slice is
    // only used while `array` is alive.
    let slice = unsafe { array.as_slice() }.map_err(|_| shape_err(format!("{what}: array is not contiguous")))?;
    if let Some(bad) = slice.iter().position(|v| !v.is_finite()) {
        let idx = unravel(bad, shape);
        return Err(shape_err(format!("{what} contains a non-finite value ({}) at index {idx}", slice[bad])));
    }
    let (ptr, len) = (slice.as_ptr(), slice.len());
    Ok(Batch { array, ptr, len, n, batched, item_len })
}

/// A flat index as a numpy multi-index `(i, j, ..)`.
fn unravel(mut flat: usize, shape: &[usize]) -> String {
    let mut idx = vec![0usize; shape.len()];
    for d in (0..shape.len()).rev() {
        let s = shape[d].max(1);
        idx[d] = flat % s;
        flat /= s;
    }
    shape_str(&idx.iter().map(|x| x.to_string()).collect::<Vec<_>>())
}

/// The common batch length of several inputs: unbatched inputs broadcast against batched ones, and every
/// batched input must have the same length. Returns `(n, batched)`.
pub fn common_batch(inputs: &[(&Batch<'_>, &str)]) -> PyResult<(usize, bool)> {
    let mut found: Option<(usize, &str)> = None;
    for (b, what) in inputs {
        if b.batched {
            match found {
                None => found = Some((b.n, what)),
                Some((n, first)) if n != b.n => {
                    return Err(shape_err(format!("batch lengths differ: {first} has {n} items, {what} has {}", b.n)))
                }
                _ => {}
            }
        }
    }
    Ok(found.map(|(n, _)| (n, true)).unwrap_or((1, false)))
}

/// A zeroed C-ordered float64 array of shape `(lead?, item_shape..)`.
pub fn output<'py>(py: Python<'py>, lead: Option<usize>, item_shape: &[usize]) -> Bound<'py, PyArrayDyn<f64>> {
    let (dims, k) = output_dims(lead, item_shape);
    PyArrayDyn::<f64>::zeros(py, &dims[..k], false)
}

/// An uninitialised C-ordered float64 array of shape `(lead?, item_shape..)`: the caller must write every
/// scalar before the array reaches Python (the kinematics closures do; on an error the array is dropped).
pub fn output_uninit<'py>(py: Python<'py>, lead: Option<usize>, item_shape: &[usize]) -> Bound<'py, PyArrayDyn<f64>> {
    let (dims, k) = output_dims(lead, item_shape);
    // SAFETY: float64 has no invalid bit patterns; every element is written before Python sees it.
    unsafe { PyArrayDyn::<f64>::new(py, &dims[..k], false) }
}

/// The dimensions `(lead?, item..)` on the stack (ndarray keeps up to 4 inline: no allocation).
fn output_dims(lead: Option<usize>, item_shape: &[usize]) -> ([usize; 8], usize) {
    let mut dims = [0usize; 8];
    let mut k = 0;
    for d in lead.iter().chain(item_shape) {
        dims[k] = *d;
        k += 1;
    }
    (dims, k)
}

/// The mutable buffer of an array made by [`output`].
///
/// # Safety
/// `array` must be C-contiguous and not aliased by any other live slice or Python view while the
/// returned slice is used (true for a fresh [`output`] array not yet returned to Python).
#[inline]
#[allow(clippy::mut_from_ref)] // the array owns its buffer; exclusivity is the caller's contract
pub unsafe fn output_slice<'a>(array: &'a Bound<'_, PyArrayDyn<f64>>) -> &'a mut [f64] {
    array.as_slice_mut().expect("a fresh output array is contiguous")
}

/// A joint-space vector `(nq,)` as a new numpy array.
pub fn vector_to_py<'py>(py: Python<'py>, x: &[Real]) -> Bound<'py, PyArrayDyn<f64>> {
    let out = output(py, None, &[x.len()]);
    // SAFETY: fresh array.
    unsafe { output_slice(&out) }.copy_from_slice(x);
    out
}

/// Writes a transform as a row-major 4x4 homogeneous matrix into `out[0..16]`.
#[inline]
pub fn write_se3(x: &Se3, out: &mut [f64]) {
    x.write_row_major(out);
}

/// Writes a `6 x nq` matrix row-major into `out[0..6 nq]` (numpy's `(6, nq)` C order).
#[inline]
pub fn write_mat6x(m: &Mat6X, out: &mut [f64]) {
    let nq = m.ncols();
    for k in 0..nq {
        let c = m.column(k);
        for r in 0..6 {
            out[r * nq + k] = c[r];
        }
    }
}

/// Writes a twist (or any 6-vector `[lin; ang]`) into `out[0..6]`.
#[inline]
pub fn write_motion(m: &Motion, out: &mut [f64]) {
    out[0] = m.lin.x;
    out[1] = m.lin.y;
    out[2] = m.lin.z;
    out[3] = m.ang.x;
    out[4] = m.ang.y;
    out[5] = m.ang.z;
}

/// Reads a row-major 4x4 homogeneous matrix and checks that it is a rigid transform (tolerance 1e-6).
pub fn read_se3(x: &[f64]) -> armkit::Result<Se3> {
    let m = armkit::math::Mat4::from_row_slice(&x[..16]);
    Se3::from_homogeneous(&m, 1e-6)
}
