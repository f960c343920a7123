//! Solver settings: a plain struct of the common Ipopt options plus a
//! pass-through list for any other option.

use std::fmt;
use std::path::PathBuf;

use super::error::Error;

/// Ipopt's barrier parameter update strategy (option `mu_strategy`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuStrategy {
    /// `monotone`: Fiacco–McCormick decrease of mu (Ipopt's default).
    Monotone,
    /// `adaptive`: mu chosen anew in every iteration.
    Adaptive,
}

impl MuStrategy {
    /// The Ipopt option value.
    pub fn as_str(self) -> &'static str {
        match self {
            MuStrategy::Monotone => "monotone",
            MuStrategy::Adaptive => "adaptive",
        }
    }
}

/// Ipopt's built-in finite-difference derivative test (option `derivative_test`).
///
/// Its report is written to Ipopt's output (console if `print_level` > 0, or
/// the output file); see also [`super::check_derivatives`] for a Rust-side check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeTest {
    /// `first-order`: gradient and Jacobian.
    FirstOrder,
    /// `second-order`: gradient, Jacobian and Hessian.
    SecondOrder,
}

impl DerivativeTest {
    /// The Ipopt option value.
    pub fn as_str(self) -> &'static str {
        match self {
            DerivativeTest::FirstOrder => "first-order",
            DerivativeTest::SecondOrder => "second-order",
        }
    }
}

/// The value of an Ipopt option: string, number or integer
/// (`AddIpoptStrOption`, `AddIpoptNumOption`, `AddIpoptIntOption`).
#[derive(Debug, Clone, PartialEq)]
pub enum OptionValue {
    /// A string option, e.g. `mu_strategy = "adaptive"`.
    Str(String),
    /// A numeric option, e.g. `tol = 1e-8`.
    Num(f64),
    /// An integer option, e.g. `max_iter = 100`.
    Int(i32),
}

impl fmt::Display for OptionValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OptionValue::Str(s) => write!(f, "{s:?}"),
            OptionValue::Num(x) => write!(f, "{x:e}"),
            OptionValue::Int(i) => write!(f, "{i}"),
        }
    }
}

impl From<&str> for OptionValue {
    fn from(s: &str) -> Self {
        OptionValue::Str(s.to_owned())
    }
}

impl From<String> for OptionValue {
    fn from(s: String) -> Self {
        OptionValue::Str(s)
    }
}

impl From<f64> for OptionValue {
    fn from(x: f64) -> Self {
        OptionValue::Num(x)
    }
}

impl From<i32> for OptionValue {
    fn from(i: i32) -> Self {
        OptionValue::Int(i)
    }
}

/// Solver settings. Every `None` leaves Ipopt's own default in place.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Convergence tolerance `tol` (default 1e-8).
    pub tol: f64,
    /// `acceptable_tol` (default `None`: Ipopt's 1e-6).
    pub acceptable_tol: Option<f64>,
    /// Iteration limit `max_iter` (default 3000).
    pub max_iter: usize,
    /// Console `print_level`, 0..=12 (default 0: silent). Set before any other option.
    pub print_level: i32,
    /// Print Ipopt's banner (default false, i.e. option `sb = yes`).
    pub print_banner: bool,
    /// Also write Ipopt's output to this file (default `None`).
    pub output_file: Option<PathBuf>,
    /// Print level of `output_file`, 0..=12 (default 5).
    pub output_file_print_level: i32,
    /// `linear_solver`, e.g. `"mumps"` (default `None`: Ipopt's MUMPS), or
    /// `"dmocc"` for dmocc's own KKT solver (crate `dmocc-kkt`, given to
    /// Ipopt as MA27; see `linear_solver.rs`).
    pub linear_solver: Option<String>,
    /// `mu_strategy` (default `None`: Ipopt's monotone).
    pub mu_strategy: Option<MuStrategy>,
    /// Ipopt's built-in `derivative_test` (default `None`).
    pub derivative_test: Option<DerivativeTest>,
    /// `bound_relax_factor` (default `None`: Ipopt's 1e-8).
    pub bound_relax_factor: Option<f64>,
    /// Ipopt options file to read (option `option_file_name`). Default `None`:
    /// no file is read, not even an `ipopt.opt` in the working directory, so
    /// that these settings are the only source of options.
    pub options_file: Option<PathBuf>,
    /// Any other Ipopt options, set last (so they override the fields above).
    pub options: Vec<(String, OptionValue)>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tol: 1e-8,
            acceptable_tol: None,
            max_iter: 3000,
            print_level: 0,
            print_banner: false,
            output_file: None,
            output_file_print_level: 5,
            linear_solver: None,
            mu_strategy: None,
            derivative_test: None,
            bound_relax_factor: None,
            options_file: None,
            options: Vec::new(),
        }
    }
}

fn invalid(field: &'static str, reason: impl Into<String>) -> Error {
    Error::InvalidSettings {
        field,
        reason: reason.into(),
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), Error> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("{value} must be finite and > 0")))
    }
}

fn print_level_ok(field: &'static str, level: i32) -> Result<(), Error> {
    if (0..=12).contains(&level) {
        Ok(())
    } else {
        Err(invalid(field, format!("{level} is not in 0..=12")))
    }
}

fn c_string_ok(field: &'static str, s: &str) -> Result<(), Error> {
    if s.is_empty() || s.contains('\0') {
        Err(invalid(field, format!("{s:?} is empty or contains NUL")))
    } else {
        Ok(())
    }
}

impl Settings {
    /// Adds a pass-through option: `settings.with_option("mu_init", 1e-2)`.
    pub fn with_option(mut self, name: impl Into<String>, value: impl Into<OptionValue>) -> Self {
        self.options.push((name.into(), value.into()));
        self
    }

    /// Checks the obvious errors (non-positive tolerances, print levels outside
    /// 0..=12, empty names, ...) that need no Ipopt call. Unknown option names
    /// and bad option values are detected by Ipopt during [`super::Solver::solve`].
    pub fn validate(&self) -> Result<(), Error> {
        positive("tol", self.tol)?;
        if let Some(t) = self.acceptable_tol {
            positive("acceptable_tol", t)?;
        }
        if i32::try_from(self.max_iter).is_err() {
            return Err(invalid(
                "max_iter",
                format!("{} exceeds i32::MAX", self.max_iter),
            ));
        }
        print_level_ok("print_level", self.print_level)?;
        print_level_ok("output_file_print_level", self.output_file_print_level)?;
        if let Some(path) = &self.output_file {
            let bytes = path.as_os_str().as_encoded_bytes();
            if bytes.is_empty() || bytes.contains(&0) {
                return Err(invalid("output_file", "empty path or path containing NUL"));
            }
        }
        if let Some(path) = &self.options_file {
            match path.to_str() {
                Some(p) => c_string_ok("options_file", p)?,
                None => return Err(invalid("options_file", "path is not valid UTF-8")),
            }
        }
        if let Some(s) = &self.linear_solver {
            c_string_ok("linear_solver", s)?;
            super::linear_solver::availability(s).map_err(|why| invalid("linear_solver", why))?;
        }
        if let Some(b) = self.bound_relax_factor {
            if !(b.is_finite() && b >= 0.0) {
                return Err(invalid(
                    "bound_relax_factor",
                    format!("{b} must be finite and >= 0"),
                ));
            }
        }
        for (name, value) in &self.options {
            c_string_ok("options", name)?;
            match value {
                OptionValue::Str(s) if s.contains('\0') => {
                    return Err(invalid("options", format!("value of {name} contains NUL")))
                }
                OptionValue::Num(x) if x.is_nan() => {
                    return Err(invalid("options", format!("value of {name} is NaN")))
                }
                OptionValue::Str(s) if name == "linear_solver" => {
                    super::linear_solver::availability(s).map_err(|why| invalid("options", why))?;
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The options in the order they are given to Ipopt (print_level first,
    /// pass-through options last). The output file is handled separately.
    pub(crate) fn ipopt_options(&self) -> Vec<(String, OptionValue)> {
        let mut opts: Vec<(String, OptionValue)> = vec![
            ("print_level".into(), OptionValue::Int(self.print_level)),
            (
                "sb".into(),
                OptionValue::from(if self.print_banner { "no" } else { "yes" }),
            ),
            (
                "option_file_name".into(),
                OptionValue::Str(
                    self.options_file
                        .as_deref()
                        .and_then(|p| p.to_str())
                        .unwrap_or("")
                        .to_owned(),
                ),
            ),
            ("tol".into(), OptionValue::Num(self.tol)),
            (
                "max_iter".into(),
                OptionValue::Int(i32::try_from(self.max_iter).unwrap_or(i32::MAX)),
            ),
        ];
        if let Some(t) = self.acceptable_tol {
            opts.push(("acceptable_tol".into(), OptionValue::Num(t)));
        }
        if let Some(s) = &self.linear_solver {
            opts.push(("linear_solver".into(), OptionValue::from(s.as_str())));
        }
        if let Some(s) = self.mu_strategy {
            opts.push(("mu_strategy".into(), OptionValue::from(s.as_str())));
        }
        if let Some(d) = self.derivative_test {
            opts.push(("derivative_test".into(), OptionValue::from(d.as_str())));
        }
        if let Some(b) = self.bound_relax_factor {
            opts.push(("bound_relax_factor".into(), OptionValue::Num(b)));
        }
        opts
    }
}
