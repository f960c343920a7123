//! The self-contained HTML report of a comparison, and writing all figures to a folder.
use super::figures::{self, FigureError, FINGER_SEGMENT_LENGTHS};
use super::solution_file::{write_atomically, SolutionFile, SolutionFileError};
use super::tables::{
    cross_table_table, escape_html, solve_statistics_table, table2_table, wants_spiral,
};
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

/// The figures of a comparison and those left out.
#[derive(Clone, Debug, Default)]
pub struct Figures {
    /// (file name without `.svg`, caption, SVG text), in report order, animations
    /// (`animation_<criterion>`) last.
    pub drawn: Vec<(String, String, String)>,
    /// (figure, why it was left out).
    pub omitted: Vec<(String, String)>,
}

impl Figures {
    fn add(&mut self, name: &str, caption: String, result: Result<String, FigureError>) {
        match result {
            Ok(svg) => self.drawn.push((name.to_string(), caption, svg)),
            Err(e) => self.omitted.push((name.to_string(), e.to_string())),
        }
    }
    fn omit(&mut self, name: &str, why: &str) {
        self.omitted.push((name.to_string(), why.to_string()));
    }
}

/// Every figure the solutions allow, each drawn on its own: one that cannot be drawn is
/// left out with the reason, the rest is drawn. The log-spiral figures only when the
/// scenario asks for them (`[report.spiral]`; files without report options: when they
/// have a fingertip path), the jerk only with a target point, the quality figures only
/// with a quality section (a missing one is listed as left out).
pub fn all_figures(solutions: &[SolutionFile]) -> Figures {
    let mut f = Figures::default();
    if solutions.is_empty() {
        f.omit("all", "no solutions given");
        return f;
    }
    let label = solutions[0].report.label().to_string();
    // The finger-only figures only for files written before body skeletons were stored
    // (which the general figures cannot draw); a model without `[report]` and without
    // point targets is drawn by the general code, not as a finger.
    let legacy = solutions[0].report == Default::default()
        && solutions[0].points.is_empty()
        && solutions.iter().any(|s| s.bodies.is_empty());
    if let Some(sp) = &solutions[0].report.spiral {
        let plane = format!("{}-{}", sp.plane.labels[0], sp.plane.labels[1]);
        f.add(
            "tip_paths",
            format!("Paths of {} in the {plane} plane with the reference logarithmic spiral of each path (pole at the {}, through start and end).", sp.point, sp.pole_label),
            figures::spiral_paths(solutions),
        );
        f.add(
            "spiral_differences",
            format!(
                "Absolute radial difference of each path of {} to its spiral along the movement.",
                sp.point
            ),
            figures::spiral_point_differences(solutions),
        );
    } else if legacy && solutions.iter().all(|s| !s.tip.is_empty()) {
        f.add(
            "tip_paths",
            "Fingertip paths in the y-z plane with the reference logarithmic spiral of each path (pole at the MCP, through start and end; the paper's Figure 3 left).".into(),
            figures::tip_paths(solutions),
        );
        f.add(
            "spiral_differences",
            "Absolute radial difference of each fingertip path to its spiral along the movement (Figure 3 right).".into(),
            figures::spiral_differences(solutions),
        );
    }
    if !legacy {
        f.add(
            "point_paths",
            "Paths of the target points and of the named body points in the world-axis projections that show them (dots: starts, crosses: targets).".into(),
            figures::point_paths(solutions),
        );
        f.add(
            "joint_coordinates",
            "Joint coordinates over time, one panel per coordinate (rad for angles, m for lengths).".into(),
            figures::joint_coordinates(solutions),
        );
    }
    f.add(
        "joint_torques",
        "Joint torques (forces for translational coordinates) over time, constant on each interval.".into(),
        figures::joint_torques(solutions),
    );
    if !legacy {
        f.add(
            "energies",
            "Kinetic, potential (gravity and springs) and total energy at the nodes.".into(),
            figures::energies(solutions),
        );
    }
    if solutions.iter().all(|s| !s.jerk.is_empty()) {
        let point = solutions[0]
            .points
            .first()
            .map(|p| p.name.clone())
            .unwrap_or_else(|| "fingertip".into());
        f.add(
            "energy_jerk",
            format!("Kinetic energy and jerk magnitude of {point} over time."),
            figures::energy_and_jerk(solutions),
        );
    }
    let (drawn, bodies_missing): (Vec<&SolutionFile>, Vec<&SolutionFile>) =
        solutions.iter().partition(|s| !s.bodies.is_empty());
    if legacy {
        f.add(
            "snapshots",
            "Finger configurations at t = 0, T/3, 2T/3 and T (nearest nodes; the paper's Table 3)."
                .into(),
            figures::snapshots(solutions, &FINGER_SEGMENT_LENGTHS),
        );
    } else if bodies_missing.is_empty() {
        f.add(
            "snapshots",
            format!("The {label} at t = 0, T/3, 2T/3 and T (nearest nodes), every body projected on {}.", plane_words(solutions)),
            figures::model_snapshots(solutions),
        );
    } else {
        f.omit("snapshots", &format!("solution {}: field `bodies` is empty (written before body skeletons were stored: solve again)", bodies_missing[0].criterion));
    }
    let with_history: Vec<SolutionFile> = solutions
        .iter()
        .filter(|s| !s.history.is_empty())
        .cloned()
        .collect();
    for s in solutions.iter().filter(|s| s.history.is_empty()) {
        f.omit(
            &format!("convergence ({})", s.criterion),
            &format!("solution {}: field `history` is empty (status {}): left out of the convergence figure", s.criterion, s.status),
        );
    }
    if with_history.is_empty() {
        f.omit("convergence", "no solution has an Ipopt history");
    } else {
        f.add(
            "convergence",
            "Ipopt convergence history of the best start of each solve.".into(),
            figures::convergence(&with_history),
        );
    }
    if solutions.iter().all(|s| s.quality.is_some()) {
        f.add(
            "quality_balance",
            "Discretisation quality: energy change, cumulative work of torques and dampers, and their balance over time.".into(),
            figures::quality_balance(solutions),
        );
        f.add(
            "quality_steps",
            "Discretisation quality: largest per-step change of the coordinates and of the body orientations, with the warning thresholds (dashed).".into(),
            figures::quality_steps(solutions),
        );
    } else if !legacy {
        let missing: Vec<&str> = solutions
            .iter()
            .filter(|s| s.quality.is_none())
            .map(|s| s.criterion.as_str())
            .collect();
        f.omit(
            "quality",
            &format!("no discretisation-quality section in the solution files of {} (written by a solver without it)", missing.join(", ")),
        );
    }
    for s in solutions {
        let name = format!("animation_{}", file_safe(&s.criterion));
        if legacy {
            f.add(
                &name,
                format!("Animation of the {} movement.", s.criterion),
                figures::animation(s, &FINGER_SEGMENT_LENGTHS),
            );
        } else if drawn.iter().any(|d| std::ptr::eq(*d, s)) {
            f.add(
                &name,
                format!("Animation of the {} movement.", s.criterion),
                figures::model_animation(s),
            );
        } else {
            f.omit(
                &name,
                &format!("solution {}: field `bodies` is empty", s.criterion),
            );
        }
    }
    f
}

fn plane_words(solutions: &[SolutionFile]) -> String {
    match (
        &solutions[0].report.plane,
        figures::drawing_plane(solutions),
    ) {
        (Some(p), _) => format!("the scenario's {}-{} plane", p.labels[0], p.labels[1]),
        (None, Some(p)) => format!(
            "the best-fitting plane ({} to the right, {} up)",
            p.labels[0], p.labels[1]
        ),
        (None, None) => "a plane".into(),
    }
}

/// Every figure of a comparison as (file name without `.svg`, caption, SVG text); an error
/// for the first figure that cannot be drawn (see [`all_figures`] for the figures that can).
pub fn figures(solutions: &[SolutionFile]) -> Result<Vec<(String, String, String)>, FigureError> {
    let f = all_figures(solutions);
    match f.omitted.first() {
        Some((figure, why)) => Err(FigureError::Plot {
            figure: figure.clone(),
            message: why.clone(),
        }),
        None => Ok(f.drawn),
    }
}

fn file_safe(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    // File systems allow 255 bytes: long names keep 40 characters and a hash of the whole,
    // so that distinct names stay distinct.
    if s.len() > 64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        name.hash(&mut h);
        format!("{}_{:016x}", &s[..40], h.finish())
    } else {
        s
    }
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
    report_with_omissions(title, parameters, solutions, figures, &[])
}

/// [`report`] with a section listing the figures left out and why (`omitted`: (figure,
/// reason)); the Table 2 section only when the scenario asks for the spiral comparison.
pub fn report_with_omissions(
    title: &str,
    parameters: &[(String, String)],
    solutions: &[SolutionFile],
    figures: &[(String, String)],
    omitted: &[(String, String)],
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
    if wants_spiral(solutions) {
        let heading = match solutions.first().and_then(|s| s.report.spiral.as_ref()) {
            Some(sp) => format!("Path of {} and logarithmic spiral", sp.point),
            None => "Fingertip path and logarithmic spiral (Table 2)".to_string(),
        };
        out.push_str(&format!(
            "<h2 id=\"table2\">{}</h2>\n",
            escape_html(&heading)
        ));
        out.push_str(&table2_table(solutions).to_html());
    }
    out.push_str("<h2 id=\"cross\">Cross table of the criteria</h2>\n");
    out.push_str(&cross_table_table(solutions).to_html());
    out.push_str("<h2 id=\"statistics\">Solve statistics</h2>\n");
    out.push_str(&solve_statistics_table(solutions).to_html());
    if !omitted.is_empty() {
        out.push_str("<h2 id=\"omitted\">Left out</h2>\n<ul>\n");
        for (figure, why) in omitted {
            out.push_str(&format!(
                "<li class=\"omitted\"><b>{}</b>: {}</li>\n",
                escape_html(figure),
                escape_html(why)
            ));
        }
        out.push_str("</ul>\n");
    }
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

/// What was written, and what was left out.
#[derive(Clone, Debug, Default)]
pub struct Written {
    /// The files written.
    pub paths: Vec<PathBuf>,
    /// (figure, why it was left out).
    pub omitted: Vec<(String, String)>,
}

/// Writes every figure as `dir/<name>.svg` (animations as `dir/animation_<criterion>.svg`),
/// each file atomically; returns the paths written, or the first figure that could not be
/// drawn (see [`write_all_figures`] for writing what can be drawn).
pub fn write_figures(dir: &Path, solutions: &[SolutionFile]) -> Result<Vec<PathBuf>, ReportError> {
    create_dir(dir)?;
    write_figure_files(dir, &figures(solutions)?)
}

/// Writes every figure that can be drawn (as [`write_figures`]) and says which were left
/// out and why.
pub fn write_all_figures(dir: &Path, solutions: &[SolutionFile]) -> Result<Written, ReportError> {
    create_dir(dir)?;
    let f = all_figures(solutions);
    Ok(Written {
        paths: write_figure_files(dir, &f.drawn)?,
        omitted: f.omitted,
    })
}

/// Writes each figure as `dir/<name>.svg` and, but for the animations, `dir/<name>.png`
/// (skipped when the machine has no font: install fonts-dejavu-core). The PNGs are
/// rendered on every core at once (resvg is pure Rust); the files are written in order.
fn write_figure_files(
    dir: &Path,
    all: &[(String, String, String)],
) -> Result<Vec<PathBuf>, ReportError> {
    let rendered = render_pngs(all);
    let mut paths = Vec::new();
    for ((name, _, svg), png) in all.iter().zip(rendered) {
        let path = dir.join(format!("{name}.svg"));
        write_atomically(&path, svg.as_bytes())?;
        paths.push(path);
        match png {
            None | Some(Err(crate::report::png::PngError::NoFont)) => {}
            Some(Ok(png)) => {
                let path = dir.join(format!("{name}.png"));
                write_atomically(&path, &png)?;
                paths.push(path);
            }
            Some(Err(source)) => {
                return Err(ReportError::Png {
                    figure: name.clone(),
                    source,
                })
            }
        }
    }
    Ok(paths)
}

type Rendered = Option<Result<Vec<u8>, crate::report::png::PngError>>;

/// The PNG of every figure but the animations (`None`), rendered by up to as many threads
/// as the machine has cores, each taking every k-th figure.
fn render_pngs(all: &[(String, String, String)]) -> Vec<Rendered> {
    let render = |(name, _, svg): &(String, String, String)| -> Rendered {
        (!name.starts_with("animation_")).then(|| crate::report::png::svg_to_png(svg))
    };
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(all.len().max(1));
    if threads <= 1 {
        return all.iter().map(render).collect();
    }
    let mut out: Vec<Rendered> = (0..all.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (t..all.len())
                        .step_by(threads)
                        .map(|i| (i, render(&all[i])))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for w in workers {
            // A panic while rendering one figure is that thread's; resume it here.
            for (i, png) in w.join().unwrap_or_else(|e| std::panic::resume_unwind(e)) {
                out[i] = png;
            }
        }
    });
    out
}

/// Writes every figure that can be drawn (as [`write_all_figures`]) and `dir/report.html`
/// with the figures inlined (animations included) and a list of the figures left out,
/// each file atomically; returns the paths written and the figures left out.
pub fn write_comparison(
    dir: &Path,
    title: &str,
    parameters: &[(String, String)],
    solutions: &[SolutionFile],
) -> Result<Written, ReportError> {
    create_dir(dir)?;
    let f = all_figures(solutions);
    let mut paths = write_figure_files(dir, &f.drawn)?;
    let inline: Vec<(String, String)> = f.drawn.into_iter().map(|(_, c, s)| (c, s)).collect();
    let html = report_with_omissions(title, parameters, solutions, &inline, &f.omitted);
    let path = dir.join("report.html");
    write_atomically(&path, html.as_bytes())?;
    paths.push(path);
    Ok(Written {
        paths,
        omitted: f.omitted,
    })
}
