//! The muscle-driven parts of `dmocc solve`, `check` and `compare`.
use super::output::{with_criterion, write_trajectory_csv};
use super::peer_nlp::PeerFiles;
use super::progress::{install_interrupt_handler, Progress};
use super::{exit, status_code};
use dmocc::ocp::checks::residuals_in;
use dmocc::ocp::criteria::criterion_by_name;
use dmocc::ocp::muscle_driven::solve::{midpoint_states, residual_summary};
use dmocc::ocp::muscle_driven::{
    default_start, solve_muscle_driven_with, MuscleDrivenNlp, MuscleDrivenProblem, MuscleQuantity,
    MuscleSolution, MuscleTerm,
};
use dmocc::ocp::Criterion;
use dmocc::report::SolutionFile;
use dmocc::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// (name, torque or kinematic term and its weight, muscle quantity, its weight).
pub type ComparedCriterion = (
    &'static str,
    Option<(&'static str, f64)>,
    MuscleQuantity,
    f64,
);

/// The muscle criteria that `dmocc compare` solves on a muscle-driven scenario: (name,
/// torque or kinematic term and its weight, excitation or activation term and its weight).
pub const COMPARED: [ComparedCriterion; 4] = [
    ("min_excitation", None, MuscleQuantity::Excitation, 1.0),
    ("min_activation", None, MuscleQuantity::Activation, 1.0),
    (
        "min_jerk+10min_excitation",
        Some(("min_jerk", 1.0)),
        MuscleQuantity::Excitation,
        10.0,
    ),
    (
        "min_kinetic_energy+1e-4min_excitation",
        Some(("min_kinetic_energy", 1.0)),
        MuscleQuantity::Excitation,
        1e-4,
    ),
];

/// `p` with the criterion torque_term + weight * muscle quantity.
pub fn with_muscle_criterion(
    p: &MuscleDrivenProblem,
    torque: Option<(&str, f64)>,
    quantity: MuscleQuantity,
    weight: f64,
) -> MuscleDrivenProblem {
    let mut q = p.clone();
    let point = q.base.target.first_point().cloned();
    q.base.criterion = Criterion {
        terms: match torque {
            Some((name, w)) => vec![(w, criterion_by_name(name, point.as_ref()).expect("known"))],
            None => vec![(0.0, Arc::new(dmocc::ocp::criteria::MinEffort))],
        },
    };
    let mut t = MuscleTerm::new(quantity);
    t.weight = weight;
    q.muscle_terms = vec![t];
    q
}

/// The muscle-driven problem of a compared criterion's name ([`COMPARED`]), if it is one.
pub fn compared_problem(p: &MuscleDrivenProblem, name: &str) -> Option<MuscleDrivenProblem> {
    COMPARED
        .iter()
        .find(|c| c.0 == name)
        .map(|&(_, torque, quantity, weight)| with_muscle_criterion(p, torque, quantity, weight))
}

/// Whether `name` is one of the muscle criteria of [`COMPARED`].
pub fn is_compared(name: &str) -> bool {
    COMPARED.iter().any(|c| c.0 == name)
}

/// Solves and writes DIR/solution.json and trajectory.csv; returns the file written. An
/// error is (exit code, message) with the codes of the torque-driven solve: a problem that
/// cannot be posed or an option Ipopt refuses is bad input (1, located in the file), another
/// Ipopt error and a file that cannot be written 9. A solve that fails (a non-finite
/// evaluation included) is no error: it writes its last point, and its status gives the code.
pub fn solve_and_write(
    s: &Scenario,
    p: &MuscleDrivenProblem,
    dir: &Path,
    label: &str,
    quiet: bool,
) -> Result<(MuscleSolution, SolutionFile), (u8, String)> {
    let mut progress = Progress::new(label, quiet);
    let result = solve_muscle_driven_with(
        p,
        None,
        &s.options.settings,
        s.options.transcription,
        &mut |r| progress.update(0, r),
    );
    progress.finish();
    let sol = result.map_err(|e| super::output::solve_error(s, &e))?;
    let other = |e: String| (exit::OTHER, e);
    std::fs::create_dir_all(dir)
        .map_err(|e| other(format!("{}: cannot create: {e}", dir.display())))?;
    let res = residuals_in(&p.base, s.options.transcription, &sol.solution.trajectory)
        .map_err(|e| other(e.to_string()))?;
    let mut file = SolutionFile::new(&s.name, &p.base, &sol.solution, &s.dof_names, res)
        .with_report(
            &p.base,
            &sol.solution.trajectory,
            s.report.options.clone(),
            &s.report.points,
        )
        .with_muscles(p, &sol);
    // The name the folder, the summary line and the report use.
    file.criterion = label.to_string();
    file.write(&dir.join("solution.json"))
        .map_err(|e| other(e.to_string()))?;
    write_trajectory_csv(&dir.join("trajectory.csv"), s, &sol.solution.trajectory)
        .map_err(|e| other(e.to_string()))?;
    Ok((sol, file))
}

fn summary(label: &str, sol: &MuscleSolution) {
    say!(
        "{label:<38} {:<20} objective {:>14.8e}  iterations {:>4}  time {:>7.3} s",
        sol.solution.status.to_string(),
        sol.solution.objective,
        sol.solution.iterations,
        sol.solution.solve_seconds
    );
    let ranges = fibre_ranges(sol);
    say!(
        "  fibre length l~ in [{:.3}, {:.3}] (of [0.2, 1.8]), velocity v~ in [{:.3}, {:.3}] (of [-1, 1]); residuals {}",
        ranges.0,
        ranges.1,
        ranges.2,
        ranges.3,
        sol.residuals
            .iter()
            .map(|(k, v)| format!("{k} {v:.1e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    say!(
        "  {}",
        dmocc::report::quality_summary::quality_line(&sol.solution.quality)
    );
    for w in &sol.solution.quality.warnings {
        say_err!("warning: {label}: {w}");
    }
}

/// The line of a solve stopped by a callback that failed (a non-finite value): exit 8,
/// as in the torque-driven solve.
fn evaluation_error(label: &str, sol: &MuscleSolution) {
    if let Some(e) = &sol.solution.error {
        say_err!("error: {label}: evaluation failed: {e}; wrote the last point evaluated");
    }
}

/// (min l~, max l~, min v~, max v~) along the solution.
pub fn fibre_ranges(sol: &MuscleSolution) -> (f64, f64, f64, f64) {
    let mut r = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in sol.midpoints.iter().flatten() {
        r.0 = r.0.min(s.fibre.length);
        r.1 = r.1.max(s.fibre.length);
        r.2 = r.2.min(s.fibre.velocity);
        r.3 = r.3.max(s.fibre.velocity);
    }
    r
}

/// Writes the default start of `p` (the one the solve starts from, [`default_start`]) as
/// DIR/guess.json: a muscle-driven solution file with status `initial_guess`, u_n, tau_n
/// (the muscles' net torque along the start), a_n, e_n, the muscle forces and fibre states
/// at the midpoints, the criteria's values and the residuals there.
pub fn write_guess(
    dir: &Path,
    s: &Scenario,
    p: &MuscleDrivenProblem,
    label: &str,
) -> Result<(), (u8, String)> {
    let (it, state) = default_start(p);
    let nlp = MuscleDrivenNlp::with_transcription(p.clone(), &it, &state, s.options.transcription)
        .map_err(|e| (exit::INPUT, super::output::problem_error(s, &e.to_string())))?;
    let x = nlp.start().to_vec();
    let objective = nlp.muscle_objective(&x) + nlp.skeleton_objective(&x);
    let sol = MuscleSolution {
        solution: super::solve::guess_solution(s, &p.base, label.to_string(), objective, it),
        midpoints: midpoint_states(p, &nlp.iterate(&x), &state),
        residuals: residual_summary(&nlp, &x),
        state,
    };
    let other = |e: String| (exit::OTHER, e);
    std::fs::create_dir_all(dir)
        .map_err(|e| other(format!("{}: cannot create: {e}", dir.display())))?;
    let res = residuals_in(&p.base, s.options.transcription, &sol.solution.trajectory)
        .map_err(|e| other(e.to_string()))?;
    let mut file =
        SolutionFile::new(&s.name, &p.base, &sol.solution, &s.dof_names, res).with_muscles(p, &sol);
    file.criterion = label.to_string();
    file.status = "initial_guess".into();
    file.write(&dir.join("guess.json"))
        .map_err(|e| other(e.to_string()))
}

/// `dmocc solve` on a muscle-driven scenario, with the scenario's criterion or the one
/// of [`COMPARED`] named `chosen`; `files` says which of the peer's files to write besides
/// the solution (guess.json and nlp_start.json before the solve, timings.json after it).
pub fn solve(
    s: &Scenario,
    p: &MuscleDrivenProblem,
    chosen: Option<&str>,
    out: Option<PathBuf>,
    quiet: bool,
    files: PeerFiles,
) -> u8 {
    let chosen_problem = chosen.and_then(|c| compared_problem(p, c));
    let p = chosen_problem.as_ref().unwrap_or(p);
    let name = chosen.map_or_else(|| p.criterion_name(), str::to_string);
    let dir = out.unwrap_or_else(|| super::default_out(&s.name).join(&name));
    let written = (if files.guess {
        write_guess(&dir, s, p, &name)
    } else {
        Ok(())
    })
    .and_then(|()| {
        if files.nlp {
            super::peer_nlp::write_muscle_nlp(&dir, s, p)
        } else {
            Ok(())
        }
    });
    if let Err((code, e)) = written {
        say_err!("error: {e}");
        return code;
    }
    install_interrupt_handler();
    match solve_and_write(s, p, &dir, &name, quiet) {
        Ok((sol, _)) => {
            summary(&name, &sol);
            say!("  wrote {}/solution.json and trajectory.csv", dir.display());
            evaluation_error(&s.file, &sol);
            let timings = super::peer_nlp::Timings::of(&sol.solution);
            match files.timings {
                true => match super::peer_nlp::write_timings(&dir, &timings) {
                    Ok(()) => status_code(sol.solution.status),
                    Err((code, e)) => {
                        say_err!("error: {e}");
                        code
                    }
                },
                false => status_code(sol.solution.status),
            }
        }
        Err((code, e)) => {
            say_err!("error: {e}");
            code
        }
    }
}

/// `dmocc check`'s lines on the muscles: fibre length at u_0 and the net passive torque
/// there.
pub fn check(s: &Scenario, p: &MuscleDrivenProblem) {
    let u0 = &p.base.initial.u;
    let zero = vec![0.0; u0.len()];
    say!(
        "muscles ({}; activation tau_a = {} s, tau_d = {} s, b = {}; excitations in [{}, {}], activations in [{}, {}]; criterion {}):",
        p.muscles.len(),
        p.muscles.activation.activation_time,
        p.muscles.activation.deactivation_time,
        p.muscles.activation.smoothness,
        p.excitation_bounds.0,
        p.excitation_bounds.1,
        p.activation_bounds.0,
        p.activation_bounds.1,
        p.criterion_name()
    );
    for m in &p.muscles.muscles {
        let (passive, fibre) = m.state(u0, &zero, 0.0);
        let arms: Vec<String> = m
            .path
            .moment_arms(u0)
            .iter()
            .zip(&s.dof_names)
            .map(|(r, n)| format!("{n} {r:+.4}"))
            .collect();
        say!(
            "  {:<6} F_max {:>7.1} N  l_opt {:.4} m  alpha0 {:.4} rad  moment arms at u_0 [m]: {}  l~(u_0) = {:.4}  passive force {:.4} N",
            m.name,
            m.max_isometric_force,
            m.optimal_fibre_length,
            m.pennation_at_optimal,
            arms.join(", "),
            fibre.length,
            passive
        );
    }
    let passive = p.muscles.net_force(u0, &zero, &vec![0.0; p.muscles.len()]);
    let static_torque = {
        let dynamics = dmocc::mechanics::ReducedDynamics::new(&p.base.system);
        let node = dmocc::mechanics::NodalKinematics::new(&p.base.system, u0);
        node.jacobian.tr_mul(&dynamics.potential_gradient)
    };
    say!(
        "  net passive muscle torque at u_0: ({}) N m; gravity torque there dV/du = ({}) N m",
        passive
            .iter()
            .map(|v| format!("{v:.6e}"))
            .collect::<Vec<_>>()
            .join(", "),
        static_torque
            .iter()
            .map(|v| format!("{v:.6e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if let Some(r) = &p.reserves {
        say!(
            "  reserves: |rho| <= {} N m, penalty weight {}",
            r.bound,
            r.weight
        );
    }
}

/// `dmocc compare` on a muscle-driven scenario: the torque-driven criteria on the skeleton
/// (with the scenario's torque bounds) and the muscle criteria of [`COMPARED`], or those of
/// them `chosen` names.
pub fn compare(
    s: &Scenario,
    p: &MuscleDrivenProblem,
    dir: &Path,
    chosen: Option<&[String]>,
    quiet: bool,
) -> (Vec<SolutionFile>, u8) {
    install_interrupt_handler();
    let mut files = Vec::new();
    let mut worst = exit::SUCCESS;
    let wanted = |name: &str| chosen.is_none_or(|c| c.iter().any(|x| x == name));
    let torque_driven: Vec<&str> = match chosen {
        Some(c) => c
            .iter()
            .map(String::as_str)
            .filter(|n| !COMPARED.iter().any(|m| m.0 == *n))
            .collect(),
        None => dmocc::ocp::PAPER_CRITERIA.to_vec(),
    };
    for name in torque_driven {
        let mut t = s.clone();
        match with_criterion(s, name) {
            Ok(c) => t.problem.criterion = c,
            Err(e) => {
                say_err!("error: {e}");
                return (files, exit::INPUT);
            }
        }
        let mut progress = Progress::new(name, quiet);
        let result = dmocc::ocp::solve::solve(&t.problem, None, &t.options, &mut |k, r| {
            progress.update(k, r)
        });
        progress.finish();
        match result
            .map_err(|e| super::output::solve_error(&t, &e))
            .and_then(|sol| {
                super::output::write_solution(&dir.join(name), &t, &sol)
                    .map(|f| (sol, f))
                    .map_err(|e| (exit::OTHER, e))
            }) {
            Ok((sol, f)) => {
                say!(
                    "{name:<38} {:<20} objective {:>14.8e}  iterations {:>4}  time {:>7.3} s  (torque-driven)",
                    sol.status.to_string(),
                    sol.objective,
                    sol.iterations,
                    sol.solve_seconds
                );
                if let Some(e) = &sol.error {
                    say_err!(
                        "error: {name}: evaluation failed: {e}; wrote the last point evaluated"
                    );
                }
                worst = worst.max(status_code(sol.status));
                files.push(f);
            }
            Err((code, e)) => {
                say_err!("error: {name}: {e}");
                worst = worst.max(code);
            }
        }
    }
    for (name, torque, quantity, weight) in COMPARED {
        if !wanted(name) {
            continue;
        }
        let q = with_muscle_criterion(p, torque, quantity, weight);
        match solve_and_write(s, &q, &dir.join(name), name, quiet) {
            Ok((sol, f)) => {
                summary(name, &sol);
                evaluation_error(name, &sol);
                worst = worst.max(status_code(sol.solution.status));
                files.push(f);
            }
            Err((code, e)) => {
                say_err!("error: {name}: {e}");
                worst = worst.max(code);
            }
        }
    }
    (files, worst)
}

/// The muscle figures written: (stem, SVG) of each, and the paths of the files.
pub type WrittenFigures = (Vec<(String, String)>, Vec<std::path::PathBuf>);

/// Writes the muscle figures of `files` (none when no solution has muscles) as
/// `dir/<stem>.svg` and `.png`; an error is (exit code, message).
pub fn write_figure_files(
    dir: &Path,
    files: &[SolutionFile],
) -> Result<WrittenFigures, (u8, String)> {
    let figures = dmocc::report::figures::muscles::muscle_figures(files)
        .map_err(|e| (exit::OTHER, e.to_string()))?;
    let mut paths = Vec::new();
    for (stem, svg) in &figures {
        let path = dir.join(format!("{stem}.svg"));
        std::fs::write(&path, svg).map_err(|e| {
            (
                exit::OTHER,
                format!("{}: cannot write: {e}", path.display()),
            )
        })?;
        paths.push(path);
        match dmocc::report::png::svg_to_png(svg) {
            Ok(png) => {
                let path = dir.join(format!("{stem}.png"));
                std::fs::write(&path, png).map_err(|e| {
                    (
                        exit::OTHER,
                        format!("{}: cannot write: {e}", path.display()),
                    )
                })?;
                paths.push(path);
            }
            Err(e) => say_err!("warning: {stem}: no PNG: {e}"),
        }
    }
    Ok((figures, paths))
}

/// Writes the muscle figures (SVG) into `dir` and appends them to `dir/report.html`.
pub fn write_figures(dir: &Path, files: &[SolutionFile]) -> u8 {
    let figures = match write_figure_files(dir, files) {
        Ok((f, _)) => f,
        Err((code, e)) => {
            say_err!("error: {e}");
            return code;
        }
    };
    let mut section = String::from("<h2>Muscles</h2>\n");
    for (_, svg) in &figures {
        section.push_str(&format!("<figure>{svg}</figure>\n"));
    }
    let report = dir.join("report.html");
    match std::fs::read_to_string(&report) {
        Ok(html) if html.contains("</body>") => {
            let html = html.replacen("</body>", &format!("{section}</body>"), 1);
            if let Err(e) = std::fs::write(&report, html) {
                say_err!("error: {}: cannot write: {e}", report.display());
                return exit::OTHER;
            }
        }
        _ => say_err!(
            "warning: {}: no report to add the muscle figures to",
            report.display()
        ),
    }
    say!(
        "wrote {} muscle figures into {} and its report.html",
        figures.len(),
        dir.display()
    );
    exit::SUCCESS
}
