//! The outcome of a solve: Ipopt's `ApplicationReturnStatus`.

use std::fmt;

use super::ffi::ApplicationReturnStatus as ars;

/// Ipopt's `ApplicationReturnStatus` (from `IpReturnCodes_inc.h`), one variant per code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// `Solve_Succeeded` (0): the optimality conditions hold to `tol`.
    Succeeded,
    /// `Solved_To_Acceptable_Level` (1): the optimality conditions hold to `acceptable_tol`.
    SolvedToAcceptableLevel,
    /// `Infeasible_Problem_Detected` (2): converged to a stationary point of the infeasibility.
    InfeasibleProblemDetected,
    /// `Search_Direction_Becomes_Too_Small` (3): no more progress is possible.
    SearchDirectionBecomesTooSmall,
    /// `Diverging_Iterates` (4): the iterates grew beyond `diverging_iterates_tol`.
    DivergingIterates,
    /// `User_Requested_Stop` (5): the intermediate callback returned `false`.
    UserRequestedStop,
    /// `Feasible_Point_Found` (6): a feasible point was found (square problems).
    FeasiblePointFound,
    /// `Maximum_Iterations_Exceeded` (-1): `max_iter` iterations were done.
    MaximumIterationsExceeded,
    /// `Restoration_Failed` (-2): the feasibility restoration phase failed.
    RestorationFailed,
    /// `Error_In_Step_Computation` (-3): the linear system could not be solved.
    ErrorInStepComputation,
    /// `Maximum_CpuTime_Exceeded` (-4): `max_cpu_time` was exceeded.
    MaximumCpuTimeExceeded,
    /// `Not_Enough_Degrees_Of_Freedom` (-10): more equality constraints than variables.
    NotEnoughDegreesOfFreedom,
    /// `Invalid_Problem_Definition` (-11): Ipopt rejected the problem (e.g. bad bounds).
    InvalidProblemDefinition,
    /// `Invalid_Option` (-12): an option had an invalid value.
    InvalidOption,
    /// `Invalid_Number_Detected` (-13): a callback returned NaN/Inf or failed at the start.
    InvalidNumberDetected,
    /// `Unrecoverable_Exception` (-100): Ipopt raised an internal exception.
    UnrecoverableException,
    /// `NonIpopt_Exception_Thrown` (-101): a foreign exception was thrown inside Ipopt.
    NonIpoptExceptionThrown,
    /// `Insufficient_Memory` (-102): memory allocation failed.
    InsufficientMemory,
    /// `Internal_Error` (-199): an unknown internal error.
    InternalError,
}

/// All statuses, in the order of `IpReturnCodes_inc.h`.
const ALL: [Status; 19] = [
    Status::Succeeded,
    Status::SolvedToAcceptableLevel,
    Status::InfeasibleProblemDetected,
    Status::SearchDirectionBecomesTooSmall,
    Status::DivergingIterates,
    Status::UserRequestedStop,
    Status::FeasiblePointFound,
    Status::MaximumIterationsExceeded,
    Status::RestorationFailed,
    Status::ErrorInStepComputation,
    Status::MaximumCpuTimeExceeded,
    Status::NotEnoughDegreesOfFreedom,
    Status::InvalidProblemDefinition,
    Status::InvalidOption,
    Status::InvalidNumberDetected,
    Status::UnrecoverableException,
    Status::NonIpoptExceptionThrown,
    Status::InsufficientMemory,
    Status::InternalError,
];

impl Status {
    /// True for [`Status::Succeeded`] and [`Status::SolvedToAcceptableLevel`].
    pub fn is_success(self) -> bool {
        matches!(self, Status::Succeeded | Status::SolvedToAcceptableLevel)
    }

    /// Ipopt's numeric code of this status (e.g. 0 for `Solve_Succeeded`).
    pub fn code(self) -> i32 {
        match self {
            Status::Succeeded => ars::Solve_Succeeded,
            Status::SolvedToAcceptableLevel => ars::Solved_To_Acceptable_Level,
            Status::InfeasibleProblemDetected => ars::Infeasible_Problem_Detected,
            Status::SearchDirectionBecomesTooSmall => ars::Search_Direction_Becomes_Too_Small,
            Status::DivergingIterates => ars::Diverging_Iterates,
            Status::UserRequestedStop => ars::User_Requested_Stop,
            Status::FeasiblePointFound => ars::Feasible_Point_Found,
            Status::MaximumIterationsExceeded => ars::Maximum_Iterations_Exceeded,
            Status::RestorationFailed => ars::Restoration_Failed,
            Status::ErrorInStepComputation => ars::Error_In_Step_Computation,
            Status::MaximumCpuTimeExceeded => ars::Maximum_CpuTime_Exceeded,
            Status::NotEnoughDegreesOfFreedom => ars::Not_Enough_Degrees_Of_Freedom,
            Status::InvalidProblemDefinition => ars::Invalid_Problem_Definition,
            Status::InvalidOption => ars::Invalid_Option,
            Status::InvalidNumberDetected => ars::Invalid_Number_Detected,
            Status::UnrecoverableException => ars::Unrecoverable_Exception,
            Status::NonIpoptExceptionThrown => ars::NonIpopt_Exception_Thrown,
            Status::InsufficientMemory => ars::Insufficient_Memory,
            Status::InternalError => ars::Internal_Error,
        }
    }

    /// The status with Ipopt code `code`, or `None` for a code Ipopt does not define.
    pub fn from_code(code: i32) -> Option<Status> {
        ALL.into_iter().find(|s| s.code() == code)
    }

    /// Ipopt's own name of this status, e.g. `"Solve_Succeeded"`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Succeeded => "Solve_Succeeded",
            Status::SolvedToAcceptableLevel => "Solved_To_Acceptable_Level",
            Status::InfeasibleProblemDetected => "Infeasible_Problem_Detected",
            Status::SearchDirectionBecomesTooSmall => "Search_Direction_Becomes_Too_Small",
            Status::DivergingIterates => "Diverging_Iterates",
            Status::UserRequestedStop => "User_Requested_Stop",
            Status::FeasiblePointFound => "Feasible_Point_Found",
            Status::MaximumIterationsExceeded => "Maximum_Iterations_Exceeded",
            Status::RestorationFailed => "Restoration_Failed",
            Status::ErrorInStepComputation => "Error_In_Step_Computation",
            Status::MaximumCpuTimeExceeded => "Maximum_CpuTime_Exceeded",
            Status::NotEnoughDegreesOfFreedom => "Not_Enough_Degrees_Of_Freedom",
            Status::InvalidProblemDefinition => "Invalid_Problem_Definition",
            Status::InvalidOption => "Invalid_Option",
            Status::InvalidNumberDetected => "Invalid_Number_Detected",
            Status::UnrecoverableException => "Unrecoverable_Exception",
            Status::NonIpoptExceptionThrown => "NonIpopt_Exception_Thrown",
            Status::InsufficientMemory => "Insufficient_Memory",
            Status::InternalError => "Internal_Error",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for s in ALL {
            assert_eq!(Status::from_code(s.code()), Some(s));
        }
        assert_eq!(Status::Succeeded.code(), 0);
        assert_eq!(Status::InternalError.code(), -199);
        assert_eq!(Status::from_code(42), None);
    }
}
