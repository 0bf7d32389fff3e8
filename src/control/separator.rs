//! A PASF of either order behind one type, for the per-joint pipeline, or a user's own
//! separation filter ([`SeparationFilter`], e.g. a comb filter).

use super::error::ControlError;
use super::pasf::Pasf;
use super::pasf_high::PasfHigh;

/// A separation filter of one signal into its periodic and aperiodic parts, the role the
/// PASF plays in a joint's pipeline ([`crate::control::JointControl::with_separators`]).
pub trait SeparationFilter: std::fmt::Debug + Send {
    /// One sample `x`; `(periodic, aperiodic)`, in `x`'s unit.
    fn step(&mut self, x: f64) -> (f64, f64);
    /// The pipeline's convergence rate ρ (rad/s): `rho_startup` until `t_switch`, then `rho`
    /// (the PASF's, 1 and 0.01 rad/s by default). A filter without such a rate ignores it.
    fn set_rho(&mut self, _rho: f64) -> Result<(), ControlError> {
        Ok(())
    }
    /// Steady state of a constant `x` (all periodic): the angle before the first tick.
    fn fill(&mut self, x: f64);
    /// A copy of this filter, in its present state.
    fn box_clone(&self) -> Box<dyn SeparationFilter>;
}

impl Clone for Box<dyn SeparationFilter> {
    fn clone(&self) -> Self {
        self.box_clone()
    }
}

/// First-order PASF (order 1, exactly control.md's recursion) or m-th order PASF, or a
/// user's own separation filter.
// The variants differ in size, but a joint holds its separators once, for the whole run, and
// steps them every tick: boxing the larger one would only add an indirection to each step.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Separator {
    /// Order 1, eq. (4)-(6).
    First(Pasf),
    /// Order m >= 2, Butterworth per phase.
    High(PasfHigh),
    /// A user's own.
    Custom(Box<dyn SeparationFilter>),
}

impl Separator {
    /// PASF of `order` (1..=8), `period` (s), `rho` (rad/s) at `ts` (s).
    pub fn new(order: usize, period: f64, rho: f64, ts: f64) -> Result<Self, ControlError> {
        if order == 1 {
            Ok(Separator::First(Pasf::new(period, rho, ts)?))
        } else {
            Ok(Separator::High(PasfHigh::new(order, period, rho, ts)?))
        }
    }

    /// One sample; `(periodic, aperiodic)`.
    #[inline]
    pub fn step(&mut self, x: f64) -> (f64, f64) {
        match self {
            Separator::First(f) => f.step(x),
            Separator::High(f) => f.step(x),
            Separator::Custom(f) => f.step(x),
        }
    }

    /// Changes ρ (rad/s) while running.
    pub fn set_rho(&mut self, rho: f64) -> Result<(), ControlError> {
        match self {
            Separator::First(f) => f.set_rho(rho),
            Separator::High(f) => f.set_rho(rho),
            Separator::Custom(f) => f.set_rho(rho),
        }
    }

    /// Steady state of a constant `x`.
    pub fn fill(&mut self, x: f64) {
        match self {
            Separator::First(f) => f.fill(x),
            Separator::High(f) => f.fill(x),
            Separator::Custom(f) => f.fill(x),
        }
    }

    /// Current ρ (rad/s); NaN for a user's filter (it need not have one).
    pub fn rho(&self) -> f64 {
        match self {
            Separator::First(f) => f.rho(),
            Separator::High(f) => f.rho(),
            Separator::Custom(_) => f64::NAN,
        }
    }
}
