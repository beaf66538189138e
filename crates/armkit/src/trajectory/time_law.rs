//! Scalar time laws: rest-to-rest profiles `s(t)` from `s(0) = 0` to `s(T) = 1` with `sd(0) = sd(T) = 0`,
//! together with their first and second derivatives. A point-to-point joint motion is
//! `q(t) = q0 + (q1 - q0) s(t)` and a Cartesian path is followed at the parameter `s(t)`.
//!
//! Every law is held outside `[0, T]`: `s = 0` before, `s = 1` after, with `sd = sdd = 0`.
//!
//! Limits are given for the *normalised* motion (a displacement of 1): a joint of displacement `h` moved
//! along `s(t)` has velocity `h sd` and acceleration `h sdd`, so per-joint limits `v_j, a_j, j_j` become
//! `V = min_j v_j / |h_j|` (and likewise for `A`, `J`): see [`NormalisedLimits`].

use crate::error::{Error, Result};
use crate::math::Real;

/// Peak `|sd| T` of the cubic `3 tau^2 - 2 tau^3`.
const CUBIC_PEAK_VEL: Real = 1.5;
/// Peak `|sdd| T^2` of the cubic (at the ends).
const CUBIC_PEAK_ACC: Real = 6.0;
/// Peak `|sd| T` of the quintic `10 tau^3 - 15 tau^4 + 6 tau^5` (at `tau = 1/2`: 30/16).
const QUINTIC_PEAK_VEL: Real = 1.875;
/// Peak `|sdd| T^2` of the quintic: `10 / sqrt(3)`, at `tau = 1/2 -+ sqrt(3)/6`.
const QUINTIC_PEAK_ACC: Real = 5.773_502_691_896_258;
/// Relative slack allowed when a given duration is checked against limits (rounding of `T`).
const LIMIT_SLACK: Real = 1e-9;

/// Limits of a normalised (unit displacement) motion: `V` (1/s), `A` (1/s^2), `J` (1/s^3); `+inf` where
/// there is no limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalisedLimits {
    /// Peak `|sd|`.
    pub v: Real,
    /// Peak `|sdd|`.
    pub a: Real,
    /// Peak `|sddd|` (used by the double-S law only).
    pub j: Real,
}

impl NormalisedLimits {
    /// No limit at all.
    pub fn none() -> Self {
        NormalisedLimits { v: Real::INFINITY, a: Real::INFINITY, j: Real::INFINITY }
    }

    /// The synchronised limits of a multi-coordinate motion of displacements `delta`:
    /// `V = min_j v_max_j / |delta_j|` (likewise `A`, `J`), joints that do not move being ignored.
    /// `v_max`, `a_max`, `j_max` are each empty (no limit), one value (every coordinate) or one per
    /// coordinate; every entry must be `> 0` (`+inf` allowed: no limit).
    ///
    /// Errors: [`Error::Shape`] (lengths), [`Error::Invalid`] (a limit `<= 0` or NaN).
    pub fn synchronised(delta: &[Real], v_max: &[Real], a_max: &[Real], j_max: &[Real]) -> Result<Self> {
        let n = delta.len();
        let ratio = |lim: &[Real], what: &str| -> Result<Real> {
            if !(lim.is_empty() || lim.len() == 1 || lim.len() == n) {
                return Err(Error::Shape {
                    what: what.into(),
                    expected: format!("one value or length {n}"),
                    got: format!("length {}", lim.len()),
                });
            }
            if let Some(bad) = lim.iter().find(|x| x.is_nan() || **x <= 0.0) {
                return Err(Error::invalid(what, format!("limits must be > 0, got {bad}")));
            }
            let mut r = Real::INFINITY;
            if lim.is_empty() {
                return Ok(r);
            }
            for (k, d) in delta.iter().enumerate() {
                let l = if lim.len() == 1 { lim[0] } else { lim[k] };
                if d.abs() > 0.0 {
                    r = r.min(l / d.abs());
                }
            }
            Ok(r)
        };
        Ok(NormalisedLimits { v: ratio(v_max, "v_max")?, a: ratio(a_max, "a_max")?, j: ratio(j_max, "j_max")? })
    }
}

/// A rest-to-rest scalar profile `s: [0, T] -> [0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeLaw {
    /// `s = 3 tau^2 - 2 tau^3`, `tau = t / T` (zero boundary velocities; acceleration jumps at the ends).
    Cubic {
        /// `T` (s).
        duration: Real,
    },
    /// `s = 10 tau^3 - 15 tau^4 + 6 tau^5`: zero boundary velocity and acceleration. It is also the
    /// minimum-jerk rest-to-rest profile (it minimises `int sddd^2 dt`; Flash & Hogan 1985).
    Quintic {
        /// `T` (s).
        duration: Real,
    },
    /// Linear segment with parabolic blends (LSPB, trapezoidal velocity): `sdd = A` on `[0, ta]`, `sd = V`
    /// on `[ta, T - ta]`, `sdd = -A` on `[T - ta, T]`, with `V = A ta` and `V (T - ta) = 1`.
    Trapezoidal {
        /// `T` (s).
        duration: Real,
        /// The blend time `ta` (s), `0 < ta <= T/2`.
        blend: Real,
    },
    /// Jerk-limited double-S (seven-segment) profile (Biagiotti & Melchiorri, *Trajectory Planning for
    /// Automatic Machines and Robots*, 2008, sec. 3.4), rest to rest, symmetric about `T/2`: jerk `+J`
    /// on `[0, tj]`, `0` on `[tj, ta - tj]`, `-J` on `[ta - tj, ta]`, cruise at `vlim` on
    /// `[ta, ta + tv]`, then the mirror image. Stretched in time by `scale >= 1` (velocities / `scale`,
    /// accelerations / `scale^2`, jerks / `scale^3`) when a longer duration than the minimum was asked.
    DoubleS {
        /// Jerk phase `tj` (s, unscaled).
        tj: Real,
        /// Acceleration phase `ta` (s, unscaled), `ta >= 2 tj`.
        ta: Real,
        /// Cruise phase `tv` (s, unscaled).
        tv: Real,
        /// The jerk `J` (1/s^3, unscaled).
        jerk: Real,
        /// Time scale (>= 1): the law runs `scale` times slower than the minimum-time one.
        scale: Real,
    },
}

fn check_duration(duration: Real) -> Result<()> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Error::invalid("duration", format!("must be finite and > 0, got {duration}")));
    }
    Ok(())
}

fn check_fits(what: &str, needed: Real, duration: Real) -> Result<()> {
    if duration < needed * (1.0 - LIMIT_SLACK) {
        return Err(Error::invalid(
            "duration",
            format!("{duration} s is too short for the {what} limits (at least {needed} s needed)"),
        ));
    }
    Ok(())
}

/// Checks that a motion of amplitude `amplitude` (the largest `|q1 - q0|`, or a path length) along `law`
/// has a finite duration and finite peak velocity `amplitude * peak sd` and acceleration
/// `amplitude * peak sdd`: a duration of `1e-300` s or a limit of `1e300` is finite, yet the motion's
/// accelerations overflow (issue 20). The standstill law (duration 0, amplitude 0) passes.
///
/// Errors: [`Error::Invalid`] naming the duration and the overflowing quantity.
pub fn check_motion(law: &TimeLaw, amplitude: Real) -> Result<()> {
    let t = law.duration();
    if t == 0.0 && amplitude == 0.0 {
        return Ok(());
    }
    let (v, a) = (law.peak_velocity(), law.peak_acceleration());
    let (v, a) = if amplitude > 0.0 { (amplitude * v, amplitude * a) } else { (v, a) };
    if !(t.is_finite() && t > 0.0 && v.is_finite() && a.is_finite()) {
        return Err(Error::invalid(
            "duration",
            format!(
                "{t} s gives a peak velocity {v:e} and acceleration {a:e} that are not finite (the duration is too \
                 short, or a limit too large, for this motion)"
            ),
        ));
    }
    Ok(())
}

impl TimeLaw {
    /// The cubic law of duration `duration` (s). Errors: [`Error::Invalid`] (not finite or `<= 0`, or so
    /// short that `sdd ~ 1 / T^2` overflows, see [`check_motion`]).
    pub fn cubic(duration: Real) -> Result<Self> {
        check_duration(duration)?;
        let law = TimeLaw::Cubic { duration };
        check_motion(&law, 1.0)?;
        Ok(law)
    }

    /// The quintic (= minimum-jerk) law of duration `duration` (s). Errors as [`TimeLaw::cubic`].
    pub fn quintic(duration: Real) -> Result<Self> {
        check_duration(duration)?;
        let law = TimeLaw::Quintic { duration };
        check_motion(&law, 1.0)?;
        Ok(law)
    }

    /// The shortest cubic within `lim.v` and `lim.a`: `T = max(1.5 / V, sqrt(6 / A))`; with `duration`
    /// given, that duration after checking it is at least the minimum.
    ///
    /// Errors: [`Error::Invalid`] (no duration and no limit, or a duration too short for the limits).
    pub fn cubic_within(duration: Option<Real>, lim: &NormalisedLimits) -> Result<Self> {
        let t_min = (CUBIC_PEAK_VEL / lim.v).max((CUBIC_PEAK_ACC / lim.a).sqrt());
        Self::polynomial_within("cubic", duration, t_min).map(|duration| TimeLaw::Cubic { duration })
    }

    /// The shortest quintic within `lim.v` and `lim.a`: `T = max(1.875 / V, sqrt(5.7735 / A))`; with
    /// `duration` given, that duration after checking it. Errors as [`TimeLaw::cubic_within`].
    pub fn quintic_within(duration: Option<Real>, lim: &NormalisedLimits) -> Result<Self> {
        let t_min = (QUINTIC_PEAK_VEL / lim.v).max((QUINTIC_PEAK_ACC / lim.a).sqrt());
        Self::polynomial_within("quintic", duration, t_min).map(|duration| TimeLaw::Quintic { duration })
    }

    fn polynomial_within(what: &str, duration: Option<Real>, t_min: Real) -> Result<Real> {
        match duration {
            Some(d) => {
                check_duration(d)?;
                check_fits(what, t_min, d)?;
                Ok(d)
            }
            None if t_min.is_finite() && t_min > 0.0 => Ok(t_min),
            None => Err(Error::invalid("duration", "give a duration or velocity / acceleration limits")),
        }
    }

    /// A trapezoidal law.
    ///
    /// - No duration: the minimum-time law within `V`, `A` (`A` must be finite): `ta = V / A`,
    ///   `T = 1 / V + V / A` when `V^2 / A <= 1`, else the triangular law `ta = 1 / sqrt(A)`, `T = 2 ta`.
    /// - A duration and a finite `A`: the blend that uses the full acceleration
    ///   (Siciliano et al., *Robotics*, eq. 4.6): `ta = T/2 - sqrt(A^2 T^2 - 4 A) / (2 A)`, which needs
    ///   `A >= 4 / T^2`; then `V = 1 / (T - ta)` must be within `V`.
    /// - A duration only: `ta = T / 3` (`V = 1.5 / T`), or, if that exceeds `V`, cruise at `V`
    ///   (`ta = T - 1 / V`, which needs `V T > 1`).
    ///
    /// Errors: [`Error::Invalid`] (duration not `> 0`, limits unreachable in that duration, no
    /// acceleration limit and no duration).
    pub fn trapezoidal(duration: Option<Real>, lim: &NormalisedLimits) -> Result<Self> {
        let (v, a) = (lim.v, lim.a);
        match duration {
            None => {
                if !a.is_finite() {
                    if v.is_infinite() {
                        // Nothing moves (every displacement is 0) or no limit at all.
                        return Err(Error::invalid("a_max", "a trapezoidal law needs a duration or a_max"));
                    }
                    return Err(Error::invalid("a_max", "a trapezoidal law from limits needs a_max"));
                }
                if v * v / a <= 1.0 {
                    let blend = v / a;
                    Ok(TimeLaw::Trapezoidal { duration: 1.0 / v + blend, blend })
                } else {
                    let blend = 1.0 / a.sqrt();
                    Ok(TimeLaw::Trapezoidal { duration: 2.0 * blend, blend })
                }
            }
            Some(t) => {
                check_duration(t)?;
                let blend = if a.is_finite() {
                    let disc = a * a * t * t - 4.0 * a;
                    if disc < -LIMIT_SLACK * a * a * t * t {
                        return Err(Error::invalid(
                            "duration",
                            format!("{t} s is too short for a_max (at least {} s needed)", 2.0 / a.sqrt()),
                        ));
                    }
                    0.5 * t - disc.max(0.0).sqrt() / (2.0 * a)
                } else if 1.5 / t <= v {
                    t / 3.0
                } else {
                    check_fits("velocity", 1.0 / v, t)?;
                    (t - 1.0 / v).max(0.0)
                };
                let blend = blend.clamp(0.0, 0.5 * t);
                if 1.0 / (t - blend) > v * (1.0 + LIMIT_SLACK) {
                    return Err(Error::invalid(
                        "duration",
                        format!("{t} s needs a cruise velocity above v_max with this acceleration"),
                    ));
                }
                Ok(TimeLaw::Trapezoidal { duration: t, blend })
            }
        }
    }

    /// The minimum-time double-S law within `V`, `A`, `J` (all finite), stretched to `duration` when given
    /// (which must be at least the minimum).
    ///
    /// With `vlim` the peak velocity, the acceleration phase lasts `ta = tj + vlim / A` with `tj = A / J`
    /// when `vlim >= A^2 / J` (the acceleration saturates), else `tj = sqrt(vlim / J)`, `ta = 2 tj`, and
    /// covers `vlim ta / 2`. If `V ta(V) <= 1` the law cruises at `V` for `tv = (1 - V ta) / V`; otherwise
    /// `vlim < V` solves `vlim ta(vlim) = 1`: `ta = (tj + sqrt(tj^2 + 4 / A)) / 2` when `1 >= 2 A^3 / J^2`,
    /// else `tj = (1 / (2 J))^(1/3)`, `ta = 2 tj`.
    ///
    /// Errors: [`Error::Invalid`] (a limit infinite, a duration too short or not `> 0`).
    pub fn double_s(duration: Option<Real>, lim: &NormalisedLimits) -> Result<Self> {
        let (v, a, j) = (lim.v, lim.a, lim.j);
        if !(v.is_finite() && a.is_finite() && j.is_finite()) {
            return Err(Error::invalid("limits", "a double-S law needs finite v_max, a_max and j_max"));
        }
        // Acceleration phase reaching the peak velocity vp.
        let accel_phase = |vp: Real| -> (Real, Real) {
            if vp * j >= a * a {
                (a / j, a / j + vp / a)
            } else {
                let tj = (vp / j).sqrt();
                (tj, 2.0 * tj)
            }
        };
        let (tj0, ta0) = accel_phase(v);
        let (tj, ta, tv) = if v * ta0 <= 1.0 {
            (tj0, ta0, (1.0 - v * ta0) / v)
        } else if 1.0 >= 2.0 * a * a * a / (j * j) {
            let tj = a / j;
            (tj, 0.5 * (tj + (tj * tj + 4.0 / a).sqrt()), 0.0)
        } else {
            let tj = (0.5 / j).cbrt();
            (tj, 2.0 * tj, 0.0)
        };
        let t_min = 2.0 * ta + tv;
        let scale = match duration {
            Some(d) => {
                check_duration(d)?;
                check_fits("double-S", t_min, d)?;
                (d / t_min).max(1.0)
            }
            None => 1.0,
        };
        Ok(TimeLaw::DoubleS { tj, ta, tv, jerk: j, scale })
    }

    /// The law named `profile` (`"cubic"`, `"quintic"`, `"minimum_jerk"`, `"trapezoidal"`, `"double_s"`)
    /// with an optional duration and limits (see each constructor).
    ///
    /// Errors: [`Error::Invalid`] (unknown name; and each constructor's errors).
    pub fn named(profile: &str, duration: Option<Real>, lim: &NormalisedLimits) -> Result<Self> {
        Self::check_profile(profile)?;
        let law = match profile {
            "cubic" => Self::cubic_within(duration, lim),
            "quintic" | "minimum_jerk" | "min_jerk" => Self::quintic_within(duration, lim),
            "trapezoidal" | "lspb" | "trapezoid" => Self::trapezoidal(duration, lim),
            _ => Self::double_s(duration, lim),
        }?;
        check_motion(&law, 1.0)?;
        Ok(law)
    }

    /// Checks that `profile` names a law (see [`TimeLaw::named`]). Errors: [`Error::Invalid`].
    pub fn check_profile(profile: &str) -> Result<()> {
        match profile {
            "cubic" | "quintic" | "minimum_jerk" | "min_jerk" | "trapezoidal" | "lspb" | "trapezoid" | "double_s"
            | "double-s" | "s_curve" => Ok(()),
            other => Err(Error::invalid(
                "profile",
                format!("unknown profile '{other}' (known: cubic, quintic, minimum_jerk, trapezoidal, double_s)"),
            )),
        }
    }

    /// `T` (s).
    pub fn duration(&self) -> Real {
        match *self {
            TimeLaw::Cubic { duration } | TimeLaw::Quintic { duration } | TimeLaw::Trapezoidal { duration, .. } => {
                duration
            }
            TimeLaw::DoubleS { ta, tv, scale, .. } => scale * (2.0 * ta + tv),
        }
    }

    /// The peak `|sd|` (1/s) over the motion.
    pub fn peak_velocity(&self) -> Real {
        match *self {
            TimeLaw::Cubic { duration } => CUBIC_PEAK_VEL / duration,
            TimeLaw::Quintic { duration } => QUINTIC_PEAK_VEL / duration,
            TimeLaw::Trapezoidal { duration, blend } => 1.0 / (duration - blend),
            TimeLaw::DoubleS { .. } => self.eval(0.5 * self.duration())[1],
        }
    }

    /// The peak `|sdd|` (1/s^2) over the motion.
    pub fn peak_acceleration(&self) -> Real {
        match *self {
            TimeLaw::Cubic { duration } => CUBIC_PEAK_ACC / (duration * duration),
            TimeLaw::Quintic { duration } => QUINTIC_PEAK_ACC / (duration * duration),
            // sdd = V / ta on the blends, V = 1 / (T - ta)
            TimeLaw::Trapezoidal { duration, blend } => 1.0 / ((duration - blend) * blend),
            // the acceleration plateau J tj, slowed by scale^2
            TimeLaw::DoubleS { tj, jerk, scale, .. } => jerk * tj / (scale * scale),
        }
    }

    /// `[s, sd, sdd]` at time `t` (s); `[0, 0, 0]` before 0 and `[1, 0, 0]` after `T` (the hold). At `t = 0`
    /// the acceleration is the law's right limit (the cubic and trapezoidal laws start with `sdd > 0`), at
    /// `t = T` its left limit (the cubic ends with `sdd = -6 / T^2`, the trapezoid with `-a`): the end state
    /// of the motion, not of the hold. The standstill law (`T = 0`, a zero-length motion given no duration)
    /// is the hold `[1, 0, 0]` at every `t` (issue 20: it evaluated `0 / 0` at `t = 0`).
    #[inline]
    pub fn eval(&self, t: Real) -> [Real; 3] {
        let big_t = self.duration();
        if t > big_t || big_t == 0.0 {
            return [1.0, 0.0, 0.0];
        }
        if t < 0.0 {
            return [0.0, 0.0, 0.0];
        }
        match *self {
            TimeLaw::Cubic { duration } => {
                let x = t / duration;
                let s = x * x * (3.0 - 2.0 * x);
                let sd = 6.0 * x * (1.0 - x) / duration;
                let sdd = (6.0 - 12.0 * x) / (duration * duration);
                [s, sd, sdd]
            }
            TimeLaw::Quintic { duration } => {
                let x = t / duration;
                let x2 = x * x;
                let s = x2 * x * (10.0 + x * (-15.0 + 6.0 * x));
                let sd = 30.0 * x2 * (1.0 - x) * (1.0 - x) / duration;
                let sdd = 60.0 * x * (1.0 + x * (-3.0 + 2.0 * x)) / (duration * duration);
                [s, sd, sdd]
            }
            TimeLaw::Trapezoidal { duration, blend } => {
                // Mirror the second half: s(t) = 1 - s(T - t), sd(t) = sd(T - t), sdd(t) = -sdd(T - t).
                let (tt, mirror) = if t > 0.5 * duration { (duration - t, true) } else { (t, false) };
                let v = 1.0 / (duration - blend);
                let [s, sd, sdd] = if tt < blend {
                    let a = v / blend;
                    [0.5 * a * tt * tt, a * tt, a]
                } else {
                    [v * (tt - 0.5 * blend), v, 0.0]
                };
                if mirror {
                    [1.0 - s, sd, -sdd]
                } else {
                    [s, sd, sdd]
                }
            }
            TimeLaw::DoubleS { tj, ta, tv, jerk, scale } => {
                let tu = t / scale;
                let total = 2.0 * ta + tv;
                let (tt, mirror) = if tu > 0.5 * total { (total - tu, true) } else { (tu, false) };
                let alim = jerk * tj;
                let vlim = alim * (ta - tj);
                let [s, sd, sdd] = if tt < tj {
                    [jerk * tt * tt * tt / 6.0, 0.5 * jerk * tt * tt, jerk * tt]
                } else if tt < ta - tj {
                    [alim / 6.0 * (3.0 * tt * tt - 3.0 * tj * tt + tj * tj), alim * (tt - 0.5 * tj), alim]
                } else if tt < ta {
                    let r = ta - tt;
                    [vlim * (0.5 * ta - r) + jerk * r * r * r / 6.0, vlim - 0.5 * jerk * r * r, jerk * r]
                } else {
                    [vlim * (tt - 0.5 * ta), vlim, 0.0]
                };
                let (sd, sdd) = (sd / scale, sdd / (scale * scale));
                if mirror {
                    [1.0 - s, sd, -sdd]
                } else {
                    [s, sd, sdd]
                }
            }
        }
    }
}
