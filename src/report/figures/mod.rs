//! Figures of a comparison (SVG, drawn with plotters or written directly), with one shared
//! style: every criterion keeps one colour across all figures, every figure has a legend
//! and axis labels with units, and is 800 px wide.
//!
//! Each data series is an SVG `<polyline>` tagged with `class="series <criterion>"`
//! (reference spirals: `class="spiral <criterion>"`), so that tests and style sheets can
//! find them. PNG output is not offered: plotters' bitmap backend needs a font
//! rasteriser (its `ttf` or `ab_glyph` feature with a font), which this crate does not
//! enable.
pub mod bodies;
pub mod convergence;
pub mod coordinates;
pub mod energies;
pub mod energy_jerk;
pub mod muscles;
pub mod point_paths;
pub mod quality;
pub mod snapshots;
pub mod tip_paths;
pub mod torques;

pub use bodies::{drawing_plane, model_animation, model_snapshots};
pub use coordinates::joint_coordinates;
pub use energies::energies;
pub use point_paths::{point_paths, projections_showing};
pub use quality::{quality_balance, quality_steps};
pub use tip_paths::{spiral_paths, spiral_point_differences, SpiralLabels};

pub use convergence::convergence;
pub use energy_jerk::energy_and_jerk;
pub use snapshots::{
    animation, joint_positions, snapshot_nodes, snapshots, FINGER_SEGMENT_LENGTHS,
};
pub use tip_paths::{spiral_differences, tip_paths};
pub use torques::joint_torques;

use super::solution_file::SolutionFile;
use super::spiral::SpiralError;
use plotters::style::RGBColor;
use thiserror::Error;

/// Width of every figure \[px\].
pub const FIGURE_WIDTH: u32 = 800;

/// Why a figure could not be drawn.
#[derive(Debug, Error)]
pub enum FigureError {
    /// Nothing to draw.
    #[error("figure `{figure}`: no solutions given")]
    NoSolutions {
        /// The figure.
        figure: String,
    },
    /// A field a figure needs is empty or does not fit.
    #[error("figure `{figure}`: solution `{criterion}`: field `{field}`: {message}")]
    Field {
        /// The figure.
        figure: String,
        /// The solution's criterion.
        criterion: String,
        /// The field.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The spiral of a path is undefined.
    #[error("figure `{figure}`: solution `{criterion}`: field `tip`: {source}")]
    Spiral {
        /// The figure.
        figure: String,
        /// The solution's criterion.
        criterion: String,
        /// Why.
        source: SpiralError,
    },
    /// plotters failed.
    #[error("figure `{figure}`: drawing failed: {message}")]
    Plot {
        /// The figure.
        figure: String,
        /// plotters' message.
        message: String,
    },
}

impl FigureError {
    pub(crate) fn field(figure: &str, s: &SolutionFile, field: &str, message: String) -> Self {
        FigureError::Field {
            figure: figure.into(),
            criterion: s.criterion.clone(),
            field: field.into(),
            message,
        }
    }
    pub(crate) fn plot(figure: &str, e: impl std::fmt::Display) -> Self {
        FigureError::Plot {
            figure: figure.into(),
            message: e.to_string(),
        }
    }
}

/// The fixed colour of a criterion (the same in every figure); unknown names get grey.
pub fn criterion_colour(criterion: &str) -> RGBColor {
    match criterion {
        "min_effort" => RGBColor(0x1F, 0x77, 0xB4),
        "min_torque_change" => RGBColor(0xFF, 0x7F, 0x0E),
        "min_kinetic_energy" => RGBColor(0x2C, 0xA0, 0x2C),
        "min_jerk" => RGBColor(0xD6, 0x27, 0x28),
        "min_angular_jerk" => RGBColor(0x94, 0x67, 0xBD),
        "min_jerk_interior" => RGBColor(0x8C, 0x56, 0x4B),
        "min_excitation" => RGBColor(0x17, 0xBE, 0xCF),
        "min_activation" => RGBColor(0xBC, 0xBD, 0x22),
        "min_jerk+10min_excitation" => RGBColor(0xE3, 0x77, 0xC2),
        "min_kinetic_energy+1e-4min_excitation" => RGBColor(0x39, 0x3B, 0x79),
        _ => RGBColor(0x7F, 0x7F, 0x7F),
    }
}

/// The colour as `#RRGGBB` (upper case, as plotters writes it).
pub fn colour_hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Stroke width of data series \[px\].
pub(crate) const SERIES_WIDTH: u32 = 2;
/// Stroke width of reference spirals \[px\].
pub(crate) const SPIRAL_WIDTH: u32 = 1;
/// Stroke width of threshold lines \[px\] (3: no series has it, so tagging finds them).
pub(crate) const THRESHOLD_WIDTH: u32 = 3;
/// Font of titles, labels and legends.
pub(crate) const FONT: &str = "sans-serif";

/// Checks that the solutions are not empty.
pub(crate) fn require(figure: &str, solutions: &[SolutionFile]) -> Result<(), FigureError> {
    if solutions.is_empty() {
        Err(FigureError::NoSolutions {
            figure: figure.into(),
        })
    } else {
        Ok(())
    }
}

/// Tags the polylines of every criterion's colour: width [`SERIES_WIDTH`] becomes
/// `class="series <criterion>"`, width [`SPIRAL_WIDTH`] `class="spiral <criterion>"`.
pub(crate) fn tag_series(svg: String, solutions: &[SolutionFile]) -> String {
    let mut svg = svg;
    let mut seen = Vec::new();
    for s in solutions {
        if seen.contains(&s.criterion) {
            continue;
        }
        seen.push(s.criterion.clone());
        let hex = colour_hex(criterion_colour(&s.criterion));
        let class = super::tables::escape_html(&s.criterion);
        for (kind, width) in [("series", SERIES_WIDTH), ("spiral", SPIRAL_WIDTH)] {
            let from = format!(
                "<polyline fill=\"none\" opacity=\"1\" stroke=\"{hex}\" stroke-width=\"{width}\""
            );
            let to = format!("<polyline class=\"{kind} {class}\" fill=\"none\" opacity=\"1\" stroke=\"{hex}\" stroke-width=\"{width}\"");
            svg = svg.replace(&from, &to);
        }
    }
    svg
}

/// (min, max) of finite values, widened by 5 % (and to a unit interval if flat).
pub(crate) fn padded_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-300 {
        let w = if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
        return (lo - w, hi + w);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// One panel of a stacked line figure: one series per solution.
pub(crate) struct Panel {
    /// Panel title.
    pub title: String,
    /// x axis label with unit.
    pub x_desc: String,
    /// y axis label with unit.
    pub y_desc: String,
    /// Logarithmic y axis (non-positive values are left out).
    pub log_y: bool,
    /// Integer ticks on the x axis (iterations).
    pub x_integer: bool,
    /// (criterion, points) of every series.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Horizontal reference lines (value, label), drawn dashed in black
    /// (`class="threshold"`), e.g. warning thresholds.
    pub thresholds: Vec<(f64, String)>,
}

impl Panel {
    /// A linear panel over time t \[s\] without thresholds.
    pub(crate) fn over_time(
        title: String,
        y_desc: String,
        series: Vec<(String, Vec<(f64, f64)>)>,
    ) -> Self {
        Panel {
            title,
            x_desc: "t [s]".into(),
            y_desc,
            log_y: false,
            x_integer: false,
            series,
            thresholds: Vec::new(),
        }
    }
}

/// Height of each of `panels` stacked panels \[px\]: 300 for a few, down to 170 for many.
pub(crate) fn panel_height(panels: usize) -> u32 {
    match panels {
        0..=4 => 300,
        5..=8 => 230,
        _ => 170,
    }
}

/// Draws panels stacked vertically, `panel_height` px each, under a title; the legend
/// (criterion colours) in the first panel.
pub(crate) fn stacked_panels(
    figure: &str,
    title: &str,
    panels: &[Panel],
    panel_height: u32,
    solutions: &[SolutionFile],
) -> Result<String, FigureError> {
    use plotters::coord::combinators::IntoLogRange;
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| FigureError::plot(figure, e);
    let height = 50 + panel_height * panels.len() as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (FIGURE_WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let root = root.titled(title, (FONT, 22)).map_err(|e| err(&e))?;
        let areas = root.split_evenly((panels.len(), 1));
        for (k, (panel, area)) in panels.iter().zip(&areas).enumerate() {
            let (x0, x1) = padded_range(panel.series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
            let x0 = if x0 < 0.0 && panel.series.iter().all(|s| s.1.iter().all(|p| p.0 >= 0.0)) {
                0.0
            } else {
                x0
            };
            let mut builder = ChartBuilder::on(area);
            builder
                .caption(&panel.title, (FONT, 18))
                .margin(10)
                .x_label_area_size(45)
                .y_label_area_size(85);
            let mut labelled: Vec<&str> = Vec::new();
            if panel.log_y {
                let ys = panel
                    .series
                    .iter()
                    .flat_map(|s| s.1.iter().map(|p| p.1))
                    .filter(|v| *v > 0.0 && v.is_finite());
                let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v), h.max(v))
                });
                let (lo, hi) = if lo.is_finite() {
                    (lo / 2.0, if hi > lo { hi * 2.0 } else { lo * 10.0 })
                } else {
                    (1e-3, 1.0)
                };
                let mut chart = builder
                    .build_cartesian_2d(x0..x1, (lo..hi).log_scale())
                    .map_err(|e| err(&e))?;
                chart
                    .configure_mesh()
                    .x_desc(panel.x_desc.as_str())
                    .y_desc(panel.y_desc.as_str())
                    .label_style((FONT, 14))
                    .axis_desc_style((FONT, 16))
                    .y_label_formatter(&|v| format!("{v:.0e}"))
                    .x_label_formatter(&|v| x_tick(*v, panel.x_integer, x1 - x0))
                    .draw()
                    .map_err(|e| err(&e))?;
                for (name, pts) in &panel.series {
                    let c = criterion_colour(name);
                    let pts: Vec<(f64, f64)> = pts
                        .iter()
                        .copied()
                        .filter(|p| p.1 > 0.0 && p.1.is_finite() && p.0.is_finite())
                        .collect();
                    let s = chart
                        .draw_series(LineSeries::new(pts, c.stroke_width(SERIES_WIDTH)))
                        .map_err(|e| err(&e))?;
                    if k == 0 && !labelled.contains(&name.as_str()) {
                        labelled.push(name);
                        s.label(name.clone()).legend(move |(x, y)| {
                            Rectangle::new([(x, y - 4), (x + 20, y + 4)], c.filled())
                        });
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
            } else {
                let (y0, y1) = padded_range(
                    panel
                        .series
                        .iter()
                        .flat_map(|s| s.1.iter().map(|p| p.1))
                        .chain(panel.thresholds.iter().map(|t| t.0)),
                );
                let mut chart = builder
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(|e| err(&e))?;
                chart
                    .configure_mesh()
                    .x_desc(panel.x_desc.as_str())
                    .y_desc(panel.y_desc.as_str())
                    .label_style((FONT, 14))
                    .axis_desc_style((FONT, 16))
                    .y_label_formatter(&|v| tick(*v, y1 - y0))
                    .x_label_formatter(&|v| x_tick(*v, panel.x_integer, x1 - x0))
                    .draw()
                    .map_err(|e| err(&e))?;
                for (name, pts) in &panel.series {
                    let c = criterion_colour(name);
                    let s = chart
                        .draw_series(LineSeries::new(
                            pts.iter().copied(),
                            c.stroke_width(SERIES_WIDTH),
                        ))
                        .map_err(|e| err(&e))?;
                    if k == 0 && !labelled.contains(&name.as_str()) {
                        labelled.push(name);
                        s.label(name.clone()).legend(move |(x, y)| {
                            Rectangle::new([(x, y - 4), (x + 20, y + 4)], c.filled())
                        });
                    }
                }
                for (value, label) in &panel.thresholds {
                    chart
                        .draw_series(DashedLineSeries::new(
                            [(x0, *value), (x1, *value)],
                            6,
                            4,
                            BLACK.stroke_width(THRESHOLD_WIDTH),
                        ))
                        .map_err(|e| err(&e))?;
                    chart
                        .draw_series(std::iter::once(Text::new(
                            label.clone(),
                            (x0, *value),
                            (FONT, 13).into_font().color(&BLACK),
                        )))
                        .map_err(|e| err(&e))?;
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
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(tag_series(svg, solutions))
}

/// A tick label: "0" for values that are zero up to rounding (relative to the axis span),
/// plain decimals between 0.01 and 10^4, otherwise scientific notation.
pub(crate) fn tick(v: f64, span: f64) -> String {
    let a = v.abs();
    if a <= 1e-9 * span.abs() || a == 0.0 {
        "0".into()
    } else if (9.999e-3..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0');
        s.trim_end_matches('.').to_string()
    } else {
        let s = format!("{v:.2e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

fn x_tick(v: f64, integer: bool, span: f64) -> String {
    if integer {
        format!("{v:.0}")
    } else {
        tick(v, span)
    }
}
