//! `dmocc check`: validate a scenario and describe the model without solving.
use super::exit;
use super::output::load;
use super::Overrides;
use dmocc::ipopt::Problem;
use dmocc::ocp::initial_guess::{default_guess, inverse_kinematics};
use dmocc::ocp::{Target, Transcription};
use std::path::PathBuf;

/// Arguments of `dmocc check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
}

/// Runs `dmocc check`.
pub fn run(a: CheckArgs) -> u8 {
    let s = match load(&a.scenario, None, &a.overrides) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return exit::INPUT;
        }
    };
    let p = &s.problem;
    let sys = &p.system;
    say!("{}: {} ({})", s.file, s.name, s.description);
    say!("bodies:");
    for b in sys.bodies() {
        say!(
            "  {:<12} mass {:.6e} kg  Euler tensor E = ({:.4e}, {:.4e}, {:.4e}) kg m^2",
            b.name,
            b.mass,
            b.euler[0],
            b.euler[1],
            b.euler[2]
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
            "  {:<8} {:?} {parent} -> {}  bounds {}",
            joint.name,
            joint.kind,
            sys.bodies()[joint.child].name,
            bounds.join(", ")
        );
    }
    say!(
        "coordinates n = {}, constraints m = {}, degrees of freedom {}; total mass {:.6e} kg",
        sys.coordinates(),
        sys.constraint_count(),
        sys.dofs(),
        sys.total_mass()
    );
    say!(
        "time: T = {} s, N = {}, dt = {} s; criterion {}",
        p.duration,
        p.intervals,
        p.dt(),
        p.criterion.name()
    );
    let guess = default_guess(p);
    match Transcription::new(p.clone(), &guess) {
        Ok(nlp) => {
            say!(
                "NLP: {} variables, {} constraints, {} Jacobian nonzeros, {} Hessian nonzeros (lower triangle)",
                nlp.num_variables(),
                nlp.num_constraints(),
                nlp.jacobian_structure().len(),
                nlp.hessian_structure().len()
            );
            if let Target::Point { position, .. } = &p.target {
                let (end, dist) = inverse_kinematics(p, &p.initial.u);
                let reachable = dist < 1e-9;
                say!(
                    "target {:?} m: {} within the joint bounds (inverse kinematics: distance {:.2e} m at u = {:?} deg); components handed to Ipopt: {:?}",
                    position.as_slice(),
                    if reachable { "reachable" } else { "NOT reachable" },
                    dist,
                    end.iter().map(|v| (v.to_degrees() * 1e3).round() / 1e3).collect::<Vec<_>>(),
                    nlp.target_components()
                );
                if !reachable {
                    eprintln!("error: {}: field `target.position`: the point cannot reach it within the joint bounds (closest {:.3e} m away)", s.file, dist);
                    return exit::INPUT;
                }
            }
            exit::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {}: {e}", s.file);
            exit::INPUT
        }
    }
}
