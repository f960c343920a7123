//! The solve: the owning handle of the C problem, the `extern "C"` callbacks
//! (each guarded by `catch_unwind`) and the safe [`Solver`].

use std::any::Any;
use std::cell::Cell;
use std::ffi::{c_char, c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr::{self, NonNull};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::error::Error;
use super::ffi;
use super::problem::{Layout, Problem, Scaling};
use super::settings::{OptionValue, Settings};
use super::status::Status;

/// Ipopt with MUMPS is not thread-safe: every solve (create .. free) holds this lock.
static SOLVE_LOCK: Mutex<()> = Mutex::new(());

thread_local! {
    /// True while this thread is inside `IpoptSolve` (to refuse nested solves).
    static IN_SOLVE: Cell<bool> = const { Cell::new(false) };
}

/// Marks this thread as solving until dropped.
struct InSolve;

impl InSolve {
    fn enter() -> Result<InSolve, Error> {
        if IN_SOLVE.with(|f| f.replace(true)) {
            Err(Error::NestedSolve)
        } else {
            Ok(InSolve)
        }
    }
}

impl Drop for InSolve {
    fn drop(&mut self) {
        IN_SOLVE.with(|f| f.set(false));
    }
}

/// One call of Ipopt's intermediate callback: the row of Ipopt's iteration table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationRecord {
    /// Iteration counter (0 for the starting point).
    pub iteration: usize,
    /// Objective f(x) (unscaled).
    pub objective: f64,
    /// Primal infeasibility (max-norm of the constraint violation).
    pub inf_pr: f64,
    /// Dual infeasibility (max-norm of the scaled gradient of the Lagrangian).
    pub inf_du: f64,
    /// Barrier parameter mu.
    pub mu: f64,
    /// Max-norm of the primal step.
    pub d_norm: f64,
    /// Regularization delta_w of the Hessian (0 if none).
    pub regularization: f64,
    /// Step size of the dual variables.
    pub alpha_du: f64,
    /// Step size of the primal variables.
    pub alpha_pr: f64,
    /// Number of backtracking line-search trials.
    pub ls_trials: usize,
    /// True when the iteration belongs to the feasibility restoration phase.
    pub restoration: bool,
}

/// How often one callback ran and the wall time spent in the user's code.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CallbackTime {
    /// Number of calls (value evaluations only; structure queries are not counted).
    pub count: usize,
    /// Total wall time inside the [`Problem`] method, measured with [`Instant`].
    pub total: Duration,
}

impl CallbackTime {
    fn record(&mut self, elapsed: Duration) {
        self.count += 1;
        self.total += elapsed;
    }

    /// Mean time per call (zero when never called).
    pub fn mean(&self) -> Duration {
        if self.count == 0 {
            Duration::ZERO
        } else {
            Duration::from_secs_f64(self.total.as_secs_f64() / self.count as f64)
        }
    }
}

/// Time spent in the user's callbacks during one solve, measured in-process around the
/// [`Problem`] methods (the rest of [`Solution::wall_time`] is Ipopt itself).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CallbackTimes {
    /// [`Problem::objective`].
    pub f: CallbackTime,
    /// [`Problem::objective_gradient`].
    pub grad_f: CallbackTime,
    /// [`Problem::constraints`].
    pub g: CallbackTime,
    /// [`Problem::jacobian_values`].
    pub jac_g: CallbackTime,
    /// [`Problem::hessian_values`].
    pub h: CallbackTime,
}

impl CallbackTimes {
    /// Total time in all five callbacks.
    pub fn total(&self) -> Duration {
        self.f.total + self.grad_f.total + self.g.total + self.jac_g.total + self.h.total
    }

    /// Adds the counts and times of `other` (e.g. of another start).
    pub fn accumulate(&mut self, other: &CallbackTimes) {
        for (a, b) in [
            (&mut self.f, &other.f),
            (&mut self.grad_f, &other.grad_f),
            (&mut self.g, &other.g),
            (&mut self.jac_g, &other.jac_g),
            (&mut self.h, &other.h),
        ] {
            a.count += b.count;
            a.total += b.total;
        }
    }

    /// Total number of calls of the five callbacks.
    pub fn calls(&self) -> usize {
        self.f.count + self.grad_f.count + self.g.count + self.jac_g.count + self.h.count
    }
}

/// The result of a solve that ran to the end (whatever its [`Status`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// How the solve ended; check [`Status::is_success`].
    pub status: Status,
    /// The final iterate x (length n).
    pub x: Vec<f64>,
    /// f(x).
    pub objective: f64,
    /// g(x) (length m).
    pub constraints: Vec<f64>,
    /// Constraint multipliers (length m), with Ipopt's sign convention:
    /// grad f + J^T lambda - z_l + z_u = 0.
    pub lambda: Vec<f64>,
    /// Multipliers of the lower variable bounds, z_l >= 0 (length n).
    pub z_l: Vec<f64>,
    /// Multipliers of the upper variable bounds, z_u >= 0 (length n).
    pub z_u: Vec<f64>,
    /// Number of iterations (the last iteration counter reported).
    pub iterations: usize,
    /// Wall-clock time of `IpoptSolve`.
    pub wall_time: Duration,
    /// Every intermediate-callback record, in order.
    pub history: Vec<IterationRecord>,
    /// Time spent in the user's callbacks (part of `wall_time`).
    pub callback_times: CallbackTimes,
}

/// Solves [`Problem`]s with Ipopt using fixed [`Settings`].
#[derive(Debug, Clone, Default)]
pub struct Solver {
    settings: Settings,
    capture_option_messages: bool,
}

impl Solver {
    /// A solver with these settings.
    pub fn new(settings: Settings) -> Self {
        Solver {
            settings,
            capture_option_messages: false,
        }
    }

    /// This solver with Ipopt's console captured while the options are set: the lines
    /// Ipopt prints about an option it rejects ("Tried to set Option: ...") do not reach
    /// standard output, and the first of them is the `reason` of the
    /// [`Error::InvalidOption`]. (Descriptor 1 is redirected for that moment, with
    /// Rust's stdout locked; the iterations still print as `print_level` says.)
    pub fn capturing_option_messages(mut self) -> Self {
        self.capture_option_messages = true;
        self
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Solves `problem`. See [`Solver::solve_with_callback`].
    pub fn solve<P: Problem + ?Sized>(&self, problem: &mut P) -> Result<Solution, Error> {
        self.solve_with_callback(problem, |_| true)
    }

    /// Solves `problem`, calling `callback` once per iteration; returning
    /// `false` stops the solve with [`Status::UserRequestedStop`].
    ///
    /// Returns `Ok` whenever Ipopt ran, whatever the status (so the last
    /// iterate is kept), and `Err` for invalid settings or problem data (found
    /// before any C call), options Ipopt rejects, and panics or non-finite
    /// values in the callbacks.
    pub fn solve_with_callback<P, F>(
        &self,
        problem: &mut P,
        mut callback: F,
    ) -> Result<Solution, Error>
    where
        P: Problem + ?Sized,
        F: FnMut(&IterationRecord) -> bool,
    {
        self.settings.validate()?;
        let mut layout = Layout::from_problem(&*problem)?;
        let (n, m) = (layout.n, layout.m);

        let mut lambda = vec![0.0; m];
        let mut z_l = vec![0.0; n];
        let mut z_u = vec![0.0; n];
        let warm_start = problem.initial_multipliers(&mut lambda, &mut z_l, &mut z_u);
        if warm_start {
            for v in [&lambda, &z_l, &z_u] {
                if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                    return Err(Error::NonFiniteValue {
                        callback: "initial_multipliers",
                        index,
                    });
                }
            }
        }

        let mut options = self.settings.ipopt_options();
        if layout.hess.is_none() {
            options.push(("hessian_approximation".into(), "limited-memory".into()));
        }
        if layout.scaling.is_some() {
            options.push(("nlp_scaling_method".into(), "user-scaling".into()));
        }
        if warm_start {
            options.push(("warm_start_init_point".into(), "yes".into()));
        }
        options.extend(self.settings.options.iter().cloned());

        let mut state = SolveState::new(&mut *problem, &mut callback, &layout);

        let _in_solve = InSolve::enter()?;
        // Declared before the handle, so the handle is freed while the lock is held.
        let _guard = SOLVE_LOCK
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        super::linear_solver::prepare(&mut options);
        let handle = Handle::create::<P>(&mut layout, state.jac_rows.len(), state.hess_rows.len())?;
        let capture = if self.capture_option_messages {
            super::console::Capture::start()
        } else {
            None
        };
        let set = options
            .iter()
            .try_for_each(|(name, value)| handle.add_option(name, value));
        let said = capture.map(super::console::Capture::finish);
        set.map_err(|e| match (e, said) {
            (Error::InvalidOption { name, value, .. }, Some(said)) => Error::InvalidOption {
                name,
                value,
                reason: super::console::first_line(&said),
            },
            (e, _) => e,
        })?;
        if let Some(path) = &self.settings.output_file {
            handle.open_output_file(path, self.settings.output_file_print_level)?;
        }
        if let Some(scaling) = &layout.scaling {
            handle.set_scaling(scaling)?;
        }
        handle.set_intermediate_callback::<P>()?;

        let mut x = layout.x0.clone();
        let mut g = vec![0.0; m];
        let mut objective = f64::NAN;
        let start = Instant::now();
        // SAFETY: `handle` is a live problem; `x` has n entries and `g`,
        // `lambda` (m), `z_l`, `z_u` (n) have the lengths Ipopt writes (a NULL
        // pointer is passed for an empty array). `state` outlives the call and
        // is only accessed through `user_data` by the callbacks, sequentially
        // on this thread, until IpoptSolve returns.
        let code = unsafe {
            ffi::IpoptSolve(
                handle.as_ptr(),
                x.as_mut_ptr(),
                ptr_or_null(&mut g),
                &mut objective,
                ptr_or_null(&mut lambda),
                z_l.as_mut_ptr(),
                z_u.as_mut_ptr(),
                (&mut state as *mut SolveState<'_, P>).cast::<c_void>(),
            )
        };
        let wall_time = start.elapsed();
        drop(handle);
        drop(_guard);

        if let Some(err) = state.failure.take() {
            return Err(err);
        }
        let code: i32 = code;
        let status = Status::from_code(code).ok_or(Error::UnknownStatus { code })?;
        let history = std::mem::take(&mut state.history);
        Ok(Solution {
            status,
            x,
            objective,
            constraints: g,
            lambda,
            z_l,
            z_u,
            iterations: history.last().map_or(0, |r| r.iteration),
            wall_time,
            history,
            callback_times: state.times,
        })
    }
}

/// Pointer to the data of `v`, or NULL when `v` is empty.
fn ptr_or_null(v: &mut [f64]) -> *mut f64 {
    if v.is_empty() {
        ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}

/// The owning handle of an `IpoptProblem`; frees it in `Drop`.
struct Handle(NonNull<ffi::IpoptProblemInfo>);

impl Handle {
    /// `CreateIpoptProblem` with C-style (0-based) indices and the callbacks for `P`.
    fn create<P: Problem + ?Sized>(
        layout: &mut Layout,
        nele_jac: usize,
        nele_hess: usize,
    ) -> Result<Handle, Error> {
        let (n, m) = (layout.n, layout.m);
        // SAFETY: the bound arrays have n and m entries (NULL for m = 0, which
        // Ipopt accepts), and Ipopt copies them; the dimensions were checked to
        // fit in i32; the callbacks have exactly the C signatures.
        let raw = unsafe {
            ffi::CreateIpoptProblem(
                n as ffi::Index,
                layout.x_l.as_mut_ptr(),
                layout.x_u.as_mut_ptr(),
                m as ffi::Index,
                ptr_or_null(&mut layout.g_l),
                ptr_or_null(&mut layout.g_u),
                nele_jac as ffi::Index,
                nele_hess as ffi::Index,
                0,
                Some(eval_f::<P>),
                Some(eval_g::<P>),
                Some(eval_grad_f::<P>),
                Some(eval_jac_g::<P>),
                Some(eval_h::<P>),
            )
        };
        NonNull::new(raw).map(Handle).ok_or(Error::CreateFailed)
    }

    fn as_ptr(&self) -> ffi::IpoptProblem {
        self.0.as_ptr()
    }

    /// `AddIpopt{Str,Num,Int}Option`; FALSE becomes [`Error::InvalidOption`].
    fn add_option(&self, name: &str, value: &OptionValue) -> Result<(), Error> {
        let rejected = || Error::InvalidOption {
            name: name.to_owned(),
            value: value.to_string(),
            reason: String::new(),
        };
        let c_name = CString::new(name).map_err(|_| rejected())?;
        let key = c_name.as_ptr() as *mut c_char;
        let ok = match value {
            OptionValue::Str(s) => {
                let c_val = CString::new(s.as_str()).map_err(|_| rejected())?;
                // SAFETY: live handle; both strings are NUL-terminated and
                // outlive the call; Ipopt only reads them (copies into std::string).
                unsafe { ffi::AddIpoptStrOption(self.as_ptr(), key, c_val.as_ptr() as *mut c_char) }
            }
            // SAFETY: live handle; `key` is NUL-terminated, only read.
            OptionValue::Num(x) => unsafe { ffi::AddIpoptNumOption(self.as_ptr(), key, *x) },
            // SAFETY: live handle; `key` is NUL-terminated, only read.
            OptionValue::Int(i) => unsafe { ffi::AddIpoptIntOption(self.as_ptr(), key, *i) },
        };
        if ok == ffi::FALSE {
            Err(rejected())
        } else {
            Ok(())
        }
    }

    /// `OpenIpoptOutputFile`.
    fn open_output_file(&self, path: &std::path::Path, level: i32) -> Result<(), Error> {
        let failed = || Error::OutputFile {
            path: path.display().to_string(),
        };
        let c_path = CString::new(path.as_os_str().as_encoded_bytes()).map_err(|_| failed())?;
        // SAFETY: live handle; `c_path` is NUL-terminated and only read.
        let ok = unsafe {
            ffi::OpenIpoptOutputFile(self.as_ptr(), c_path.as_ptr() as *mut c_char, level)
        };
        if ok == ffi::FALSE {
            Err(failed())
        } else {
            Ok(())
        }
    }

    /// `SetIpoptProblemScaling` (lengths were validated against n and m).
    fn set_scaling(&self, scaling: &Scaling) -> Result<(), Error> {
        let mut x_s = scaling.variables.clone().unwrap_or_default();
        let mut g_s = scaling.constraints.clone().unwrap_or_default();
        // SAFETY: live handle; the factor arrays have n resp. m entries or are
        // NULL (= no scaling); Ipopt copies them.
        let ok = unsafe {
            ffi::SetIpoptProblemScaling(
                self.as_ptr(),
                scaling.objective,
                ptr_or_null(&mut x_s),
                ptr_or_null(&mut g_s),
            )
        };
        if ok == ffi::FALSE {
            Err(Error::ScalingRejected)
        } else {
            Ok(())
        }
    }

    /// `SetIntermediateCallback` with the recorder for `P`.
    fn set_intermediate_callback<P: Problem + ?Sized>(&self) -> Result<(), Error> {
        // SAFETY: live handle; the callback has exactly the C signature.
        let ok = unsafe { ffi::SetIntermediateCallback(self.as_ptr(), Some(intermediate::<P>)) };
        if ok == ffi::FALSE {
            Err(Error::CreateFailed)
        } else {
            Ok(())
        }
    }
}

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: the pointer came from CreateIpoptProblem and is freed once.
        unsafe { ffi::FreeIpoptProblem(self.as_ptr()) }
    }
}

/// What the callbacks see through `user_data` during one `IpoptSolve`.
struct SolveState<'a, P: ?Sized> {
    problem: &'a mut P,
    intermediate: &'a mut dyn FnMut(&IterationRecord) -> bool,
    /// Jacobian rows/cols given to Ipopt (user structure, padded with one
    /// zero entry (0, 0) if m > 0 and the structure is empty).
    jac_rows: Vec<ffi::Index>,
    jac_cols: Vec<ffi::Index>,
    /// Number of Jacobian entries the user writes.
    jac_user: usize,
    hess_rows: Vec<ffi::Index>,
    hess_cols: Vec<ffi::Index>,
    has_hessian: bool,
    history: Vec<IterationRecord>,
    /// Time spent in the user's callbacks.
    times: CallbackTimes,
    /// The first panic or non-finite value; once set, no user code runs again.
    failure: Option<Error>,
}

impl<'a, P: Problem + ?Sized> SolveState<'a, P> {
    fn new(
        problem: &'a mut P,
        intermediate: &'a mut dyn FnMut(&IterationRecord) -> bool,
        layout: &Layout,
    ) -> Self {
        let mut jac = layout.jac.clone();
        let jac_user = jac.len();
        if layout.m > 0 && jac.is_empty() {
            jac.push((0, 0));
        }
        let hess = layout.hess.clone().unwrap_or_default();
        SolveState {
            problem,
            intermediate,
            jac_rows: jac.iter().map(|&(r, _)| r as ffi::Index).collect(),
            jac_cols: jac.iter().map(|&(_, c)| c as ffi::Index).collect(),
            jac_user,
            hess_rows: hess.iter().map(|&(r, _)| r as ffi::Index).collect(),
            hess_cols: hess.iter().map(|&(_, c)| c as ffi::Index).collect(),
            has_hessian: layout.hess.is_some(),
            history: Vec::new(),
            times: CallbackTimes::default(),
            failure: None,
        }
    }

    /// Runs `f` on the problem unless a failure was recorded; a panic is
    /// caught and recorded. `None` means "return FALSE to Ipopt".
    fn guarded<R>(&mut self, callback: &'static str, f: impl FnOnce(&mut P) -> R) -> Option<R> {
        if self.failure.is_some() {
            return None;
        }
        let problem = &mut *self.problem;
        match catch_unwind(AssertUnwindSafe(|| f(problem))) {
            Ok(r) => Some(r),
            Err(payload) => {
                self.failure = Some(Error::CallbackPanicked {
                    callback,
                    message: panic_message(payload.as_ref()),
                });
                None
            }
        }
    }

    /// True if all `values` are finite; otherwise records the first bad index.
    fn all_finite(&mut self, callback: &'static str, values: &[f64]) -> bool {
        match values.iter().position(|v| !v.is_finite()) {
            None => true,
            Some(index) => {
                if self.failure.is_none() {
                    self.failure = Some(Error::NonFiniteValue { callback, index });
                }
                false
            }
        }
    }
}

/// The text of a panic payload (`&str` or `String`), or a placeholder.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "<non-string panic payload>".to_owned()
    }
}

/// A slice view of a C array, empty for NULL or length 0.
///
/// # Safety
/// If `p` is non-NULL and `len > 0`, `p` must point to `len` valid f64 for `'a`.
unsafe fn slice_in<'a>(p: *const f64, len: usize) -> &'a [f64] {
    if p.is_null() || len == 0 {
        &[]
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts(p, len) }
    }
}

/// A mutable slice view of a C array, empty for NULL or length 0.
///
/// # Safety
/// If `p` is non-NULL and `len > 0`, `p` must point to `len` valid f64 for
/// `'a`, not aliased by any other live reference.
unsafe fn slice_out<'a>(p: *mut f64, len: usize) -> &'a mut [f64] {
    if p.is_null() || len == 0 {
        &mut []
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts_mut(p, len) }
    }
}

/// Recovers the state from `user_data`.
///
/// # Safety
/// `user_data` must be the `&mut SolveState<P>` given to `IpoptSolve`.
unsafe fn state<'s, P: ?Sized>(user_data: ffi::UserDataPtr) -> &'s mut SolveState<'s, P> {
    // SAFETY: guaranteed by the caller; Ipopt calls the callbacks one at a
    // time on the solving thread, so this is the only live reference.
    unsafe { &mut *user_data.cast::<SolveState<'s, P>>() }
}

/// The outer guard of every `extern "C"` callback: a panic (in the user's code
/// it is already caught and recorded by [`SolveState::guarded`]; here only a
/// bug in this module) never unwinds into Ipopt, it becomes FALSE.
fn boundary(body: impl FnOnce() -> ffi::Bool) -> ffi::Bool {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(ffi::FALSE)
}

fn to_bool(ok: bool) -> ffi::Bool {
    if ok {
        ffi::TRUE
    } else {
        ffi::FALSE
    }
}

/// Eval_F_CB: `*obj_value = f(x)`.
unsafe extern "C" fn eval_f<P: Problem + ?Sized>(
    n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    obj_value: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    boundary(|| {
        // SAFETY: user_data is our SolveState; x has n entries.
        let (state, x) = unsafe { (state::<P>(user_data), slice_in(x, n as usize)) };
        let t0 = Instant::now();
        let result = state.guarded("objective", |p| p.objective(x, new_x != 0));
        state.times.f.record(t0.elapsed());
        match result {
            Some(Some(f)) if state.all_finite("objective", &[f]) => {
                // SAFETY: obj_value points to one writable Number.
                unsafe { *obj_value = f };
                ffi::TRUE
            }
            _ => ffi::FALSE,
        }
    })
}

/// Eval_Grad_F_CB: `grad_f = grad f(x)`.
unsafe extern "C" fn eval_grad_f<P: Problem + ?Sized>(
    n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    grad_f: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    boundary(|| {
        // SAFETY: user_data is our SolveState; x and grad_f have n entries and do not alias.
        let (state, x, grad) = unsafe {
            (
                state::<P>(user_data),
                slice_in(x, n as usize),
                slice_out(grad_f, n as usize),
            )
        };
        let t0 = Instant::now();
        let ok = state.guarded("objective_gradient", |p| {
            p.objective_gradient(x, new_x != 0, grad)
        });
        state.times.grad_f.record(t0.elapsed());
        to_bool(ok == Some(true) && state.all_finite("objective_gradient", grad))
    })
}

/// Eval_G_CB: `g = g(x)`.
unsafe extern "C" fn eval_g<P: Problem + ?Sized>(
    n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    m: ffi::Index,
    g: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    boundary(|| {
        // SAFETY: user_data is our SolveState; x has n and g has m entries, no aliasing.
        let (state, x, g) = unsafe {
            (
                state::<P>(user_data),
                slice_in(x, n as usize),
                slice_out(g, m as usize),
            )
        };
        let t0 = Instant::now();
        let ok = state.guarded("constraints", |p| p.constraints(x, new_x != 0, g));
        state.times.g.record(t0.elapsed());
        to_bool(ok == Some(true) && state.all_finite("constraints", g))
    })
}

/// Eval_Jac_G_CB: the structure (iRow, jCol) when `values` is NULL, else the values.
unsafe extern "C" fn eval_jac_g<P: Problem + ?Sized>(
    n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    _m: ffi::Index,
    nele_jac: ffi::Index,
    i_row: *mut ffi::Index,
    j_col: *mut ffi::Index,
    values: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    boundary(|| {
        // SAFETY: user_data is our SolveState.
        let state = unsafe { state::<P>(user_data) };
        let nele = nele_jac as usize;
        if nele != state.jac_rows.len() {
            return ffi::FALSE;
        }
        if values.is_null() {
            if nele > 0 {
                // SAFETY: Ipopt passes iRow and jCol with nele_jac entries each.
                unsafe {
                    ptr::copy_nonoverlapping(state.jac_rows.as_ptr(), i_row, nele);
                    ptr::copy_nonoverlapping(state.jac_cols.as_ptr(), j_col, nele);
                }
            }
            return ffi::TRUE;
        }
        // SAFETY: x has n entries, values has nele_jac entries, no aliasing.
        let (x, values) = unsafe { (slice_in(x, n as usize), slice_out(values, nele)) };
        let (user, padding) = values.split_at_mut(state.jac_user);
        padding.fill(0.0);
        let t0 = Instant::now();
        let ok = state.guarded("jacobian_values", |p| {
            p.jacobian_values(x, new_x != 0, user)
        });
        state.times.jac_g.record(t0.elapsed());
        to_bool(ok == Some(true) && state.all_finite("jacobian_values", user))
    })
}

/// Eval_H_CB: the structure when `values` is NULL, else
/// `values = obj_factor * Hess f(x) + sum_i lambda_i Hess g_i(x)` (lower triangle).
unsafe extern "C" fn eval_h<P: Problem + ?Sized>(
    n: ffi::Index,
    x: *mut ffi::Number,
    new_x: ffi::Bool,
    obj_factor: ffi::Number,
    m: ffi::Index,
    lambda: *mut ffi::Number,
    _new_lambda: ffi::Bool,
    nele_hess: ffi::Index,
    i_row: *mut ffi::Index,
    j_col: *mut ffi::Index,
    values: *mut ffi::Number,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    boundary(|| {
        // SAFETY: user_data is our SolveState.
        let state = unsafe { state::<P>(user_data) };
        let nele = nele_hess as usize;
        if !state.has_hessian || nele != state.hess_rows.len() {
            return ffi::FALSE;
        }
        if values.is_null() {
            if nele > 0 {
                // SAFETY: Ipopt passes iRow and jCol with nele_hess entries each.
                unsafe {
                    ptr::copy_nonoverlapping(state.hess_rows.as_ptr(), i_row, nele);
                    ptr::copy_nonoverlapping(state.hess_cols.as_ptr(), j_col, nele);
                }
            }
            return ffi::TRUE;
        }
        // SAFETY: x has n, lambda m and values nele_hess entries, no aliasing.
        let (x, lambda, values) = unsafe {
            (
                slice_in(x, n as usize),
                slice_in(lambda, m as usize),
                slice_out(values, nele),
            )
        };
        let t0 = Instant::now();
        let ok = state.guarded("hessian_values", |p| {
            p.hessian_values(x, new_x != 0, obj_factor, lambda, values)
        });
        state.times.h.record(t0.elapsed());
        to_bool(ok == Some(true) && state.all_finite("hessian_values", values))
    })
}

/// Intermediate_CB: records the iteration and asks the user callback whether to go on.
unsafe extern "C" fn intermediate<P: Problem + ?Sized>(
    alg_mod: ffi::Index,
    iter_count: ffi::Index,
    obj_value: ffi::Number,
    inf_pr: ffi::Number,
    inf_du: ffi::Number,
    mu: ffi::Number,
    d_norm: ffi::Number,
    regularization_size: ffi::Number,
    alpha_du: ffi::Number,
    alpha_pr: ffi::Number,
    ls_trials: ffi::Index,
    user_data: ffi::UserDataPtr,
) -> ffi::Bool {
    boundary(|| {
        // SAFETY: user_data is our SolveState.
        let state = unsafe { state::<P>(user_data) };
        if state.failure.is_some() {
            return ffi::FALSE;
        }
        let record = IterationRecord {
            iteration: usize::try_from(iter_count).unwrap_or(0),
            objective: obj_value,
            inf_pr,
            inf_du,
            mu,
            d_norm,
            regularization: regularization_size,
            alpha_du,
            alpha_pr,
            ls_trials: usize::try_from(ls_trials).unwrap_or(0),
            restoration: alg_mod == ffi::AlgorithmMode::RestorationPhaseMode as ffi::Index,
        };
        state.history.push(record);
        let user = &mut *state.intermediate;
        match catch_unwind(AssertUnwindSafe(|| user(&record))) {
            Ok(go_on) => to_bool(go_on),
            Err(payload) => {
                state.failure = Some(Error::CallbackPanicked {
                    callback: "intermediate",
                    message: panic_message(payload.as_ref()),
                });
                ffi::FALSE
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panic_messages() {
        let p = catch_unwind(|| panic!("plain")).unwrap_err();
        assert_eq!(panic_message(p.as_ref()), "plain");
        let p = catch_unwind(|| panic!("formatted {}", 3)).unwrap_err();
        assert_eq!(panic_message(p.as_ref()), "formatted 3");
    }
}
