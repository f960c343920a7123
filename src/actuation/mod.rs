//! Muscle-tendon actuation, usable on any model of the mechanics layer.
//!
//! - [`curves`]: De Groote et al. (2016)'s active and passive force-length and
//!   force-velocity curves with OpenSim's constants;
//! - [`muscle`]: the rigid-tendon Hill unit (pennation at constant width, fibre damping),
//!   F = F_max (a f_L f_V + f_PE + beta v~) cos(alpha);
//! - [`path`]: muscle-tendon lengths l_MT(u) (constant moment arms or a polynomial) and
//!   the moment arms r = -dl_MT/du;
//! - [`activation`]: the smooth activation dynamics da/dt(e, a) with b, tau_a, tau_d;
//! - [`set`]: a [`MuscleSet`] giving the net generalised force sum_m r_m F_m and its exact
//!   first and second derivatives on an interval of the midpoint discretisation.
//!
//! Everything is generic over the mechanics' [`crate::mechanics::scalar::Real`], so exact
//! derivatives come from dual numbers run through the same code.
pub mod activation;
pub mod curves;
pub mod finger;
pub mod muscle;
pub mod path;
pub mod set;

pub use activation::ActivationDynamics;
pub use muscle::{FibreState, MuscleTendonUnit};
pub use path::{Monomial, MusclePath};
pub use set::{MidpointState, MuscleSet};
