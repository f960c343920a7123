//! Mass properties of rigid bodies from their shapes.
//!
//! Every shape is described in its *geometry frame*: its axis of symmetry (if any) is the
//! frame's second axis e_2, and the shape extends from the frame's origin along +e_2.
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use thiserror::Error;

/// A rigid body's shape, in its geometry frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Solid circular cylinder of `length` along e_2 and `radius`, from the origin to
    /// `length` e_2.
    Cylinder {
        /// Length along e_2 \[m\].
        length: f64,
        /// Radius \[m\].
        radius: f64,
    },
    /// Solid circular cone of `length` along e_2, with its base (of `radius`) at the
    /// origin and its apex at `length` e_2 (`apex_first = false`), or the other way
    /// round (`apex_first = true`).
    Cone {
        /// Height along e_2 \[m\].
        length: f64,
        /// Radius of the base \[m\].
        radius: f64,
        /// Whether the apex (not the base) is at the origin.
        apex_first: bool,
    },
    /// Solid box with edge lengths `size` = (a1, a2, a3) along e_1, e_2, e_3, spanning
    /// \[-a1/2, a1/2\] x \[0, a2\] x \[-a3/2, a3/2\].
    Box {
        /// Edge lengths \[m\].
        size: [f64; 3],
    },
    /// Solid sphere of `radius`, centred at the origin.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
}

/// How much matter a body has: a density (the mass follows from the shape's volume) or a
/// mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Matter {
    /// Uniform density \[kg/m^3\].
    Density(f64),
    /// Total mass \[kg\], spread uniformly.
    Mass(f64),
}

/// Mass, centre of mass and inertia tensor of a body, in its geometry frame.
#[derive(Clone, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass m \[kg\].
    pub mass: f64,
    /// Centre of mass in the geometry frame \[m\].
    pub centre_of_mass: Vector3<f64>,
    /// Inertia tensor J about the centre of mass, in the geometry frame \[kg m^2\].
    pub inertia: Matrix3<f64>,
}

/// Why mass properties are not physical.
#[derive(Debug, Error, PartialEq)]
pub enum MassError {
    /// A length, radius, mass or density is not positive and finite.
    #[error("{what} must be positive and finite, got {value}")]
    NotPositive {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The inertia tensor is not symmetric positive definite or breaks the triangle
    /// inequality J_i <= J_j + J_k.
    #[error("inertia tensor is not physical: {0}")]
    Inertia(String),
}

fn positive(what: &'static str, value: f64) -> Result<f64, MassError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MassError::NotPositive { what, value })
    }
}

impl Shape {
    /// Volume \[m^3\].
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        match *self {
            Shape::Cylinder { length, radius } => PI * radius * radius * length,
            Shape::Cone { length, radius, .. } => PI * radius * radius * length / 3.0,
            Shape::Box { size } => size[0] * size[1] * size[2],
            Shape::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
        }
    }

    /// The point of the shape farthest along +e_2 from the origin (the distal end), in the
    /// geometry frame.
    pub fn distal_end(&self) -> Vector3<f64> {
        match *self {
            Shape::Cylinder { length, .. } | Shape::Cone { length, .. } => {
                Vector3::new(0.0, length, 0.0)
            }
            Shape::Box { size } => Vector3::new(0.0, size[1], 0.0),
            Shape::Sphere { radius } => Vector3::new(0.0, radius, 0.0),
        }
    }

    /// Checks that every dimension is positive and finite.
    pub fn validate(&self) -> Result<(), MassError> {
        match *self {
            Shape::Cylinder { length, radius } | Shape::Cone { length, radius, .. } => {
                positive("length", length)?;
                positive("radius", radius)?;
            }
            Shape::Box { size } => {
                for s in size {
                    positive("box edge", s)?;
                }
            }
            Shape::Sphere { radius } => {
                positive("radius", radius)?;
            }
        }
        Ok(())
    }

    /// Mass properties of the uniformly filled shape.
    ///
    /// - cylinder: m = rho pi r^2 l, c = l/2 e_2, J_2 = m r^2/2, J_1 = J_3 = m (3 r^2 + l^2)/12;
    /// - cone: m = rho pi r^2 l/3, c = l/4 e_2 from the base, J_2 = 3 m r^2/10,
    ///   J_1 = J_3 = 3 m r^2/20 + 3 m l^2/80;
    /// - box: m = rho a1 a2 a3, c = a2/2 e_2, J_i = m (a_j^2 + a_k^2)/12;
    /// - sphere: m = rho 4/3 pi r^3, c = 0, J_i = 2 m r^2/5.
    pub fn mass_properties(&self, matter: Matter) -> Result<MassProperties, MassError> {
        self.validate()?;
        let mass = match matter {
            Matter::Density(rho) => positive("density", rho)? * self.volume(),
            Matter::Mass(m) => positive("mass", m)?,
        };
        let m = mass;
        let (centre_of_mass, diag) = match *self {
            Shape::Cylinder {
                length: l,
                radius: r,
            } => {
                let j_perp = m * (3.0 * r * r + l * l) / 12.0;
                (
                    Vector3::new(0.0, l / 2.0, 0.0),
                    Vector3::new(j_perp, m * r * r / 2.0, j_perp),
                )
            }
            Shape::Cone {
                length: l,
                radius: r,
                apex_first,
            } => {
                let j_perp = 3.0 * m * r * r / 20.0 + 3.0 * m * l * l / 80.0;
                let c = if apex_first { 0.75 * l } else { 0.25 * l };
                (
                    Vector3::new(0.0, c, 0.0),
                    Vector3::new(j_perp, 0.3 * m * r * r, j_perp),
                )
            }
            Shape::Box { size: [a, b, c] } => (
                Vector3::new(0.0, b / 2.0, 0.0),
                Vector3::new(
                    m * (b * b + c * c) / 12.0,
                    m * (a * a + c * c) / 12.0,
                    m * (a * a + b * b) / 12.0,
                ),
            ),
            Shape::Sphere { radius: r } => (Vector3::zeros(), Vector3::repeat(0.4 * m * r * r)),
        };
        Ok(MassProperties {
            mass,
            centre_of_mass,
            inertia: Matrix3::from_diagonal(&diag),
        })
    }
}

impl MassProperties {
    /// Mass properties given directly: mass, centre of mass and inertia tensor about the
    /// centre of mass (all in the geometry frame), checked for physical sense.
    pub fn given(
        mass: f64,
        centre_of_mass: Vector3<f64>,
        inertia: Matrix3<f64>,
    ) -> Result<Self, MassError> {
        positive("mass", mass)?;
        if !centre_of_mass.iter().all(|c| c.is_finite()) {
            return Err(MassError::Inertia("centre of mass is not finite".into()));
        }
        let props = MassProperties {
            mass,
            centre_of_mass,
            inertia,
        };
        props.principal()?;
        Ok(props)
    }

    /// Principal axes and principal values of the Euler tensor E = 1/2 tr(J) I - J.
    ///
    /// Returns (A, (E_1, E_2, E_3)) with the columns of the rotation A the principal axes in
    /// the geometry frame. A diagonal J keeps A = I (the order of the axes is kept).
    pub fn principal(&self) -> Result<(Matrix3<f64>, Vector3<f64>), MassError> {
        let j = &self.inertia;
        if !j.iter().all(|v| v.is_finite()) {
            return Err(MassError::Inertia("entries are not finite".into()));
        }
        let asym = (j - j.transpose()).abs().max();
        if asym > 1e-12 * j.abs().max().max(f64::MIN_POSITIVE) {
            return Err(MassError::Inertia("tensor is not symmetric".into()));
        }
        let off = j[(0, 1)].abs() + j[(0, 2)].abs() + j[(1, 2)].abs();
        let (axes, values) = if off == 0.0 {
            (Matrix3::identity(), j.diagonal())
        } else {
            let eig = SymmetricEigen::new(*j);
            let mut a = eig.eigenvectors;
            if a.determinant() < 0.0 {
                a.column_mut(2).neg_mut();
            }
            (a, eig.eigenvalues)
        };
        for i in 0..3 {
            let (a, b, c) = (values[i], values[(i + 1) % 3], values[(i + 2) % 3]);
            if a <= 0.0 {
                return Err(MassError::Inertia(format!(
                    "principal moment {a} is not positive"
                )));
            }
            if a > (b + c) * (1.0 + 1e-12) {
                return Err(MassError::Inertia(format!(
                    "principal moment {a} exceeds the sum {b} + {c} of the other two"
                )));
            }
        }
        let trace_half = 0.5 * values.sum();
        let euler = Vector3::new(
            (trace_half - values[0]).max(0.0),
            (trace_half - values[1]).max(0.0),
            (trace_half - values[2]).max(0.0),
        );
        Ok((axes, euler))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cylinder_euler_tensor_matches_the_spec() {
        let (l, r, rho) = (0.0466, 0.01, 1100.0);
        let p = Shape::Cylinder {
            length: l,
            radius: r,
        }
        .mass_properties(Matter::Density(rho))
        .unwrap();
        let m = rho * std::f64::consts::PI * r * r * l;
        assert_relative_eq!(p.mass, m, max_relative = 1e-15);
        let (_, e) = p.principal().unwrap();
        assert_relative_eq!(e[0], m * r * r / 4.0, max_relative = 1e-13);
        assert_relative_eq!(e[1], m * l * l / 12.0, max_relative = 1e-13);
        assert_relative_eq!(e[2], m * r * r / 4.0, max_relative = 1e-13);
    }

    #[test]
    fn cone_euler_tensor_matches_the_spec() {
        let (l, r) = (0.0184, 0.008);
        let p = Shape::Cone {
            length: l,
            radius: r,
            apex_first: false,
        }
        .mass_properties(Matter::Mass(2.0))
        .unwrap();
        let (_, e) = p.principal().unwrap();
        assert_relative_eq!(e[0], 3.0 * 2.0 * r * r / 20.0, max_relative = 1e-13);
        assert_relative_eq!(e[1], 3.0 * 2.0 * l * l / 80.0, max_relative = 1e-13);
        assert_relative_eq!(p.centre_of_mass[1], l / 4.0);
    }

    #[test]
    fn rotated_inertia_gives_principal_axes() {
        let j = Matrix3::new(2.0, 0.5, 0.0, 0.5, 2.0, 0.0, 0.0, 0.0, 3.0);
        let p = MassProperties::given(1.0, Vector3::zeros(), j).unwrap();
        let (a, e) = p.principal().unwrap();
        let jd = a.transpose() * j * a;
        assert!((jd - Matrix3::from_diagonal(&jd.diagonal())).abs().max() < 1e-12);
        assert_relative_eq!(e.sum(), 0.5 * j.trace(), max_relative = 1e-12);
    }

    #[test]
    fn unphysical_inertia_is_rejected() {
        let j = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0));
        assert!(MassProperties::given(1.0, Vector3::zeros(), j).is_err());
        let bad = Shape::Cylinder {
            length: -1.0,
            radius: 1.0,
        };
        assert!(bad.mass_properties(Matter::Density(1.0)).is_err());
    }
}
