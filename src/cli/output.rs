//! Loading scenarios with command-line overrides, warm starts, and writing results.
use super::Overrides;
use dmocc::ocp::checks::residuals_in;
use dmocc::ocp::criteria::{criterion_by_name, Criterion, CRITERION_NAMES};
use dmocc::ocp::solve::OcpSolution;
use dmocc::ocp::Iterate;
use dmocc::report::solution_file::write_atomically;
use dmocc::report::SolutionFile;
use dmocc::scenario::{self, Scenario};
use std::fmt::Write as _;
use std::path::Path;

/// Loads a scenario and applies the overrides; the error is ready to print.
pub fn load(path: &Path, criterion: Option<&str>, o: &Overrides) -> Result<Scenario, String> {
    let mut s = scenario::load(path).map_err(|e| e.to_string())?;
    if let Some(n) = o.intervals {
        if !(4..=1_000_000).contains(&n) {
            return Err(format!("--intervals {n}: N must be between 4 and 1000000"));
        }
        let estimate = scenario::limits::jacobian_estimate(&s.problem.system, n);
        if estimate > scenario::limits::MAX_JACOBIAN_NONZEROS {
            return Err(format!(
                "--intervals {n}: the NLP would have about {estimate:.2e} Jacobian non-zeros, more than the limit {:.0e} (fix: use fewer intervals; docs/scale.md)",
                scenario::limits::MAX_JACOBIAN_NONZEROS
            ));
        }
        s.problem.intervals = n;
        // The muscle-driven problem's skeleton too (it was converted before the override).
        if let Some(m) = s.muscles.as_mut() {
            m.base.intervals = n;
        }
    }
    if let Some(k) = o.starts {
        if !(1..=10_000).contains(&k) {
            return Err(format!("--starts {k}: give 1 to 10000 starts"));
        }
        s.options.starts = k;
    }
    if let Some(ls) = &o.linear_solver {
        dmocc::ipopt::linear_solver_availability(ls)
            .map_err(|why| format!("--linear-solver {ls}: {why}"))?;
        // The flag overrides the scenario's choice, wherever the file makes it.
        s.options
            .settings
            .options
            .retain(|(name, _)| name != "linear_solver");
        s.options.settings.linear_solver = Some(ls.clone());
    }
    if let Some(name) = criterion {
        s.problem.criterion = with_criterion(&s, name)?;
    }
    Ok(s)
}

/// The scenario's problem with another single criterion.
pub fn with_criterion(s: &Scenario, name: &str) -> Result<Criterion, String> {
    criterion_by_name(name, s.point.as_ref())
        .map(Criterion::single)
        .ok_or_else(|| {
            if CRITERION_NAMES.contains(&name) {
                format!("--criterion {name}: {}: the scenario has no body point for it (give [target] with body and position)", s.file)
            } else {
                format!("--criterion {name}: not a criterion; use one of {}", CRITERION_NAMES.join(", "))
            }
        })
}

/// A warm start from a solution file, resampled to the scenario's N when it differs
/// (u linear in time, tau sampled at the interval midpoints).
pub fn warm_start(s: &Scenario, path: &Path) -> Result<Iterate, String> {
    let f = SolutionFile::read(path).map_err(|e| e.to_string())?;
    let d = s.problem.dofs();
    if f.joints.len() != d {
        return Err(format!(
            "{}: field `joints`: the solution has {} joint angles, the scenario {d}",
            path.display(),
            f.joints.len()
        ));
    }
    let n = s.problem.intervals;
    let t_end = f.t[f.n];
    let sample_u = |t: f64| -> Vec<f64> {
        let x = (t / t_end * f.n as f64).clamp(0.0, f.n as f64);
        let k = (x.floor() as usize).min(f.n - 1);
        let a = x - k as f64;
        (0..d)
            .map(|i| (1.0 - a) * f.u[k][i] + a * f.u[k + 1][i])
            .collect()
    };
    let mut u: Vec<Vec<f64>> = (0..=n)
        .map(|k| sample_u(k as f64 / n as f64 * t_end))
        .collect();
    u[0] = s.problem.initial.u.clone();
    let tau = (0..n)
        .map(|k| {
            let x = ((k as f64 + 0.5) / n as f64 * f.n as f64).floor() as usize;
            f.tau[x.min(f.n - 1)].clone()
        })
        .collect();
    Ok(Iterate::new(&s.problem, u, tau))
}

/// Writes DIR/solution.json and DIR/trajectory.csv; returns the solution file.
pub fn write_solution(dir: &Path, s: &Scenario, sol: &OcpSolution) -> Result<SolutionFile, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let res = residuals_in(&s.problem, s.options.transcription, &sol.trajectory)
        .map_err(|e| e.to_string())?;
    let file = SolutionFile::new(&s.name, &s.problem, sol, &s.dof_names, res).with_report(
        &s.problem,
        &sol.trajectory,
        s.report.options.clone(),
        &s.report.points,
    );
    file.write(&dir.join("solution.json"))
        .map_err(|e| e.to_string())?;
    write_trajectory_csv(&dir.join("trajectory.csv"), s, &sol.trajectory)
        .map_err(|e| e.to_string())?;
    Ok(file)
}

/// trajectory.csv: one row per node: t, joint angles, torques (of the interval starting
/// there; empty at t_N), the target point, kinetic, potential and total energy.
pub fn write_trajectory_csv(
    path: &Path,
    s: &Scenario,
    it: &Iterate,
) -> Result<(), dmocc::report::SolutionFileError> {
    let system = &s.problem.system;
    let dynamics = dmocc::mechanics::ReducedDynamics::new(system);
    let momenta = it.momenta(&dynamics);
    let point = s.problem.target.first_point();
    let mut out = String::from("t");
    let units = dof_units(system);
    let field = super::sweep::csv_field;
    for (j, (unit, _)) in s.dof_names.iter().zip(&units) {
        let _ = write!(out, ",{}", field(&format!("{j}_{unit}")));
    }
    for (j, (_, unit)) in s.dof_names.iter().zip(&units) {
        let _ = write!(out, ",{}", field(&format!("tau_{j}_{unit}")));
    }
    if point.is_some() {
        out.push_str(",tip_x_m,tip_y_m,tip_z_m");
    }
    out.push_str(",kinetic_J,potential_J,energy_J\n");
    for (k, node) in it.nodes.iter().enumerate() {
        let _ = write!(out, "{}", k as f64 * it.dt);
        for v in &it.u[k] {
            let _ = write!(out, ",{v}");
        }
        for i in 0..s.dof_names.len() {
            match it.tau.get(k) {
                Some(t) => {
                    let _ = write!(out, ",{}", t[i]);
                }
                None => out.push(','),
            }
        }
        if let Some(p) = point {
            let x = p.position(node.q.as_slice());
            let _ = write!(out, ",{},{},{}", x[0], x[1], x[2]);
        }
        let mr = system.reduced_mass(node);
        let pk = nalgebra::DVector::from_column_slice(&momenta[k]);
        let kinetic = mr
            .cholesky()
            .map(|c| 0.5 * pk.dot(&c.solve(&pk)))
            .unwrap_or(f64::NAN);
        let v = system.potential(node.q.as_slice()) + system.spring_energy(&it.u[k]);
        let _ = writeln!(out, ",{kinetic},{v},{}", kinetic + v);
    }
    write_atomically(path, out.as_bytes())
}

/// The units of each degree of freedom and of its generalised force: (`m`, `N`) for the
/// translations of a free joint, (`rad`, `Nm`) for angles.
fn dof_units(system: &dmocc::mechanics::MultibodySystem) -> Vec<(&'static str, &'static str)> {
    let mut units = Vec::with_capacity(system.dofs());
    for joint in system.joints() {
        let translations = match joint.kind {
            dmocc::mechanics::JointKind::Free => 3,
            _ => 0,
        };
        for i in 0..joint.kind.dofs() {
            units.push(if i < translations {
                ("m", "N")
            } else {
                ("rad", "Nm")
            });
        }
    }
    units
}

/// The scenario's parameters for reports: (name, value) rows.
pub fn parameters(s: &Scenario) -> Vec<(String, String)> {
    let p = &s.problem;
    let mut rows = vec![
        ("scenario".to_string(), format!("{} ({})", s.name, s.file)),
        ("description".to_string(), s.description.clone()),
        (
            "time".to_string(),
            format!(
                "T = {} s, N = {}, dt = {} s",
                p.duration,
                p.intervals,
                p.dt()
            ),
        ),
        (
            "gravity".to_string(),
            format!("{:?} m/s^2", p.system.gravity.as_slice()),
        ),
    ];
    for b in p.system.bodies() {
        rows.push((
            format!("body {}", b.name),
            format!(
                "mass {:.6e} kg, E = ({:.4e}, {:.4e}, {:.4e}) kg m^2",
                b.mass, b.euler[0], b.euler[1], b.euler[2]
            ),
        ));
    }
    for (i, name) in s.dof_names.iter().enumerate() {
        let (lo, hi) = p.joint_bounds[i];
        let (tl, th) = p.torque_bounds[i];
        rows.push((
            format!("joint {name}"),
            format!(
                "[{:.1}, {:.1}] deg, torque [{tl}, {th}] N m, u_0 = {:.1} deg",
                lo.to_degrees(),
                hi.to_degrees(),
                p.initial.u[i].to_degrees()
            ),
        ));
    }
    for (i, (_, position)) in p.target.points().iter().enumerate() {
        rows.push((
            format!("target {}", i + 1),
            format!("{:?} m", position.as_slice()),
        ));
    }
    rows.push(("starts".to_string(), s.options.starts.to_string()));
    rows.push(("Ipopt tol".to_string(), s.options.settings.tol.to_string()));
    rows
}

/// The exit code and message of a solve that could not start: a problem the scenario
/// states but that cannot be solved (a target component or path constraint along a
/// direction the point never moves, an Ipopt option) is bad input, located in the file.
pub fn solve_error(s: &Scenario, e: &dmocc::ocp::solve::SolveError) -> (u8, String) {
    use dmocc::ocp::solve::SolveError;
    match e {
        SolveError::Problem(p) => (super::exit::INPUT, problem_error(s, &p.to_string())),
        SolveError::Ipopt(
            i @ (dmocc::ipopt::Error::InvalidOption { .. }
            | dmocc::ipopt::Error::InvalidSettings { .. }),
        ) => (
            super::exit::INPUT,
            format!("{}: field `solver.options`: {i}", s.file),
        ),
        SolveError::Ipopt(i) => (super::exit::OTHER, format!("{}: {i}", s.file)),
    }
}

/// A problem error (a [`dmocc::ocp::ProblemError`]'s text) with the scenario field it is
/// about, its line and column, and a fix.
pub fn problem_error(s: &Scenario, message: &str) -> String {
    let field_fix: Option<(String, String)> = if let Some(rest) =
        message.strip_prefix("path constraint ")
    {
        rest.split(':').next().and_then(|i| i.trim().parse::<usize>().ok()).map(|i| {
            (
                format!("path_constraints[{i}]"),
                "the point cannot move along this direction: move the bounds to include its value, or remove the constraint".to_string(),
            )
        })
    } else if message.starts_with("target component") {
        Some((
            if s.spec.targets.is_some() { "targets" } else { "target.position" }.to_string(),
            "set this component to the value the point has in every configuration (e.g. x = 0 for the planar finger)".to_string(),
        ))
    } else if message.starts_with("the redundant transcription") {
        Some((
            "solver.transcription".to_string(),
            "use transcription = \"reduced\", or a criterion and joints the redundant one supports"
                .to_string(),
        ))
    } else if message.starts_with("the multiplier transcription") {
        Some((
            "solver.transcription".to_string(),
            "use transcription = \"reduced\", or a problem the multiplier one supports (docs/scale.md)"
                .to_string(),
        ))
    } else {
        scale_source(s, message)
    };
    match field_fix {
        Some((field, fix)) => {
            let e = dmocc::scenario::ScenarioError::invalid(
                s.file.clone(),
                field,
                format!("{message} (fix: {fix})"),
            );
            match dmocc::scenario::input::read_text(
                Path::new(&s.file),
                dmocc::scenario::input::SCENARIO_LIMIT,
            ) {
                Ok(text) => e.located(&text).to_string(),
                Err(_) => e.to_string(),
            }
        }
        None => format!("{}: {message}", s.file),
    }
}

/// The field that sets a scale outside [`dmocc::ocp::problem::SCALE_RANGE`] (the message
/// of the transcription's scale check: `the reference torque is V ...`, `the system's
/// size is V ...`, `the criterion's scale is V ...`), and its fix.
///
/// The reference torque: when it is too large and the problem without gravity (or without
/// the joints' springs and dampers) has it in range, `gravity` (the stiffest or most
/// damped joint's `stiffness` or `damping`); else the masses, i.e. the heaviest body's
/// `density` or `mass` (the torque is proportional to the masses, and the heaviest body
/// sets it at both ends). The system's size: the body farthest from the origin or of the
/// largest radius of gyration at u_0 (its `shape`, or the joint that places it). The
/// criterion's scale: `criterion`.
fn scale_source(s: &Scenario, message: &str) -> Option<(String, String)> {
    use dmocc::ocp::{initial_guess::default_guess, Transcription};
    let value = |what: &str| -> Option<f64> {
        let rest = message.strip_prefix(what)?.strip_prefix(" is ")?;
        rest.split_whitespace().next()?.parse().ok()
    };
    let p = &s.problem;
    let sys = &p.system;
    let heaviest = || {
        let k = (0..sys.bodies().len())
            .max_by(|&a, &b| sys.bodies()[a].mass.total_cmp(&sys.bodies()[b].mass))?;
        let by_density = s.spec.bodies.get(k).is_some_and(|b| b.density.is_some());
        Some(if by_density {
            (
                format!("bodies[{k}].density"),
                "give the body's density in kg/m^3 (water: 1000)".to_string(),
            )
        } else {
            (
                format!("bodies[{k}].mass"),
                "give the body's mass in kg".to_string(),
            )
        })
    };
    if let Some(tau) = value("the reference torque") {
        // Whether the problem changed by `change` still has its reference torque refused.
        let refused = |change: &dyn Fn(&mut dmocc::ocp::OptimalControlProblem) -> bool| {
            let mut q = p.clone();
            if !change(&mut q) {
                return true;
            }
            let guess = default_guess(&q);
            matches!(Transcription::new(q, &guess), Err(e) if e.to_string().starts_with("the reference torque"))
        };
        if tau > 1.0 {
            let no_gravity = |q: &mut dmocc::ocp::OptimalControlProblem| {
                q.system.gravity = nalgebra::Vector3::zeros();
                true
            };
            if s.spec.gravity.is_some() && sys.gravity.norm() > 0.0 && !refused(&no_gravity) {
                return Some((
                    "gravity".to_string(),
                    "give the gravitational acceleration in m/s^2, e.g. [0.0, 0.0, -9.81]"
                        .to_string(),
                ));
            }
            if let Some(springs) = sys.springs() {
                let no_springs = |q: &mut dmocc::ocp::OptimalControlProblem| {
                    let zero = vec![0.0; springs.stiffness.len()];
                    let none = dmocc::mechanics::JointSprings {
                        stiffness: zero.clone(),
                        damping: zero,
                        rest: springs.rest.clone(),
                    };
                    match q.system.clone().with_springs(none) {
                        Ok(system) => {
                            q.system = system;
                            true
                        }
                        Err(_) => false,
                    }
                };
                if !refused(&no_springs) {
                    let per_second = 1.0 / p.duration;
                    let (i, stiff) = (0..springs.stiffness.len())
                        .map(|i| {
                            let (k, c) = (springs.stiffness[i], springs.damping[i] * per_second);
                            (i, k >= c, k.max(c))
                        })
                        .max_by(|a, b| a.2.total_cmp(&b.2))
                        .map(|(i, stiff, _)| (i, stiff))?;
                    let j = (0..sys.joints().len()).find(|&j| {
                        (sys.dof_offset(j)..sys.dof_offset(j) + sys.joints()[j].kind.dofs())
                            .contains(&i)
                    })?;
                    let local = i - sys.dof_offset(j);
                    let (key, unit) = if stiff {
                        ("stiffness", "N m/rad")
                    } else {
                        ("damping", "N m s/rad")
                    };
                    let spec = s.spec.joints.get(j);
                    let per_dof = spec.and_then(|js| {
                        if stiff {
                            js.stiffness.as_ref()
                        } else {
                            js.damping.as_ref()
                        }
                    });
                    let index = if matches!(per_dof, Some(dmocc::scenario::schema::PerDof::Many(_)))
                    {
                        format!("[{local}]")
                    } else {
                        String::new()
                    };
                    return Some((
                        format!("joints[{j}].{key}{index}"),
                        format!("give the joint's {key} in {unit}"),
                    ));
                }
            }
        }
        return heaviest();
    }
    if value("the system's size").is_some() {
        let guess = default_guess(p);
        let q = &guess.nodes.first()?.q;
        let (k, gyration) = sys
            .bodies()
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let e = &b.euler;
                let r = (2.0 * (e[0] + e[1] + e[2]) / b.mass).sqrt();
                let phi = nalgebra::Vector3::new(q[12 * k], q[12 * k + 1], q[12 * k + 2]).norm();
                (k, r >= phi, r.max(phi))
            })
            .max_by(|a, b| a.2.total_cmp(&b.2))
            .map(|(k, gyration, _)| (k, gyration))?;
        // Placed by a joint point the file gives, or by the bodies' lengths.
        let j = sys.joint_of_body(k);
        let placed = s.spec.joints.get(j).and_then(|js| {
            js.parent_point
                .map(|_| "parent_point")
                .or(js.child_point.map(|_| "child_point"))
        });
        return Some(match placed {
            Some(key) if !gyration => (
                format!("joints[{j}].{key}"),
                "give the joint's point in metres, at distances of the bodies' sizes".to_string(),
            ),
            _ => (
                format!("bodies[{k}].shape"),
                "give the bodies' dimensions in metres".to_string(),
            ),
        });
    }
    if value("the criterion's scale").is_some() {
        return Some((
            "criterion".to_string(),
            "weigh the criterion's terms so that the criterion is of order 1 at the start, or change masses, lengths and the duration".to_string(),
        ));
    }
    None
}
