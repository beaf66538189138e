//! The one error type of armkit. Bad input returns one of these; a bug panics; an expected numerical
//! outcome (an IK that did not converge) is a value, not an error.

/// Every way an armkit call can reject its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A URDF document could not be turned into a model.
    #[error("URDF error at {element}: {message}")]
    Urdf {
        /// The element (e.g. `joint 'panda_joint1'` or `line 12`) where the problem is.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// A model description (DH table, builder call) is inconsistent.
    #[error("model error at {element}: {message}")]
    Model {
        /// The element (e.g. `DH row 3`, `link 'tool'`) where the problem is.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// An input has the wrong length or shape.
    #[error("{what}: expected {expected}, got {got}")]
    Shape {
        /// Which input.
        what: String,
        /// The expected size or shape, in words (e.g. `length 7`).
        expected: String,
        /// What was given.
        got: String,
    },
    /// An input contains NaN or infinity.
    #[error("{what} contains a non-finite value at index {index}")]
    NonFinite {
        /// Which input.
        what: String,
        /// The first offending flat index.
        index: usize,
    },
    /// A frame, joint or link name that the model does not have.
    #[error("unknown {kind} '{name}'{hint}")]
    UnknownName {
        /// `frame`, `joint` or `link`.
        kind: &'static str,
        /// The name given.
        name: String,
        /// A suggestion such as ` (known: a, b, c)`.
        hint: String,
    },
    /// A value outside its admissible range (a seed outside joint limits, a non-SE(3) matrix).
    #[error("invalid {what}: {message}")]
    Invalid {
        /// Which input.
        what: String,
        /// Why it is not acceptable.
        message: String,
    },
    /// An output (a simulation log, a batch) would not fit in memory: refused before allocating.
    #[error("{what} would need {bytes} bytes, more than can be allocated{hint}")]
    OutOfMemory {
        /// What would be allocated.
        what: String,
        /// The estimated size (bytes; `u128::MAX` when even the estimate overflows).
        bytes: u128,
        /// How to make it smaller, e.g. ` (record fewer rows: record_every, record="state")`.
        hint: String,
    },
    /// The operation is not supported for this model (e.g. a floating joint, or a geometry with no
    /// closed-form inverse kinematics).
    #[error("not supported: {0}")]
    Unsupported(String),
    /// A simulation could not go on: its controller failed or returned a non-finite torque, or the state
    /// diverged. What was simulated before `t` stays valid (the simulator keeps its log up to there).
    #[error("simulation stopped at t = {t} s (step {step}){}: {message}", joint_suffix(.joint))]
    Simulation {
        /// Simulated time of the failure (s).
        t: f64,
        /// Index of the step that failed (0 = the first step of the run).
        step: u64,
        /// The coordinate (index into `q`) and its joint's name, when one joint is to blame.
        joint: Option<(usize, String)>,
        /// What went wrong.
        message: String,
    },
}

fn joint_suffix(joint: &Option<(usize, String)>) -> String {
    match joint {
        Some((k, name)) => format!(" at joint {k} '{name}'"),
        None => String::new(),
    }
}

/// The result type of armkit.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A [`Error::Shape`] for a vector of the wrong length.
    pub fn length(what: &str, expected: usize, got: usize) -> Self {
        Error::Shape { what: what.into(), expected: format!("length {expected}"), got: format!("length {got}") }
    }
    /// A [`Error::Invalid`].
    pub fn invalid(what: &str, message: impl Into<String>) -> Self {
        Error::Invalid { what: what.into(), message: message.into() }
    }
}

/// Checks that a slice has the expected length and only finite entries.
pub fn check_vector(what: &str, x: &[f64], expected: usize) -> Result<()> {
    if x.len() != expected {
        return Err(Error::length(what, expected, x.len()));
    }
    check_finite(what, x)
}

/// Checks that every entry is finite.
pub fn check_finite(what: &str, x: &[f64]) -> Result<()> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite { what: what.into(), index }),
        None => Ok(()),
    }
}
