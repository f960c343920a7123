//! The scalar type the mechanics is written in.
//!
//! Every kinematic and dynamic function is generic over [`Real`], so that the same code
//! runs on `f64` and on num-dual's dual numbers (`Dual64`, `HyperDual64`, ...): forward
//! automatic differentiation gives exact first and second derivatives.
use num_dual::DualNum;

/// A real number or a dual number over `f64`.
pub trait Real: DualNum<Primitive = f64> + Copy + nalgebra::Scalar {}

impl<T: DualNum<Primitive = f64> + Copy + nalgebra::Scalar> Real for T {}

/// The constant `c` as a `T`.
#[inline]
pub fn constant<T: Real>(c: f64) -> T {
    T::from(c)
}
