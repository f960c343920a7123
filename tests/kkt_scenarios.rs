//! dmocc's own KKT solver (`linear_solver = "dmocc"`) against MUMPS on every
//! shipped scenario under each of the paper's four criteria (one start, the
//! scenario's N): the same status, the objective to 1e-9 relative, and no
//! more iterations.

use dmocc::ocp::criteria::{criterion_by_name, Criterion, PAPER_CRITERIA};
use dmocc::ocp::solve::solve;
use dmocc::scenario;
use std::path::Path;

#[test]
fn every_scenario_and_criterion_matches_mumps() {
    let mut files: Vec<String> = std::fs::read_dir("scenarios")
        .unwrap()
        .map(|e| e.unwrap().path().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 6);
    let mut failures = Vec::new();
    let mut compared = 0;
    for file in &files {
        let s = scenario::load(Path::new(file)).unwrap();
        for name in PAPER_CRITERIA {
            let Some(term) = criterion_by_name(name, s.point.as_ref()) else {
                continue;
            };
            let mut problem = s.problem.clone();
            problem.criterion = Criterion::single(term);
            let mut options = s.options.clone();
            options.starts = 1;
            let mumps = solve(&problem, None, &options, &mut |_, _| true).unwrap();
            options.settings.linear_solver = Some("dmocc".into());
            let ours = solve(&problem, None, &options, &mut |_, _| true).unwrap();
            let rel = (ours.objective - mumps.objective).abs() / mumps.objective.abs().max(1e-300);
            println!(
                "{file} {name}: mumps {} J = {:.12e} {} it {:.3} s | dmocc {} J = {:.12e} {} it {:.3} s | rel {rel:.1e}",
                mumps.status,
                mumps.objective,
                mumps.iterations,
                mumps.solve_seconds,
                ours.status,
                ours.objective,
                ours.iterations,
                ours.solve_seconds
            );
            compared += 1;
            if ours.status != mumps.status || rel > 1e-9 || ours.iterations > mumps.iterations {
                failures.push(format!(
                    "{file} {name}: status {} vs {}, rel {rel:.1e}, iterations {} vs {}",
                    ours.status, mumps.status, ours.iterations, mumps.iterations
                ));
            }
        }
    }
    assert!(compared >= 20, "only {compared} comparisons");
    assert!(failures.is_empty(), "{failures:#?}");
}
