//! Whether a muscle-driven solution stays where the muscle model is physical: the
//! normalised fibre velocity v~ in [-1, 1] and length l~ in [0.2, 1.8] (De Groote et al.
//! 2016). Below v~ = -1 the force-velocity curve f_V is negative, so the active fibre force
//! a f_L f_V pushes: an optimum there exploits the curve's extrapolation, not a muscle.
//! Outside the length range the curves are extrapolated beyond the data they were fitted
//! to.
use crate::actuation::MidpointState;

/// Valid normalised fibre lengths l~.
pub const LENGTH_RANGE: (f64, f64) = (0.2, 1.8);
/// Valid normalised fibre velocities v~ (shortening at v_max is -1).
pub const VELOCITY_RANGE: (f64, f64) = (-1.0, 1.0);

/// One warning per muscle whose fibre leaves the valid ranges at some interval midpoint
/// (`midpoints[n][m]`, muscle m named `names[m]`), with the extreme value and where.
pub fn fibre_warnings(names: &[String], midpoints: &[Vec<MidpointState>]) -> Vec<String> {
    let mut out = Vec::new();
    for (m, name) in names.iter().enumerate() {
        let along = || {
            midpoints
                .iter()
                .enumerate()
                .filter_map(|(n, row)| row.get(m).map(|s| (n, s.fibre)))
        };
        let (n_min, v_min) = along()
            .map(|(n, f)| (n, f.velocity))
            .fold((0, f64::INFINITY), min_of);
        let (n_max, v_max) = along()
            .map(|(n, f)| (n, -f.velocity))
            .fold((0, f64::INFINITY), min_of);
        let (n_short, l_min) = along()
            .map(|(n, f)| (n, f.length))
            .fold((0, f64::INFINITY), min_of);
        let (n_long, l_max) = along()
            .map(|(n, f)| (n, -f.length))
            .fold((0, f64::INFINITY), min_of);
        if v_min < VELOCITY_RANGE.0 {
            out.push(format!(
                "muscle {name}: fibre velocity v~ = {v_min:.4} at interval {n_min}, below {}: the force-velocity curve is negative there and the active fibre force pushes; the solution is not physical",
                VELOCITY_RANGE.0
            ));
        }
        if -v_max > VELOCITY_RANGE.1 {
            out.push(format!(
                "muscle {name}: fibre velocity v~ = {:.4} at interval {n_max}, above {} (lengthening faster than v_max)",
                -v_max, VELOCITY_RANGE.1
            ));
        }
        if l_min < LENGTH_RANGE.0 || -l_max > LENGTH_RANGE.1 {
            let (n, l) = if l_min < LENGTH_RANGE.0 {
                (n_short, l_min)
            } else {
                (n_long, -l_max)
            };
            out.push(format!(
                "muscle {name}: fibre length l~ = {l:.4} at interval {n}, outside [{}, {}], where the force-length curves are extrapolated",
                LENGTH_RANGE.0, LENGTH_RANGE.1
            ));
        }
    }
    out
}

/// The smaller (interval, value), the first on ties (a NaN value is never the smaller: a
/// non-finite state is the evaluation's error to report, not this check's).
fn min_of(a: (usize, f64), b: (usize, f64)) -> (usize, f64) {
    if b.1 < a.1 {
        b
    } else {
        a
    }
}
