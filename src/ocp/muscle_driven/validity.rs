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

/// The smallest and largest v~ and l~ of one muscle over the midpoints, each with its
/// interval (the first on ties; a NaN is never an extreme: a non-finite state is the
/// evaluation's error to report, not this check's).
struct Extremes {
    v_min: (usize, f64),
    v_max: (usize, f64),
    l_min: (usize, f64),
    l_max: (usize, f64),
}

/// [`Extremes`] of muscle m over `midpoints[n][m]`, in one pass.
fn extremes(midpoints: &[Vec<MidpointState>], m: usize) -> Extremes {
    let mut e = Extremes {
        v_min: (0, f64::INFINITY),
        v_max: (0, f64::NEG_INFINITY),
        l_min: (0, f64::INFINITY),
        l_max: (0, f64::NEG_INFINITY),
    };
    for (n, s) in midpoints
        .iter()
        .enumerate()
        .filter_map(|(n, r)| Some((n, r.get(m)?)))
    {
        let (v, l) = (s.fibre.velocity, s.fibre.length);
        if v < e.v_min.1 {
            e.v_min = (n, v);
        }
        if v > e.v_max.1 {
            e.v_max = (n, v);
        }
        if l < e.l_min.1 {
            e.l_min = (n, l);
        }
        if l > e.l_max.1 {
            e.l_max = (n, l);
        }
    }
    e
}

/// One warning per muscle whose fibre leaves the valid ranges at some interval midpoint
/// (`midpoints[n][m]`, muscle m named `names[m]`), with the extreme value and where.
pub fn fibre_warnings(names: &[String], midpoints: &[Vec<MidpointState>]) -> Vec<String> {
    let mut out = Vec::new();
    for (m, name) in names.iter().enumerate() {
        let e = extremes(midpoints, m);
        if e.v_min.1 < VELOCITY_RANGE.0 {
            out.push(format!(
                "muscle {name}: fibre velocity v~ = {:.4} at interval {}, below {}: the force-velocity curve is negative there and the active fibre force pushes; the solution is not physical",
                e.v_min.1, e.v_min.0, VELOCITY_RANGE.0
            ));
        }
        if e.v_max.1 > VELOCITY_RANGE.1 {
            out.push(format!(
                "muscle {name}: fibre velocity v~ = {:.4} at interval {}, above {} (lengthening faster than v_max)",
                e.v_max.1, e.v_max.0, VELOCITY_RANGE.1
            ));
        }
        let outside = if e.l_min.1 < LENGTH_RANGE.0 {
            Some(e.l_min)
        } else {
            (e.l_max.1 > LENGTH_RANGE.1).then_some(e.l_max)
        };
        if let Some((n, l)) = outside {
            out.push(format!(
                "muscle {name}: fibre length l~ = {l:.4} at interval {n}, outside [{}, {}], where the force-length curves are extrapolated",
                LENGTH_RANGE.0, LENGTH_RANGE.1
            ));
        }
    }
    out
}
