//! The self-contained HTML report of a comparison, and writing all figures to a folder.
use super::figures::{self, FigureError, FINGER_SEGMENT_LENGTHS};
use super::solution_file::{write_atomically, SolutionFile, SolutionFileError};
use super::tables::{cross_table_table, escape_html, solve_statistics_table, table2_table};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a report could not be made or written.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A file could not be written (names the file).
    #[error(transparent)]
    File(#[from] SolutionFileError),
    /// A figure could not be rendered to PNG (names the figure).
    #[error("{figure}.png: {source}")]
    Png {
        /// The figure.
        figure: String,
        /// What happened.
        source: crate::report::png::PngError,
    },
    /// The output folder could not be created.
    #[error("{path}: {source}")]
    Dir {
        /// The folder.
        path: String,
        /// What happened.
        source: std::io::Error,
    },
}

/// Every figure of a comparison as (file name without `.svg`, caption, SVG text), in
/// report order, animations (`animation_<criterion>`) last.
pub fn figures(solutions: &[SolutionFile]) -> Result<Vec<(String, String, String)>, FigureError> {
    let mut out = vec![
        (
            "tip_paths".to_string(),
            "Fingertip paths in the y-z plane with the reference logarithmic spiral of each path (pole at the MCP, through start and end; the paper's Figure 3 left).".to_string(),
            figures::tip_paths(solutions)?,
        ),
        (
            "spiral_differences".into(),
            "Absolute radial difference of each fingertip path to its spiral along the movement (Figure 3 right).".into(),
            figures::spiral_differences(solutions)?,
        ),
        (
            "joint_torques".into(),
            "Joint torques over time (Figure 4).".into(),
            figures::joint_torques(solutions)?,
        ),
        (
            "energy_jerk".into(),
            "Kinetic energy and fingertip jerk magnitude over time (Figure 5).".into(),
            figures::energy_and_jerk(solutions)?,
        ),
        (
            "snapshots".into(),
            "Finger configurations at t = 0, T/3, 2T/3 and T (nearest nodes; the paper's Table 3).".into(),
            figures::snapshots(solutions, &FINGER_SEGMENT_LENGTHS)?,
        ),
        (
            "convergence".into(),
            "Ipopt convergence history of the best start of each solve.".into(),
            figures::convergence(solutions)?,
        ),
    ];
    for s in solutions {
        out.push((
            format!("animation_{}", file_safe(&s.criterion)),
            format!("Animation of the {} movement.", s.criterion),
            figures::animation(s, &FINGER_SEGMENT_LENGTHS)?,
        ));
    }
    Ok(out)
}

fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Strips an XML declaration (plotters writes none; kept for foreign SVGs) so the SVG can
/// be inlined in HTML.
fn inline_svg(svg: &str) -> &str {
    let s = svg.trim_start();
    if s.starts_with("<?xml") {
        s.find("?>").map(|k| &s[k + 2..]).unwrap_or(s)
    } else {
        s
    }
}

/// A self-contained HTML page: the title, the scenario's parameters, the Table 2
/// analogue, the cross table of the four paper criteria, the solve statistics (status,
/// iterations, time, starts, residuals) and the figures (inline SVG with captions).
pub fn report(
    title: &str,
    parameters: &[(String, String)],
    solutions: &[SolutionFile],
    figures: &[(String, String)],
) -> String {
    let mut out = String::new();
    let t = escape_html(title);
    out.push_str(&format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{t}</title>\n<style>\n\
         body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; }}\n\
         table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}\n\
         th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }}\n\
         th {{ background: #eee; }} td:first-child, th:first-child {{ text-align: left; }}\n\
         figure {{ margin: 1.5em 0; }} figcaption {{ font-size: 0.9em; color: #333; }}\n\
         p.note {{ font-size: 0.85em; color: #444; }}\n</style>\n</head>\n<body>\n<h1>{t}</h1>\n"
    ));
    out.push_str("<h2 id=\"parameters\">Scenario parameters</h2>\n<table>\n<thead><tr><th>parameter</th><th>value</th></tr></thead>\n<tbody>\n");
    for (k, v) in parameters {
        out.push_str(&format!(
            "<tr><td>{}</td><td>{}</td></tr>\n",
            escape_html(k),
            escape_html(v)
        ));
    }
    out.push_str("</tbody>\n</table>\n");
    out.push_str("<h2 id=\"table2\">Fingertip path and logarithmic spiral (Table 2)</h2>\n");
    out.push_str(&table2_table(solutions).to_html());
    out.push_str("<h2 id=\"cross\">Cross table of the criteria</h2>\n");
    out.push_str(&cross_table_table(solutions).to_html());
    out.push_str("<h2 id=\"statistics\">Solve statistics</h2>\n");
    out.push_str(&solve_statistics_table(solutions).to_html());
    if !figures.is_empty() {
        out.push_str("<h2 id=\"figures\">Figures</h2>\n");
    }
    for (caption, svg) in figures {
        out.push_str("<figure>\n");
        out.push_str(inline_svg(svg));
        out.push_str(&format!(
            "\n<figcaption>{}</figcaption>\n</figure>\n",
            escape_html(caption)
        ));
    }
    out.push_str("</body>\n</html>\n");
    out
}

fn create_dir(dir: &Path) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Dir {
        path: dir.display().to_string(),
        source,
    })
}

/// Writes every figure as `dir/<name>.svg` (animations as `dir/animation_<criterion>.svg`),
/// each file atomically; returns the paths written.
pub fn write_figures(dir: &Path, solutions: &[SolutionFile]) -> Result<Vec<PathBuf>, ReportError> {
    create_dir(dir)?;
    write_figure_files(dir, &figures(solutions)?)
}

/// Writes each figure as `dir/<name>.svg` and, but for the animations, `dir/<name>.png`
/// (skipped when the machine has no font: install fonts-dejavu-core).
fn write_figure_files(
    dir: &Path,
    all: &[(String, String, String)],
) -> Result<Vec<PathBuf>, ReportError> {
    let mut paths = Vec::new();
    for (name, _, svg) in all {
        let path = dir.join(format!("{name}.svg"));
        write_atomically(&path, svg.as_bytes())?;
        paths.push(path);
        if name.starts_with("animation_") {
            continue;
        }
        match crate::report::png::svg_to_png(svg) {
            Ok(png) => {
                let path = dir.join(format!("{name}.png"));
                write_atomically(&path, &png)?;
                paths.push(path);
            }
            Err(crate::report::png::PngError::NoFont) => {}
            Err(source) => {
                return Err(ReportError::Png {
                    figure: name.clone(),
                    source,
                })
            }
        }
    }
    Ok(paths)
}

/// Writes every figure (as [`write_figures`]) and `dir/report.html` with the figures
/// inlined (animations included), each file atomically; returns the paths written.
pub fn write_comparison(
    dir: &Path,
    title: &str,
    parameters: &[(String, String)],
    solutions: &[SolutionFile],
) -> Result<Vec<PathBuf>, ReportError> {
    create_dir(dir)?;
    let all = figures(solutions)?;
    let mut paths = write_figure_files(dir, &all)?;
    let inline: Vec<(String, String)> = all.into_iter().map(|(_, c, s)| (c, s)).collect();
    let html = report(title, parameters, solutions, &inline);
    let path = dir.join("report.html");
    write_atomically(&path, html.as_bytes())?;
    paths.push(path);
    Ok(paths)
}
