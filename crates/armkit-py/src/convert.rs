//! The one place where numpy arrays and Python values become core inputs, and core results become numpy
//! arrays.
//!
//! Inputs: any array-like convertible to float64 is accepted. A C-contiguous float64 ndarray is read in
//! place (no copy, no dynamic borrow tracking: these reads are on the hot path); anything else goes
//! through `numpy.asarray(x, dtype=float64, order="C")` once. Every input is checked for shape (an item
//! shape, optionally preceded by one batch axis) and for NaN/infinity, with a message naming the
//! argument, the expected shape and the shape given (`armkit.ShapeError`), and for NaN/infinity
//! (`armkit.NonFiniteError`); complex input is refused (`TypeError`), never truncated. [`single`] reads one
//! item and refuses a batch.
//!
//! Outputs: one freshly allocated C-ordered float64 array per result ([`array`]: the one allocation-size
//! check, `MemoryError` when it does not fit), written in place; [`write_matrix`] writes any matrix in
//! numpy's row-major order.

use nalgebra::{Dim, Matrix, RawStorage};
use std::sync::atomic::{AtomicPtr, Ordering};

use numpy::npyffi::{
    npy_intp, NpyTypes, PyArrayObject, NPY_ARRAY_ALIGNED, NPY_ARRAY_C_CONTIGUOUS, NPY_TYPES, PY_ARRAY_API,
};
use numpy::{PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyMemoryError, PyTypeError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyComplex, PyDict};

use armkit::math::Real;
use armkit::spatial::{Motion, Se3};

use crate::errors::{non_finite_err, shape_err};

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

/// `obj` itself when it is an exact `numpy.ndarray` of native-order float64, aligned and C-contiguous: the
/// per-call fast path, read from the array's struct (one pointer comparison for the type, no dtype
/// object call).
#[inline]
fn exact_f64<'a, 'py>(obj: &'a Bound<'py, PyAny>) -> Option<&'a Bound<'py, PyArrayDyn<f64>>> {
    static ARRAY_TYPE: AtomicPtr<pyo3::ffi::PyTypeObject> = AtomicPtr::new(std::ptr::null_mut());
    let mut ty = ARRAY_TYPE.load(Ordering::Relaxed);
    if ty.is_null() {
        // SAFETY: numpy's C API table (loaded once by rust-numpy); the type object lives as long as numpy.
        ty = unsafe { PY_ARRAY_API.get_type_object(obj.py(), NpyTypes::PyArray_Type) };
        ARRAY_TYPE.store(ty, Ordering::Relaxed);
    }
    // SAFETY: `obj` is a live object; when its type is exactly ndarray its struct is a PyArrayObject
    // whose descriptor is a live PyArray_Descr.
    unsafe {
        if pyo3::ffi::Py_TYPE(obj.as_ptr()) != ty {
            return None;
        }
        let a = obj.as_ptr() as *const PyArrayObject;
        let descr = &*(*a).descr;
        let swapped = if cfg!(target_endian = "little") { b'>' } else { b'<' };
        let native = descr.byteorder != swapped as std::ffi::c_char;
        let flags = NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED;
        (descr.type_num == NPY_TYPES::NPY_DOUBLE as std::ffi::c_int && native && (*a).flags & flags == flags)
            .then(|| obj.cast_unchecked::<PyArrayDyn<f64>>())
    }
}

/// True when every entry is finite, in one pass without a branch per entry (`0 v` is 0 for a finite
/// `v` and NaN for an infinite or NaN one, and a NaN survives the sums).
#[inline]
pub fn all_finite(x: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            acc[k] += 0.0 * c[k];
        }
    }
    let tail: f64 = chunks.remainder().iter().map(|v| 0.0 * v).sum();
    acc[0] + acc[1] + acc[2] + acc[3] + tail == 0.0
}

/// The index of the first non-finite entry (`None` when all are finite: the common case is one pass).
#[inline]
pub fn first_non_finite(x: &[f64]) -> Option<usize> {
    if all_finite(x) {
        None
    } else {
        x.iter().position(|v| !v.is_finite())
    }
}

/// `obj` as a C-contiguous float64 array: itself when it already is one, else a converted copy.
pub fn f64_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Some(a) = exact_f64(obj) {
        return Ok(a.clone());
    }
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        if a.is_c_contiguous() {
            return Ok(a.clone());
        }
    }
    // complex input is refused (numpy would drop the imaginary part of an array with only a warning)
    let is_complex = |x: &Bound<'py, PyAny>| match x.cast::<PyUntypedArray>() {
        Ok(a) => a.dtype().kind() == b'c',
        Err(_) => x.is_instance_of::<PyComplex>(),
    };
    let complex_err =
        || PyTypeError::new_err(format!("{what}: complex values are not accepted (expected real numbers)"));
    if is_complex(obj) {
        return Err(complex_err());
    }
    let py = obj.py();
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    kwargs.set_item("order", "C")?;
    let converted = asarray(py)?.call((obj,), Some(&kwargs)).map_err(|e| {
        // (a sequence holding complex numbers: say so rather than "cannot be read")
        match asarray(py).and_then(|f| f.call1((obj,))) {
            Ok(a) if is_complex(&a) => complex_err(),
            _ => shape_err(format!("{what}: cannot be read as a float64 array ({e})")),
        }
    })?;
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
/// Errors: `armkit.ShapeError` when not convertible to float64 or of a wrong shape (the message gives the
/// expected `(..)` or `(n, ..)` and the shape given), `armkit.NonFiniteError` for a NaN/infinite entry
/// (the message gives its index), `TypeError` for complex input.
pub fn batch<'py>(obj: &Bound<'py, PyAny>, what: &str, item_shape: &[usize]) -> PyResult<Batch<'py>> {
    let array = f64_array(obj, what)?;
    let shape = array.shape();
    let k = item_shape.len();
    let same = |a: &[usize]| a.len() == k && a.iter().zip(item_shape).all(|(x, y)| x == y);
    let batched = if same(shape) {
        false
    } else if !shape.is_empty() && same(&shape[1..]) {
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
    let len = n * item_len;
    // SAFETY: `f64_array` returns a C-contiguous float64 array (checked, or made by asarray) of `len`
    // scalars; the slice is only used while `array` is alive.
    let slice = unsafe { std::slice::from_raw_parts(array.data() as *const f64, len) };
    if let Some(bad) = first_non_finite(slice) {
        let idx = unravel(bad, shape);
        return Err(non_finite_err(format!("{what} contains a non-finite value ({}) at index {idx}", slice[bad])));
    }
    let ptr = slice.as_ptr();
    Ok(Batch { array, ptr, len, n, batched, item_len })
}

/// Reads `obj` as exactly one item of shape `item_shape` (finite): "read one item, reject a batch".
pub fn single<'py>(obj: &Bound<'py, PyAny>, what: &str, item_shape: &[usize]) -> PyResult<Batch<'py>> {
    let b = batch(obj, what, item_shape)?;
    if b.batched {
        return Err(shape_err(format!(
            "{what}: expected shape {}, got a batch {}",
            item_shape_str(None, item_shape),
            item_shape_str(Some(&b.n.to_string()), item_shape)
        )));
    }
    Ok(b)
}

/// [`single`] copied into a `Vec` (for values kept beyond the call).
pub fn single_vec(obj: &Bound<'_, PyAny>, what: &str, item_shape: &[usize]) -> PyResult<Vec<Real>> {
    Ok(single(obj, what, item_shape)?.as_slice().to_vec())
}

/// Reads one (4, 4) rigid transform `what` (finite, a rotation within 1e-6).
pub fn pose(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Se3> {
    read_se3(single(obj, what, &[4, 4])?.as_slice()).map_err(crate::errors::to_py)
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

/// A new C-ordered float64 array of shape `(lead?, item_shape..)`, zeroed when `zeroed`, else
/// uninitialised (the caller writes every scalar before Python sees it; on an error it is dropped).
///
/// The one allocation-size check of the binding: a shape whose byte count overflows, or an allocation
/// numpy cannot make, is a `MemoryError` (never an abort or a panic).
pub fn array<'py>(
    py: Python<'py>,
    lead: Option<usize>,
    item_shape: &[usize],
    zeroed: bool,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mut dims = [0 as npy_intp; 8];
    let mut k = 0;
    let mut bytes = Some(std::mem::size_of::<f64>());
    for &d in lead.iter().chain(item_shape) {
        bytes = bytes.and_then(|b| b.checked_mul(d));
        dims[k] = npy_intp::try_from(d).unwrap_or(npy_intp::MAX);
        k += 1;
    }
    if bytes.is_none_or(|b| b > isize::MAX as usize) {
        let shape: Vec<String> = dims[..k].iter().map(|d| d.to_string()).collect();
        return Err(PyMemoryError::new_err(format!("an output of shape {} does not fit in memory", shape_str(&shape))));
    }
    // SAFETY: numpy's C API (initialised by the import of rust-numpy); `PyArray_Zeros`/`PyArray_Empty`
    // steal the descriptor reference and return a new reference or NULL with MemoryError set.
    unsafe {
        let descr = PY_ARRAY_API.PyArray_DescrFromType(py, NPY_TYPES::NPY_DOUBLE as std::ffi::c_int);
        let ptr = if zeroed {
            PY_ARRAY_API.PyArray_Zeros(py, k as std::ffi::c_int, dims.as_mut_ptr(), descr, 0)
        } else {
            PY_ARRAY_API.PyArray_Empty(py, k as std::ffi::c_int, dims.as_mut_ptr(), descr, 0)
        };
        Ok(Bound::from_owned_ptr_or_err(py, ptr)?.cast_into_unchecked())
    }
}

/// A zeroed C-ordered float64 array of shape `(lead?, item_shape..)` for an output whose size is bounded
/// by an input already in memory (batch outputs use the fallible [`array`]).
pub fn output<'py>(py: Python<'py>, lead: Option<usize>, item_shape: &[usize]) -> Bound<'py, PyArrayDyn<f64>> {
    let (dims, k) = output_dims(lead, item_shape);
    PyArrayDyn::<f64>::zeros(py, &dims[..k], false)
}

/// An uninitialised [`output`]: the caller writes every scalar before the array reaches Python.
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

/// Checks a computed output: a non-finite value from finite inputs (an overflow, e.g. dynamics at
/// `|q| >= 1e300`) is an `armkit.NonFiniteError` naming the item, never returned silently.
pub fn check_finite_output(what: &str, out: &[f64], item_len: usize, batched: bool) -> PyResult<()> {
    match first_non_finite(out) {
        None => Ok(()),
        Some(i) => {
            let at = if batched { format!(" at batch item {}", i / item_len.max(1)) } else { String::new() };
            Err(non_finite_err(format!(
                "{what} is not finite{at} ({}) although every input is: an input too large for float64 \
                 arithmetic, or a singular mass matrix (massless links without armature)",
                out[i]
            )))
        }
    }
}

/// The mutable buffer of an array made by [`array`] or [`output`].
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

/// The one matrix writer: an `r x c` nalgebra matrix (column-major) into `out[0..r c]` in numpy's
/// row-major C order, `out[i c + j] = m[(i, j)]`.
#[inline]
pub fn write_matrix<R: Dim, C: Dim, S: RawStorage<Real, R, C>>(m: &Matrix<Real, R, C, S>, out: &mut [f64]) {
    let cols = m.ncols();
    for (j, col) in m.column_iter().enumerate() {
        for (i, v) in col.iter().enumerate() {
            out[i * cols + j] = *v;
        }
    }
}

/// A matrix as a new `(r, c)` numpy array (see [`write_matrix`]).
pub fn matrix_to_py<'py, R: Dim, C: Dim, S: RawStorage<Real, R, C>>(
    py: Python<'py>,
    m: &Matrix<Real, R, C, S>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let out = array(py, None, &[m.nrows(), m.ncols()], false)?;
    // SAFETY: fresh array.
    write_matrix(m, unsafe { output_slice(&out) });
    Ok(out)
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

/// A count from Python (a number of knots, iterations, ...): a negative integer is an `ArmkitError` naming
/// `what` (pyo3's own `usize` conversion would raise `OverflowError`).
pub fn count(value: i64, what: &str) -> PyResult<usize> {
    usize::try_from(value).map_err(|_| crate::errors::value_err(format!("{what} must be >= 0, got {value}")))
}
