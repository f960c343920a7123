//! Size limits (`scenario::limits`): big models are refused with the field named before
//! the NLP is allocated, and the coupling estimate matches its definition on trees.
use dmocc::scenario::limits::{coupled_pairs, jacobian_estimate, MAX_JACOBIAN_NONZEROS};
use dmocc::scenario::parse;

/// A scenario of `nb` links; link k hangs from link parent(k) (None: the base).
fn tree(nb: usize, n: usize, parent: impl Fn(usize) -> Option<usize>) -> String {
    let mut s = String::from("name = \"tree\"\n");
    for k in 0..nb {
        s += &format!("[[bodies]]\nname = \"l{k}\"\nshape = {{ type = \"cylinder\", length = 0.1, radius = 0.01 }}\ndensity = 1000.0\n");
    }
    for k in 0..nb {
        let p = parent(k).map_or("base".to_string(), |p| format!("l{p}"));
        s += &format!("[[joints]]\nname = \"j{k}\"\ntype = \"revolute\"\nparent = \"{p}\"\nchild = \"l{k}\"\naxis = [1.0, 0.0, 0.0]\n");
    }
    s += &format!("[controls]\ntorque_bounds = [-1.0, 1.0]\n[time]\nduration = 1.0\nintervals = {n}\n[criterion]\nname = \"min_effort\"\n");
    s
}

/// The error of a refused scenario.
fn refused(text: &str, file: &str) -> String {
    match parse(text, file) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("{file} was accepted"),
    }
}

/// Link k's parent link (None: the base).
type Parent = Box<dyn Fn(usize) -> Option<usize>>;

fn chain(nb: usize, n: usize) -> String {
    tree(nb, n, |k| k.checked_sub(1))
}

/// c by its definition: pairs (i, j) of coordinates with one on the other's root path.
fn brute_force_pairs(parent: &[Option<usize>]) -> f64 {
    let ancestors = |mut k: usize| {
        let mut a = vec![k];
        while let Some(p) = parent[k] {
            a.push(p);
            k = p;
        }
        a
    };
    let nb = parent.len();
    let mut c = 0.0;
    for i in 0..nb {
        for j in 0..nb {
            if ancestors(i).contains(&j) || ancestors(j).contains(&i) {
                c += 1.0;
            }
        }
    }
    c
}

#[test]
fn coupling_matches_its_definition_on_chains_and_branched_trees() {
    // A chain: every pair couples (c = d^2); a star: only the diagonal (c = d); a binary
    // tree and a two-branch tree in between.
    let shapes: Vec<(usize, Parent)> = vec![
        (12, Box::new(|k: usize| k.checked_sub(1))),
        (12, Box::new(|_| None)),
        (
            15,
            Box::new(|k: usize| if k == 0 { None } else { Some((k - 1) / 2) }),
        ),
        (
            11,
            Box::new(|k: usize| match k {
                0 => None,
                1 | 2 => Some(0),
                k => Some(k - 2),
            }),
        ),
    ];
    for (nb, parent) in &shapes {
        let s = parse(&tree(*nb, 10, parent), "t.toml").expect("valid tree");
        let parents: Vec<Option<usize>> = (0..*nb).map(parent).collect();
        let c = coupled_pairs(&s.problem.system);
        assert_eq!(c, brute_force_pairs(&parents), "{nb} bodies");
        assert_eq!(jacobian_estimate(&s.problem.system, 10), 40.0 * c);
        // Every body's subtree list: the bodies whose root path passes through its joint.
        for j in 0..*nb {
            let brute: Vec<usize> = (0..*nb)
                .filter(|&k| {
                    let mut a = Some(k);
                    while let Some(x) = a {
                        if x == j {
                            return true;
                        }
                        a = parents[x];
                    }
                    false
                })
                .collect();
            assert_eq!(s.problem.system.subtree(j), brute.as_slice());
        }
    }
}

#[test]
fn a_long_chain_is_refused_at_its_joints_and_many_intervals_at_time_intervals() {
    // 2000 links: even N = 4 exceeds the limit, so the fix is fewer bodies.
    let e = refused(&chain(2000, 10), "big.toml");
    assert!(e.starts_with("big.toml:"), "{e}");
    assert!(
        e.contains("field `joints`") && e.contains("Jacobian non-zeros"),
        "{e}"
    );
    // 100 links at N = 5000: at most MAX / (4 c) = 1250 intervals.
    let e = refused(&chain(100, 5000), "long.toml");
    let largest = (MAX_JACOBIAN_NONZEROS / 4e4).floor() as usize;
    assert!(e.contains("field `time.intervals`"), "{e}");
    assert!(
        e.contains(&format!("use at most {largest} intervals")),
        "{e}"
    );
    // ... and that N is accepted.
    assert!(parse(&chain(100, largest), "ok.toml").is_ok());
}

#[test]
fn too_many_bodies_are_refused_before_the_system_is_built() {
    let e = refused(&tree(5001, 10, |_| None), "many.toml");
    assert!(
        e.contains("field `bodies`") && e.contains("5001 bodies"),
        "{e}"
    );
}
