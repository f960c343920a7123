//! The six muscle-tendon units of the index finger (MCP, PIP, DIP flexion), with constant
//! moment arms: the canonical muscle-driven finger of docs/muscle_finger.md.
use super::muscle::MuscleTendonUnit;
use super::path::MusclePath;
use super::set::MuscleSet;

/// (name, F_max \[N\], l_opt \[m\], alpha0 \[rad\], r_MCP, r_PIP, r_DIP \[m\]).
pub const INDEX_FINGER_MUSCLES: [(&str, f64, f64, f64, [f64; 3]); 6] = [
    ("FDP", 197.3, 0.0749, 0.1222, [0.0101, 0.0098, 0.0065]),
    ("FDS", 162.5, 0.0835, 0.1047, [0.0121, 0.0083, 0.0]),
    ("EDC", 48.8, 0.0700, 0.0524, [-0.0087, -0.0052, -0.0036]),
    ("EIP", 47.3, 0.0589, 0.1047, [-0.0092, -0.0065, -0.0027]),
    ("LUM", 12.6, 0.0660, 0.0209, [0.0031, -0.0035, 0.0]),
    ("UI", 84.0, 0.0150, 0.1606, [0.0036, -0.0025, 0.0]),
];

/// The canonical set: every fibre at its optimal length at u = 0, so
/// l_MT(u) - l_ts = l_opt cos(alpha0) - r . u.
pub fn index_finger_muscles() -> MuscleSet {
    let muscles = INDEX_FINGER_MUSCLES
        .iter()
        .map(|&(name, f, l, alpha, r)| {
            MuscleTendonUnit::new(
                name,
                f,
                l,
                alpha,
                MusclePath::ConstantMomentArms {
                    length_at_zero: l * alpha.cos(),
                    moment_arms: r.to_vec(),
                },
            )
        })
        .collect();
    MuscleSet::new(muscles, 3)
}
