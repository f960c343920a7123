//! The fingertip path against a logarithmic spiral (docs/index_finger.md section 4, the paper's Table 2).
//!
//! Polar coordinates in the y-z plane with the pole at the MCP joint centre (the origin):
//! r = sqrt(y^2 + z^2), theta = atan2(z, y) (measured from +y towards +z), unwrapped along
//! the nodes so that theta never jumps by 2 pi. The reference spiral of a path passes
//! through its start (r_0, theta_0) and its end (r_N, theta_N):
//! r_s(theta) = r_0 exp(b (theta - theta_0)), b = ln(r_N / r_0) / (theta_N - theta_0).
//!
//! Definitions of the metrics (the paper leaves them open):
//! - radial difference at node n: |r_n - r_s(theta_n)| \[m\]; the mean and the maximum over
//!   all nodes n = 0..N are reported (the end nodes contribute 0 by construction);
//! - slope difference at node n: |D r_n - D r_s(theta_n)| \[m/rad\], where D is the same
//!   finite-difference derivative in theta applied to both the path's radii and the
//!   spiral's radii at the path's angles: central differences
//!   (f_{n+1} - f_{n-1}) / (theta_{n+1} - theta_{n-1}) at interior nodes, one-sided
//!   differences at n = 0 and n = N. Differentiating both the same way makes a path that
//!   is a logarithmic spiral give exactly zero (up to rounding). Nodes whose difference
//!   quotient has |delta theta| <= [`MIN_DELTA_THETA`] (the tip does not move around the
//!   pole there, e.g. at rest) are left out of the mean; [`SpiralMetrics::slope_nodes`]
//!   says how many nodes counted.
use thiserror::Error;

/// Smallest |delta theta| \[rad\] of a difference quotient that counts for the slope metric.
pub const MIN_DELTA_THETA: f64 = 1e-9;

/// Why the spiral metrics of a path are undefined.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SpiralError {
    /// Fewer than two nodes.
    #[error("tip path has {0} nodes, needs at least 2")]
    TooFewNodes(usize),
    /// A row is not (x, y, z).
    #[error("tip row {node} has {len} entries, needs 3 (x, y, z)")]
    BadRow {
        /// The node.
        node: usize,
        /// Its length.
        len: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("tip row {0} holds a non-finite coordinate")]
    NonFinite(usize),
    /// The tip is at the pole, where theta is undefined.
    #[error("tip at node {0} is at the pole (r = 0): theta undefined")]
    ZeroRadius(usize),
    /// Start and end have the same polar angle, so the spiral is undefined.
    #[error("theta_N = theta_0 = {0} rad: the spiral through start and end is undefined")]
    DegenerateAngle(f64),
    /// The path does not move around the pole at all (no slope can be formed).
    #[error("no node has |delta theta| > {MIN_DELTA_THETA} rad for the slope")]
    NoSlope,
}

/// The comparison of one fingertip path with its logarithmic spiral.
#[derive(Clone, Debug, PartialEq)]
pub struct SpiralMetrics {
    /// Radius of the start \[m\].
    pub r0: f64,
    /// Polar angle of the start \[rad\].
    pub theta0: f64,
    /// Radius of the end \[m\].
    pub rn: f64,
    /// Polar angle of the end (unwrapped) \[rad\].
    pub thetan: f64,
    /// Growth rate b = ln(r_N / r_0) / (theta_N - theta_0) \[1/rad\].
    pub b: f64,
    /// Mean over nodes of |r_n - r_s(theta_n)| \[m\].
    pub mean_radial_difference: f64,
    /// Mean over nodes of |D r_n - D r_s(theta_n)| \[m/rad\] (see the module doc).
    pub mean_slope_difference: f64,
    /// Max over nodes of |r_n - r_s(theta_n)| \[m\].
    pub max_radial_difference: f64,
    /// Number of nodes that counted for the slope mean.
    pub slope_nodes: usize,
    /// |r_n - r_s(theta_n)| at every node \[m\].
    pub radial_differences: Vec<f64>,
}

impl SpiralMetrics {
    /// r_s(theta) of the reference spiral \[m\].
    pub fn spiral_radius(&self, theta: f64) -> f64 {
        self.r0 * (self.b * (theta - self.theta0)).exp()
    }

    /// `count` (>= 2) points (y, z) of the reference spiral from theta_0 to theta_N \[m\].
    pub fn spiral_points(&self, count: usize) -> Vec<(f64, f64)> {
        let count = count.max(2);
        (0..count)
            .map(|k| {
                let th = self.theta0 + (self.thetan - self.theta0) * k as f64 / (count - 1) as f64;
                let r = self.spiral_radius(th);
                (r * th.cos(), r * th.sin())
            })
            .collect()
    }
}

/// Polar coordinates (r, theta) of the tip rows in the y-z plane, theta unwrapped.
pub fn polar_path(tip: &[Vec<f64>]) -> Result<Vec<(f64, f64)>, SpiralError> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(tip.len());
    for (n, row) in tip.iter().enumerate() {
        if row.len() != 3 {
            return Err(SpiralError::BadRow {
                node: n,
                len: row.len(),
            });
        }
        if row.iter().any(|v| !v.is_finite()) {
            return Err(SpiralError::NonFinite(n));
        }
        let (y, z) = (row[1], row[2]);
        let r = y.hypot(z);
        if r == 0.0 {
            return Err(SpiralError::ZeroRadius(n));
        }
        let mut th = z.atan2(y);
        if let Some(&(_, prev)) = out.last() {
            let two_pi = 2.0 * std::f64::consts::PI;
            th += two_pi * ((prev - th) / two_pi).round();
        }
        out.push((r, th));
    }
    Ok(out)
}

/// The spiral metrics of a fingertip path (rows (x, y, z) in metres, one per node).
pub fn spiral_metrics(tip: &[Vec<f64>]) -> Result<SpiralMetrics, SpiralError> {
    if tip.len() < 2 {
        return Err(SpiralError::TooFewNodes(tip.len()));
    }
    let polar = polar_path(tip)?;
    let n = polar.len() - 1;
    let (r0, theta0) = polar[0];
    let (rn, thetan) = polar[n];
    if thetan == theta0 {
        return Err(SpiralError::DegenerateAngle(theta0));
    }
    let b = (rn / r0).ln() / (thetan - theta0);
    let spiral = |th: f64| r0 * (b * (th - theta0)).exp();
    let rs: Vec<f64> = polar.iter().map(|&(_, th)| spiral(th)).collect();
    let radial_differences: Vec<f64> = polar
        .iter()
        .zip(&rs)
        .map(|(&(r, _), s)| (r - s).abs())
        .collect();
    let mean_radial_difference = radial_differences.iter().sum::<f64>() / (n + 1) as f64;
    let max_radial_difference = radial_differences.iter().fold(0.0f64, |a, &d| a.max(d));
    let mut slope_sum = 0.0;
    let mut slope_nodes = 0;
    for k in 0..=n {
        let (a, c) = match k {
            0 => (0, 1),
            k if k == n => (n - 1, n),
            k => (k - 1, k + 1),
        };
        let dth = polar[c].1 - polar[a].1;
        if dth.abs() <= MIN_DELTA_THETA {
            continue;
        }
        let path_slope = (polar[c].0 - polar[a].0) / dth;
        let spiral_slope = (rs[c] - rs[a]) / dth;
        slope_sum += (path_slope - spiral_slope).abs();
        slope_nodes += 1;
    }
    if slope_nodes == 0 {
        return Err(SpiralError::NoSlope);
    }
    Ok(SpiralMetrics {
        r0,
        theta0,
        rn,
        thetan,
        b,
        mean_radial_difference,
        mean_slope_difference: slope_sum / slope_nodes as f64,
        max_radial_difference,
        slope_nodes,
        radial_differences,
    })
}
