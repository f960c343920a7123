//! `solution.json`: a solved (or failed) problem as docs/index_finger.md section 5 describes it.
//!
//! Numbers are written by serde_json's shortest round-trip formatting and read back with
//! its exact float parser, so every f64 reads back bit for bit. JSON has no NaN or
//! infinity: those are written as the strings `"NaN"`, `"inf"` and `"-inf"` (as Rust
//! prints them, and as trajectory.csv holds them) and read back as such; `null` (what
//! older versions wrote) reads as NaN. See [`numbers`].
use crate::ipopt::IterationRecord;
use crate::mechanics::BodyPoint;
use crate::ocp::checks::Residuals;
pub use crate::ocp::numbers;
use crate::ocp::solve::{evaluate_criteria, OcpSolution};
use crate::ocp::Iterate;
use crate::ocp::{OptimalControlProblem, CRITERION_NAMES};
use crate::report::model_data::{
    body_tracks, coordinate_kinds, point_track, potential_energies, target_tracks, BodyTrack,
    CoordinateKind, PointRole, PointTrack, ReportOptions,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

/// Why a solution file could not be read or written.
#[derive(Debug, Error)]
pub enum SolutionFileError {
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What happened.
        source: std::io::Error,
    },
    /// The JSON is malformed or a field is missing or of the wrong type.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: String,
        /// serde_json's message (names the field, line and column).
        message: String,
    },
    /// The arrays do not fit together.
    #[error("{path}: field `{field}`: {message}")]
    Inconsistent {
        /// The file.
        path: String,
        /// The field.
        field: String,
        /// What is wrong.
        message: String,
    },
}

/// One Ipopt iteration, as stored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Iteration.
    pub iteration: usize,
    /// Objective (as Ipopt reports it).
    #[serde(with = "numbers::one")]
    pub objective: f64,
    /// Primal infeasibility.
    #[serde(with = "numbers::one")]
    pub inf_pr: f64,
    /// Dual infeasibility.
    #[serde(with = "numbers::one")]
    pub inf_du: f64,
    /// Barrier parameter.
    #[serde(with = "numbers::one")]
    pub mu: f64,
    /// Whether in the restoration phase.
    pub restoration: bool,
}

/// What a multi-start found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Starts {
    /// Starts tried.
    pub tried: usize,
    /// Starts that converged.
    pub converged: usize,
    /// Starts that reached the best objective (1e-6 relative).
    pub reached_best: usize,
    /// Index of the best start (0 = default guess).
    pub best: usize,
    /// Objective of every start (null where it failed).
    pub objectives: Vec<Option<f64>>,
    /// Whether the multi-start was interrupted (Ctrl-C, SIGTERM) before every start ran:
    /// the result is the best of the starts tried, and a sweep solves the point again.
    #[serde(default)]
    pub interrupted: bool,
    /// Why the multi-start stopped before its last start by the early-stop rule
    /// (`--early-stop`, see README), if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_early: Option<String>,
}

/// The contents of `solution.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolutionFile {
    /// Scenario name.
    pub scenario: String,
    /// Criterion name.
    pub criterion: String,
    /// Ipopt's status (its name, e.g. `Solve_Succeeded`).
    pub status: String,
    /// Objective value of the criterion (without any tie-break term).
    #[serde(with = "numbers::one")]
    pub objective: f64,
    /// Ipopt iterations.
    pub iterations: usize,
    /// Wall time of the solve \[s\].
    #[serde(with = "numbers::one")]
    pub solve_seconds: f64,
    /// Time step \[s\].
    #[serde(with = "numbers::one")]
    pub dt: f64,
    /// Number of intervals N.
    #[serde(rename = "N")]
    pub n: usize,
    /// Names of the generalised coordinates (one per joint angle).
    pub joints: Vec<String>,
    /// Node times t_0..t_N \[s\].
    #[serde(with = "numbers::list")]
    pub t: Vec<f64>,
    /// u_0..u_N \[rad\], one row per node.
    #[serde(with = "numbers::rows")]
    pub u: Vec<Vec<f64>>,
    /// tau_0..tau_{N-1} \[N m\], one row per interval.
    #[serde(with = "numbers::rows")]
    pub tau: Vec<Vec<f64>>,
    /// Target point (fingertip) at every node \[m\] (empty without a point target).
    #[serde(with = "numbers::rows")]
    pub tip: Vec<Vec<f64>>,
    /// Every criterion's value on this solution.
    #[serde(with = "numbers::map")]
    pub criteria: BTreeMap<String, f64>,
    /// Discrete momenta pi_0..pi_N \[N m s\].
    #[serde(with = "numbers::rows")]
    pub momentum: Vec<Vec<f64>>,
    /// Kinetic energy 1/2 pi_n^T (P^T M P)^{-1} pi_n at every node \[J\].
    #[serde(with = "numbers::list")]
    pub kinetic_energy: Vec<f64>,
    /// Times of the tip jerk values (the centre t_{n+3/2} of each third difference) \[s\].
    #[serde(with = "numbers::list")]
    pub jerk_t: Vec<f64>,
    /// |j_n| of the tip, with rest nodes \[m/s^3\].
    #[serde(with = "numbers::list")]
    pub jerk: Vec<f64>,
    /// Constraint checks.
    pub residuals: Residuals,
    /// Multi-start summary.
    pub starts: Starts,
    /// Ipopt's iteration history of the best start.
    pub history: Vec<HistoryRow>,
    /// The evaluation error that stopped the solve, if any (then `status` is
    /// `Invalid_Number_Detected` and the trajectory the last point evaluated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The discretisation-quality section (work-energy balance, largest steps, replay,
    /// warnings); absent in files written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quality: Option<crate::ocp::Quality>,
    /// The grids of a refinement that ended on this solution (`--refine`), coarsest first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement: Option<Vec<crate::ocp::refine::RefineLevel>>,
    /// The check of the solve's scales at the solution (re-solves with the solution's own
    /// scales when they differed from the start's by more than a factor 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale_check: Option<crate::ocp::solve::ScaleCheck>,
    /// The first-order (KKT) residuals in physical units with the solution's own scales;
    /// absent in files written before it existed and for muscle-driven solutions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kkt: Option<crate::ocp::kkt_check::PhysicalKkt>,
    /// Muscle names, in order (muscle-driven problems only; then `tau` is the muscles' net
    /// joint torque plus reserves).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muscles: Option<Vec<String>>,
    /// Activations at the nodes, N+1 rows of M.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<Vec<Vec<f64>>>,
    /// Excitations per interval, N rows of M.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub e: Option<Vec<Vec<f64>>>,
    /// Muscle forces F_m at each interval's midpoint \[N\], N rows of M.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muscle_force: Option<Vec<Vec<f64>>>,
    /// Reserve torques \[N m\], N rows of d (only when reserves are on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reserve: Option<Vec<Vec<f64>>>,
    /// Normalised fibre lengths at the midpoints, N rows of M.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub norm_fibre_length: Option<Vec<Vec<f64>>>,
    /// Normalised fibre velocities at the midpoints, N rows of M.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub norm_fibre_velocity: Option<Vec<Vec<f64>>>,
    /// Largest residuals of the muscle rows: torque, activation, initial_activation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muscle_residuals: Option<BTreeMap<String, f64>>,
    /// The kind of every generalised coordinate (angle or length; empty in older files:
    /// every coordinate an angle).
    #[serde(default)]
    pub coordinate_kinds: Vec<CoordinateKind>,
    /// The skeleton of every body at every node (for snapshots and animations).
    #[serde(default)]
    pub bodies: Vec<BodyTrack>,
    /// The paths of the target points and of the body points the scenario names.
    #[serde(default)]
    pub points: Vec<PointTrack>,
    /// Potential energy (gravity and springs) at every node \[J\].
    #[serde(default)]
    pub potential_energy: Vec<f64>,
    /// The scenario's report options (`[report]`).
    #[serde(default)]
    pub report: ReportOptions,
}

impl SolutionFile {
    /// The solution file of a solved problem.
    pub fn new(
        scenario: &str,
        problem: &OptimalControlProblem,
        solution: &OcpSolution,
        joint_names: &[String],
        residuals: Residuals,
    ) -> Self {
        let it = &solution.trajectory;
        let n = it.intervals();
        let dt = it.dt;
        let tip: Vec<Vec<f64>> = match problem.target.first_point() {
            Some(point) => it
                .nodes
                .iter()
                .map(|node| point.position(node.q.as_slice()).as_slice().to_vec())
                .collect(),
            None => Vec::new(),
        };
        let (jerk_t, jerk) = match problem.target.first_point() {
            Some(point) => {
                let js = crate::ocp::criteria::point_jerks(point, it);
                (
                    (0..js.len()).map(|k| (k as f64 - 0.5) * dt).collect(),
                    js.iter().map(|j| j.norm()).collect(),
                )
            }
            None => (Vec::new(), Vec::new()),
        };
        // The momenta of the solution's own transcription (a redundant solution's controls
        // act through the director-built null space).
        let momentum = solution.momenta(problem);
        let kinetic_energy = momentum
            .iter()
            .zip(&it.nodes)
            .map(|(p, node)| {
                let mr = problem.system.reduced_mass(node);
                let p = nalgebra::DVector::from_column_slice(p);
                let w = mr
                    .cholesky()
                    .map(|c| c.solve(&p))
                    .unwrap_or_else(|| p.clone());
                0.5 * p.dot(&w)
            })
            .collect();
        SolutionFile {
            scenario: scenario.to_string(),
            criterion: solution.criterion.clone(),
            status: solution.status.to_string(),
            objective: solution.objective,
            iterations: solution.iterations,
            solve_seconds: solution.solve_seconds,
            dt,
            n,
            joints: joint_names.to_vec(),
            t: (0..=n).map(|k| k as f64 * dt).collect(),
            u: it.u.clone(),
            tau: it.tau.clone(),
            tip,
            criteria: evaluate_criteria(problem, it, &CRITERION_NAMES)
                .into_iter()
                .collect(),
            momentum,
            kinetic_energy,
            jerk_t,
            jerk,
            residuals,
            starts: Starts {
                tried: solution.starts.tried,
                converged: solution.starts.converged,
                reached_best: solution.starts.reached_best,
                best: solution.starts.best,
                objectives: solution
                    .starts
                    .objectives
                    .iter()
                    .map(|o| o.is_finite().then_some(*o))
                    .collect(),
                interrupted: solution.starts.interrupted,
                stopped_early: None,
            },
            history: solution.history.iter().map(history_row).collect(),
            error: solution.error.clone(),
            quality: Some(solution.quality.clone()),
            refinement: None,
            scale_check: Some(solution.scale_check.clone()),
            kkt: solution
                .kkt
                .stationarity
                .is_finite()
                .then(|| solution.kkt.clone()),
            muscles: None,
            a: None,
            e: None,
            muscle_force: None,
            reserve: None,
            norm_fibre_length: None,
            norm_fibre_velocity: None,
            muscle_residuals: None,
            coordinate_kinds: coordinate_kinds(&problem.system),
            bodies: body_tracks(&problem.system, it),
            points: target_tracks(problem, it),
            potential_energy: potential_energies(&problem.system, it),
            report: ReportOptions::default(),
        }
    }

    /// The file with the scenario's report options and the paths of the body points it
    /// names (`points`: (name, point) pairs) added.
    pub fn with_report(
        mut self,
        problem: &OptimalControlProblem,
        trajectory: &Iterate,
        options: ReportOptions,
        points: &[(String, BodyPoint)],
    ) -> Self {
        for (name, point) in points {
            self.points.push(point_track(
                &problem.system,
                name,
                PointRole::Named,
                point,
                None,
                trajectory,
            ));
        }
        self.report = options;
        self
    }

    /// Writes the file atomically (a temporary file renamed into place).
    pub fn write(&self, path: &Path) -> Result<(), SolutionFileError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| SolutionFileError::Format {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        write_atomically(path, text.as_bytes())
    }

    /// Reads and checks a solution file.
    pub fn read(path: &Path) -> Result<Self, SolutionFileError> {
        let text = crate::scenario::input::read_text(path, crate::scenario::input::DATA_LIMIT)
            .map_err(|source| SolutionFileError::Io {
                path: path.display().to_string(),
                source,
            })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and checks the text of a solution file; `path` names it in errors.
    pub fn parse(text: &str, path: &str) -> Result<Self, SolutionFileError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let file: SolutionFile = serde_json::from_str(text).map_err(|e| {
            let field = top_level_field_at(text, e.line(), e.column());
            SolutionFileError::Format {
                path: path.to_string(),
                message: match field {
                    // A field missing from the file's own object is reported at its
                    // closing brace, after the last key: that key is not the culprit.
                    // (One missing inside a nested object is reported at that object's
                    // brace, and the nested object's key is the right name.)
                    Some(f) if !names(&e.to_string(), &f, text, e.line(), e.column()) => {
                        format!("field `{f}`: {e}")
                    }
                    _ => e.to_string(),
                },
            }
        })?;
        file.check(path)?;
        Ok(file)
    }

    fn check(&self, path: &str) -> Result<(), SolutionFileError> {
        let bad = |field: &str, message: String| SolutionFileError::Inconsistent {
            path: path.to_string(),
            field: field.to_string(),
            message,
        };
        let d = self.joints.len();
        if d == 0 {
            return Err(bad(
                "joints",
                "is empty: a solution has one name per joint angle".into(),
            ));
        }
        if self.n == 0 {
            return Err(bad(
                "N",
                "is 0: a trajectory has at least one interval".into(),
            ));
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(bad(
                "dt",
                format!("must be a positive finite time step, got {}", self.dt),
            ));
        }
        if self.t.len() != self.n + 1 {
            return Err(bad(
                "t",
                format!("has {} entries, N + 1 = {}", self.t.len(), self.n + 1),
            ));
        }
        if self.u.len() != self.n + 1 || self.u.iter().any(|r| r.len() != d) {
            return Err(bad(
                "u",
                format!("needs N + 1 = {} rows of {d}", self.n + 1),
            ));
        }
        if self.tau.len() != self.n || self.tau.iter().any(|r| r.len() != d) {
            return Err(bad("tau", format!("needs N = {} rows of {d}", self.n)));
        }
        if !self.tip.is_empty()
            && (self.tip.len() != self.n + 1 || self.tip.iter().any(|r| r.len() != 3))
        {
            return Err(bad(
                "tip",
                format!("needs N + 1 = {} rows of 3", self.n + 1),
            ));
        }
        let t_rows: Vec<Vec<f64>> = self.t.iter().map(|&t| vec![t]).collect();
        for (field, rows) in [
            ("t", &t_rows),
            ("u", &self.u),
            ("tau", &self.tau),
            ("tip", &self.tip),
        ] {
            if let Some((k, v)) = first_non_finite(rows) {
                return Err(bad(
                    field,
                    format!(
                        "row {k} holds {v}: the trajectory must be finite (was the file edited?)"
                    ),
                ));
            }
        }
        // The node times t_k = k dt (to rounding): increasing from 0, as dt says.
        let tol = 1e-9 * self.dt * (self.n as f64).max(1.0);
        if let Some(k) = (0..=self.n).find(|&k| (self.t[k] - k as f64 * self.dt).abs() > tol) {
            return Err(bad(
                "t",
                format!(
                    "t[{k}] = {} is not k dt = {} (the node times are 0, dt, 2 dt, ..., N dt with dt = {})",
                    self.t[k],
                    k as f64 * self.dt,
                    self.dt
                ),
            ));
        }
        if !self.momentum.is_empty()
            && (self.momentum.len() != self.n + 1 || self.momentum.iter().any(|r| r.len() != d))
        {
            return Err(bad(
                "momentum",
                format!("needs N + 1 = {} rows of {d}", self.n + 1),
            ));
        }
        if !self.kinetic_energy.is_empty() && self.kinetic_energy.len() != self.n + 1 {
            return Err(bad(
                "kinetic_energy",
                format!(
                    "has {} entries, N + 1 = {}",
                    self.kinetic_energy.len(),
                    self.n + 1
                ),
            ));
        }
        if self.jerk.len() != self.jerk_t.len() {
            return Err(bad(
                "jerk",
                format!(
                    "has {} entries, `jerk_t` {}",
                    self.jerk.len(),
                    self.jerk_t.len()
                ),
            ));
        }
        if self.starts.best > self.starts.tried.max(1)
            || self.starts.reached_best > self.starts.tried.max(1)
        {
            return Err(bad(
                "starts",
                "`best` and `reached_best` cannot exceed `tried`".into(),
            ));
        }
        Ok(())
    }
}

/// Whether serde's message already names the right field: it names `field`, or it is a
/// field missing from the file's own object (reported at its closing brace, after the
/// last key `field`, which is not the culprit).
fn names(message: &str, field: &str, text: &str, line: usize, column: usize) -> bool {
    message.contains(&format!("`{field}`"))
        || (message.starts_with("missing field") && at_the_end(text, line, column))
}

/// Whether the 1-based (line, column) position is the text's last non-blank character
/// (the closing brace of the top-level object).
fn at_the_end(text: &str, line: usize, column: usize) -> bool {
    let trimmed = text.trim_end();
    let last_line = trimmed.lines().count();
    let last_column = trimmed.lines().last().map_or(0, |l| l.chars().count());
    line == last_line.max(1) && column == last_column
}

/// The first row index and value of `rows` that is not finite.
fn first_non_finite(rows: &[Vec<f64>]) -> Option<(usize, f64)> {
    rows.iter()
        .enumerate()
        .find_map(|(k, r)| r.iter().find(|v| !v.is_finite()).map(|&v| (k, v)))
}

/// The top-level field of a JSON object whose value contains the position (1-based line
/// and column, as serde_json reports them): the last key read at depth 1 before it.
fn top_level_field_at(text: &str, line: usize, column: usize) -> Option<String> {
    let offset: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum::<usize>()
        + column.saturating_sub(1);
    let bytes = text.as_bytes();
    let (mut depth, mut i, mut key, mut last_string) = (0usize, 0usize, None, None);
    while i < bytes.len().min(offset + 1) {
        match bytes[i] {
            b'"' => {
                let start = i + 1;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                last_string = text.get(start..i.min(bytes.len())).map(str::to_string);
            }
            b':' if depth == 1 => key = last_string.take(),
            b'{' | b'[' => depth += 1,
            b'}' | b']' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    key
}

fn history_row(r: &IterationRecord) -> HistoryRow {
    HistoryRow {
        iteration: r.iteration,
        objective: r.objective,
        inf_pr: r.inf_pr,
        inf_du: r.inf_du,
        mu: r.mu,
        restoration: r.restoration,
    }
}

/// Writes `bytes` to a temporary file beside `path` and renames it into place, so that a
/// crash never leaves a half-written file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SolutionFileError> {
    let io = |source| SolutionFileError::Io {
        path: path.display().to_string(),
        source,
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    // On any failure (a full disk, `path` a directory) the temporary file is removed.
    let written = std::fs::write(&tmp, bytes).and_then(|_| std::fs::rename(&tmp, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(io)
}
