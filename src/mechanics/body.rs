//! A rigid body in the director (rotationless) formulation.
//!
//! Its configuration is q = (phi, d_1, d_2, d_3) in R^12: phi the centre of mass and d_I
//! the body-fixed orthonormal directors along the principal axes. With the Euler tensor
//! E = 1/2 tr(J) I - J (principal values E_I), the kinetic energy is
//! T = 1/2 qdot^T M qdot with the constant mass matrix M = diag(m I3, E_1 I3, E_2 I3, E_3 I3).
use super::shape::{MassError, MassProperties, Matter, Shape};
use nalgebra::{Matrix3, Vector3};

/// Number of redundant coordinates of one body.
pub const BODY_COORDINATES: usize = 12;

/// A rigid body: mass, principal values of the Euler tensor, and where its principal
/// frame sits in its geometry frame.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// Name, unique within a system.
    pub name: String,
    /// Shape, where the body was made from one (for drawing and reach).
    pub shape: Option<Shape>,
    /// Mass m \[kg\].
    pub mass: f64,
    /// Principal values (E_1, E_2, E_3) of the Euler tensor \[kg m^2\].
    pub euler: Vector3<f64>,
    /// Centre of mass in the geometry frame \[m\].
    pub centre_of_mass: Vector3<f64>,
    /// Principal axes (columns) in the geometry frame: d_I = R e'_I with e'_I the
    /// columns of this matrix and R the rotation of the geometry frame.
    pub principal_axes: Matrix3<f64>,
}

impl RigidBody {
    /// A uniformly filled body of the given shape.
    pub fn from_shape(name: &str, shape: Shape, matter: Matter) -> Result<Self, MassError> {
        let props = shape.mass_properties(matter)?;
        let mut body = Self::from_mass_properties(name, &props)?;
        body.shape = Some(shape);
        Ok(body)
    }

    /// A body of given mass, centre of mass and inertia tensor (geometry frame).
    pub fn from_mass_properties(name: &str, props: &MassProperties) -> Result<Self, MassError> {
        let (principal_axes, euler) = props.principal()?;
        Ok(RigidBody {
            name: name.to_string(),
            shape: None,
            mass: props.mass,
            euler,
            centre_of_mass: props.centre_of_mass,
            principal_axes,
        })
    }

    /// Director-frame coordinates X of a point given in the geometry frame:
    /// x = phi + X_I d_I, X = A^T (x_geom - c).
    pub fn director_coordinates(&self, point: &Vector3<f64>) -> Vector3<f64> {
        self.principal_axes.transpose() * (point - self.centre_of_mass)
    }

    /// Director-frame coordinates of a direction given in the geometry frame: A^T a.
    pub fn director_direction(&self, direction: &Vector3<f64>) -> Vector3<f64> {
        self.principal_axes.transpose() * direction
    }

    /// The diagonal of the body's mass matrix, (m, m, m, E_1, E_1, E_1, E_2, .., E_3).
    pub fn mass_diagonal(&self) -> [f64; BODY_COORDINATES] {
        let mut d = [0.0; BODY_COORDINATES];
        for i in 0..3 {
            d[i] = self.mass;
            d[3 + i] = self.euler[0];
            d[6 + i] = self.euler[1];
            d[9 + i] = self.euler[2];
        }
        d
    }

    /// The inertia tensor about the centre of mass in director coordinates,
    /// J = diag(E_2 + E_3, E_1 + E_3, E_1 + E_2).
    pub fn principal_inertia(&self) -> Vector3<f64> {
        let e = &self.euler;
        Vector3::new(e[1] + e[2], e[0] + e[2], e[0] + e[1])
    }
}
