//! Solvers for the path energy: exact Newton (default), and the paper's L-BFGS and
//! gradient descent, all minimising the same [`crate::energy`] functional, driven level by
//! level by the §3.3 [`ladder`](mod@ladder).

use serde::Serialize;

pub use ladder::{
    baseline, ladder, resting_nodes, solve, time_grid_estimate, work_estimate, work_plan, Progress, Solution,
    SolveOptions,
};
pub use scale::{MorphScale, Units};

/// Which optimiser minimises the path energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Exact-Hessian Newton with damping and a backtracking line search.
    Newton,
    /// Limited-memory BFGS (the paper's quasi-Newton method).
    Lbfgs,
    /// Steepest descent with a backtracking line search (the paper's gradient method).
    Gradient,
}

impl std::str::FromStr for Method {
    type Err = crate::MorphError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "newton" => Ok(Method::Newton),
            "lbfgs" => Ok(Method::Lbfgs),
            "gradient" => Ok(Method::Gradient),
            _ => Err(crate::MorphError::BadOption(format!("unknown method '{s}' (newton, lbfgs, gradient)"))),
        }
    }
}

/// How the first path is made before optimisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Init {
    /// The paper's §3.3: the linear blend at 2 steps, then the frame-doubling ladder.
    Linear,
    /// ARAP interpolation (Alexa et al. 2000) at the final step count, then one solve.
    Arap,
    /// A path given by the caller (a warm start, e.g. the previous solve while dragging),
    /// at the final step count, then one solve.
    Given,
}

impl std::str::FromStr for Init {
    type Err = crate::MorphError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "linear" => Ok(Init::Linear),
            "arap" => Ok(Init::Arap),
            _ => Err(crate::MorphError::BadOption(format!("unknown init '{s}' (linear, arap)"))),
        }
    }
}

/// Why an optimiser stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The convergence test passed.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// The line search could not decrease the energy any more (at machine precision).
    LineSearchFailed,
    /// Nothing to optimise (every node fixed).
    NoUnknowns,
    /// Newton: the gradient vanished at the problem's scale where the Hessian is not
    /// positive definite: a saddle (a uniform growth's linear blend under the paper's
    /// energy) or a flat valley. First-order optimal; no descent direction is shown.
    Stationary,
}

impl StopReason {
    /// The level passed a stop test: the optimum, a rigid motion, a stationary point, or
    /// nothing to solve.
    pub fn is_success(self) -> bool {
        matches!(self, StopReason::Converged | StopReason::NoUnknowns | StopReason::Stationary)
    }
}

/// One rung of the ladder (or the single ARAP-started solve).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LevelReport {
    /// Steps per key segment at this level.
    pub steps: usize,
    /// Frames in the whole path at this level.
    pub frames: usize,
    pub iterations: usize,
    /// Sparse Cholesky factorisations (Newton; failed ones included), 0 otherwise.
    pub factorizations: usize,
    /// Newton: conjugate-gradient iterations preconditioned by an earlier factorisation
    /// (steps solved without factoring), 0 otherwise.
    pub cg_iterations: usize,
    /// Newton: iterations of the re-timing of this level's start ([`retime`]), each one
    /// Hessian assembly; 0 otherwise.
    pub retime_iterations: usize,
    pub energy: f64,
    /// Euclidean norm of the gradient over the free coordinates at the end.
    pub gradient_norm: f64,
    pub time_ms: f64,
    pub stop: StopReason,
}

/// The whole solve: one entry per level, and a summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveReport {
    pub method: Method,
    pub init: Init,
    /// The step energy minimised (and every energy reported).
    pub energy: crate::energy::StepEnergy,
    pub levels: Vec<LevelReport>,
    /// Every level reached its convergence test.
    pub converged: bool,
    pub total_ms: f64,
    /// Per key segment: the largest step's largest nodal displacement ÷ the median step's
    /// (1 for even spacing; see [`crate::metrics::smoothness`]).
    pub smoothness: Vec<f64>,
    /// Per key segment: the nodes' path length ÷ their key-to-key distance (1 for
    /// straight motion; see [`crate::metrics::detour`]).
    pub detour: Vec<f64>,
    /// The smallest element area ÷ that element's area in key 0 over the whole path
    /// (below [`crate::metrics::COLLAPSE_RATIO`] the notes flag a near-collapse).
    pub smallest_area_ratio: f64,
    /// Free-text notes (e.g. a fallback that was taken).
    pub notes: Vec<String>,
}

pub mod budget;
pub mod cg;
pub mod continuation;
pub mod gradient;
pub mod ladder;
pub mod lbfgs;
pub mod newton;
pub mod objective;
pub mod ordering;
pub mod prolong;
pub mod retime;
pub mod scale;
pub mod split;
pub mod timegrid;

/// What an optimiser reports after each iteration (for progress and cancellation).
#[derive(Clone, Copy, Debug)]
pub struct IterInfo {
    pub iteration: usize,
    pub energy: f64,
    pub gradient_norm: f64,
}

/// Result of minimising one level.
#[derive(Clone, Copy, Debug)]
pub struct LevelOutcome {
    pub iterations: usize,
    pub energy: f64,
    pub gradient_norm: f64,
    pub stop: StopReason,
}
