//! Paths of the target points and of the body points a scenario names, in the world-axis
//! projections that show them, one line per criterion and point.
use super::{
    criterion_colour, padded_range, require, tag_series, FigureError, FIGURE_WIDTH, FONT,
    SERIES_WIDTH,
};
use crate::report::model_data::{PointRole, ProjectionPlane};
use crate::report::solution_file::SolutionFile;
use plotters::prelude::*;

const FIGURE: &str = "point_paths";

/// Height of one projection panel \[px\].
const PANEL_HEIGHT: u32 = 520;

/// The world-axis projections (xy, yz, xz) in which a cloud of points spreads in both
/// directions by at least 2 % of its largest spread; when none does (a straight or
/// planar-degenerate motion), the one of largest spread.
pub fn projections_showing(points: &[[f64; 3]]) -> Vec<ProjectionPlane> {
    let extent = |a: usize| {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[a]), h.max(p[a]))
            });
        if hi >= lo {
            hi - lo
        } else {
            0.0
        }
    };
    let e = [extent(0), extent(1), extent(2)];
    let big = e.iter().copied().fold(0.0, f64::max);
    let planes = [(0, 1), (1, 2), (0, 2)];
    let shown: Vec<ProjectionPlane> = planes
        .iter()
        .filter(|(a, b)| big > 0.0 && e[*a] >= 0.02 * big && e[*b] >= 0.02 * big)
        .map(|&(a, b)| ProjectionPlane::axes(a, b))
        .collect();
    if !shown.is_empty() {
        return shown;
    }
    let best = planes
        .iter()
        .max_by(|x, y| (e[x.0] + e[x.1]).total_cmp(&(e[y.0] + e[y.1])))
        .copied()
        .unwrap_or((1, 2));
    vec![ProjectionPlane::axes(best.0, best.1)]
}

/// The paths of every point of the solution files (`points`: the target points and the
/// scenario's named points) in each world-axis projection that shows them
/// ([`projections_showing`]), one panel per projection with equal axis scales; each path a
/// line of its criterion's colour (`class="series <criterion>"`), its start a dot, a
/// target a cross, the point's name at its end.
pub fn point_paths(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    require(FIGURE, solutions)?;
    let names: Vec<&str> = solutions[0]
        .points
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    if names.is_empty() {
        return Err(FigureError::field(
            FIGURE,
            &solutions[0],
            "points",
            "is empty (the problem has no target point and the scenario names no body point in [[report.points]])".into(),
        ));
    }
    for s in solutions {
        for p in &s.points {
            if p.positions.len() != s.t.len()
                || p.positions.iter().flatten().any(|v| !v.is_finite())
            {
                return Err(FigureError::field(
                    FIGURE,
                    s,
                    "points",
                    format!("path of `{}` needs {} finite positions", p.name, s.t.len()),
                ));
            }
        }
    }
    let cloud: Vec<[f64; 3]> = solutions
        .iter()
        .flat_map(|s| s.points.iter())
        .flat_map(|p| p.positions.iter().copied().chain(p.target))
        .collect();
    let planes = projections_showing(&cloud);
    let err = |e: &dyn std::fmt::Display| FigureError::plot(FIGURE, e);
    let label = solutions[0].report.label().to_string();
    let mut svg = String::new();
    {
        let height = 50 + PANEL_HEIGHT * planes.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (FIGURE_WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(&format!("Point paths of the {label}"), (FONT, 22))
            .map_err(|e| err(&e))?;
        let areas = root.split_evenly((planes.len(), 1));
        for (k, (plane, area)) in planes.iter().zip(&areas).enumerate() {
            let project = |p: &[f64; 3]| plane.project(p);
            let (a0, a1) = padded_range(cloud.iter().map(|p| project(p).0));
            let (b0, b1) = padded_range(cloud.iter().map(|p| project(p).1));
            let builder = || {
                let mut b = ChartBuilder::on(area);
                b.margin(15).x_label_area_size(45).y_label_area_size(80);
                b
            };
            let (pw, ph) = builder()
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .map_err(|e| err(&e))?
                .plotting_area()
                .dim_in_pixel();
            let scale = ((a1 - a0) / pw as f64).max((b1 - b0) / ph as f64);
            let (ca, cb) = (0.5 * (a0 + a1), 0.5 * (b0 + b1));
            let (ha, hb) = (0.5 * scale * pw as f64, 0.5 * scale * ph as f64);
            let mut chart = builder()
                .caption(
                    format!("{}-{} projection", plane.labels[0], plane.labels[1]),
                    (FONT, 17),
                )
                .build_cartesian_2d(ca - ha..ca + ha, cb - hb..cb + hb)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(format!("{} [m]", plane.labels[0]))
                .y_desc(format!("{} [m]", plane.labels[1]))
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 16))
                .x_label_formatter(&|v| super::tick(*v, 2.0 * ha))
                .y_label_formatter(&|v| super::tick(*v, 2.0 * hb))
                .draw()
                .map_err(|e| err(&e))?;
            let mut labelled: Vec<&str> = Vec::new();
            for s in solutions {
                let c = criterion_colour(&s.criterion);
                for p in &s.points {
                    let pts: Vec<(f64, f64)> = p.positions.iter().map(project).collect();
                    let series = chart
                        .draw_series(LineSeries::new(pts.clone(), c.stroke_width(SERIES_WIDTH)))
                        .map_err(|e| err(&e))?;
                    if k == 0 && !labelled.contains(&s.criterion.as_str()) {
                        labelled.push(&s.criterion);
                        series.label(s.criterion.clone()).legend(move |(x, y)| {
                            Rectangle::new([(x, y - 4), (x + 20, y + 4)], c.filled())
                        });
                    }
                    if let Some(&start) = pts.first() {
                        chart
                            .draw_series(std::iter::once(Circle::new(start, 3, c.filled())))
                            .map_err(|e| err(&e))?;
                    }
                }
            }
            for p in &solutions[0].points {
                if let Some(t) = &p.target {
                    chart
                        .draw_series(std::iter::once(Cross::new(project(t), 6, BLACK)))
                        .map_err(|e| err(&e))?;
                }
                if let Some(end) = p.positions.last() {
                    let role = match p.role {
                        PointRole::Target => "",
                        PointRole::Named => " (named)",
                    };
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("{}{role}", p.name),
                            project(end),
                            (FONT, 14).into_font().color(&BLACK),
                        )))
                        .map_err(|e| err(&e))?;
                }
            }
            if k == 0 {
                chart
                    .configure_series_labels()
                    .label_font((FONT, 14))
                    .background_style(WHITE.mix(0.9))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(tag_series(svg, solutions))
}
