//! Plain-text (markdown) and HTML tables of a comparison: the paper's Table 2 analogue,
//! the cross table of criteria, and the solve statistics.
use super::solution_file::SolutionFile;
use super::spiral::spiral_metrics;
use crate::ocp::PAPER_CRITERIA;

/// The paper's Table 2: mean difference of the fingertip path to the spiral \[m\].
pub const PAPER_TABLE2: [(&str, f64); 4] = [
    ("min_effort", 0.0160),
    ("min_torque_change", 0.0038),
    ("min_kinetic_energy", 0.0019),
    ("min_jerk", 0.0019),
];

/// The paper's Table 2 value of a criterion (None for criteria the paper does not have).
pub fn paper_table2_value(criterion: &str) -> Option<f64> {
    PAPER_TABLE2
        .iter()
        .find(|(c, _)| *c == criterion)
        .map(|(_, v)| *v)
}

/// A table: a header row and rows of cells (already formatted).
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Column headers.
    pub headers: Vec<String>,
    /// Rows, each with one cell per header.
    pub rows: Vec<Vec<String>>,
    /// Notes printed below the table.
    pub notes: Vec<String>,
}

impl Table {
    /// The table as GitHub markdown (columns padded for plain-text reading).
    pub fn to_markdown(&self) -> String {
        let cols = self.headers.len();
        let mut width: Vec<usize> = self.headers.iter().map(|h| h.chars().count()).collect();
        for row in &self.rows {
            for (k, cell) in row.iter().enumerate().take(cols) {
                width[k] = width[k].max(cell.chars().count());
            }
        }
        let line = |cells: &[String]| {
            let mut s = String::from("|");
            for (k, w) in width.iter().enumerate() {
                let c = cells.get(k).map(String::as_str).unwrap_or("");
                s.push_str(&format!(" {c:<w$} |"));
            }
            s.push('\n');
            s
        };
        let mut out = line(&self.headers);
        out.push('|');
        for w in &width {
            out.push_str(&format!("-{}-|", "-".repeat(*w)));
        }
        out.push('\n');
        for row in &self.rows {
            out.push_str(&line(row));
        }
        for note in &self.notes {
            out.push('\n');
            out.push_str(note);
            out.push('\n');
        }
        out
    }

    /// The table as an HTML `<table>` (cells escaped), notes as paragraphs.
    pub fn to_html(&self) -> String {
        let mut out = String::from("<table>\n<thead><tr>");
        for h in &self.headers {
            out.push_str(&format!("<th>{}</th>", escape_html(h)));
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for row in &self.rows {
            out.push_str("<tr>");
            for c in row {
                out.push_str(&format!("<td>{}</td>", escape_html(c)));
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody>\n</table>\n");
        for note in &self.notes {
            out.push_str(&format!("<p class=\"note\">{}</p>\n", escape_html(note)));
        }
        out
    }
}

/// Escapes `&`, `<`, `>`, `"` and `'` for HTML and XML text and attributes.
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Whether the solutions ask for the log-spiral comparison (the first one's
/// `report.spiral`, or, for files without report options, a fingertip path).
pub fn wants_spiral(solutions: &[SolutionFile]) -> bool {
    solutions.first().is_some_and(|s| {
        s.report.spiral.is_some()
            || (s.report == Default::default() && !s.tip.is_empty() && s.points.is_empty())
    })
}

/// The Table 2 analogue as a [`Table`] (see [`table2`]): the spiral metrics of the point
/// the scenario's `[report.spiral]` names (for files without report options: of `tip`,
/// pole at the origin, y-z plane), and the paper's column only when the scenario asks for
/// it (`paper_table2`, the index finger).
pub fn table2_table(solutions: &[SolutionFile]) -> Table {
    let paper = solutions
        .first()
        .is_some_and(|s| s.report.paper_table2 || s.report == Default::default());
    let mut headers = [
        "criterion",
        "status",
        "objective",
        "iterations",
        "solve time [s]",
        "mean radial difference to spiral [m]",
        "mean slope difference [m/rad]",
    ]
    .map(String::from)
    .to_vec();
    if paper {
        headers.push("paper Table 2 [m]".into());
    }
    headers.push("resolved at this N".into());
    let mut notes = Vec::new();
    let mut pole = "MCP joint".to_string();
    let rows = solutions
        .iter()
        .map(|s| {
            let path = match (
                &s.report.spiral,
                crate::report::figures::tip_paths::spiral_inputs("table2", std::slice::from_ref(s)),
            ) {
                (Some(sp), Ok((p, _))) => {
                    pole = sp.pole_label.clone();
                    Ok(p[0].tip.clone())
                }
                (Some(_), Err(e)) => Err(e.to_string()),
                (None, _) => Ok(s.tip.clone()),
            };
            let (radial, slope) =
                match path.and_then(|p| spiral_metrics(&p).map_err(|e| e.to_string())) {
                    Ok(m) => (
                        format!("{:.4}", m.mean_radial_difference),
                        format!("{:.4}", m.mean_slope_difference),
                    ),
                    Err(e) => {
                        notes.push(format!("{}: no spiral metrics: {e}", s.criterion));
                        ("-".into(), "-".into())
                    }
                };
            let mut row = vec![
                s.criterion.clone(),
                s.status.clone(),
                format!("{:.6e}", s.objective),
                s.iterations.to_string(),
                format!("{:.2}", s.solve_seconds),
                radial,
                slope,
            ];
            if paper {
                row.push(
                    paper_table2_value(&s.criterion)
                        .map(|v| format!("{v:.4}"))
                        .unwrap_or_else(|| "-".into()),
                );
            }
            row.push(crate::report::quality_summary::resolution_cell(
                s.quality.as_ref(),
            ));
            row
        })
        .collect();
    notes.push(format!(
        "Radial difference: mean over nodes of |r_n - r_s(theta_n)|, pole at the {pole}, \
         spiral through start and end. Slope difference: mean over nodes of the absolute difference of \
         dr/dtheta of path and spiral, both by central differences in theta along the nodes \
         (one-sided at the ends)."
    ));
    Table {
        headers,
        rows,
        notes,
    }
}

/// The Table 2 analogue (markdown): one row per solution with criterion, status, objective,
/// iterations, solve time, mean radial and slope difference to the spiral, and the paper's
/// Table 2 value ("-" for criteria the paper does not have).
pub fn table2(solutions: &[SolutionFile]) -> String {
    table2_table(solutions).to_markdown()
}

/// The columns of the cross table: the solutions' criteria (in order, each once) when every
/// solution was evaluated under them, else the paper's four.
pub fn compared_criteria(solutions: &[SolutionFile]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in solutions {
        if !out.contains(&s.criterion) {
            out.push(s.criterion.clone());
        }
    }
    if !out.is_empty()
        && out
            .iter()
            .all(|c| solutions.iter().all(|s| s.criteria.contains_key(c)))
    {
        out
    } else {
        PAPER_CRITERIA.iter().map(|c| c.to_string()).collect()
    }
}

/// The cross table as a [`Table`] (see [`cross_table`]).
pub fn cross_table_table(solutions: &[SolutionFile]) -> Table {
    let criteria = compared_criteria(solutions);
    let mut headers = vec!["solution \\ criterion".to_string()];
    headers.extend(criteria.iter().cloned());
    let value = |s: &SolutionFile, c: &str| s.criteria.get(c).copied().filter(|v| v.is_finite());
    let minima: Vec<Option<f64>> = criteria
        .iter()
        .map(|c| {
            solutions
                .iter()
                .filter_map(|s| value(s, c))
                .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))))
        })
        .collect();
    let diagonal: Vec<Option<f64>> = criteria
        .iter()
        .map(|c| {
            solutions
                .iter()
                .find(|s| s.criterion == *c)
                .and_then(|s| value(s, c))
        })
        .collect();
    let rows = solutions
        .iter()
        .map(|s| {
            let mut row = vec![s.criterion.clone()];
            for (k, c) in criteria.iter().enumerate() {
                row.push(match value(s, c) {
                    None => "-".into(),
                    Some(v) => {
                        let star = if minima[k] == Some(v) { "*" } else { "" };
                        let ratio = match diagonal[k] {
                            Some(d) if d > 0.0 && v / d < 1e3 => format!(" ({:.3}x)", v / d),
                            Some(d) if d > 0.0 => format!(" ({:.2e}x)", v / d),
                            _ => String::new(),
                        };
                        format!("{v:.4e}{star}{ratio}")
                    }
                });
            }
            row
        })
        .collect();
    Table {
        headers,
        rows,
        notes: vec![
            "Rows: the criterion solved; columns: the criterion evaluated on that solution \
             (SI units). *: the smallest value of the column. In parentheses: the ratio to \
             the column's diagonal entry (the solution that minimises that criterion)."
                .into(),
        ],
    }
}

/// The cross table (markdown): rows = solutions, columns = the four paper criteria
/// evaluated on them, the column minimum marked with `*`, the ratio to the column's
/// diagonal entry in parentheses.
pub fn cross_table(solutions: &[SolutionFile]) -> String {
    cross_table_table(solutions).to_markdown()
}

/// Solve statistics as a [`Table`]: status, iterations, time, starts and residuals.
pub fn solve_statistics_table(solutions: &[SolutionFile]) -> Table {
    let headers = [
        "criterion",
        "status",
        "iterations",
        "solve time [s]",
        "starts (best/converged/tried)",
        "DEL residual [N m s]",
        "pi_0 residual [N m s]",
        "pi_N residual [N m s]",
        "target distance [m]",
        "bound violation",
        "holonomic |g(q)|",
    ]
    .map(String::from)
    .to_vec();
    let rows = solutions
        .iter()
        .map(|s| {
            let r = &s.residuals;
            vec![
                s.criterion.clone(),
                s.status.clone(),
                s.iterations.to_string(),
                format!("{:.2}", s.solve_seconds),
                format!(
                    "{}/{}/{}",
                    s.starts.reached_best, s.starts.converged, s.starts.tried
                ),
                format!("{:.2e}", r.del_max),
                format!("{:.2e}", r.initial_momentum),
                format!("{:.2e}", r.final_momentum),
                format!("{:.2e}", r.target),
                format!("{:.2e}", r.bound_violation),
                format!("{:.2e}", r.holonomic),
            ]
        })
        .collect();
    Table {
        headers,
        rows,
        notes: Vec::new(),
    }
}

/// Solve statistics (markdown).
pub fn solve_statistics(solutions: &[SolutionFile]) -> String {
    solve_statistics_table(solutions).to_markdown()
}
