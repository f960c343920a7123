//! Tables and the HTML report: every table, header and criterion appears; the cross table
//! is 4x4 numeric with the column minima marked; write_comparison writes every file.
mod report_common;
use dmocc::report::{cross_table, report, table2, write_comparison};
use report_common::{four, PAPER};

/// The body rows of a markdown table, split into trimmed cells (without the outer bars).
fn markdown_rows(table: &str) -> Vec<Vec<String>> {
    table
        .lines()
        .filter(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            l.trim()
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

#[test]
fn table2_has_every_criterion_and_the_paper_values() {
    let t = table2(&four());
    for h in [
        "criterion",
        "status",
        "objective",
        "iterations",
        "solve time [s]",
        "mean radial difference to spiral [m]",
        "mean slope difference",
        "paper Table 2 [m]",
    ] {
        assert!(t.contains(h), "header {h}");
    }
    let rows = markdown_rows(&t);
    assert_eq!(rows.len(), 4);
    let paper = ["0.0160", "0.0038", "0.0019", "0.0019"];
    for (row, (c, p)) in rows.iter().zip(PAPER.iter().zip(paper)) {
        assert_eq!(row[0], *c);
        assert_eq!(row[7], p, "{c}");
        let radial: f64 = row[5].parse().unwrap();
        assert!(radial > 0.0 && radial < 0.05, "{c}: radial {radial}");
    }
    // A criterion the paper does not have gets "-".
    let mut other = four();
    other[0].criterion = "min_angular_jerk".into();
    assert_eq!(markdown_rows(&table2(&other[..1]))[0][7], "-");
}

#[test]
fn cross_table_is_4x4_with_column_minima_marked() {
    let t = cross_table(&four());
    for c in PAPER {
        assert!(t.lines().next().unwrap().contains(c), "column {c}");
    }
    let rows = markdown_rows(&t);
    assert_eq!(rows.len(), 4);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 5, "{row:?}");
        assert_eq!(row[0], PAPER[i]);
        for (j, cell) in row[1..].iter().enumerate() {
            let number = cell.split(['*', ' ']).next().unwrap();
            let v: f64 = number.parse().unwrap_or_else(|_| panic!("cell {cell}"));
            assert!(v > 0.0);
            // The synthetic solutions are optimal on the diagonal.
            assert_eq!(cell.contains('*'), i == j, "row {i} column {j}: {cell}");
            if i == j {
                assert!(cell.contains("(1.000x)"), "{cell}");
            }
        }
    }
}

#[test]
fn the_report_holds_every_table_parameter_and_figure() {
    let sols = four();
    let params = vec![
        ("N".to_string(), "30".to_string()),
        ("torque bound".to_string(), "1.0 N m <&>".to_string()),
    ];
    let figs = vec![(
        "Tip paths".to_string(),
        dmocc::report::figures::tip_paths(&sols).unwrap(),
    )];
    let html = report("Four <criteria>", &params, &sols, &figs);
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<title>Four &lt;criteria&gt;</title>"));
    for id in ["parameters", "table2", "cross", "statistics", "figures"] {
        assert!(html.contains(&format!("id=\"{id}\"")), "section {id}");
    }
    assert!(html.contains("1.0 N m &lt;&amp;&gt;"), "escaped parameter");
    for h in [
        "mean radial difference to spiral [m]",
        "paper Table 2 [m]",
        "DEL residual [N m s]",
        "starts (best/converged/tried)",
        "holonomic",
    ] {
        assert!(html.contains(h), "header {h}");
    }
    for c in PAPER {
        assert!(
            html.matches(&format!("<td>{c}</td>")).count() >= 3,
            "{c} in 3 tables"
        );
    }
    assert_eq!(html.matches("<table>").count(), 4);
    assert!(html.contains("<svg") && html.contains("<figcaption>Tip paths</figcaption>"));
    // The cross table: 4 rows of 4 numeric cells after the criterion.
    let cross = html.split("id=\"cross\"").nth(1).unwrap();
    let cross = cross.split("</table>").next().unwrap();
    let rows: Vec<&str> = cross.split("<tr>").skip(2).collect();
    assert_eq!(rows.len(), 4);
    for r in rows {
        let cells: Vec<&str> = r
            .split("<td>")
            .skip(2)
            .map(|c| c.split("</td>").next().unwrap())
            .collect();
        assert_eq!(cells.len(), 4);
        for c in cells {
            c.split(['*', ' ']).next().unwrap().parse::<f64>().unwrap();
        }
    }
}

#[test]
fn write_comparison_writes_every_file() {
    let dir = std::env::temp_dir().join(format!("dmocc-report-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let written = write_comparison(&dir, "t", &[], &four()).unwrap();
    assert!(written.omitted.is_empty(), "{:?}", written.omitted);
    let paths = written.paths;
    let names: Vec<String> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
        .collect();
    for n in [
        "tip_paths.svg",
        "spiral_differences.svg",
        "joint_torques.svg",
        "energy_jerk.svg",
        "snapshots.svg",
        "convergence.svg",
        "animation_min_effort.svg",
        "animation_min_jerk.svg",
        "report.html",
        "tip_paths.png",
        "convergence.png",
    ] {
        assert!(names.contains(&n.to_string()), "{n} in {names:?}");
        assert!(std::fs::metadata(dir.join(n)).unwrap().len() > 1000, "{n}");
    }
    // Six figures as SVG and PNG, four animations (SVG only), the report.
    assert_eq!(paths.len(), 6 + 6 + 4 + 1);
    // No temporary files are left behind.
    let leftovers = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with('.')
        })
        .count();
    assert_eq!(leftovers, 0);
    let figs = dmocc::report::write_figures(&dir.join("plots"), &four()).unwrap();
    assert_eq!(figs.len(), 6 + 6 + 4);
    std::fs::remove_dir_all(&dir).unwrap();
}
