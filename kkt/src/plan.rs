//! The analysis of a sparsity pattern (checked triplets and assembly tree),
//! remembered between calls.
//!
//! Ipopt factorises matrices of one pattern many times (every iteration,
//! every trial of the inertia correction) and passes the pattern and the
//! pivot order (IKEEP) with each MA27BD call. Building the assembly tree
//! takes longer than the numeric factorisation of a small KKT matrix, so
//! the last [`KEPT`] analyses are kept, keyed by the full pattern and the
//! order. A hit returns exactly what the analysis would compute again, so
//! the result of a call does not depend on earlier calls.

use std::sync::{Arc, Mutex};

use crate::ordering;
use crate::pattern::Triplets;
use crate::supernodes::Tree;

/// Number of analyses kept (Ipopt's restoration phase adds a second pattern).
pub const KEPT: usize = 4;

/// One analysis.
#[derive(Debug)]
pub struct Plan {
    irn: Vec<i32>,
    icn: Vec<i32>,
    order: Vec<usize>,
    /// The checked entries.
    pub triplets: Triplets,
    /// The assembly tree of the (postordered) order.
    pub tree: Tree,
}

static PLANS: Mutex<Vec<Arc<Plan>>> = Mutex::new(Vec::new());

impl Plan {
    fn matches(&self, irn: &[i32], icn: &[i32], order: Option<&[usize]>) -> bool {
        self.irn == irn
            && self.icn == icn
            && order.is_none_or(|o| o == self.order.as_slice() || o == self.tree.order.as_slice())
    }
}

/// The analysis of the pattern (`n`, 1-based `irn`, `icn`) for the pivot
/// `order` (AMD when `None`), from the kept ones or computed and kept.
pub fn plan(n: usize, irn: &[i32], icn: &[i32], order: Option<Vec<usize>>) -> Arc<Plan> {
    let mut plans = PLANS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(i) = plans
        .iter()
        .position(|p| p.triplets.n == n && p.matches(irn, icn, order.as_deref()))
    {
        let p = plans.remove(i);
        plans.insert(0, Arc::clone(&p));
        return p;
    }
    drop(plans);
    let triplets = Triplets::new(n, irn, icn);
    let order = order.unwrap_or_else(|| ordering::amd_order(&triplets));
    let tree = Tree::new(&triplets, &order);
    let p = Arc::new(Plan {
        irn: irn.to_vec(),
        icn: icn.to_vec(),
        order,
        triplets,
        tree,
    });
    let mut plans = PLANS.lock().unwrap_or_else(|e| e.into_inner());
    plans.insert(0, Arc::clone(&p));
    plans.truncate(KEPT);
    p
}
