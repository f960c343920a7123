//! Snapshots and animations of any model: every body's skeleton (inboard joint point
//! joined to its outboard joint points and its distal end), projected on the scenario's
//! plane (`[report] plane`) or on the best-fitting plane of the motion.
use super::snapshots::{points_attr, snapshot_nodes, svg_open};
use super::{colour_hex, criterion_colour, require, FigureError, FIGURE_WIDTH};
use crate::report::model_data::ProjectionPlane;
use crate::report::solution_file::SolutionFile;
use crate::report::tables::escape_html;
use std::fmt::Write;

const SNAPSHOTS: &str = "snapshots";

/// Every body's projected skeleton at one node.
type Frame = Vec<Vec<(f64, f64)>>;
const ANIMATION: &str = "animation";

/// The plane of the drawings: the first solution's `report.plane`, else the best-fitting
/// plane of all skeleton points of all solutions.
pub fn drawing_plane(solutions: &[SolutionFile]) -> Option<ProjectionPlane> {
    if let Some(p) = solutions.first().and_then(|s| s.report.plane.clone()) {
        return Some(p);
    }
    let cloud: Vec<[f64; 3]> = solutions
        .iter()
        .flat_map(|s| s.bodies.iter())
        .flat_map(|b| b.points.iter().flatten().copied())
        .collect();
    ProjectionPlane::best_fitting(&cloud)
}

fn check(figure: &str, s: &SolutionFile) -> Result<(), FigureError> {
    if s.bodies.is_empty() {
        return Err(FigureError::field(
            figure,
            s,
            "bodies",
            "is empty (solution files written before body skeletons were stored lack it: solve again)".into(),
        ));
    }
    for b in &s.bodies {
        if b.points.len() != s.t.len()
            || b.points
                .iter()
                .any(|r| r.is_empty() || r.len() != b.points[0].len())
            || b.points.iter().flatten().flatten().any(|v| !v.is_finite())
        {
            return Err(FigureError::field(
                figure,
                s,
                "bodies",
                format!(
                    "body `{}` needs {} rows of the same number of finite points",
                    b.name,
                    s.t.len()
                ),
            ));
        }
    }
    Ok(())
}

/// The drawing order of a skeleton: one arm \[p0, p1\], several \[p1, p0, p2, p0, p3, ...\].
fn skeleton_path(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    match points.len() {
        0 | 1 => points.to_vec(),
        2 => points.to_vec(),
        _ => {
            let mut out = vec![points[1]];
            for p in &points[2..] {
                out.push(points[0]);
                out.push(*p);
            }
            out
        }
    }
}

/// Maps plane coordinates \[m\] to pixels, one scale for both axes.
struct Fit {
    a0: f64,
    b1: f64,
    scale: f64,
}

impl Fit {
    fn new(points: impl Iterator<Item = (f64, f64)>, w: f64, h: f64) -> Fit {
        let (mut a0, mut a1, mut b0, mut b1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (a, b) in points {
            a0 = a0.min(a);
            a1 = a1.max(a);
            b0 = b0.min(b);
            b1 = b1.max(b);
        }
        if !a0.is_finite() {
            (a0, a1, b0, b1) = (0.0, 1.0, 0.0, 1.0);
        }
        let pad = 0.06 * (a1 - a0).max(b1 - b0).max(1e-9);
        let (a0, a1, b0, b1) = (a0 - pad, a1 + pad, b0 - pad, b1 + pad);
        let scale = (w / (a1 - a0)).min(h / (b1 - b0));
        // Centre the box.
        let (ea, eb) = (w / scale - (a1 - a0), h / scale - (b1 - b0));
        Fit {
            a0: a0 - 0.5 * ea,
            b1: b1 + 0.5 * eb,
            scale,
        }
    }
    fn px(&self, (a, b): (f64, f64), ox: f64, oy: f64) -> (f64, f64) {
        (
            ox + (a - self.a0) * self.scale,
            oy + (self.b1 - b) * self.scale,
        )
    }
}

/// A round length near a quarter of `span` (1, 2 or 5 times a power of ten) \[m\].
fn bar_length(span: f64) -> f64 {
    let x = (span / 4.0).max(1e-12);
    let p = 10f64.powf(x.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|l| *l <= x)
        .unwrap_or(p)
}

fn scale_bar(out: &mut String, fit: &Fit, plane: &ProjectionPlane, x: f64, y: f64, span: f64) {
    let metres = bar_length(span);
    let len = metres * fit.scale;
    let text = if metres >= 1.0 {
        format!("{metres} m")
    } else {
        format!("{} mm", metres * 1e3)
    };
    let _ = writeln!(
        out,
        "<line x1=\"{x:.2}\" y1=\"{y:.2}\" x2=\"{:.2}\" y2=\"{y:.2}\" stroke=\"#000000\" stroke-width=\"2\"/>",
        x + len
    );
    let _ = writeln!(
        out,
        "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"12\">{text} (equal scales; right: {}, up: {})</text>",
        x + len + 8.0,
        y + 4.0,
        escape_html(&plane.labels[0]),
        escape_html(&plane.labels[1])
    );
}

fn projected(s: &SolutionFile, plane: &ProjectionPlane, n: usize) -> Vec<Vec<(f64, f64)>> {
    s.bodies
        .iter()
        .map(|b| b.points[n].iter().map(|p| plane.project(p)).collect())
        .collect()
}

/// The model at the nodes nearest to t = 0, T/3, 2T/3 and T: one row per solution, every
/// body a polyline of the criterion's colour (`class="body <criterion>"`, one per body and
/// cell) with its inboard joint as a dot, target points as crosses, all cells at one scale.
pub fn model_snapshots(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    require(SNAPSHOTS, solutions)?;
    for s in solutions {
        check(SNAPSHOTS, s)?;
    }
    let plane = drawing_plane(solutions).ok_or_else(|| {
        FigureError::field(
            SNAPSHOTS,
            &solutions[0],
            "bodies",
            "has no points to fit a plane to".into(),
        )
    })?;
    let nodes: Vec<[usize; 4]> = solutions
        .iter()
        .map(|s| {
            snapshot_nodes(&s.t)
                .ok_or_else(|| FigureError::field(SNAPSHOTS, s, "t", "is empty".into()))
        })
        .collect::<Result<_, _>>()?;
    let cells: Vec<Vec<Frame>> = solutions
        .iter()
        .zip(&nodes)
        .map(|(s, ns)| ns.iter().map(|&n| projected(s, &plane, n)).collect())
        .collect();
    let targets: Vec<(f64, f64)> = solutions[0]
        .points
        .iter()
        .filter_map(|p| p.target.as_ref().map(|t| plane.project(t)))
        .collect();
    let (label_w, top, cell_w, cell_h, bottom) = (140.0, 60.0, 162.0, 150.0, 40.0);
    let all = || {
        cells
            .iter()
            .flatten()
            .flatten()
            .flatten()
            .copied()
            .chain(targets.iter().copied())
    };
    let fit = Fit::new(all(), cell_w - 10.0, cell_h - 10.0);
    let span = (cell_w - 10.0) / fit.scale;
    let width = FIGURE_WIDTH as f64;
    let height = top + cell_h * solutions.len() as f64 + bottom;
    let label = escape_html(solutions[0].report.label());
    let mut out = String::new();
    svg_open(&mut out, width, height);
    let _ = writeln!(
        out,
        "<text x=\"{:.0}\" y=\"20\" font-size=\"18\" text-anchor=\"middle\">{label} configurations at t = 0, T/3, 2T/3, T</text>",
        width / 2.0
    );
    for (c, frac) in ["0", "T/3", "2T/3", "T"].iter().enumerate() {
        let x = label_w + cell_w * (c as f64 + 0.5);
        let n = nodes[0][c];
        let _ = writeln!(
            out,
            "<text x=\"{x:.1}\" y=\"40\" font-size=\"14\" text-anchor=\"middle\">t = {frac}</text>\n<text x=\"{x:.1}\" y=\"55\" font-size=\"12\" text-anchor=\"middle\">({:.2} s, node {n})</text>",
            solutions[0].t[n]
        );
    }
    for (r, s) in solutions.iter().enumerate() {
        let hex = colour_hex(criterion_colour(&s.criterion));
        let name = escape_html(&s.criterion);
        let oy = top + cell_h * r as f64;
        let _ = writeln!(
            out,
            "<text x=\"8\" y=\"{:.1}\" font-size=\"13\" fill=\"{hex}\" font-weight=\"bold\">{name}</text>",
            oy + cell_h / 2.0
        );
        for c in 0..4 {
            let ox = label_w + cell_w * c as f64 + 5.0;
            let _ = writeln!(
                out,
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#CCCCCC\"/>",
                ox - 5.0, oy, cell_w, cell_h
            );
            for &t in &targets {
                let (tx, ty) = fit.px(t, ox, oy + 5.0);
                cross(&mut out, tx, ty, 5.0);
            }
            for body in &cells[r][c] {
                let ps: Vec<(f64, f64)> = body.iter().map(|&p| fit.px(p, ox, oy + 5.0)).collect();
                let _ = writeln!(
                    out,
                    "<polyline class=\"body {name}\" data-node=\"{}\" fill=\"none\" stroke=\"{hex}\" stroke-width=\"4\" stroke-linecap=\"round\" stroke-linejoin=\"round\" points=\"{}\"/>",
                    nodes[r][c],
                    points_attr(&skeleton_path(&ps))
                );
                let (x, y) = ps[0];
                let _ = writeln!(
                    out,
                    "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"3\" fill=\"#FFFFFF\" stroke=\"#000000\" stroke-width=\"1\"/>"
                );
            }
        }
    }
    scale_bar(&mut out, &fit, &plane, label_w, height - bottom / 2.0, span);
    out.push_str("</svg>\n");
    Ok(out)
}

fn cross(out: &mut String, x: f64, y: f64, r: f64) {
    let _ = writeln!(
        out,
        "<path d=\"M{:.2},{:.2} L{:.2},{:.2} M{:.2},{:.2} L{:.2},{:.2}\" stroke=\"#000000\" stroke-width=\"1\"/>",
        x - r, y - r, x + r, y + r, x - r, y + r, x + r, y - r
    );
}

/// An animated SVG of one movement: every body (`class="body <criterion>"`) moves through
/// the nodes in real time (SMIL `<animate>` of each polyline's points, repeating), over
/// the faint paths of the solution's points (`class="trace <criterion>"`) and its targets.
pub fn model_animation(solution: &SolutionFile) -> Result<String, FigureError> {
    let s = solution;
    check(ANIMATION, s)?;
    let plane = drawing_plane(std::slice::from_ref(s)).ok_or_else(|| {
        FigureError::field(
            ANIMATION,
            s,
            "bodies",
            "has no points to fit a plane to".into(),
        )
    })?;
    let frames: Vec<Frame> = (0..s.t.len()).map(|n| projected(s, &plane, n)).collect();
    let traces: Vec<Vec<(f64, f64)>> = s
        .points
        .iter()
        .map(|p| p.positions.iter().map(|x| plane.project(x)).collect())
        .collect();
    let targets: Vec<(f64, f64)> = s
        .points
        .iter()
        .filter_map(|p| p.target.as_ref().map(|t| plane.project(t)))
        .collect();
    let (w, h, top) = (FIGURE_WIDTH as f64, 560.0, 50.0);
    let fit = Fit::new(
        frames
            .iter()
            .flatten()
            .flatten()
            .copied()
            .chain(traces.iter().flatten().copied())
            .chain(targets.iter().copied()),
        w - 40.0,
        h - top - 60.0,
    );
    let span = (w - 40.0) / fit.scale;
    let (t0, t1) = (s.t[0], *s.t.last().expect("checked"));
    let dur = if t1 > t0 { t1 - t0 } else { 1.0 };
    let key_attr = if s.t.len() >= 2 && t1 > t0 {
        let mut k: Vec<String> =
            s.t.iter()
                .map(|t| format!("{:.6}", (t - t0) / dur))
                .collect();
        k[0] = "0".into();
        *k.last_mut().expect("non-empty") = "1".into();
        format!(" keyTimes=\"{}\"", k.join(";"))
    } else {
        String::new()
    };
    let hex = colour_hex(criterion_colour(&s.criterion));
    let name = escape_html(&s.criterion);
    let label = escape_html(s.report.label());
    let mut out = String::new();
    svg_open(&mut out, w, h);
    let _ = writeln!(
        out,
        "<text x=\"{:.0}\" y=\"28\" font-size=\"20\" text-anchor=\"middle\" fill=\"{hex}\">{name}: {label} movement ({dur:.2} s, repeating)</text>",
        w / 2.0
    );
    for tr in &traces {
        let ps: Vec<(f64, f64)> = tr.iter().map(|&p| fit.px(p, 20.0, top)).collect();
        let _ = writeln!(
            out,
            "<polyline class=\"trace {name}\" fill=\"none\" stroke=\"{hex}\" stroke-width=\"1\" stroke-opacity=\"0.5\" points=\"{}\"/>",
            points_attr(&ps)
        );
    }
    for &t in &targets {
        let (tx, ty) = fit.px(t, 20.0, top);
        cross(&mut out, tx, ty, 6.0);
    }
    for k in 0..s.bodies.len() {
        let values: Vec<String> = frames
            .iter()
            .map(|f| {
                let ps: Vec<(f64, f64)> = f[k].iter().map(|&p| fit.px(p, 20.0, top)).collect();
                points_attr(&skeleton_path(&ps))
            })
            .collect();
        let _ = writeln!(
            out,
            "<polyline class=\"body {name}\" fill=\"none\" stroke=\"{hex}\" stroke-width=\"5\" stroke-linecap=\"round\" stroke-linejoin=\"round\" points=\"{}\">\n<animate attributeName=\"points\" dur=\"{dur:.6}s\" repeatCount=\"indefinite\" calcMode=\"linear\"{key_attr} values=\"{}\"/>\n</polyline>",
            values[0],
            values.join(";")
        );
    }
    scale_bar(&mut out, &fit, &plane, 20.0, h - 25.0, span);
    out.push_str("</svg>\n");
    Ok(out)
}
