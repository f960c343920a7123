//! Fingertip paths in the y-z plane with their reference spirals (the paper's Figure 3
//! left), and the radial difference of each path to its spiral (Figure 3 right).
use super::{
    criterion_colour, padded_range, require, tag_series, FigureError, FIGURE_WIDTH, FONT,
    SERIES_WIDTH, SPIRAL_WIDTH,
};
use crate::report::solution_file::SolutionFile;
use crate::report::spiral::{spiral_metrics, SpiralMetrics};
use plotters::prelude::*;

const PATHS: &str = "tip_paths";
const DIFFERENCES: &str = "spiral_differences";

/// What the spiral figures call things.
#[derive(Clone, Debug, PartialEq)]
pub struct SpiralLabels {
    /// The followed point (e.g. `fingertip`).
    pub point: String,
    /// The pole (e.g. `MCP`).
    pub pole: String,
    /// The in-plane axes (e.g. `y`, `z`).
    pub axes: [String; 2],
}

impl Default for SpiralLabels {
    /// The index finger's: the fingertip, the MCP, the y-z plane.
    fn default() -> Self {
        SpiralLabels {
            point: "fingertip".into(),
            pole: "MCP".into(),
            axes: ["y".into(), "z".into()],
        }
    }
}

/// The solutions with `tip` replaced by the path of the point their `report.spiral` names,
/// in the spiral's plane coordinates relative to its pole (rows (0, a, b)), and the labels;
/// an error when a solution asks for no spiral or lacks the point.
pub fn spiral_inputs(
    figure: &str,
    solutions: &[SolutionFile],
) -> Result<(Vec<SolutionFile>, SpiralLabels), FigureError> {
    require(figure, solutions)?;
    let mut out = Vec::new();
    let mut labels = None;
    for s in solutions {
        let spiral = s.report.spiral.as_ref().ok_or_else(|| {
            FigureError::field(
                figure,
                s,
                "report.spiral",
                "is missing (the scenario asks for no log-spiral comparison)".into(),
            )
        })?;
        let track = s
            .points
            .iter()
            .find(|p| p.name == spiral.point)
            .ok_or_else(|| {
                FigureError::field(
                    figure,
                    s,
                    "points",
                    format!("has no path of `{}`", spiral.point),
                )
            })?;
        let mut t = s.clone();
        t.tip = track
            .positions
            .iter()
            .map(|p| {
                let d = [
                    p[0] - spiral.pole[0],
                    p[1] - spiral.pole[1],
                    p[2] - spiral.pole[2],
                ];
                let (a, b) = spiral.plane.project(&d);
                vec![0.0, a, b]
            })
            .collect();
        labels.get_or_insert_with(|| SpiralLabels {
            point: spiral.point.clone(),
            pole: spiral.pole_label.clone(),
            axes: spiral.plane.labels.clone(),
        });
        out.push(t);
    }
    Ok((out, labels.unwrap_or_default()))
}

fn metrics(figure: &str, s: &SolutionFile) -> Result<SpiralMetrics, FigureError> {
    if s.tip.is_empty() {
        return Err(FigureError::field(
            figure,
            s,
            "tip",
            "is empty (the problem has no point target)".into(),
        ));
    }
    spiral_metrics(&s.tip).map_err(|source| FigureError::Spiral {
        figure: figure.into(),
        criterion: s.criterion.clone(),
        source,
    })
}

/// Fingertip paths of the solutions in the y-z plane \[m\], each with its reference
/// logarithmic spiral (pole at the MCP = origin, through the path's start and end; thin
/// line of the same colour), equal axis scales, the MCP, start and target marked.
pub fn tip_paths(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    tip_paths_labelled(solutions, &SpiralLabels::default())
}

/// The paths of the point each solution's `report.spiral` names, with their spirals (as
/// [`tip_paths`], in the spiral's plane, labelled from the scenario).
pub fn spiral_paths(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    let (projected, labels) = spiral_inputs(PATHS, solutions)?;
    tip_paths_labelled(&projected, &labels)
}

/// The radial differences of the point each solution's `report.spiral` names (as
/// [`spiral_differences`], labelled from the scenario).
pub fn spiral_point_differences(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    let (projected, labels) = spiral_inputs(DIFFERENCES, solutions)?;
    spiral_differences_labelled(&projected, &labels)
}

fn tip_paths_labelled(
    solutions: &[SolutionFile],
    labels: &SpiralLabels,
) -> Result<String, FigureError> {
    require(PATHS, solutions)?;
    let all: Vec<SpiralMetrics> = solutions
        .iter()
        .map(|s| metrics(PATHS, s))
        .collect::<Result<_, _>>()?;
    let spirals: Vec<Vec<(f64, f64)>> = all.iter().map(|m| m.spiral_points(200)).collect();
    let paths: Vec<Vec<(f64, f64)>> = solutions
        .iter()
        .map(|s| s.tip.iter().map(|p| (p[1], p[2])).collect())
        .collect();
    let points = || {
        paths
            .iter()
            .chain(&spirals)
            .flatten()
            .copied()
            .chain(std::iter::once((0.0, 0.0)))
    };
    let (y0, y1) = padded_range(points().map(|p| p.0));
    let (z0, z1) = padded_range(points().map(|p| p.1));
    let err = |e: &dyn std::fmt::Display| FigureError::plot(PATHS, e);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (FIGURE_WIDTH, 720)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root
            .titled(
                &format!(
                    "{} paths and their logarithmic spirals",
                    capitalised(&labels.point)
                ),
                (FONT, 22),
            )
            .map_err(|e| err(&e))?;
        let builder = || {
            let mut b = ChartBuilder::on(&root);
            b.margin(15).x_label_area_size(50).y_label_area_size(75);
            b
        };
        // Equal scales: widen the ranges to the aspect ratio of the plotting area.
        let (pw, ph) = builder()
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(|e| err(&e))?
            .plotting_area()
            .dim_in_pixel();
        let scale = ((y1 - y0) / pw as f64).max((z1 - z0) / ph as f64);
        let (cy, cz) = (0.5 * (y0 + y1), 0.5 * (z0 + z1));
        let (hy, hz) = (0.5 * scale * pw as f64, 0.5 * scale * ph as f64);
        let mut chart = builder()
            .build_cartesian_2d(cy - hy..cy + hy, cz - hz..cz + hz)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(format!("{} [m]", labels.axes[0]))
            .y_desc(format!("{} [m]", labels.axes[1]))
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .x_label_formatter(&|v| super::tick(*v, 1.0))
            .y_label_formatter(&|v| super::tick(*v, 1.0))
            .draw()
            .map_err(|e| err(&e))?;
        for (k, s) in solutions.iter().enumerate() {
            let c = criterion_colour(&s.criterion);
            chart
                .draw_series(LineSeries::new(
                    spirals[k].iter().copied(),
                    c.stroke_width(SPIRAL_WIDTH),
                ))
                .map_err(|e| err(&e))?;
        }
        let mut labelled: Vec<&str> = Vec::new();
        for (k, s) in solutions.iter().enumerate() {
            let c = criterion_colour(&s.criterion);
            let series = chart
                .draw_series(LineSeries::new(
                    paths[k].iter().copied(),
                    c.stroke_width(SERIES_WIDTH),
                ))
                .map_err(|e| err(&e))?;
            if !labelled.contains(&s.criterion.as_str()) {
                labelled.push(&s.criterion);
                series.label(s.criterion.clone()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 4), (x + 20, y + 4)], c.filled())
                });
            }
        }
        let first = &paths[0];
        let start = first[0];
        let target = *first.last().expect("at least two nodes");
        let marks: [(&str, (f64, f64)); 3] = [
            (labels.pole.as_str(), (0.0, 0.0)),
            ("start", start),
            ("target", target),
        ];
        for (label, p) in marks {
            chart
                .draw_series(std::iter::once(Circle::new(p, 5, BLACK.filled())))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.to_string(),
                    p,
                    (FONT, 16).into_font().color(&BLACK).pos(
                        plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Left,
                            plotters::style::text_anchor::VPos::Bottom,
                        ),
                    ),
                )))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(|e| err(&e))?
            .label(format!(
                "thin lines: reference spirals (pole at the {})",
                labels.pole
            ))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
        chart
            .configure_series_labels()
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(tag_series(svg, solutions))
}

/// The absolute radial difference |r_n - r_s(theta_n)| \[mm\] of each fingertip path to its
/// reference spiral along the movement (over time t \[s\]), one line per solution.
pub fn spiral_differences(solutions: &[SolutionFile]) -> Result<String, FigureError> {
    spiral_differences_labelled(solutions, &SpiralLabels::default())
}

fn spiral_differences_labelled(
    solutions: &[SolutionFile],
    labels: &SpiralLabels,
) -> Result<String, FigureError> {
    require(DIFFERENCES, solutions)?;
    let all: Vec<SpiralMetrics> = solutions
        .iter()
        .map(|s| metrics(DIFFERENCES, s))
        .collect::<Result<_, _>>()?;
    let err = |e: &dyn std::fmt::Display| FigureError::plot(DIFFERENCES, e);
    let (t0, t1) = padded_range(solutions.iter().flat_map(|s| s.t.iter().copied()));
    let (_, d1) = padded_range(
        all.iter()
            .flat_map(|m| m.radial_differences.iter().map(|d| d * 1e3))
            .chain([0.0]),
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (FIGURE_WIDTH, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Radial difference of the {} path to its spiral",
                    labels.point
                ),
                (FONT, 22),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(75)
            .build_cartesian_2d(t0.max(0.0)..t1, 0.0..d1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("|r - r_s(theta)| [mm]")
            .y_label_formatter(&|v| super::tick(*v, d1))
            .x_label_formatter(&|v| super::tick(*v, t1 - t0))
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()
            .map_err(|e| err(&e))?;
        for (s, m) in solutions.iter().zip(&all) {
            let c = criterion_colour(&s.criterion);
            let series = chart
                .draw_series(LineSeries::new(
                    s.t.iter()
                        .zip(&m.radial_differences)
                        .map(|(t, d)| (*t, d * 1e3)),
                    c.stroke_width(SERIES_WIDTH),
                ))
                .map_err(|e| err(&e))?;
            series
                .label(format!(
                    "{} (mean {:.2} mm)",
                    s.criterion,
                    m.mean_radial_difference * 1e3
                ))
                .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 20, y + 4)], c.filled()));
        }
        chart
            .configure_series_labels()
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(tag_series(svg, solutions))
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}
