//! Finger configurations: snapshots at four instants, one row per criterion (the paper's
//! Table 3), and an animated SVG of each movement (SMIL `<animate>`).
//!
//! These SVGs are written directly (not with plotters). Joint positions in the y-z plane
//! follow the planar chain: the MCP at the origin, segment k of length l_k at the
//! absolute angle u_0 + ... + u_k, measured from +y towards +z.
use super::{colour_hex, criterion_colour, require, FigureError, FIGURE_WIDTH, FONT};
use crate::report::solution_file::SolutionFile;
use crate::report::tables::escape_html;
use std::fmt::Write;

const SNAPSHOTS: &str = "snapshots";
const ANIMATION: &str = "animation";

/// Segment lengths of the index finger \[m\]: proximal, medial, distal phalanx (spec
/// section 1; the distal one ends at the fingertip).
pub const FINGER_SEGMENT_LENGTHS: [f64; 3] = [0.0466, 0.0272, 0.0184];

/// Joint positions (y, z) \[m\] of a planar chain with relative angles `u` \[rad\]: the base
/// (origin) followed by the end of every segment (for the finger: MCP, PIP, DIP, tip).
/// Uses min(u.len(), segment_lengths.len()) segments.
pub fn joint_positions(u: &[f64], segment_lengths: &[f64]) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0)];
    let (mut y, mut z, mut angle) = (0.0, 0.0, 0.0);
    for (du, l) in u.iter().zip(segment_lengths) {
        angle += du;
        y += l * angle.cos();
        z += l * angle.sin();
        out.push((y, z));
    }
    out
}

/// The nodes nearest to t = 0, T/3, 2T/3 and T (T = last entry of `t`); None if `t` is
/// empty.
pub fn snapshot_nodes(t: &[f64]) -> Option<[usize; 4]> {
    let (t0, t1) = (*t.first()?, *t.last()?);
    let nearest = |target: f64| {
        (0..t.len())
            .min_by(|&a, &b| (t[a] - target).abs().total_cmp(&(t[b] - target).abs()))
            .unwrap_or(0)
    };
    Some([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].map(|f| nearest(t0 + f * (t1 - t0))))
}

fn check(figure: &str, s: &SolutionFile, segment_lengths: &[f64]) -> Result<(), FigureError> {
    if segment_lengths.is_empty() || segment_lengths.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
        return Err(FigureError::field(
            figure,
            s,
            "segment_lengths",
            "must be non-empty, positive and finite".into(),
        ));
    }
    if s.u.is_empty() || s.u.iter().any(|r| r.len() != segment_lengths.len()) {
        return Err(FigureError::field(
            figure,
            s,
            "u",
            format!(
                "needs non-empty rows of {} joint angles (one per segment)",
                segment_lengths.len()
            ),
        ));
    }
    if s.t.len() != s.u.len() {
        return Err(FigureError::field(
            figure,
            s,
            "t",
            format!("has {} entries, u has {} rows", s.t.len(), s.u.len()),
        ));
    }
    Ok(())
}

/// Maps (y, z) \[m\] to pixels with one scale for both axes.
pub(super) struct View {
    ymin: f64,
    zmax: f64,
    scale: f64,
}

impl View {
    /// A view of the box \[ymin, ymax\] x \[zmin, zmax\] fitted into w x h pixels.
    fn fit(points: impl Iterator<Item = (f64, f64)>, w: f64, h: f64) -> View {
        let (mut y0, mut y1, mut z0, mut z1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (y, z) in points {
            y0 = y0.min(y);
            y1 = y1.max(y);
            z0 = z0.min(z);
            z1 = z1.max(z);
        }
        let pad = 0.06 * (y1 - y0).max(z1 - z0).max(1e-9);
        let (y0, y1, z0, z1) = (y0 - pad, y1 + pad, z0 - pad, z1 + pad);
        let scale = (w / (y1 - y0)).min(h / (z1 - z0));
        View {
            ymin: y0,
            zmax: z1,
            scale,
        }
    }
    fn px(&self, (y, z): (f64, f64), ox: f64, oy: f64) -> (f64, f64) {
        (
            ox + (y - self.ymin) * self.scale,
            oy + (self.zmax - z) * self.scale,
        )
    }
}

pub(super) fn points_attr(ps: &[(f64, f64)]) -> String {
    let mut s = String::new();
    for (k, (x, y)) in ps.iter().enumerate() {
        if k > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{x:.2},{y:.2}");
    }
    s
}

pub(super) fn svg_open(out: &mut String, w: f64, h: f64) {
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"{FONT}\">"
    );
    let _ = writeln!(
        out,
        "<rect x=\"0\" y=\"0\" width=\"{w:.0}\" height=\"{h:.0}\" fill=\"#FFFFFF\"/>"
    );
}

/// Draws a scale bar of `metres` at (x, y) px.
fn scale_bar(out: &mut String, view: &View, x: f64, y: f64, metres: f64) {
    let len = metres * view.scale;
    let _ = writeln!(
        out,
        "<line x1=\"{x:.2}\" y1=\"{y:.2}\" x2=\"{:.2}\" y2=\"{y:.2}\" stroke=\"#000000\" stroke-width=\"2\"/>",
        x + len
    );
    let _ = writeln!(
        out,
        "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"13\">{:.0} mm (same scale in y and z; y to the right, z up)</text>",
        x + len + 8.0,
        y + 4.0,
        metres * 1e3
    );
}

/// The finger at the nodes nearest to t = 0, T/3, 2T/3, T: one row per solution, the
/// segments (`segment_lengths` \[m\], one per joint, e.g. [`FINGER_SEGMENT_LENGTHS`]) as a
/// polyline of the criterion's colour (`class="finger <criterion>"`) with joint markers,
/// the fingertip target (end of the first path) as a cross, all cells at one scale.
pub fn snapshots(
    solutions: &[SolutionFile],
    segment_lengths: &[f64],
) -> Result<String, FigureError> {
    require(SNAPSHOTS, solutions)?;
    for s in solutions {
        check(SNAPSHOTS, s, segment_lengths)?;
    }
    let nodes: Vec<[usize; 4]> = solutions
        .iter()
        .map(|s| snapshot_nodes(&s.t).expect("t checked non-empty"))
        .collect();
    let chains: Vec<Vec<Vec<(f64, f64)>>> = solutions
        .iter()
        .zip(&nodes)
        .map(|(s, ns)| {
            ns.iter()
                .map(|&n| joint_positions(&s.u[n], segment_lengths))
                .collect()
        })
        .collect();
    let (label_w, top, cell_w, cell_h, bottom) = (140.0, 60.0, 162.0, 150.0, 40.0);
    let view = View::fit(
        chains.iter().flatten().flatten().copied(),
        cell_w - 10.0,
        cell_h - 10.0,
    );
    let width = FIGURE_WIDTH as f64;
    let height = top + cell_h * solutions.len() as f64 + bottom;
    let mut out = String::new();
    svg_open(&mut out, width, height);
    let _ = writeln!(
        out,
        "<text x=\"{:.0}\" y=\"20\" font-size=\"18\" text-anchor=\"middle\">Finger configurations at t = 0, T/3, 2T/3, T</text>",
        width / 2.0
    );
    let t_end = solutions[0].t.last().copied().unwrap_or(0.0);
    for (c, frac) in ["0", "T/3", "2T/3", "T"].iter().enumerate() {
        let x = label_w + cell_w * (c as f64 + 0.5);
        let n = nodes[0][c];
        let _ = writeln!(
            out,
            "<text x=\"{x:.1}\" y=\"40\" font-size=\"14\" text-anchor=\"middle\">t = {frac}</text>\n<text x=\"{x:.1}\" y=\"55\" font-size=\"12\" text-anchor=\"middle\">({:.2} s, node {n})</text>",
            solutions[0].t[n]
        );
    }
    let _ = t_end;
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
            let ps: Vec<(f64, f64)> = chains[r][c]
                .iter()
                .map(|&p| view.px(p, ox, oy + 5.0))
                .collect();
            if let Some(target) = s.tip.last().filter(|p| p.len() == 3) {
                let (tx, ty) = view.px((target[1], target[2]), ox, oy + 5.0);
                let _ = writeln!(
                    out,
                    "<path d=\"M{:.2},{:.2} L{:.2},{:.2} M{:.2},{:.2} L{:.2},{:.2}\" stroke=\"#000000\" stroke-width=\"1\"/>",
                    tx - 5.0, ty - 5.0, tx + 5.0, ty + 5.0, tx - 5.0, ty + 5.0, tx + 5.0, ty - 5.0
                );
            }
            let _ = writeln!(
                out,
                "<polyline class=\"finger {name}\" data-node=\"{}\" fill=\"none\" stroke=\"{hex}\" stroke-width=\"4\" stroke-linecap=\"round\" points=\"{}\"/>",
                nodes[r][c],
                points_attr(&ps)
            );
            for (k, (x, y)) in ps.iter().enumerate() {
                let (rad, fill) = if k == 0 {
                    (4.0, "#000000")
                } else {
                    (3.0, "#FFFFFF")
                };
                let _ = writeln!(
                    out,
                    "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{rad}\" fill=\"{fill}\" stroke=\"#000000\" stroke-width=\"1\"/>"
                );
            }
        }
    }
    scale_bar(&mut out, &view, label_w, height - bottom / 2.0, 0.02);
    out.push_str("</svg>\n");
    Ok(out)
}

/// An animated SVG of one movement: the finger (`class="finger <criterion>"`) and its
/// joint markers move through the nodes in real time (SMIL `<animate>` of the polyline's
/// points and of the markers' centres, repeating), over the faint fingertip path and
/// the target. The MCP is the black marker at the origin.
pub fn animation(solution: &SolutionFile, segment_lengths: &[f64]) -> Result<String, FigureError> {
    let s = solution;
    check(ANIMATION, s, segment_lengths)?;
    let chains: Vec<Vec<(f64, f64)>> =
        s.u.iter()
            .map(|u| joint_positions(u, segment_lengths))
            .collect();
    let (w, h, top) = (FIGURE_WIDTH as f64, 560.0, 50.0);
    let view = View::fit(chains.iter().flatten().copied(), w - 40.0, h - top - 60.0);
    let px: Vec<Vec<(f64, f64)>> = chains
        .iter()
        .map(|c| c.iter().map(|&p| view.px(p, 20.0, top)).collect())
        .collect();
    let (t0, t1) = (s.t[0], *s.t.last().expect("checked"));
    let dur = if t1 > t0 { t1 - t0 } else { 1.0 };
    let key_times: Vec<String> = if s.t.len() >= 2 && t1 > t0 {
        let mut k: Vec<String> =
            s.t.iter()
                .map(|t| format!("{:.6}", (t - t0) / dur))
                .collect();
        k[0] = "0".into();
        *k.last_mut().expect("non-empty") = "1".into();
        k
    } else {
        Vec::new()
    };
    let hex = colour_hex(criterion_colour(&s.criterion));
    let name = escape_html(&s.criterion);
    let mut out = String::new();
    svg_open(&mut out, w, h);
    let _ = writeln!(
        out,
        "<text x=\"{:.0}\" y=\"28\" font-size=\"20\" text-anchor=\"middle\" fill=\"{hex}\">{name}: finger movement ({dur:.2} s, repeating)</text>",
        w / 2.0
    );
    let tip_trace: Vec<(f64, f64)> = px.iter().filter_map(|c| c.last().copied()).collect();
    let _ = writeln!(
        out,
        "<polyline class=\"trace {name}\" fill=\"none\" stroke=\"{hex}\" stroke-width=\"1\" stroke-opacity=\"0.5\" points=\"{}\"/>",
        points_attr(&tip_trace)
    );
    if let Some(&(tx, ty)) = tip_trace.last() {
        let _ = writeln!(
            out,
            "<path d=\"M{:.2},{:.2} L{:.2},{:.2} M{:.2},{:.2} L{:.2},{:.2}\" stroke=\"#000000\" stroke-width=\"1\"/>",
            tx - 6.0, ty - 6.0, tx + 6.0, ty + 6.0, tx - 6.0, ty + 6.0, tx + 6.0, ty - 6.0
        );
    }
    let key_attr = if key_times.is_empty() {
        String::new()
    } else {
        format!(" keyTimes=\"{}\"", key_times.join(";"))
    };
    let anim = |attr: &str, values: String| {
        format!(
            "<animate attributeName=\"{attr}\" dur=\"{dur:.6}s\" repeatCount=\"indefinite\" calcMode=\"linear\"{key_attr} values=\"{values}\"/>"
        )
    };
    let all_points: Vec<String> = px.iter().map(|c| points_attr(c)).collect();
    let _ = writeln!(
        out,
        "<polyline class=\"finger {name}\" fill=\"none\" stroke=\"{hex}\" stroke-width=\"5\" stroke-linecap=\"round\" points=\"{}\">\n{}\n</polyline>",
        all_points[0],
        anim("points", all_points.join(";"))
    );
    for k in 0..px[0].len() {
        let (x, y) = px[0][k];
        let (rad, fill) = if k == 0 {
            (5.0, "#000000")
        } else {
            (4.0, "#FFFFFF")
        };
        let xs: Vec<String> = px.iter().map(|c| format!("{:.2}", c[k].0)).collect();
        let ys: Vec<String> = px.iter().map(|c| format!("{:.2}", c[k].1)).collect();
        let _ = writeln!(
            out,
            "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{rad}\" fill=\"{fill}\" stroke=\"#000000\" stroke-width=\"1\">\n{}\n{}\n</circle>",
            anim("cx", xs.join(";")),
            anim("cy", ys.join(";"))
        );
    }
    scale_bar(&mut out, &view, 20.0, h - 25.0, 0.02);
    out.push_str("</svg>\n");
    Ok(out)
}
