//! Failure paths: infeasibility, panicking and NaN-writing callbacks, user
//! cancellation, rejected options and invalid problem data.

use dmocc::ipopt::{Error, IterationRecord, OptionValue, Problem, Settings, Solver, Status};

/// What the test problem does wrong.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Fault {
    None,
    /// `objective` panics from its `n`-th call on.
    PanicInObjective(usize),
    /// `objective_gradient` writes NaN into component 1 from its `n`-th call on.
    NanInGradient(usize),
    /// `hessian_values` writes +inf into entry 2.
    InfInHessian,
    /// `constraints` writes NaN into g[0].
    NanInConstraints,
    /// `jacobian_values` panics with a `String` payload.
    PanicInJacobian,
    /// Jacobian entry 1 has column 7 (n = 2).
    JacobianOutOfRange,
    /// Hessian entry (0, 1) is above the diagonal.
    HessianUpper,
    /// Hessian entry (1, 1) appears twice.
    HessianDuplicate,
    /// Variable 1 has bounds [3, 2].
    CrossedVariableBounds,
    /// Constraint 0 has a NaN lower bound.
    NanConstraintBound,
}

/// Rosenbrock with a redundant inequality x1 + x2 <= 10, m = 1, x0 = (-1.2, 1).
struct Rosen {
    fault: Fault,
    calls: usize,
    grad_calls: usize,
}

impl Rosen {
    fn new(fault: Fault) -> Self {
        Rosen {
            fault,
            calls: 0,
            grad_calls: 0,
        }
    }
}

impl Problem for Rosen {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        x_l.fill(f64::NEG_INFINITY);
        x_u.fill(f64::INFINITY);
        if self.fault == Fault::CrossedVariableBounds {
            x_l[1] = 3.0;
            x_u[1] = 2.0;
        }
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l[0] = if self.fault == Fault::NanConstraintBound {
            f64::NAN
        } else {
            f64::NEG_INFINITY
        };
        g_u[0] = 10.0;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[-1.2, 1.0]);
    }
    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        self.calls += 1;
        if let Fault::PanicInObjective(k) = self.fault {
            if self.calls >= k {
                panic!("objective exploded at call {}", self.calls);
            }
        }
        Some(100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2))
    }
    fn objective_gradient(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        self.grad_calls += 1;
        g[0] = -400.0 * x[0] * (x[1] - x[0] * x[0]) - 2.0 * (1.0 - x[0]);
        g[1] = 200.0 * (x[1] - x[0] * x[0]);
        if let Fault::NanInGradient(k) = self.fault {
            if self.grad_calls >= k {
                g[1] = f64::NAN;
            }
        }
        true
    }
    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        g[0] = x[0] + x[1];
        if self.fault == Fault::NanInConstraints {
            g[0] = f64::NAN;
        }
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        if self.fault == Fault::JacobianOutOfRange {
            vec![(0, 0), (0, 7)]
        } else {
            vec![(0, 0), (0, 1)]
        }
    }
    fn jacobian_values(&mut self, _x: &[f64], _new_x: bool, v: &mut [f64]) -> bool {
        if self.fault == Fault::PanicInJacobian {
            panic!("{}", String::from("jacobian is broken"));
        }
        v.fill(1.0);
        true
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        match self.fault {
            Fault::HessianUpper => vec![(0, 0), (0, 1), (1, 1)],
            Fault::HessianDuplicate => vec![(0, 0), (1, 1), (1, 0), (1, 1)],
            _ => vec![(0, 0), (1, 0), (1, 1)],
        }
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        _new_x: bool,
        s: f64,
        _l: &[f64],
        h: &mut [f64],
    ) -> bool {
        h[0] = s * (1200.0 * x[0] * x[0] - 400.0 * x[1] + 2.0);
        h[1] = s * (-400.0 * x[0]);
        h[2] = s * 200.0;
        if self.fault == Fault::InfInHessian {
            h[2] = f64::INFINITY;
        }
        true
    }
}

#[test]
fn the_unfaulty_problem_solves() {
    let mut p = Rosen::new(Fault::None);
    let sol = Solver::default().solve(&mut p).unwrap();
    assert_eq!(sol.status, Status::Succeeded);
    assert!((sol.x[0] - 1.0).abs() < 1e-6 && (sol.x[1] - 1.0).abs() < 1e-6);
}

/// min x  s.t.  x^2 + 1 <= 0  (no real x satisfies it).
struct Infeasible;

impl Problem for Infeasible {
    fn num_variables(&self) -> usize {
        1
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn variable_bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        x_l[0] = f64::NEG_INFINITY;
        x_u[0] = f64::INFINITY;
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l[0] = f64::NEG_INFINITY;
        g_u[0] = 0.0;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x[0] = 2.0;
    }
    fn objective(&mut self, x: &[f64], _new_x: bool) -> Option<f64> {
        Some(x[0])
    }
    fn objective_gradient(&mut self, _x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        g[0] = 1.0;
        true
    }
    fn constraints(&mut self, x: &[f64], _new_x: bool, g: &mut [f64]) -> bool {
        g[0] = x[0] * x[0] + 1.0;
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn jacobian_values(&mut self, x: &[f64], _new_x: bool, v: &mut [f64]) -> bool {
        v[0] = 2.0 * x[0];
        true
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn hessian_values(
        &mut self,
        _x: &[f64],
        _new_x: bool,
        _s: f64,
        l: &[f64],
        h: &mut [f64],
    ) -> bool {
        h[0] = 2.0 * l[0];
        true
    }
}

#[test]
fn infeasible_problem_is_detected_and_not_an_error() {
    let sol = Solver::default().solve(&mut Infeasible).unwrap();
    assert_eq!(sol.status, Status::InfeasibleProblemDetected);
    assert!(!sol.status.is_success());
    assert_eq!(sol.status.code(), 2);
    assert_eq!(sol.status.to_string(), "Infeasible_Problem_Detected");
    // The last iterate is kept: the minimiser of the infeasibility, x = 0.
    assert!(sol.x[0].abs() < 1e-3, "x = {:?}", sol.x);
    assert!(sol.history.iter().any(|r| r.restoration));
}

#[test]
fn panicking_objective_becomes_callback_panicked() {
    let mut p = Rosen::new(Fault::PanicInObjective(3));
    let err = Solver::default().solve(&mut p).unwrap_err();
    match err {
        Error::CallbackPanicked { callback, message } => {
            assert_eq!(callback, "objective");
            assert_eq!(message, "objective exploded at call 3");
        }
        other => panic!("unexpected {other:?}"),
    }
    // No user code ran after the panic.
    assert_eq!(p.calls, 3);

    // A panic at the very first evaluation, and one with a String payload.
    let err = Solver::default()
        .solve(&mut Rosen::new(Fault::PanicInObjective(1)))
        .unwrap_err();
    assert!(matches!(
        err,
        Error::CallbackPanicked {
            callback: "objective",
            ..
        }
    ));
    let err = Solver::default()
        .solve(&mut Rosen::new(Fault::PanicInJacobian))
        .unwrap_err();
    assert_eq!(
        err,
        Error::CallbackPanicked {
            callback: "jacobian_values",
            message: "jacobian is broken".into()
        }
    );
    assert!(err.to_string().contains("jacobian is broken"));
}

#[test]
fn non_finite_values_become_errors() {
    let cases = [
        (Fault::NanInGradient(1), "objective_gradient", 1),
        (Fault::NanInGradient(4), "objective_gradient", 1),
        (Fault::InfInHessian, "hessian_values", 2),
        (Fault::NanInConstraints, "constraints", 0),
    ];
    for (fault, callback, index) in cases {
        let err = Solver::default().solve(&mut Rosen::new(fault)).unwrap_err();
        assert_eq!(err, Error::NonFiniteValue { callback, index }, "{fault:?}");
    }
}

#[test]
fn cancel_from_intermediate_callback_at_iteration_3() {
    let mut p = Rosen::new(Fault::None);
    let mut seen = Vec::new();
    let sol = Solver::default()
        .solve_with_callback(&mut p, |it: &IterationRecord| {
            seen.push(it.iteration);
            it.iteration < 3
        })
        .unwrap();
    assert_eq!(sol.status, Status::UserRequestedStop);
    assert_eq!(seen, vec![0, 1, 2, 3]);
    assert_eq!(sol.iterations, 3);
    assert_eq!(sol.history.len(), 4);
    let iters: Vec<usize> = sol.history.iter().map(|r| r.iteration).collect();
    assert_eq!(iters, vec![0, 1, 2, 3]);
    // The returned point is the iterate of iteration 3.
    assert!((sol.objective - sol.history[3].objective).abs() < 1e-12);
    assert!(sol.history[1..]
        .iter()
        .all(|r| r.alpha_pr > 0.0 && r.mu > 0.0));
}

#[test]
fn panicking_intermediate_callback_becomes_error() {
    let err = Solver::default()
        .solve_with_callback(&mut Rosen::new(Fault::None), |it| {
            if it.iteration == 2 {
                panic!("stop here");
            }
            true
        })
        .unwrap_err();
    assert_eq!(
        err,
        Error::CallbackPanicked {
            callback: "intermediate",
            message: "stop here".into()
        }
    );
}

#[test]
fn rejected_options_are_errors() {
    let unknown = Settings::default().with_option("no_such_option", 1);
    let err = Solver::new(unknown)
        .solve(&mut Rosen::new(Fault::None))
        .unwrap_err();
    assert_eq!(
        err,
        Error::InvalidOption {
            name: "no_such_option".into(),
            value: "1".into(),
            reason: String::new()
        }
    );

    let bad_value = Settings::default().with_option("mu_strategy", "foo");
    let err = Solver::new(bad_value)
        .solve(&mut Rosen::new(Fault::None))
        .unwrap_err();
    assert!(
        matches!(&err, Error::InvalidOption { name, value, .. } if name == "mu_strategy" && value.contains("foo")),
        "{err:?}"
    );

    // Out of range (tol must be > 0) and wrong type (max_iter is an integer option).
    for (name, value) in [
        ("tol", OptionValue::Num(-1.0)),
        ("max_iter", OptionValue::Num(3.5)),
    ] {
        let s = Settings::default().with_option(name, value);
        let err = Solver::new(s)
            .solve(&mut Rosen::new(Fault::None))
            .unwrap_err();
        assert!(
            matches!(&err, Error::InvalidOption { name: n, .. } if n == name),
            "{err:?}"
        );
    }

    // An output file in a directory that does not exist.
    let s = Settings {
        output_file: Some("/nonexistent-dir/ipopt.out".into()),
        ..Settings::default()
    };
    let err = Solver::new(s)
        .solve(&mut Rosen::new(Fault::None))
        .unwrap_err();
    assert!(matches!(err, Error::OutputFile { .. }), "{err:?}");
}

#[test]
fn captured_option_messages_are_the_reason() {
    // With the console captured, what Ipopt prints about a rejected option becomes the
    // error's reason (and its Display); a solve after it prints and succeeds as usual.
    for (name, value, said) in [
        (
            "no_such_option",
            OptionValue::Int(1),
            "Tried to set Option: no_such_option. It is not a valid option.",
        ),
        (
            "tol",
            OptionValue::Num(-1.0),
            "is not a valid setting for Option: tol",
        ),
    ] {
        let s = Settings::default().with_option(name, value);
        let err = Solver::new(s)
            .capturing_option_messages()
            .solve(&mut Rosen::new(Fault::None))
            .unwrap_err();
        assert!(
            matches!(&err, Error::InvalidOption { name: n, reason, .. } if n == name && reason.contains(said)),
            "{err:?}"
        );
        assert!(err.to_string().contains("(Ipopt: "), "{err}");
    }
    let ok = Solver::new(Settings::default())
        .capturing_option_messages()
        .solve(&mut Rosen::new(Fault::None))
        .unwrap();
    assert_eq!(ok.status, Status::Succeeded);
}

#[test]
fn settings_validate_catches_obvious_errors() {
    assert!(Settings::default().validate().is_ok());
    let bad = [
        Settings {
            tol: 0.0,
            ..Settings::default()
        },
        Settings {
            acceptable_tol: Some(f64::NAN),
            ..Settings::default()
        },
        Settings {
            print_level: 13,
            ..Settings::default()
        },
        Settings {
            bound_relax_factor: Some(-1.0),
            ..Settings::default()
        },
        Settings {
            linear_solver: Some(String::new()),
            ..Settings::default()
        },
        // Not a solver, and one whose library the loader does not find here.
        Settings {
            linear_solver: Some("wsmp".into()),
            ..Settings::default()
        },
        Settings {
            linear_solver: Some("ma57".into()),
            ..Settings::default()
        },
        Settings::default().with_option("", 1),
        Settings::default().with_option("linear_solver", "ma57"),
    ];
    for s in bad {
        let err = s.validate().unwrap_err();
        assert!(matches!(err, Error::InvalidSettings { .. }), "{err:?}");
        // solve() validates too, before calling any callback.
        let mut p = Rosen::new(Fault::None);
        assert_eq!(Solver::new(s).solve(&mut p).unwrap_err(), err);
        assert_eq!(p.calls, 0);
    }
}

#[test]
fn invalid_problem_data_is_rejected_before_the_c_call() {
    let cases = [
        (
            Fault::JacobianOutOfRange,
            Error::JacobianIndexOutOfRange {
                entry: 1,
                row: 0,
                col: 7,
                rows: 1,
                cols: 2,
            },
        ),
        (
            Fault::HessianUpper,
            Error::HessianUpperTriangle {
                entry: 1,
                row: 0,
                col: 1,
            },
        ),
        (
            Fault::HessianDuplicate,
            Error::DuplicateHessianEntry {
                first: 1,
                second: 3,
                row: 1,
                col: 1,
            },
        ),
        (
            Fault::CrossedVariableBounds,
            Error::InvalidVariableBounds {
                index: 1,
                lower: 3.0,
                upper: 2.0,
            },
        ),
    ];
    for (fault, expected) in cases {
        let mut p = Rosen::new(fault);
        let err = Solver::default().solve(&mut p).unwrap_err();
        assert_eq!(err, expected);
        assert_eq!(p.calls + p.grad_calls, 0, "{fault:?}: a callback ran");
    }
    let err = Solver::default()
        .solve(&mut Rosen::new(Fault::NanConstraintBound))
        .unwrap_err();
    assert!(
        matches!(err, Error::InvalidConstraintBounds { index: 0, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("constraint 0"));
}

#[test]
fn nested_solve_is_refused_not_deadlocked() {
    let mut inner = None;
    let sol = Solver::default()
        .solve_with_callback(&mut Rosen::new(Fault::None), |it| {
            if it.iteration == 1 {
                inner = Some(Solver::default().solve(&mut Infeasible));
            }
            true
        })
        .unwrap();
    assert_eq!(sol.status, Status::Succeeded);
    assert_eq!(inner, Some(Err(Error::NestedSolve)));
    // And a later, non-nested solve works again.
    assert!(Solver::default().solve(&mut Infeasible).is_ok());
}
