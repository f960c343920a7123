//! The transcription's exact derivatives against central differences of its own values.
use dmocc::ipopt::Problem;
use dmocc::ocp::index_finger::index_finger_problem;
use dmocc::ocp::initial_guess::default_guess;
use dmocc::ocp::{Transcription, CRITERION_NAMES};

fn perturbed_start(t: &Transcription, seed: u64) -> Vec<f64> {
    let mut x = vec![0.0; t.num_variables()];
    t.initial_point(&mut x);
    let mut s = seed;
    for v in x.iter_mut() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let r = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        *v += 0.2 * r * (1.0 + v.abs());
    }
    x
}

#[test]
fn derivatives_match_central_differences_for_every_criterion() {
    for name in CRITERION_NAMES {
        let p = index_finger_problem(name, 8).unwrap();
        let guess = default_guess(&p);
        let mut t = Transcription::new(p, &guess).unwrap().without_scaling();
        let x = perturbed_start(&t, 7);
        let (n, m) = (t.num_variables(), t.num_constraints());
        let h = 1e-6;
        // gradient
        let mut grad = vec![0.0; n];
        assert!(t.objective_gradient(&x, true, &mut grad));
        let f0 = t.objective(&x, true).unwrap();
        let jstruct = t.jacobian_structure();
        let mut jval = vec![0.0; jstruct.len()];
        assert!(t.jacobian_values(&x, true, &mut jval));
        let mut jdense = vec![vec![0.0; n]; m];
        for (&(r, c), v) in jstruct.iter().zip(&jval) {
            jdense[r][c] += v;
        }
        let lambda: Vec<f64> = (0..m).map(|i| ((i * 7 % 11) as f64 - 5.0) / 5.0).collect();
        let sigma = 0.7;
        let hstruct = t.hessian_structure();
        let mut hval = vec![0.0; hstruct.len()];
        assert!(t.hessian_values(&x, true, sigma, &lambda, &mut hval));
        let mut hdense = vec![vec![0.0; n]; n];
        for (&(r, c), v) in hstruct.iter().zip(&hval) {
            hdense[r][c] += v;
            if r != c {
                hdense[c][r] += v;
            }
        }
        let lag_grad = |t: &mut Transcription, x: &[f64]| -> Vec<f64> {
            let mut g = vec![0.0; n];
            t.objective_gradient(x, true, &mut g);
            let mut jv = vec![0.0; jstruct.len()];
            t.jacobian_values(x, true, &mut jv);
            let mut out: Vec<f64> = g.iter().map(|v| sigma * v).collect();
            for (&(r, c), v) in jstruct.iter().zip(&jv) {
                out[c] += lambda[r] * v;
            }
            out
        };
        let (mut eg, mut ej, mut eh) = (0.0f64, 0.0f64, 0.0f64);
        for c in 0..n {
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[c] += h;
            xm[c] -= h;
            let fd =
                (t.objective(&xp, true).unwrap() - t.objective(&xm, true).unwrap()) / (2.0 * h);
            eg = eg.max(
                (fd - grad[c]).abs()
                    / (1e-3 * f0.abs().max(1e-12) + grad[c].abs().max(fd.abs())).max(1e-30),
            );
            let mut gp = vec![0.0; m];
            let mut gm = vec![0.0; m];
            t.constraints(&xp, true, &mut gp);
            t.constraints(&xm, true, &mut gm);
            for r in 0..m {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                let scale = 1e-6 + jdense[r][c].abs().max(fd.abs());
                ej = ej.max((fd - jdense[r][c]).abs() / scale);
            }
            let lp = lag_grad(&mut t, &xp);
            let lm = lag_grad(&mut t, &xm);
            for r in 0..n {
                let fd = (lp[r] - lm[r]) / (2.0 * h);
                let scale = 1e-6 * (1.0 + hdense[r][r].abs()) + hdense[r][c].abs().max(fd.abs());
                let e = (fd - hdense[r][c]).abs() / scale;
                if e > 1e-4 {
                    println!(
                        "{name}: hessian ({r},{c}) analytic {} fd {}",
                        hdense[r][c], fd
                    );
                }
                eh = eh.max(e);
            }
        }
        println!("{name}: max rel error gradient {eg:.2e}, jacobian {ej:.2e}, hessian {eh:.2e}");
        assert!(eg < 1e-5 && ej < 1e-5 && eh < 1e-4, "{name}");
    }
}
