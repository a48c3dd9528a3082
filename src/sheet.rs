//! Solution sheets: the report's tables (parameters, the answer, the virtual displacements,
//! each load's term in Q_j, the equations, the Newton–Euler cross-check) as Markdown, LaTeX (a
//! `tabular` per table, no package needed) or a self-contained HTML page with the drawing
//! inline — for an instructor to paste into a solution handout.

use crate::fmt::fmt_num;
use crate::report::{
    displacement_tables, unknown_check_table, virtual_work_table, ReportOptions, Table,
};
use crate::solution::Solution;

/// A sheet's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SheetFormat {
    /// GitHub-flavoured Markdown tables.
    Markdown,
    /// LaTeX: a `tabular` per table.
    Latex,
    /// A self-contained HTML page.
    Html,
}

/// One block of a sheet.
enum Block {
    Heading(String),
    Para(String),
    Table(Table),
}

/// The sheet of a solution; `drawing` (an SVG document) goes inline in HTML.
pub fn sheet(
    sol: &Solution,
    opts: &ReportOptions,
    format: SheetFormat,
    drawing: Option<&str>,
) -> String {
    let blocks = blocks(sol, opts);
    match format {
        SheetFormat::Markdown => markdown(sol, &blocks),
        SheetFormat::Latex => latex(sol, &blocks),
        SheetFormat::Html => html(sol, &blocks, drawing),
    }
}

fn table(header: &[&str], rows: Vec<Vec<String>>) -> Table {
    Table {
        header: header.iter().map(|s| s.to_string()).collect(),
        rows,
    }
}

fn blocks(sol: &Solution, opts: &ReportOptions) -> Vec<Block> {
    let mut out = Vec::new();
    let is_angle = |n: &str| opts.angles.iter().any(|a| a == n);
    if !sol.parameters.is_empty() {
        out.push(Block::Heading("Parameters".into()));
        out.push(Block::Table(table(
            &["parameter", "value"],
            sol.parameters
                .iter()
                .map(|(k, v)| vec![k.clone(), fmt_num(*v)])
                .collect(),
        )));
    }
    out.push(Block::Heading("Answer".into()));
    if sol.unknowns.is_empty() {
        out.push(Block::Para(
            "Nothing is unknown: the configuration given is evaluated.".into(),
        ));
    } else {
        out.push(Block::Table(table(
            &["unknown", "value", "in degrees"],
            sol.unknowns
                .iter()
                .map(|(k, v)| {
                    let deg = if is_angle(k) {
                        fmt_num(v.to_degrees())
                    } else {
                        String::new()
                    };
                    vec![k.clone(), fmt_num(*v), deg]
                })
                .collect(),
        )));
    }
    let disp = displacement_tables(sol);
    if !disp.is_empty() {
        out.push(Block::Heading("Virtual displacements (per unit δq)".into()));
        out.extend(disp.into_iter().map(Block::Table));
    }
    if let Some(t) = virtual_work_table(sol) {
        out.push(Block::Heading(
            "Virtual work: each load's term in Q_j".into(),
        ));
        out.push(Block::Table(t));
        out.push(Block::Heading("Equations".into()));
        for (c, g) in &sol.generalized_forces {
            let terms: Vec<String> = g
                .terms
                .iter()
                .filter(|(_, v)| **v != 0.0)
                .map(|(k, v)| format!("({}) [{k}]", fmt_num(*v)))
                .collect();
            let sum = if terms.is_empty() {
                "0".to_string()
            } else {
                terms.join(" + ")
            };
            out.push(Block::Para(format!(
                "δW = Q_{c} δ{c} = 0, Q_{c} = {sum} = 0"
            )));
        }
    }
    out.push(Block::Heading("Newton–Euler cross-check".into()));
    let cc = &sol.cross_check;
    out.push(Block::Para(format!(
        "{}: largest relative discrepancy {:.1e} (tolerance {:.0e}); the equilibrium is {}.",
        if cc.agrees {
            "Virtual work and Newton–Euler agree"
        } else {
            "Virtual work and Newton–Euler DISAGREE"
        },
        cc.max_relative_discrepancy,
        cc.tolerance,
        sol.stability.kind
    )));
    if let Some(t) = unknown_check_table(sol) {
        out.push(Block::Table(t));
    }
    if !cc.reactions.is_empty() {
        out.push(Block::Table(table(
            &["joint", "on", "Fx", "Fy", "|F|"],
            cc.reactions
                .iter()
                .map(|(n, r)| {
                    vec![
                        n.clone(),
                        r.on.clone(),
                        fmt_num(r.fx),
                        fmt_num(r.fy),
                        fmt_num(r.magnitude),
                    ]
                })
                .collect(),
        )));
    }
    if !sol.members.is_empty() {
        out.push(Block::Heading("Members (tension positive)".into()));
        let elastic = sol.deformation.is_some();
        let header: &[&str] = if elastic {
            &[
                "member",
                "force",
                "state",
                "small-displacement force",
                "stretch",
            ]
        } else {
            &["member", "force", "state"]
        };
        let dash = || "—".to_string();
        out.push(Block::Table(table(
            header,
            sol.members
                .iter()
                .map(|(n, m)| {
                    let mut row = vec![
                        n.clone(),
                        m.force.map_or("indeterminate".into(), fmt_num),
                        format!("{:?}", m.state).to_lowercase(),
                    ];
                    if elastic {
                        row.push(m.small_displacement.map_or_else(dash, fmt_num));
                        row.push(m.stretch.map_or_else(dash, fmt_num));
                    }
                    row
                })
                .collect(),
        )));
        if elastic {
            out.push(Block::Para(
                "force: on the deformed shape (geometrically exact); small-displacement: on the undeformed shape (linear).".into(),
            ));
        }
    }
    out
}

fn title(sol: &Solution) -> String {
    sol.title.clone().unwrap_or_else(|| "Solution".to_string())
}

fn markdown(sol: &Solution, blocks: &[Block]) -> String {
    let cell = |s: &str| s.replace('|', "\\|").replace('\n', " ");
    let mut o = format!("# {}\n", cell(&title(sol)));
    for b in blocks {
        match b {
            Block::Heading(h) => {
                if !o.ends_with("\n\n") {
                    o.push('\n');
                }
                o.push_str(&format!("## {}\n\n", cell(h)));
            }
            Block::Para(p) => o.push_str(&format!("{}\n\n", cell(p))),
            Block::Table(t) => {
                let row = |r: &[String]| {
                    format!(
                        "| {} |\n",
                        r.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | ")
                    )
                };
                o.push_str(&row(&t.header));
                let align: Vec<String> = (0..t.header.len())
                    .map(|i| if i == 0 { ":--".into() } else { "--:".into() })
                    .collect();
                o.push_str(&row(&align));
                for r in &t.rows {
                    o.push_str(&row(r));
                }
                o.push('\n');
            }
        }
    }
    o
}

/// Text for LaTeX: specials escaped, the symbols the report uses in math mode.
fn tex(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '\\' => o.push_str("\\textbackslash{}"),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                o.push('\\');
                o.push(c);
            }
            '~' => o.push_str("\\textasciitilde{}"),
            '^' => o.push_str("\\textasciicircum{}"),
            'δ' => o.push_str("$\\delta$"),
            'φ' => o.push_str("$\\varphi$"),
            'θ' => o.push_str("$\\theta$"),
            'Σ' => o.push_str("$\\Sigma$"),
            '∂' => o.push_str("$\\partial$"),
            '·' => o.push_str("$\\cdot$"),
            '°' => o.push_str("$^\\circ$"),
            '–' => o.push_str("--"),
            '|' => o.push_str("$|$"),
            c => o.push(c),
        }
    }
    o
}

fn latex(sol: &Solution, blocks: &[Block]) -> String {
    let mut o = format!(
        "% virtwork solution sheet: paste into a document (no package needed)\n\\section*{{{}}}\n",
        tex(&title(sol))
    );
    for b in blocks {
        match b {
            Block::Heading(h) => o.push_str(&format!("\n\\subsection*{{{}}}\n", tex(h))),
            Block::Para(p) => o.push_str(&format!("{}\n\n", tex(p))),
            Block::Table(t) => {
                let cols: String = (0..t.header.len())
                    .map(|i| if i == 0 { 'l' } else { 'r' })
                    .collect();
                o.push_str(&format!("\\begin{{tabular}}{{{cols}}}\n\\hline\n"));
                let row = |r: &[String]| {
                    format!(
                        "{} \\\\\n",
                        r.iter().map(|c| tex(c)).collect::<Vec<_>>().join(" & ")
                    )
                };
                o.push_str(&row(&t.header));
                o.push_str("\\hline\n");
                for r in &t.rows {
                    o.push_str(&row(r));
                }
                o.push_str("\\hline\n\\end{tabular}\n\n");
            }
        }
    }
    o
}

fn html(sol: &Solution, blocks: &[Block], drawing: Option<&str>) -> String {
    use crate::draw::escape;
    let t = escape(&title(sol));
    let mut o = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{t}</title>\n<style>\nbody {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; color: #222; }}\ntable {{ border-collapse: collapse; margin: 0.5em 0 1em; }}\nth, td {{ border-bottom: 1px solid #ccc; padding: 0.2em 0.7em; }}\ntd {{ text-align: right; font-variant-numeric: tabular-nums; }}\ntd:first-child, th:first-child {{ text-align: left; }}\n.drawing svg {{ max-width: 100%; height: auto; }}\n</style>\n</head>\n<body>\n<h1>{t}</h1>\n"
    );
    if let Some(svg) = drawing {
        let svg = svg.find("<svg").map_or(svg, |i| &svg[i..]);
        o.push_str(&format!("<div class=\"drawing\">\n{svg}</div>\n"));
    }
    for b in blocks {
        match b {
            Block::Heading(h) => o.push_str(&format!("<h2>{}</h2>\n", escape(h))),
            Block::Para(p) => o.push_str(&format!("<p>{}</p>\n", escape(p))),
            Block::Table(tb) => {
                o.push_str("<table>\n<thead><tr>");
                for h in &tb.header {
                    o.push_str(&format!("<th>{}</th>", escape(h)));
                }
                o.push_str("</tr></thead>\n<tbody>\n");
                for r in &tb.rows {
                    o.push_str("<tr>");
                    for c in r {
                        o.push_str(&format!("<td>{}</td>", escape(c)));
                    }
                    o.push_str("</tr>\n");
                }
                o.push_str("</tbody>\n</table>\n");
            }
        }
    }
    o.push_str("</body>\n</html>\n");
    o
}
