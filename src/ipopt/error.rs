//! Errors of the Ipopt layer.

use thiserror::Error;

/// Everything that can go wrong before, during or after a solve.
///
/// A solve that runs but does not converge (infeasible, iteration limit, ...)
/// is *not* an error: it is an `Ok(Solution)` whose [`super::Status`] says so.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// Ipopt needs at least one variable.
    #[error("the problem has no variables (Ipopt needs n >= 1)")]
    NoVariables,
    /// A dimension or a number of nonzeros does not fit Ipopt's 32-bit `Index`.
    #[error("{what} = {value} does not fit Ipopt's 32-bit index type")]
    TooLarge {
        /// Which dimension.
        what: &'static str,
        /// Its value.
        value: usize,
    },
    /// A slice passed to the layer has the wrong length.
    #[error("{what} has length {actual}, expected {expected}")]
    LengthMismatch {
        /// Which slice.
        what: &'static str,
        /// The expected length.
        expected: usize,
        /// The actual length.
        actual: usize,
    },
    /// A Jacobian triplet lies outside the m x n matrix.
    #[error("Jacobian entry {entry} = ({row}, {col}) is outside the {rows} x {cols} matrix")]
    JacobianIndexOutOfRange {
        /// Position in `jacobian_structure`.
        entry: usize,
        /// Row index.
        row: usize,
        /// Column index.
        col: usize,
        /// Number of rows (constraints).
        rows: usize,
        /// Number of columns (variables).
        cols: usize,
    },
    /// A Hessian triplet lies outside the n x n matrix.
    #[error("Hessian entry {entry} = ({row}, {col}) is outside the {n} x {n} matrix")]
    HessianIndexOutOfRange {
        /// Position in `hessian_structure`.
        entry: usize,
        /// Row index.
        row: usize,
        /// Column index.
        col: usize,
        /// Number of variables.
        n: usize,
    },
    /// A Hessian triplet lies above the diagonal (only the lower triangle is allowed).
    #[error("Hessian entry {entry} = ({row}, {col}) is above the diagonal (need row >= col)")]
    HessianUpperTriangle {
        /// Position in `hessian_structure`.
        entry: usize,
        /// Row index.
        row: usize,
        /// Column index.
        col: usize,
    },
    /// The same Hessian position appears twice.
    #[error("Hessian entries {first} and {second} both are ({row}, {col})")]
    DuplicateHessianEntry {
        /// Position of the first occurrence.
        first: usize,
        /// Position of the second occurrence.
        second: usize,
        /// Row index.
        row: usize,
        /// Column index.
        col: usize,
    },
    /// A variable has lower bound > upper bound, or a NaN bound.
    #[error("variable {index} has invalid bounds [{lower}, {upper}]")]
    InvalidVariableBounds {
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A constraint has lower bound > upper bound, or a NaN bound.
    #[error("constraint {index} has invalid bounds [{lower}, {upper}]")]
    InvalidConstraintBounds {
        /// Constraint index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A user scaling factor is zero or not finite.
    #[error("scaling factor {what}[{index}] = {value} must be finite and nonzero")]
    InvalidScaling {
        /// `"objective"`, `"variables"` or `"constraints"`.
        what: &'static str,
        /// Index in that vector (0 for the objective).
        index: usize,
        /// The offending factor.
        value: f64,
    },
    /// A field of [`super::Settings`] has an impossible value.
    #[error("invalid setting {field}: {reason}")]
    InvalidSettings {
        /// The field name.
        field: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// Ipopt rejected an option: unknown name, or a value of the wrong type or range.
    #[error("Ipopt rejected option {name} = {value}{}", ipopt_said(.reason))]
    InvalidOption {
        /// The option name.
        name: String,
        /// The value, as text.
        value: String,
        /// Ipopt's own reason, the first line it printed (when the solver captured it:
        /// [`super::Solver::capturing_option_messages`]; else empty).
        reason: String,
    },
    /// Ipopt could not open the output file.
    #[error("Ipopt could not open output file {path}")]
    OutputFile {
        /// The file path.
        path: String,
    },
    /// Ipopt refused the user scaling.
    #[error("Ipopt rejected the user scaling")]
    ScalingRejected,
    /// `solve` was called from inside a callback of another solve on the same
    /// thread (Ipopt is not reentrant; this would deadlock on the solve lock).
    #[error("a solve was started from inside a callback of another solve")]
    NestedSolve,
    /// `CreateIpoptProblem` returned NULL.
    #[error("CreateIpoptProblem failed (returned NULL)")]
    CreateFailed,
    /// `IpoptSolve` returned a code that is not an `ApplicationReturnStatus`.
    #[error("IpoptSolve returned the unknown status code {code}")]
    UnknownStatus {
        /// The raw code.
        code: i32,
    },
    /// A user callback panicked; the panic was caught at the FFI boundary.
    #[error("callback {callback} panicked: {message}")]
    CallbackPanicked {
        /// The callback name (e.g. `"objective"`, `"intermediate"`).
        callback: &'static str,
        /// The panic message.
        message: String,
    },
    /// A user callback wrote NaN or an infinity.
    #[error("callback {callback} produced a non-finite value at index {index}")]
    NonFiniteValue {
        /// The callback name (e.g. `"jacobian_values"`).
        callback: &'static str,
        /// The index in the output slice.
        index: usize,
    },
    /// A user callback reported failure where the layer cannot recover (derivative check).
    #[error("callback {callback} reported an evaluation failure")]
    EvaluationFailed {
        /// The callback name.
        callback: &'static str,
    },
}

/// ` (Ipopt: REASON)`, or nothing without a reason.
fn ipopt_said(reason: &str) -> String {
    if reason.is_empty() {
        String::new()
    } else {
        format!(" (Ipopt: {reason})")
    }
}
