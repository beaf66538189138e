//! Excitation trajectories: a finite Fourier series per joint (periodic, so the data can be averaged over
//! periods), optimised for the condition number of the base regressor within the joint limits (Swevers,
//! Ganseman, Tukel, De Schutter and Van Brussel, "Optimal robot excitation and identification", IEEE
//! Trans. Robotics and Automation 13(5), 1997).

use crate::algo::regressor::RegressorWorkspace;
use crate::data::Data;
use crate::identification::base::BaseParameters;
use crate::identification::{extended_regressor, Columns};
use crate::math::{DMat, Real};
use crate::model::Model;
use crate::sim::sensor::Rng;
use crate::trajectory::JointTrajectory;
use crate::{Error, Result};

use std::f64::consts::PI;

/// A finite Fourier series per coordinate, `w = 2 pi f_0`:
///
/// `q_k(t) = q0_k + sum_(l=1..L) [a_kl / (l w) sin(l w t) - b_kl / (l w) cos(l w t)]`,
/// `qd_k = sum_l [a_kl cos(l w t) + b_kl sin(l w t)]`, `qdd_k = sum_l l w [-a_kl sin(l w t) + b_kl cos(l w t)]`.
///
/// Built by [`excitation_trajectory`] with `sum_l a_kl = 0` and `sum_l l b_kl = 0`, so it starts (and,
/// after whole periods, ends) at rest with zero acceleration. Held at its end state after `duration`.
#[derive(Clone, Debug, PartialEq)]
pub struct FourierTrajectory {
    /// The base frequency `f_0` (Hz); the period is `1 / f_0`.
    pub base_frequency: Real,
    /// The offsets `q0`, `nq`.
    pub q0: Vec<Real>,
    /// The sine coefficients of the velocity `a_kl`, `nq x L` row-major (rad/s).
    pub a: Vec<Real>,
    /// The cosine coefficients of the velocity `b_kl`, `nq x L` row-major (rad/s).
    pub b: Vec<Real>,
    /// The number of harmonics `L`.
    pub harmonics: usize,
    /// The duration (s); `eval` holds the state at `duration` afterwards.
    pub duration: Real,
}

impl FourierTrajectory {
    /// `q(t)`, `qd(t)`, `qdd(t)` of the series (not held: any `t`).
    fn eval_series(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        let w = 2.0 * PI * self.base_frequency;
        let nh = self.harmonics;
        for k in 0..self.q0.len() {
            let (mut p, mut v, mut acc) = (self.q0[k], 0.0, 0.0);
            for l in 1..=nh {
                let lw = l as Real * w;
                let (s, c) = (lw * t).sin_cos();
                let (a, b) = (self.a[k * nh + l - 1], self.b[k * nh + l - 1]);
                p += (a * s - b * c) / lw;
                v += a * c + b * s;
                acc += lw * (b * c - a * s);
            }
            q[k] = p;
            qd[k] = v;
            qdd[k] = acc;
        }
    }
}

impl JointTrajectory for FourierTrajectory {
    fn dof(&self) -> usize {
        self.q0.len()
    }

    fn duration(&self) -> Real {
        self.duration
    }

    fn eval(&self, t: Real, q: &mut [Real], qd: &mut [Real], qdd: &mut [Real]) {
        let t = t.clamp(0.0, self.duration);
        self.eval_series(t, q, qd, qdd);
        if t >= self.duration {
            qd.fill(0.0);
            qdd.fill(0.0);
        }
    }
}

/// The options of [`excitation_trajectory`].
#[derive(Clone, Debug, PartialEq)]
pub struct ExcitationOptions {
    /// The duration (s), > 0; rounded up to whole periods.
    pub duration: Real,
    /// The number of harmonics `L` (>= 2: a single harmonic cannot start at rest).
    pub harmonics: usize,
    /// The base frequency (Hz); `None`: the largest of `1 / duration` and `k / duration` closest to 0.2 Hz.
    pub base_frequency: Option<Real>,
    /// The seed of the random search.
    pub seed: u64,
    /// Velocity bound per coordinate (`nq`), rad/s or m/s; `None`: 80 % of the model's velocity limits
    /// (2 where not given).
    pub velocity_limits: Option<Vec<Real>>,
    /// Acceleration bound per coordinate (`nq`); `None`: 5 rad/s^2 (or m/s^2).
    pub acceleration_limits: Option<Vec<Real>>,
    /// The clearance from each position limit, as a fraction of the range (0.05 = 5 % each side).
    pub margin: Real,
    /// The number of candidate coefficient sets evaluated (random start, then a (1+1) evolution
    /// strategy around the best); more is slower and better conditioned.
    pub iterations: usize,
    /// The columns whose base regressor is conditioned.
    pub columns: Columns,
}

impl ExcitationOptions {
    /// Defaults for `duration` seconds: 5 harmonics, seed 0, 120 iterations, 5 % margin, friction columns.
    pub fn new(duration: Real) -> Self {
        ExcitationOptions {
            duration,
            harmonics: 5,
            base_frequency: None,
            seed: 0,
            velocity_limits: None,
            acceleration_limits: None,
            margin: 0.05,
            iterations: 120,
            columns: Columns::default(),
        }
    }
}

/// The trajectory and the condition number it reached.
#[derive(Clone, Debug)]
pub struct Excitation {
    /// The optimised series.
    pub trajectory: FourierTrajectory,
    /// The 2-norm condition number of the base regressor stacked over one period (at 50 samples).
    pub condition_number: Real,
}

/// Samples per period at which the limits are checked and the regressor stacked.
const CHECK_SAMPLES: usize = 200;
const COND_SAMPLES: usize = 50;

/// An excitation trajectory for `model`: a [`FourierTrajectory`] whose coefficients minimise the
/// condition number of the base regressor `W_b` (the columns of `base`) stacked over one period,
/// subject to `|qd| <= v_max`, `|qdd| <= a_max` and the position limits less the margin. Each candidate is
/// projected onto the rest constraints (`sum_l a_kl = 0`, `sum_l l b_kl = 0`), then scaled per joint to the
/// tightest of its bounds and centred in its range. Deterministic for a seed.
pub fn excitation_trajectory(model: &Model, base: &BaseParameters, opts: &ExcitationOptions) -> Result<Excitation> {
    let nq = model.nq;
    if !(opts.duration.is_finite() && opts.duration > 0.0) {
        return Err(Error::invalid("duration", format!("{} is not > 0", opts.duration)));
    }
    if opts.harmonics < 2 || opts.harmonics > 50 {
        return Err(Error::invalid("harmonics", format!("{} is not in 2..=50", opts.harmonics)));
    }
    if !(opts.margin.is_finite() && (0.0..0.5).contains(&opts.margin)) {
        return Err(Error::invalid("margin", format!("{} is not in [0, 0.5)", opts.margin)));
    }
    let f0 = match opts.base_frequency {
        Some(f) if f.is_finite() && f > 0.0 => f,
        Some(f) => return Err(Error::invalid("base_frequency", format!("{f} is not > 0"))),
        None => (0.2 * opts.duration).round().max(1.0) / opts.duration,
    };
    let periods = (opts.duration * f0 - 1e-9).ceil().max(1.0);
    let duration = periods / f0;
    let vmax = bound("velocity_limits", &opts.velocity_limits, nq, |k| {
        let v = model.velocity_limits[k];
        if v.is_finite() && v > 0.0 {
            0.8 * v
        } else {
            2.0
        }
    })?;
    let amax = bound("acceleration_limits", &opts.acceleration_limits, nq, |_| 5.0)?;
    let neutral = model.neutral();
    let range: Vec<(Real, Real)> = (0..nq)
        .map(|k| {
            let (lo, hi) =
                if model.is_bounded(k) { (model.lower[k], model.upper[k]) } else { (neutral[k] - PI, neutral[k] + PI) };
            let m = opts.margin * (hi - lo);
            (lo + m, hi - m)
        })
        .collect();
    let nh = opts.harmonics;
    let mut ctx = Context {
        model,
        base,
        data: Data::new(model),
        ws: RegressorWorkspace::new(model),
        w: DMat::zeros(COND_SAMPLES * nq, base.columns.count(model)),
        f0,
        nh,
        vmax,
        amax,
        range,
    };
    let mut rng = Rng::new(opts.seed);
    let iterations = opts.iterations.max(1);
    let starts = (iterations / 4).max(1);
    let mut best: Option<(Real, Vec<Real>)> = None;
    // random starts, then a (1+1) evolution strategy with the 1/5 success rule
    for it in 0..iterations {
        let x: Vec<Real> = match (&best, it < starts) {
            (Some((_, xb)), false) => {
                let sigma = ctx_sigma(it - starts);
                xb.iter().map(|v| v + sigma * rng.normal()).collect()
            }
            _ => (0..2 * nq * nh).map(|_| rng.normal()).collect(),
        };
        let cond = ctx.condition(&x);
        let better = match &best {
            Some((c, _)) => cond < *c,
            None => true,
        };
        if better {
            best = Some((cond, x));
        }
    }
    let (cond, x) = best.unwrap_or((Real::INFINITY, vec![0.0; 2 * nq * nh]));
    let mut trajectory = ctx.trajectory(&x);
    trajectory.duration = duration;
    Ok(Excitation { trajectory, condition_number: cond })
}

/// The mutation step of iteration `i` of the local search (shrinking from 0.5 to 0.05).
fn ctx_sigma(i: usize) -> Real {
    0.05 + 0.45 * (-(i as Real) / 30.0).exp()
}

/// A per-coordinate bound, given (checked `> 0`) or from the default.
fn bound(what: &str, given: &Option<Vec<Real>>, nq: usize, default: impl Fn(usize) -> Real) -> Result<Vec<Real>> {
    match given {
        Some(v) => {
            crate::error::check_vector(what, v, nq)?;
            if let Some(k) = v.iter().position(|&x| !(x > 0.0)) {
                return Err(Error::invalid(what, format!("entry {k} is {} (must be > 0)", v[k])));
            }
            Ok(v.clone())
        }
        None => Ok((0..nq).map(default).collect()),
    }
}

/// The state of one optimisation.
struct Context<'a> {
    model: &'a Model,
    base: &'a BaseParameters,
    data: Data,
    ws: RegressorWorkspace,
    w: DMat,
    f0: Real,
    nh: usize,
    vmax: Vec<Real>,
    amax: Vec<Real>,
    range: Vec<(Real, Real)>,
}

impl Context<'_> {
    /// The admissible trajectory of raw coefficients `x` (`[a; b]`, `nq x L` each): projected onto the
    /// rest constraints, scaled per joint to its tightest bound, centred in its range; one period long.
    fn trajectory(&self, x: &[Real]) -> FourierTrajectory {
        let (nq, nh) = (self.model.nq, self.nh);
        let (mut a, mut b) = (x[..nq * nh].to_vec(), x[nq * nh..].to_vec());
        let ll: Real = (1..=nh).map(|l| (l * l) as Real).sum();
        for k in 0..nq {
            let row = k * nh..(k + 1) * nh;
            // sum_l a_kl = 0 (qd(0) = 0): remove the mean
            let mean = a[row.clone()].iter().sum::<Real>() / nh as Real;
            a[row.clone()].iter_mut().for_each(|v| *v -= mean);
            // sum_l l b_kl = 0 (qdd(0) = 0): remove the component along (1, 2, ..., L)
            let lb: Real = b[row.clone()].iter().enumerate().map(|(i, v)| (i + 1) as Real * v).sum();
            b[row].iter_mut().enumerate().for_each(|(i, v)| *v -= lb / ll * (i + 1) as Real);
        }
        let mut traj = FourierTrajectory {
            base_frequency: self.f0,
            q0: vec![0.0; nq],
            a,
            b,
            harmonics: nh,
            duration: 1.0 / self.f0,
        };
        // extremes over one period of the unscaled series
        let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let mut lo = vec![Real::INFINITY; nq];
        let mut hi = vec![Real::NEG_INFINITY; nq];
        let (mut vm, mut am): (Vec<Real>, Vec<Real>) = (vec![0.0; nq], vec![0.0; nq]);
        for s in 0..CHECK_SAMPLES {
            traj.eval_series(s as Real / (CHECK_SAMPLES as Real * self.f0), &mut q, &mut qd, &mut qdd);
            for k in 0..nq {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
                vm[k] = vm[k].max(qd[k].abs());
                am[k] = am[k].max(qdd[k].abs());
            }
        }
        for k in 0..nq {
            let (rlo, rhi) = self.range[k];
            let span = (hi[k] - lo[k]).max(1e-300);
            // the largest scale within the range, velocity and acceleration bounds, with 1 % spare for the
            // sampling of the extremes (40 samples per period of the highest harmonic: under 0.4 % of a peak)
            let s =
                0.99 * ((rhi - rlo) / span).min(self.vmax[k] / vm[k].max(1e-300)).min(self.amax[k] / am[k].max(1e-300));
            for l in 0..nh {
                traj.a[k * nh + l] *= s;
                traj.b[k * nh + l] *= s;
            }
            // centre: q0 + s (lo + hi) / 2 = (rlo + rhi) / 2
            traj.q0[k] = 0.5 * (rlo + rhi) - s * 0.5 * (lo[k] + hi[k]);
        }
        traj
    }

    /// The condition number of the base regressor over one period of the trajectory of `x`.
    fn condition(&mut self, x: &[Real]) -> Real {
        let traj = self.trajectory(x);
        let nq = self.model.nq;
        let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        for s in 0..COND_SAMPLES {
            traj.eval_series(s as Real / (COND_SAMPLES as Real * self.f0), &mut q, &mut qd, &mut qdd);
            extended_regressor(
                self.model,
                &mut self.data,
                &mut self.ws,
                &self.base.columns,
                (&q, &qd, &qdd),
                &mut self.w,
                s * nq,
            );
        }
        condition_number(&self.w.select_columns(self.base.independent.iter()))
    }
}

/// The 2-norm condition number `sigma_max / sigma_min` of `a` (infinite when rank-deficient).
pub fn condition_number(a: &DMat) -> Real {
    let sv = a.clone().singular_values();
    let max = sv.max();
    let min = sv.min();
    if min > 0.0 && min.is_finite() {
        max / min
    } else {
        Real::INFINITY
    }
}
