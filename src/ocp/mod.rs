//! ocp layer.
