//! Muscle-tendon actuation, usable on any model of the mechanics layer.
//!
//! # The model
//!
//! A muscle-tendon unit ([`MuscleTendonUnit`], [`muscle`]) is a rigid-tendon Hill model:
//! its path ([`path`], [`MusclePath`]) gives the muscle-tendon length without the tendon
//! slack length, x(u) = l_MT(u) - l_ts (constant moment arms, x = l_0 - r . u, or a
//! polynomial in u), and the moment arms r = -dx/du. The fibre has constant width
//! w = l_opt sin(alpha0): l_M = sqrt(x^2 + w^2), cos(alpha) = x / l_M, normalised length
//! l~ = l_M / l_opt and velocity v~ = xdot cos(alpha) / v_max (v_max = 10 l_opt/s). The
//! tendon force is
//!
//! F = F_max (a f_L(l~) f_V(v~) + f_PE(l~) + beta v~) cos(alpha),
//!
//! with De Groote et al. (2016)'s active force-length f_L, force-velocity f_V and passive
//! f_PE curves and OpenSim's constants ([`curves`]), the fibre damping beta = 0.01 and
//! the activation a. The generalised force on the coordinates is Q = r(u) F (virtual
//! work). Activations follow De Groote's smooth first-order dynamics ([`activation`],
//! [`ActivationDynamics`]): da/dt = \[(f + 1/2)/(tau_a (1/2 + 3/2 a)) + (1/2 + 3/2 a)
//! (1/2 - f)/tau_d\] (e - a), f = 1/2 tanh(b (e - a)), with the excitation e
//! (tau_a = 15 ms, tau_d = 60 ms, b = 10 by default).
//!
//! # In the optimal control problem
//!
//! A [`MuscleSet`] ([`set`]) gives the net force sum_m r_m F_m on an interval of the
//! midpoint discretisation (at u_{n+1/2}, du = (u_{n+1} - u_n)/dt, a_{n+1/2}) with its
//! exact first and second derivatives. [`crate::ocp::muscle_driven`] ties it to the torque
//! transcription: the rows tau_n - sum_m r_m F_m - rho_n = 0 (rho optional reserves), the
//! midpoint activation rows (a_{n+1} - a_n)/dt = da/dt(e_n, a_{n+1/2}) and a_0 = e_0, with
//! the criteria min_excitation and min_activation. The canonical six-muscle index finger
//! is [`finger::index_finger_muscles`] (docs/muscle_finger.md). Everything is generic over
//! the mechanics' [`crate::mechanics::scalar::Real`], so exact derivatives come from dual
//! numbers run through the same code.
//!
//! ```
//! use dmocc::actuation::curves::{active_force_length, passive_force_length};
//! use dmocc::actuation::{MusclePath, MuscleTendonUnit};
//!
//! // A flexor of 100 N with l_opt = 5 cm and no pennation, 1 cm moment arm on one joint,
//! // its fibre at the optimal length at u = 0.
//! let path = MusclePath::ConstantMomentArms { length_at_zero: 0.05, moment_arms: vec![0.01] };
//! let m = MuscleTendonUnit::new("flexor", 100.0, 0.05, 0.0, path);
//! // Fully active and isometric at the optimal length: F = F_max (f_L(1) f_V(0) + f_PE(1))
//! // with f_V(0) = 1 (De Groote's f_L(1) is 1 to 1e-3; the passive force adds about 2 %).
//! let (force, fibre) = m.state(&[0.0], &[0.0], 1.0);
//! assert!((fibre.length - 1.0).abs() < 1e-15 && fibre.velocity == 0.0);
//! let expected = 100.0 * (active_force_length(1.0) + passive_force_length(1.0));
//! assert!((force - expected).abs() < 1e-12 * expected, "{force} {expected}");
//! assert!((1.0..1.03).contains(&(force / 100.0)), "{force}");
//! // Its torque on the joint is r F.
//! let q = m.generalised_force(&[0.0], &[0.0], 1.0);
//! assert!((q[0] - 0.01 * force).abs() < 1e-15);
//! ```
pub mod activation;
pub mod curves;
pub mod finger;
pub mod interval_derivatives;
pub mod muscle;
pub mod path;
pub mod set;

pub use activation::ActivationDynamics;
pub use muscle::{FibreState, MuscleTendonUnit};
pub use path::{Monomial, MusclePath};
pub use set::{MidpointState, MuscleSet};
