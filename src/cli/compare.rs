//! `dmocc compare`: the four criteria of the paper, solved and compared.
use super::jobs::{note_early_stop, run_groups, worker_args, Group, JobsArgs, Outcome};
use super::output::{load, with_criterion, write_solution};
use super::progress::{install_interrupt_handler, interrupted, Progress};
use super::{exit, status_code, Overrides};
use dmocc::ocp::multipliers::MULTIPLIER_CRITERIA;
use dmocc::ocp::multistart::solve_multi;
use dmocc::ocp::redundant::REDUNDANT_CRITERIA;
use dmocc::ocp::solve::TranscriptionKind;
use dmocc::ocp::PAPER_CRITERIA;
use dmocc::report::SolutionFile;
use std::path::PathBuf;

/// Arguments of `dmocc compare`.
#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// The scenario file (TOML); its criterion is replaced by each compared one.
    scenario: PathBuf,
    /// Output folder (default out/<scenario name>): DIR/<criterion>/solution.json, ...
    #[arg(long)]
    out: Option<PathBuf>,
    /// The criteria to compare (default the paper's four; on a muscle-driven scenario also
    /// its muscle criteria: min_excitation, min_activation, min_jerk+10min_excitation,
    /// min_kinetic_energy+1e-4min_excitation).
    #[arg(long, value_delimiter = ',', value_parser = compared_criterion_arg)]
    criteria: Option<Vec<String>>,
    /// Refine every criterion's solution as `dmocc solve --refine` does (grids of 2N, 4N,
    /// ... until the objective changes by less than REL_TOL and the quality is clean);
    /// each folder holds the finest solution with its sequence of grids.
    #[arg(long, value_name = "REL_TOL", num_args = 0..=1, default_missing_value = "1e-3")]
    refine: Option<f64>,
    #[command(flatten)]
    overrides: Overrides,
    #[command(flatten)]
    jobs: JobsArgs,
}

/// A name `--criteria` takes: a criterion of dmocc's (as `--criterion`), or one of the
/// muscle-driven comparison's criteria ([`super::muscles::COMPARED`]).
pub(super) fn compared_criterion_arg(s: &str) -> Result<String, String> {
    if super::muscles::COMPARED.iter().any(|c| c.0 == s) {
        return Ok(s.to_string());
    }
    super::criterion_arg(s).map_err(|e| {
        let muscles: Vec<&str> = super::muscles::COMPARED.iter().map(|c| c.0).collect();
        format!(
            "{e} (or, on a muscle-driven scenario, {})",
            muscles.join(", ")
        )
    })
}

/// Runs `dmocc compare`.
pub fn run(a: CompareArgs) -> u8 {
    if let Some(tol) = a.refine {
        if !(tol.is_finite() && tol > 0.0) {
            say_err!("error: --refine {tol}: give a positive relative change, e.g. 1e-3");
            return exit::USAGE;
        }
    }
    let base = match load(&a.scenario, None, &a.overrides) {
        Ok(s) => s,
        Err(e) => {
            say_err!("error: {e}");
            return exit::INPUT;
        }
    };
    if let Some(list) = &a.criteria {
        if let Some(twice) = list
            .iter()
            .enumerate()
            .find_map(|(i, c)| list[..i].contains(c).then_some(c))
        {
            say_err!("error: --criteria names {twice} twice: give each criterion once");
            return exit::USAGE;
        }
    }
    let muscle_names: Vec<&str> = super::muscles::COMPARED.iter().map(|c| c.0).collect();
    if let Some(p) = &base.muscles {
        let dir = a
            .out
            .clone()
            .unwrap_or_else(|| super::default_out(&base.name));
        let chosen = a.criteria.as_deref();
        let (files, worst) = super::muscles::compare(&base, p, &dir, chosen, a.overrides.quiet);
        let worst = finish_comparison(&base, &dir, &files, &[], worst);
        return worst.max(super::muscles::write_figures(&dir, &files));
    }
    if let Some(m) = a
        .criteria
        .iter()
        .flatten()
        .find(|c| muscle_names.contains(&c.as_str()))
    {
        say_err!(
            "error: --criteria {m}: a muscle criterion, and {} has no [muscles] table; use one of {}",
            a.scenario.display(),
            dmocc::ocp::criteria::CRITERION_NAMES.join(", ")
        );
        return exit::USAGE;
    }
    let mut skipped: Vec<(String, String)> = Vec::new();
    let names: Vec<String> = match a.criteria.clone() {
        Some(list) => list,
        None => {
            // The paper's four, but those the model cannot evaluate (the Cartesian jerk
            // needs a body point) are left out with a line saying why.
            let mut names = Vec::new();
            let redundant = base.options.transcription == TranscriptionKind::Redundant;
            let multipliers = base.options.transcription == TranscriptionKind::Multipliers;
            for c in PAPER_CRITERIA {
                match with_criterion(&base, c) {
                    Err(e) => skipped.push((c.to_string(), e)),
                    Ok(_) if multipliers && !MULTIPLIER_CRITERIA.contains(&c) => skipped.push((
                        c.to_string(),
                        format!(
                            "the multiplier transcription evaluates {MULTIPLIER_CRITERIA:?} only"
                        ),
                    )),
                    Ok(_) if redundant && !REDUNDANT_CRITERIA.contains(&c) => skipped.push((
                        c.to_string(),
                        format!(
                            "the redundant transcription evaluates {REDUNDANT_CRITERIA:?} only"
                        ),
                    )),
                    Ok(_) => names.push(c.to_string()),
                }
            }
            names
        }
    };
    for (c, why) in &skipped {
        say_err!("note: criterion {c} left out: {why}");
    }
    let mut scenarios = Vec::new();
    for name in &names {
        let mut s = base.clone();
        match with_criterion(&base, name) {
            Ok(c) => s.problem.criterion = c,
            Err(e) => {
                say_err!("error: {e}");
                return exit::INPUT;
            }
        }
        scenarios.push(s);
    }
    install_interrupt_handler();
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| super::default_out(&base.name));
    let mut files: Vec<SolutionFile> = Vec::new();
    let mut worst = exit::SUCCESS;
    let early = a.jobs.early_stop();
    let refine = a.refine.map(|tol| (tol, a.overrides.quiet));
    let total: usize = scenarios.iter().map(|s| s.options.starts).sum();
    if a.jobs.jobs().min(total) <= 1 {
        for (name, s) in names.iter().zip(&scenarios) {
            let mut progress = Progress::new(name, a.overrides.quiet);
            let result = solve_multi(&s.problem, None, &s.options, early, &mut |k, r| {
                progress.update(k, r)
            });
            progress.finish();
            let result = result.map_err(|e| super::output::solve_error(s, &e));
            record(&dir, name, s, result, refine, &mut files, &mut worst);
            if interrupted() {
                break;
            }
        }
    } else {
        let groups: Vec<Group> = names
            .iter()
            .zip(&scenarios)
            .map(|(name, s)| Group {
                label: name.clone(),
                problem: &s.problem,
                starts: s.options.starts,
                args: worker_args(&a.scenario, Some(name), None, &a.overrides),
                invalid: s
                    .problem
                    .validate()
                    .err()
                    .map(|e| super::output::solve_error(s, &e.into())),
            })
            .collect();
        run_groups(
            &groups,
            a.jobs.jobs(),
            early,
            a.overrides.quiet,
            &mut |g, result| {
                record(
                    &dir,
                    &names[g],
                    &scenarios[g],
                    result,
                    refine,
                    &mut files,
                    &mut worst,
                )
            },
        );
    }
    finish_comparison(&base, &dir, &files, &skipped, worst)
}

/// Writes one criterion's solution and prints its lines; `worst` takes its exit code.
fn record(
    dir: &std::path::Path,
    name: &str,
    s: &dmocc::scenario::Scenario,
    result: Outcome,
    refine: Option<(f64, bool)>,
    files: &mut Vec<SolutionFile>,
    worst: &mut u8,
) {
    let (sol, stopped_early) = match result {
        Ok(r) => r,
        Err((code, message)) => {
            say_err!("error: {name}: {message}");
            *worst = (*worst).max(code);
            return;
        }
    };
    // `--refine`: the multi-start's best, refined on 2N, 4N, ... in this process.
    let (refined, sol, levels) = match refine {
        None => (s.clone(), sol, None),
        Some((tol, quiet)) => match super::refine::refine_solution(s, sol, tol, name, quiet) {
            Ok((fine, sol, levels)) => (fine, sol, Some(levels)),
            Err(code) => {
                *worst = (*worst).max(code);
                return;
            }
        },
    };
    let s = &refined;
    let dir = dir.join(super::paths::component(name));
    match write_solution(&dir, s, &sol) {
        Ok(mut f) => {
            if levels.is_some() {
                f.refinement = levels;
                if let Err(e) = f.write(&dir.join("solution.json")) {
                    say_err!("error: {e}");
                    *worst = (*worst).max(exit::OTHER);
                }
            }
            if let Err(e) = note_early_stop(&dir, &mut f, stopped_early.as_ref()) {
                say_err!("error: {e}");
                *worst = (*worst).max(exit::OTHER);
            }
            say!(
                "{name:<20} {:<28} objective {:>14.8e}  iterations {:>4}  time {:>7.3} s  starts {}/{}",
                sol.status.to_string(),
                sol.objective,
                sol.iterations,
                sol.solve_seconds,
                sol.starts.reached_best,
                sol.starts.tried
            );
            say!(
                "{:<20} {}",
                "",
                dmocc::report::quality_summary::quality_line(&sol.quality)
            );
            if let Some(e) = &stopped_early {
                say!("{:<20} early stop: {}", "", e.reason());
            }
            files.push(f);
        }
        Err(e) => {
            say_err!("error: {e}");
            *worst = (*worst).max(exit::OTHER);
        }
    }
    if let Some(e) = &sol.error {
        say_err!("error: {name}: evaluation failed: {e}; wrote the last point evaluated");
    }
    let code = if sol.starts.interrupted {
        exit::INTERRUPTED
    } else {
        status_code(sol.status)
    };
    if code != exit::SUCCESS {
        *worst = (*worst).max(code);
    }
}

/// Prints Table 2 and the cross table and writes the figures and the report.
fn finish_comparison(
    base: &dmocc::scenario::Scenario,
    dir: &std::path::Path,
    files: &[SolutionFile],
    skipped: &[(String, String)],
    mut worst: u8,
) -> u8 {
    say!();
    if dmocc::report::tables::wants_spiral(files) {
        say!("{}", dmocc::report::table2(files));
    }
    say!("{}", dmocc::report::cross_table(files));
    let mut parameters = super::output::parameters(base);
    for (c, why) in skipped {
        parameters.push((format!("criterion {c} left out"), why.clone()));
    }
    if files.is_empty() {
        say_err!("error: no solution to report on");
        return worst.max(exit::OTHER);
    }
    match dmocc::report::write_comparison(
        dir,
        &format!("{}: comparison of criteria", base.name),
        &parameters,
        files,
    ) {
        Ok(written) => {
            say!(
                "wrote {}/<criterion>/solution.json, {} figure and report files, {}/report.html",
                dir.display(),
                written.paths.len(),
                dir.display()
            );
            for (figure, why) in &written.omitted {
                say_err!("note: {figure} left out: {why}");
            }
            if worst == exit::SUCCESS && !(written.omitted.is_empty() && skipped.is_empty()) {
                worst = exit::REPORT_INCOMPLETE;
            }
        }
        Err(e) => {
            say_err!("error: {e}");
            worst = worst.max(exit::OTHER);
        }
    }
    worst
}
