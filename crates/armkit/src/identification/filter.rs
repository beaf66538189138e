//! Zero-phase low-pass filtering and differentiation of uniformly sampled signals, and the bandwidth of
//! a motion (to choose the cut-off).

use crate::math::Real;

/// A second-order Butterworth low-pass section (bilinear transform with pre-warping):
/// `y_n = b0 x_n + b1 x_(n-1) + b2 x_(n-2) - a1 y_(n-1) - a2 y_(n-2)`.
#[derive(Clone, Copy, Debug)]
struct Biquad {
    b: [Real; 3],
    a: [Real; 2],
}

impl Biquad {
    /// Cut-off `fc` (Hz) at sampling rate `fs` (Hz): `K = tan(pi fc / fs)`,
    /// `b = [K^2, 2 K^2, K^2] / n`, `a = [2 (K^2 - 1), 1 - sqrt2 K + K^2] / n`, `n = 1 + sqrt2 K + K^2`.
    fn butterworth(fc: Real, fs: Real) -> Self {
        let k = (std::f64::consts::PI * fc / fs).tan();
        let (k2, s2) = (k * k, std::f64::consts::SQRT_2 * k);
        let n = 1.0 + s2 + k2;
        Biquad { b: [k2 / n, 2.0 * k2 / n, k2 / n], a: [2.0 * (k2 - 1.0) / n, (1.0 - s2 + k2) / n] }
    }

    /// Filters `x` in place (transposed direct form II), starting from the steady state of a constant
    /// input `x[0]` (unit gain at DC).
    fn run(&self, x: &mut [Real]) {
        let Some(&x0) = x.first() else { return };
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let (mut z1, mut z2) = ((1.0 - b0) * x0, (b2 - a2) * x0);
        for v in x.iter_mut() {
            let y = b0 * *v + z1;
            z1 = b1 * *v - a1 * y + z2;
            z2 = b2 * *v - a2 * y;
            *v = y;
        }
    }
}

/// Zero-phase low-pass filter of `x` (sampled at `fs` Hz) with cut-off `fc` Hz: a second-order
/// Butterworth run forward then backward (fourth order, gain `1 / (1 + (f / fc)^4)`, no phase), with the
/// ends extended by odd reflection over `3 fs / fc` samples to tame the transients (as scipy's
/// `filtfilt`). Writes into `out` (same length); `scratch` is resized as needed.
pub fn filtfilt(x: &[Real], fs: Real, fc: Real, out: &mut [Real], scratch: &mut Vec<Real>) {
    let n = x.len();
    if n == 0 {
        return;
    }
    let pad = ((3.0 * fs / fc).ceil() as usize).min(n - 1);
    let f = Biquad::butterworth(fc, fs);
    scratch.clear();
    // odd reflection: 2 x_0 - x_(pad..1), the signal, 2 x_(n-1) - x_(n-2..n-1-pad)
    scratch.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
    scratch.extend_from_slice(x);
    scratch.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
    f.run(scratch);
    scratch.reverse();
    f.run(scratch);
    scratch.reverse();
    out.copy_from_slice(&scratch[pad..pad + n]);
}

/// The derivative of `x` sampled every `dt` s: central differences `(x_(i+1) - x_(i-1)) / 2 dt` inside,
/// one-sided at the ends. Writes into `out` (same length, at least 2).
pub fn differentiate(x: &[Real], dt: Real, out: &mut [Real]) {
    let n = x.len();
    if n < 2 {
        out.fill(0.0);
        return;
    }
    out[0] = (x[1] - x[0]) / dt;
    out[n - 1] = (x[n - 1] - x[n - 2]) / dt;
    for i in 1..n - 1 {
        out[i] = (x[i + 1] - x[i - 1]) / (2.0 * dt);
    }
}

/// The bandwidth of a motion: the frequency (Hz) below which `fraction` of the velocity-weighted power
/// `sum_k (2 pi f)^2 |X_k(f)|^2` of the columns `x_k` (less the line through their end points) lies, from their discrete Fourier
/// transform at the multiples of `1 / T` up to `f_max` Hz (`T` the record length). `x` is `n x m`
/// row-major (`m` signals), sampled at `fs`.
pub fn bandwidth(x: &[Real], m: usize, fs: Real, f_max: Real, fraction: Real) -> Real {
    let n = x.len() / m.max(1);
    if n < 4 || m == 0 {
        return f_max;
    }
    // decimate by block averages to about 8 f_max (the DFT sum is over the decimated samples)
    let step = ((fs / (8.0 * f_max)).floor() as usize).max(1);
    let nd = n / step;
    let fsd = fs / step as Real;
    let df = fsd / nd as Real;
    let bins = ((f_max / df).floor() as usize).clamp(1, nd / 2);
    let mut power = vec![0.0; bins + 1];
    let mut sig = vec![0.0; nd];
    for k in 0..m {
        for (i, s) in sig.iter_mut().enumerate() {
            *s = (0..step).map(|j| x[(i * step + j) * m + k]).sum::<Real>() / step as Real;
        }
        // remove the line through the end points: a record that does not end where it starts would
        // otherwise leak a 1/f tail (a jump at the wrap-around) that the f^2 weight makes dominant
        let (first, last) = (sig[0], sig[nd - 1]);
        for (i, v) in sig.iter_mut().enumerate() {
            *v -= first + (last - first) * i as Real / (nd - 1) as Real;
        }
        for (b, p) in power.iter_mut().enumerate().skip(1) {
            // |X(f_b)|^2, X(f_b) = sum_i x_i exp(-2 pi i b i / nd), by Goertzel's recurrence
            // s_i = x_i + 2 cos(w) s_{i-1} - s_{i-2}: |X|^2 = s_1^2 + s_2^2 - 2 cos(w) s_1 s_2 at the end
            // (Goertzel, "An algorithm for the evaluation of finite trigonometric series", 1958)
            let w = 2.0 * std::f64::consts::PI * b as Real / nd as Real;
            let k = 2.0 * w.cos();
            let (mut s1, mut s2) = (0.0, 0.0);
            for &v in &sig {
                (s1, s2) = (v + k * s1 - s2, s1);
            }
            let f = b as Real * df;
            *p += f * f * (s1 * s1 + s2 * s2 - k * s1 * s2).max(0.0);
        }
    }
    let total: Real = power.iter().sum();
    if !(total > 0.0) {
        return f_max;
    }
    let mut acc = 0.0;
    for (b, p) in power.iter().enumerate() {
        acc += p;
        if acc >= fraction * total {
            return (b as Real * df).max(df);
        }
    }
    f_max
}
