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
    /// The controller's reference, `rows x nref`.
    pub reference: Vec<Real>,
    /// The controller's error, `rows x nerr`.
    pub error: Vec<Real>,
    /// Steps in which each coordinate's command was clipped at its effort limit, `nq` (whole run).
    pub saturation_count: Vec<u64>,
    /// Steps in which each coordinate was beyond a position limit, `nq` (whole run).
    pub limit_count: Vec<u64>,
    /// Steps in which each coordinate exceeded its velocity limit, `nq` (whole run).
    pub velocity_count: Vec<u64>,
}

impl Log {
    /// An empty full log with room for `capacity` rows.
    pub fn with_capacity(nq: usize, capacity: usize, nref: usize, nerr: usize) -> Self {
        Self::with_content(nq, capacity, nref, nerr, LogContent::Full)
    }

    /// An empty log with room for `capacity` rows of `content` (the buffers it does not record are empty).
    pub fn with_content(nq: usize, capacity: usize, nref: usize, nerr: usize, content: LogContent) -> Self {
        if content == LogContent::State {
            return Log {
                content,
                nq,
                nref,
                nerr,
                t: vec![0.0; capacity],
                q: vec![0.0; capacity * nq],
                qd: vec![0.0; capacity * nq],
                saturation_count: vec![0; nq],
                limit_count: vec![0; nq],
                velocity_count: vec![0; nq],
                ..Log::default()
            };
        }
        Log {
            content,
            nq,
            nref,
            nerr,
            rows: 0,
            t: vec![0.0; capacity],
            q: vec![0.0; capacity * nq],
            qd: vec![0.0; capacity * nq],
            qdd: vec![0.0; capacity * nq],
            tau_cmd: vec![0.0; capacity * nq],
            tau: vec![0.0; capacity * nq],
            ee_pose: vec![0.0; capacity * 16],
            ee_twist: vec![0.0; capacity * 6],
            contact_wrench: vec![0.0; capacity * 6],
            ft: vec![0.0; capacity * 6],
            energy: vec![0.0; capacity],
            reference: vec![0.0; capacity * nref],
            error: vec![0.0; capacity * nerr],
            saturation_count: vec![0; nq],
            limit_count: vec![0; nq],
            velocity_count: vec![0; nq],
        }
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
