//! Every figure is a well-formed SVG with one tagged series per criterion (and panel) and
//! finite coordinates; criteria keep their colour across figures.
mod report_common;
use dmocc::report::figures::{self, colour_hex, criterion_colour, FINGER_SEGMENT_LENGTHS};
use report_common::{check_coordinates, check_well_formed, count_tags_with, four, PAPER};

fn check(name: &str, svg: &str) {
    let names = check_well_formed(svg).unwrap_or_else(|e| panic!("{name}: not well formed: {e}"));
    assert_eq!(names[0], "svg", "{name}: root element");
    let numbers = check_coordinates(svg).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(numbers > 50, "{name}: only {numbers} coordinates");
}

fn series(svg: &str, kind: &str, criterion: &str) -> usize {
    count_tags_with(svg, "polyline", &format!("class=\"{kind} {criterion}\""))
}

#[test]
fn checker_rejects_broken_svg() {
    assert!(check_well_formed("<svg><g></svg></g>").is_err());
    assert!(check_well_formed("<svg><polyline points=\"1,2\"></svg>").is_err());
    assert!(check_well_formed("<svg a=1/>").is_err());
    assert!(check_well_formed("<svg><a/></svg>").is_ok());
    assert!(check_coordinates("<svg><polyline points=\"1,NaN 2,3\"/></svg>").is_err());
    assert!(check_coordinates("<svg><circle cx=\"inf\"/></svg>").is_err());
}

#[test]
fn tip_paths_have_a_path_and_a_spiral_per_criterion() {
    let sols = four();
    let svg = figures::tip_paths(&sols).unwrap();
    check("tip_paths", &svg);
    for c in PAPER {
        assert_eq!(series(&svg, "series", c), 1, "{c} path");
        assert_eq!(series(&svg, "spiral", c), 1, "{c} spiral");
    }
    for label in ["MCP", "start", "target", "y [m]", "z [m]"] {
        assert!(svg.contains(label), "missing {label}");
    }
}

#[test]
fn tip_paths_have_equal_axis_scales() {
    // A path along a quarter circle of radius 0.05 around the MCP: its y extent and z
    // extent are equal, so with equal scales the drawn polyline spans equal pixel widths
    // and heights.
    let mut s = report_common::synthetic("min_jerk", 3, 40);
    s.tip = (0..=40)
        .map(|i| {
            let th = 0.05 + 1.4 * i as f64 / 40.0;
            vec![0.0, 0.05 * th.cos(), 0.05 * th.sin()]
        })
        .collect();
    let svg = figures::tip_paths(std::slice::from_ref(&s)).unwrap();
    let tag = svg
        .split('<')
        .find(|t| t.contains("class=\"series min_jerk\""))
        .unwrap();
    let pts = tag
        .split("points=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    let xy: Vec<(f64, f64)> = pts
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect();
    let span = |f: fn(&(f64, f64)) -> f64| {
        let v: Vec<f64> = xy.iter().map(f).collect();
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    let (w, h) = (span(|p| p.0), span(|p| p.1));
    let expected = (1.45f64.cos() - 0.05f64.cos()).abs() / (1.45f64.sin() - 0.05f64.sin()).abs();
    assert!(
        (w / h - expected).abs() < 0.02,
        "pixel aspect {} vs data aspect {expected}",
        w / h
    );
}

#[test]
fn spiral_differences_one_line_per_criterion() {
    let svg = figures::spiral_differences(&four()).unwrap();
    check("spiral_differences", &svg);
    for c in PAPER {
        assert_eq!(series(&svg, "series", c), 1, "{c}");
    }
    assert!(svg.contains("t [s]") && svg.contains("[mm]"));
}

#[test]
fn joint_torques_one_panel_per_joint() {
    let svg = figures::joint_torques(&four()).unwrap();
    check("joint_torques", &svg);
    for c in PAPER {
        assert_eq!(
            series(&svg, "series", c),
            3,
            "{c}: one line per joint panel"
        );
    }
    for j in ["tau_alpha [N m]", "tau_beta [N m]", "tau_gamma [N m]"] {
        assert!(svg.contains(j), "missing axis label {j}");
    }
}

#[test]
fn energy_and_jerk_two_panels() {
    let svg = figures::energy_and_jerk(&four()).unwrap();
    check("energy_jerk", &svg);
    for c in PAPER {
        assert_eq!(series(&svg, "series", c), 2, "{c}");
    }
    assert!(svg.contains("T [J]") && svg.contains("m/s^3"));
}

#[test]
fn convergence_three_log_panels() {
    let svg = figures::convergence(&four()).unwrap();
    check("convergence", &svg);
    for c in PAPER {
        assert_eq!(series(&svg, "series", c), 3, "{c}");
    }
    assert!(svg.contains("inf_pr") && svg.contains("inf_du") && svg.contains("iteration"));
}

#[test]
fn snapshots_four_instants_per_criterion() {
    let sols = four();
    let svg = figures::snapshots(&sols, &FINGER_SEGMENT_LENGTHS).unwrap();
    check("snapshots", &svg);
    for c in PAPER {
        assert_eq!(series(&svg, "finger", c), 4, "{c}");
    }
    // 4 joint markers (MCP, PIP, DIP, tip) per snapshot.
    assert_eq!(count_tags_with(&svg, "circle", "cx="), 16 * 4);
    // The nearest nodes of 0, T/3, 2T/3, T for N = 30: 0, 10, 20, 30.
    for n in [0, 10, 20, 30] {
        assert!(svg.contains(&format!("data-node=\"{n}\"")), "node {n}");
    }
}

#[test]
fn animation_animates_the_finger() {
    let sols = four();
    let svg = figures::animation(&sols[1], &FINGER_SEGMENT_LENGTHS).unwrap();
    check("animation", &svg);
    assert_eq!(series(&svg, "finger", "min_torque_change"), 1);
    // The polyline's points and cx, cy of 4 joint markers.
    assert_eq!(svg.matches("<animate ").count(), 1 + 2 * 4);
    // Every animation holds one value per node (31 nodes).
    let values = svg
        .split("values=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    assert_eq!(values.split(';').count(), 31);
}

#[test]
fn criteria_keep_their_colour_across_figures() {
    let sols = four();
    let all = [
        figures::tip_paths(&sols).unwrap(),
        figures::spiral_differences(&sols).unwrap(),
        figures::joint_torques(&sols).unwrap(),
        figures::energy_and_jerk(&sols).unwrap(),
        figures::convergence(&sols).unwrap(),
        figures::snapshots(&sols, &FINGER_SEGMENT_LENGTHS).unwrap(),
    ];
    let mut hexes: Vec<String> = PAPER
        .iter()
        .map(|c| colour_hex(criterion_colour(c)))
        .collect();
    hexes.dedup();
    assert_eq!(hexes.len(), 4, "distinct colours");
    for svg in &all {
        for c in PAPER {
            let hex = colour_hex(criterion_colour(c));
            for tag in svg.split('<').filter(|t| t.contains(&format!(" {c}\""))) {
                assert!(tag.contains(&format!("stroke=\"{hex}\"")), "{c}: {tag}");
            }
        }
    }
}
