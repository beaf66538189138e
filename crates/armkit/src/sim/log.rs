//! The [`Log`] of a run: preallocated row-major buffers filled by the step loop (states, torques, contact
//! wrench, sensor, the controller's reference and error), and the derived quantities (end-effector pose
//! and twist, energy) computed from the recorded states after the loop.

use crate::algo::{self, Reference};
use crate::data::Data;
use crate::math::Real;
use crate::model::Model;

/// What a [`Log`] records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LogContent {
    /// Everything: the state, accelerations, torques, wrenches, sensor, the controller's reference and
    /// error, and the derived end-effector pose, twist and energy (the default).
    #[default]
    Full,
    /// The state only, `t`, `q`, `qd` (what `mujoco.rollout` records); every other buffer is empty
    /// (length 0) and [`Log::finish`] does nothing. The counts are kept.
    State,
}

impl std::str::FromStr for LogContent {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s {
            "full" => Ok(LogContent::Full),
            "state" => Ok(LogContent::State),
            _ => Err(crate::Error::invalid("record", format!("'{s}': expected 'full' or 'state'"))),
        }
    }
}

/// The record of a simulation, one row per recorded step (the state at the start of the step and what
/// acted during it). Every buffer is row-major with `rows` rows; `capacity` rows are allocated up front
/// (for the buffers that `content` records; the others are empty).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Log {
    /// What the log records.
    pub content: LogContent,
    /// Number of coordinates.
    pub nq: usize,
    /// Length of the controller's reference (0 without controller).
    pub nref: usize,
    /// Length of the controller's error (0 without controller).
    pub nerr: usize,
    /// Rows written.
    pub rows: usize,
    /// Time at the start of each recorded step (s), `rows`.
    pub t: Vec<Real>,
    /// The index of the phase each recorded step belongs to (0 for a one-phase run), `rows`.
    pub phase: Vec<u32>,
    /// Joint positions, `rows x nq`.
    pub q: Vec<Real>,
    /// Joint velocities, `rows x nq`.
    pub qd: Vec<Real>,
    /// Joint accelerations at the recorded state under the applied torques and all forces, `rows x nq`.
    pub qdd: Vec<Real>,
    /// Commanded torques (the controller's output or the `step` argument), `rows x nq`.
    pub tau_cmd: Vec<Real>,
    /// Applied torques (after saturation), `rows x nq`.
    pub tau: Vec<Real>,
    /// The end-effector pose `world_from_ee`, `rows x 16` (row-major 4x4), filled by [`Log::finish`].
    pub ee_pose: Vec<Real>,
    /// The end-effector twist, world reference `[v_origin; w]`, `rows x 6`, filled by [`Log::finish`].
    pub ee_twist: Vec<Real>,
    /// The environment's wrench on the robot, world axes, moment about the end-effector origin
    /// (the sum over contact points), `rows x 6`.
    pub contact_wrench: Vec<Real>,
    /// The force/torque sensor's reading, sensor frame (zero without sensor), `rows x 6`.
    pub ft: Vec<Real>,
    /// Kinetic plus potential energy (J), `rows`, filled by [`Log::finish`].
    pub energy: Vec<Real>,
    /// The controller's reference, `rows x nref` (a phase whose controller's reference is shorter than
    /// `nref` fills the rest of its rows with NaN).
    pub reference: Vec<Real>,
    /// The controller's error, `rows x nerr` (NaN-padded like `reference`).
    pub error: Vec<Real>,
    /// Steps in which each coordinate's command was clipped at its effort limit, `nq` (whole run).
    pub saturation_count: Vec<u64>,
    /// Steps in which each coordinate was beyond a position limit, `nq` (whole run).
    pub limit_count: Vec<u64>,
    /// Steps in which each coordinate exceeded its velocity limit, `nq` (whole run).
    pub velocity_count: Vec<u64>,
}

impl Log {
    /// An empty full log with room for `capacity` rows (see [`Log::with_content`]).
    pub fn with_capacity(nq: usize, capacity: usize, nref: usize, nerr: usize) -> crate::Result<Self> {
        Self::with_content(nq, capacity, nref, nerr, LogContent::Full)
    }

    /// The bytes a log of `capacity` rows of `content` takes:
    /// `capacity (8 (1 + 2 nq) + 4)` for the state, plus `capacity 8 (3 nq + 35 + nref + nerr)` for a
    /// full log (`u128`, so that it never overflows).
    pub fn bytes(nq: usize, capacity: usize, nref: usize, nerr: usize, content: LogContent) -> u128 {
        let (nq, cap) = (nq as u128, capacity as u128);
        let state = cap * (8 * (1 + 2 * nq) + 4);
        match content {
            LogContent::State => state,
            LogContent::Full => state + cap * 8 * (3 * nq + 16 + 6 + 6 + 6 + 1 + nref as u128 + nerr as u128),
        }
    }

    /// An `Error::OutOfMemory` naming `what` when `bytes` exceed the machine's physical memory (or
    /// `isize::MAX`): the check made before allocating a log or a batch of logs.
    pub fn check_fits(bytes: u128, what: &str) -> crate::Result<()> {
        if bytes > physical_memory().unwrap_or(u128::MAX).min(isize::MAX as u128) {
            return Err(crate::Error::OutOfMemory {
                what: what.into(),
                bytes,
                hint: " (record fewer rows: a larger record_every, record=\"state\", or a shorter run)".into(),
            });
        }
        Ok(())
    }

    /// An empty log with room for `capacity` rows of `content` (the buffers it does not record are empty).
    ///
    /// The size is estimated first ([`Log::bytes`]) and every buffer is reserved fallibly: a log larger
    /// than the machine's physical memory, or one the allocator refuses, is an `Error::OutOfMemory`
    /// (never an abort).
    pub fn with_content(
        nq: usize,
        capacity: usize,
        nref: usize,
        nerr: usize,
        content: LogContent,
    ) -> crate::Result<Self> {
        let bytes = Self::bytes(nq, capacity, nref, nerr, content);
        let refuse = || crate::Error::OutOfMemory {
            what: format!(
                "the log of {capacity} rows ({} record)",
                if content == LogContent::State { "state" } else { "full" }
            ),
            bytes,
            hint: " (record fewer rows: a larger record_every, record=\"state\", or a shorter run)".into(),
        };
        Self::check_fits(bytes, &format!("the log of {capacity} rows"))?;
        let zeros = |n: usize| -> crate::Result<Vec<Real>> {
            let mut v = Vec::new();
            v.try_reserve_exact(n).map_err(|_| refuse())?;
            v.resize(n, 0.0);
            Ok(v)
        };
        let mut phase = Vec::new();
        phase.try_reserve_exact(capacity).map_err(|_| refuse())?;
        phase.resize(capacity, 0);
        let mut log = Log {
            content,
            nq,
            nref,
            nerr,
            rows: 0,
            t: zeros(capacity)?,
            phase,
            q: zeros(capacity * nq)?,
            qd: zeros(capacity * nq)?,
            saturation_count: vec![0; nq],
            limit_count: vec![0; nq],
            velocity_count: vec![0; nq],
            ..Log::default()
        };
        if content == LogContent::Full {
            log.qdd = zeros(capacity * nq)?;
            log.tau_cmd = zeros(capacity * nq)?;
            log.tau = zeros(capacity * nq)?;
            log.ee_pose = zeros(capacity * 16)?;
            log.ee_twist = zeros(capacity * 6)?;
            log.contact_wrench = zeros(capacity * 6)?;
            log.ft = zeros(capacity * 6)?;
            log.energy = zeros(capacity)?;
            log.reference = zeros(capacity * nref)?;
            log.error = zeros(capacity * nerr)?;
        }
        Ok(log)
    }

    /// A log with `self`'s content, sizes and widths and no rows (no buffers).
    pub fn empty_like(&self) -> Log {
        Log { content: self.content, nq: self.nq, nref: self.nref, nerr: self.nerr, ..Log::default() }
    }

    /// Rows allocated.
    pub fn capacity(&self) -> usize {
        self.t.len()
    }

    /// Row `i` of a `rows x width` buffer.
    #[inline]
    pub fn row(buf: &[Real], width: usize, i: usize) -> &[Real] {
        &buf[i * width..(i + 1) * width]
    }

    #[inline]
    pub(crate) fn row_mut(buf: &mut [Real], width: usize, i: usize) -> &mut [Real] {
        &mut buf[i * width..(i + 1) * width]
    }

    /// Fills the derived rows `start..rows` (ee pose and twist of frame `ee`, energy) from the recorded
    /// states, with one velocity pass per row: `T = sum_i 1/2 v_i^T I_i v_i + sum_k 1/2 armature_k qd_k^2`,
    /// `V = -g . sum_i (R_i h_i + m_i p_i)`, the twist `X_world_from_joint v_j` moved to the frame's
    /// origin. Allocates nothing.
    /// A state-only log ([`LogContent::State`]) has nothing to derive.
    pub fn finish(&mut self, model: &Model, data: &mut Data, ee: usize, start: usize) {
        if self.content == LogContent::State {
            return;
        }
        let nq = self.nq;
        for i in start..self.rows {
            let q = &self.q[i * nq..(i + 1) * nq];
            let qd = &self.qd[i * nq..(i + 1) * nq];
            algo::forward_velocity(model, data, q, qd);
            self.derive_row(model, data, ee, i);
        }
    }

    /// Fills derived row `i` (see [`Log::finish`]) from the joint placements `data.world_from_joint` and
    /// twists `data.v` already at row `i`'s state (as `forward_velocity` or forward dynamics leave them).
    pub(crate) fn derive_row(&mut self, model: &Model, data: &Data, ee: usize, i: usize) {
        let nq = self.nq;
        let fj = model.frames[ee].joint;
        let qd = &self.qd[i * nq..(i + 1) * nq];
        let mut ke = 0.0;
        let mut moment = crate::math::Vec3::zeros();
        for j in 1..model.njoints() {
            let inertia = &model.inertias[j];
            ke += inertia.kinetic_energy(&data.v[j]);
            let x = &data.world_from_joint[j];
            moment += x.rot * inertia.h + x.trans * inertia.mass;
        }
        for k in 0..nq {
            ke += 0.5 * model.armature[k] * qd[k] * qd[k];
        }
        let pose = algo::frame_placement(model, data, ee);
        let v_spatial = data.world_from_joint[fj].act_motion(&data.v[fj]);
        let v = algo::spatial_to_reference(&v_spatial, &pose, Reference::World);
        pose.write_row_major(Self::row_mut(&mut self.ee_pose, 16, i));
        let tw = Self::row_mut(&mut self.ee_twist, 6, i);
        tw[..3].copy_from_slice(v.lin.as_slice());
        tw[3..].copy_from_slice(v.ang.as_slice());
        self.energy[i] = ke - model.gravity.dot(&moment);
    }
}

/// The machine's physical memory (bytes) from `/proc/meminfo` (Linux), read once; `None` elsewhere.
fn physical_memory() -> Option<u128> {
    static MEM: std::sync::OnceLock<Option<u128>> = std::sync::OnceLock::new();
    *MEM.get_or_init(|| {
        let text = std::fs::read_to_string("/proc/meminfo").ok()?;
        let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
        let kb: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb * 1024)
    })
}
