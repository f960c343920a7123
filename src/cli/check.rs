//! `dmocc check`: validate a scenario and describe the model without solving.
use super::exit;
use super::output::load;
use super::Overrides;
use dmocc::ipopt::Problem;
use dmocc::mechanics::JointKind;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::{Target, Transcription};
use dmocc::scenario::convert::{chain_reach, reachability};
use std::path::PathBuf;

/// Arguments of `dmocc check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// Number of time intervals N (overrides time.intervals; changes the NLP's size).
    #[arg(long, value_parser = super::intervals_arg)]
    intervals: Option<usize>,
}

/// Runs `dmocc check`.
pub fn run(a: CheckArgs) -> u8 {
    let overrides = Overrides {
        intervals: a.intervals,
        starts: None,
        quiet: true,
        linear_solver: None,
    };
    let s = match load(&a.scenario, None, &overrides) {
        Ok(s) => s,
        Err(e) => {
            say_err!("error: {e}");
            return exit::INPUT;
        }
    };
    let p = &s.problem;
    let sys = &p.system;
    say!("{}: {} ({})", s.file, s.name, s.description);
    say!("bodies:");
    for b in sys.bodies() {
        let e = &b.euler;
        say!(
            "  {:<12} mass {:.6e} kg  principal inertia J = ({:.4e}, {:.4e}, {:.4e}) kg m^2  Euler tensor E = ({:.4e}, {:.4e}, {:.4e}) kg m^2",
            b.name,
            b.mass,
            e[1] + e[2],
            e[0] + e[2],
            e[0] + e[1],
            e[0],
            e[1],
            e[2]
        );
    }
    say!("joints:");
    for (j, joint) in sys.joints().iter().enumerate() {
        let parent = joint
            .parent
            .map(|k| sys.bodies()[k].name.as_str())
            .unwrap_or("base");
        let off = sys.dof_offset(j);
        let bounds: Vec<String> = (off..off + joint.kind.dofs())
            .map(|i| {
                let (lo, hi) = p.joint_bounds[i];
                format!("[{:.1}, {:.1}] deg", lo.to_degrees(), hi.to_degrees())
            })
            .collect();
        say!(
            "  {:<8} {:<34} {parent} -> {}  bounds {}",
            joint.name,
            kind(&joint.kind),
            sys.bodies()[joint.child].name,
            bounds.join(", ")
        );
    }
    say!(
        "coordinates n = {}, constraints m = {}, degrees of freedom {} ({}); total mass {:.6e} kg",
        sys.coordinates(),
        sys.constraint_count(),
        sys.dofs(),
        s.dof_names.join(", "),
        sys.total_mass()
    );
    say!(
        "time: T = {} s, N = {}, dt = {} s; criterion {}",
        p.duration,
        p.intervals,
        p.dt(),
        p.criterion.name()
    );
    if let Some(mp) = &s.muscles {
        super::muscles::check(&s, mp);
        let (it, st) = dmocc::ocp::muscle_driven::default_start(mp);
        if let Ok(nlp) = dmocc::ocp::muscle_driven::MuscleDrivenNlp::new(mp.clone(), &it, &st) {
            say!(
                "muscle-driven NLP: {} variables, {} equality rows (the torque transcription's plus N d torque rows, N M activation rows, M rows a_0 = e_0)",
                nlp.num_variables(),
                nlp.num_constraints()
            );
        }
    }
    let guess = default_guess(p);
    if s.options.transcription == dmocc::ocp::solve::TranscriptionKind::Multipliers {
        match dmocc::ocp::multipliers::MultiplierTranscription::new(p.clone(), &guess) {
            Ok(nlp) => say!(
                "multiplier NLP (the one solved): {} variables, {} constraints, {} Jacobian nonzeros, {} Hessian nonzeros (lower triangle)",
                nlp.num_variables(),
                nlp.num_constraints(),
                nlp.jacobian_structure().len(),
                nlp.hessian_structure().len()
            ),
            Err(e) => {
                say_err!("error: {}", super::output::problem_error(&s, &e.to_string()));
                return exit::INPUT;
            }
        }
    }
    match Transcription::new(p.clone(), &guess) {
        Ok(nlp) => {
            say!(
                "NLP: {} variables, {} constraints, {} Jacobian nonzeros, {} Hessian nonzeros (lower triangle)",
                nlp.num_variables(),
                nlp.num_constraints(),
                nlp.jacobian_structure().len(),
                nlp.hessian_structure().len()
            );
            if let Target::Point { position, point } = &p.target {
                let (base, reach, base_joint) = chain_reach(sys, point);
                let dist = (position - base).norm();
                let r = reachability(p);
                say!(
                    "target {:?} m: {} within the joint bounds (inverse kinematics: distance {:.2e} m at u = {:?} deg); {} m from the base joint `{base_joint}`, reach of the chain {} m; components handed to Ipopt: {:?}",
                    position.as_slice(),
                    if r.reachable { "reachable" } else { "NOT reachable" },
                    r.distance,
                    r.degrees(),
                    dmocc::scenario::convert::distinct_digits(dist, reach).0,
                    dmocc::scenario::convert::distinct_digits(dist, reach).1,
                    nlp.target_components()
                );
                if dist > reach * (1.0 + 1e-12) {
                    let (d, r) = dmocc::scenario::convert::distinct_digits(dist, reach);
                    say_err!("error: {}: field `target.position`: lies {d} m from the base joint `{base_joint}`, farther than the chain can reach: at most {r} m (fix: move the target within reach)", s.file);
                    return exit::INPUT;
                }
                if !r.reachable {
                    say_err!("error: {}: field `target.position`: cannot be reached within the joint bounds: inverse kinematics gets no closer than {:.3e} m (the chain's reach is {reach:.6} m) (fix: move the target, or widen the joints' `bounds_deg`)", s.file, r.distance);
                    return exit::INPUT;
                }
            } else if let Target::Points(list) = &p.target {
                let r = reachability(p);
                for ((point, position), comps) in list.iter().zip(nlp.target_components_of_all()) {
                    let (base, reach, base_joint) = chain_reach(sys, point);
                    say!(
                        "target {:?} m for a point on `{}`: {:.6} m from the base joint `{base_joint}`, reach {reach:.6} m; components handed to Ipopt: {comps:?}",
                        position.as_slice(),
                        sys.bodies()[point.body].name,
                        (position - base).norm()
                    );
                }
                say!(
                    "all {} targets {} within the joint bounds (inverse kinematics: distance {:.2e} m)",
                    list.len(),
                    if r.reachable { "reachable" } else { "NOT reachable" },
                    r.distance
                );
                if !r.reachable {
                    say_err!("error: {}: field `targets`: cannot be reached together within the joint bounds: inverse kinematics gets no closer than {:.3e} m (fix: move the targets, or widen the joints' `bounds_deg`)", s.file, r.distance);
                    return exit::INPUT;
                }
            } else {
                say!(
                    "target: {}",
                    match &p.target {
                        Target::Configuration(_) => "a final configuration".to_string(),
                        Target::Orientation { body, .. } =>
                            format!("the final orientation of `{}`", sys.bodies()[*body].name),
                        _ => "none (free end)".to_string(),
                    }
                );
            }
            exit::SUCCESS
        }
        Err(e) => {
            say_err!(
                "error: {}",
                super::output::problem_error(&s, &e.to_string())
            );
            exit::INPUT
        }
    }
}

/// A joint's type and axes, e.g. `revolute about \[1, 0, 0\]`.
fn kind(k: &JointKind) -> String {
    let v = |a: &nalgebra::Vector3<f64>| format!("[{}, {}, {}]", a[0], a[1], a[2]);
    match k {
        JointKind::Revolute { axis } => format!("revolute about {}", v(axis)),
        JointKind::Universal { first, second } => {
            format!("universal about {} then {}", v(first), v(second))
        }
        JointKind::Spherical => "spherical".into(),
        JointKind::Free => "free".into(),
        JointKind::Fixed => "fixed".into(),
    }
}
