//! The readable text report of a [`Solution`]: one function per section, each taking the
//! solution and the [`ReportOptions`].

pub use crate::fmt::fmt_num;
use crate::solution::{Method, Solution, StabilityKind};
use std::fmt::Write;

fn deg_note(name: &str, v: f64, angles: &[String]) -> String {
    if angles.iter().any(|a| a == name) {
        format!(" rad ({}°)", fmt_num(v.to_degrees()))
    } else {
        String::new()
    }
}

fn table(out: &mut String, header: &[String], rows: &[Vec<String>]) {
    let ncol = header.len();
    let mut w = vec![0; ncol];
    for r in std::iter::once(header).chain(rows.iter().map(Vec::as_slice)) {
        for (i, c) in r.iter().enumerate().take(ncol) {
            w[i] = w[i].max(c.chars().count());
        }
    }
    let line = |out: &mut String, r: &[String]| {
        let mut s = String::from("  ");
        for (i, c) in r.iter().enumerate().take(ncol) {
            let pad = w[i] - c.chars().count();
            if i == 0 {
                s.push_str(c);
                s.push_str(&" ".repeat(pad));
            } else {
                s.push_str("  ");
                s.push_str(&" ".repeat(pad));
                s.push_str(c);
            }
        }
        let _ = writeln!(out, "{}", s.trim_end());
    };
    line(out, header);
    for r in rows {
        line(out, r);
    }
}

/// What the report shows beyond the solution itself.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReportOptions {
    /// The coordinates (and parameters) that are angles: shown in degrees too.
    pub angles: Vec<String>,
    /// Joints whose reaction by virtual work (a released constraint) is shown beside the
    /// Newton–Euler value.
    pub reactions: Vec<String>,
}

/// Renders the report.
///
/// ```
/// let text = std::fs::read_to_string("problems/tethered_cart.json").unwrap();
/// let problem = virtwork::Problem::from_json(&text).unwrap();
/// let solution = problem.solve().unwrap();
/// let opts = problem.report_options(&["O".to_string()]).unwrap();
/// let report = virtwork::report::text(&solution, &opts);
/// assert!(report.contains("R = 86.60254038"));
/// assert!(report.contains("Reaction at O (released constraint"));
/// ```
pub fn text(sol: &Solution, opts: &ReportOptions) -> String {
    let mut o = String::new();
    header(&mut o, sol, opts);
    unknowns(&mut o, sol, opts);
    displacements(&mut o, sol);
    virtual_work(&mut o, sol);
    deformation(&mut o, sol);
    distributed_loads(&mut o, sol);
    solver(&mut o, sol);
    cross_check(&mut o, sol);
    for (name, r) in &sol.released {
        released_unknown(&mut o, name, r);
    }
    for j in &opts.reactions {
        released_reaction(&mut o, sol, j);
    }
    warnings(&mut o, sol);
    o
}

/// The title, the parameters, and a banner when the cross-check failed.
fn header(o: &mut String, sol: &Solution, opts: &ReportOptions) {
    if let Some(t) = &sol.title {
        let _ = writeln!(o, "{t}");
        let _ = writeln!(o, "{}", "=".repeat(t.chars().count()));
    }
    if !sol.parameters.is_empty() {
        // a parameter that gives an angle coordinate its value is shown in degrees too
        let ps: Vec<String> = sol
            .parameters
            .iter()
            .map(|(k, v)| {
                if opts.angles.iter().any(|a| a == k) {
                    format!("{k} = {} ({}°)", fmt_num(*v), fmt_num(v.to_degrees()))
                } else {
                    format!("{k} = {}", fmt_num(*v))
                }
            })
            .collect();
        let _ = writeln!(o, "parameters: {}", ps.join(", "));
    }
    let cc = &sol.cross_check;
    if !cc.agrees {
        let _ = writeln!(
            o,
            "\n!!! CROSS-CHECK FAILED: virtual work and Newton–Euler disagree (relative {:.3e} > {:.1e}) !!!",
            cc.max_relative_discrepancy, cc.tolerance
        );
    }
}

/// The unknowns and every coordinate.
fn unknowns(o: &mut String, sol: &Solution, opts: &ReportOptions) {
    let _ = writeln!(o, "\nUnknowns");
    for (k, v) in &sol.unknowns {
        let _ = writeln!(
            o,
            "  {k} = {}{}",
            fmt_num(*v),
            deg_note(k, *v, &opts.angles)
        );
    }
    let _ = writeln!(o, "\nCoordinates");
    for (k, v) in &sol.coordinates {
        let _ = writeln!(
            o,
            "  {k} = {}{}",
            fmt_num(*v),
            deg_note(k, *v, &opts.angles)
        );
    }
}

/// A table of the report: its header and rows, as text cells.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Table {
    pub(crate) header: Vec<String>,
    pub(crate) rows: Vec<Vec<String>>,
}

/// The virtual displacements of the loads' points per unit δq (δx, δy per coordinate), and of
/// the bodies' rotations (δφ) — the tables a student writes; empty without coordinates.
pub(crate) fn displacement_tables(sol: &Solution) -> Vec<Table> {
    // the coordinates whose table the solution carries (all of them, but for a large mechanism
    // solved by the sparse engine only those asked)
    let coords: Vec<&String> = sol.generalized_forces.keys().collect();
    if coords.is_empty() || sol.virtual_displacements.is_empty() {
        return Vec::new();
    }
    let mut header = vec!["load".to_string(), "point".to_string()];
    for c in &coords {
        header.push(format!("δx/δ{c}"));
        header.push(format!("δy/δ{c}"));
    }
    let mut rows = Vec::new();
    let mut rot_rows = Vec::new();
    for d in &sol.virtual_displacements {
        let mut r = vec![d.load.clone(), d.point.clone()];
        if d.dphi.is_empty() {
            for c in &coords {
                r.push(fmt_num(d.dx.get(*c).copied().unwrap_or(0.0)));
                r.push(fmt_num(d.dy.get(*c).copied().unwrap_or(0.0)));
            }
            rows.push(r);
        } else {
            for c in &coords {
                r.push(fmt_num(d.dphi.get(*c).copied().unwrap_or(0.0)));
            }
            rot_rows.push(r);
        }
    }
    let mut out = Vec::new();
    if !rows.is_empty() {
        out.push(Table { header, rows });
    }
    if !rot_rows.is_empty() {
        let mut h = vec!["load".to_string(), "body".to_string()];
        for c in &coords {
            h.push(format!("δφ/δ{c}"));
        }
        out.push(Table {
            header: h,
            rows: rot_rows,
        });
    }
    out
}

/// The virtual displacements of the loads' points, per unit δq.
fn displacements(o: &mut String, sol: &Solution) {
    let tables = displacement_tables(sol);
    if tables.is_empty() {
        return;
    }
    let _ = writeln!(o, "\nVirtual displacements (per unit δq)");
    for (i, tb) in tables.iter().enumerate() {
        if i > 0 {
            let _ = writeln!(o);
        }
        table(o, &tb.header, &tb.rows);
    }
}

/// Each load's term in each Q_j, their sums and scales.
fn virtual_work(o: &mut String, sol: &Solution) {
    // the coordinates whose table the solution carries (all of them, but for a large mechanism
    // solved by the sparse engine only those asked)
    let coords: Vec<&String> = sol.generalized_forces.keys().collect();
    if coords.is_empty() {
        if sol.deformation.is_some() {
            let _ = writeln!(
                o,
                "\nVirtual work\n  a structure with elastic members: δW = 0 for every virtual displacement of its bodies (each elastic member's work is −(its tension)·δ(its length)); with the joints' multipliers these are the equations solved, on the deformed shape and, for the small-displacement answer, on the undeformed one"
            );
        } else if sol.stability.kind == StabilityKind::Rigid {
            let _ = writeln!(
                o,
                "\nVirtual work\n  a structure has no virtual displacement of its own: each reaction and member force is found by virtual work by releasing its constraint (the column \"by virtual work\" below; --reaction NAME shows one beside Newton–Euler)"
            );
        }
        return;
    }
    // virtual work table
    let _ = writeln!(
        o,
        "\nVirtual work  δW = Σ Q_j δq_j  (each load's term in Q_j)"
    );
    if let Some(tb) = virtual_work_table(sol) {
        table(o, &tb.header, &tb.rows);
    }
    // what the table at rest does not show: the dashpots' terms in motion, the loads in time
    for (c, g) in &sol.generalized_forces {
        for (label, rates) in &g.rate_terms {
            let parts: Vec<String> = rates
                .iter()
                .map(|(r, v)| format!("{}·{r}", fmt_num(*v)))
                .collect();
            let _ = writeln!(
                o,
                "  in motion {label} adds {} to Q_{c} (nothing at rest)",
                parts.join(" + ")
            );
        }
    }
    if !sol.time_dependent.is_empty() {
        let _ = writeln!(
            o,
            "  {} {} on t: {} terms are at t = {}",
            sol.time_dependent.join(", "),
            if sol.time_dependent.len() == 1 {
                "depends"
            } else {
                "depend"
            },
            if sol.time_dependent.len() == 1 {
                "its"
            } else {
                "their"
            },
            fmt_num(sol.time)
        );
    }
}

/// Each load's term in each Q_j (an unknown magnitude's with its coefficient), their sums and
/// scales; `None` without coordinates.
pub(crate) fn virtual_work_table(sol: &Solution) -> Option<Table> {
    let coords: Vec<&String> = sol.generalized_forces.keys().collect();
    if coords.is_empty() {
        return None;
    }
    let mut header = vec!["term".to_string()];
    for c in &coords {
        header.push(format!("Q_{c}"));
    }
    // every term's label once, in the order met (a set keeps this linear in the terms)
    let mut labels: Vec<String> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for g in sol.generalized_forces.values() {
        for k in g.terms.keys() {
            if seen.insert(k.as_str()) {
                labels.push(k.clone());
            }
        }
    }
    let mut rows = Vec::new();
    for l in &labels {
        let mut r = vec![l.clone()];
        for c in &coords {
            let g = &sol.generalized_forces[*c];
            let v = g.terms.get(l).copied().unwrap_or(0.0);
            let coef = g.coefficients.get(l);
            r.push(match coef {
                Some(cf) if sol.unknowns.contains_key(l) => {
                    format!("{} (= {}·{l})", fmt_num(v), fmt_num(*cf))
                }
                _ => fmt_num(v),
            });
        }
        rows.push(r);
    }
    let mut sum = vec!["sum Q_j".to_string()];
    let mut scale = vec!["scale".to_string()];
    for c in &coords {
        let g = &sol.generalized_forces[*c];
        sum.push(format!("{:.3e}", g.value));
        scale.push(format!("{:.3e}", g.scale));
    }
    rows.push(sum);
    rows.push(scale);
    Some(Table { header, rows })
}

/// Each unknown by virtual work beside Newton–Euler, with their relative difference; `None`
/// without unknowns.
pub(crate) fn unknown_check_table(sol: &Solution) -> Option<Table> {
    let cc = &sol.cross_check;
    if cc.unknowns.is_empty() {
        return None;
    }
    let header: Vec<String> = ["unknown", "virtual work", "Newton–Euler", "rel. diff"]
        .map(String::from)
        .into();
    let rows: Vec<Vec<String>> = cc
        .unknowns
        .iter()
        .map(|(n, u)| {
            vec![
                n.clone(),
                fmt_num(u.virtual_work),
                u.newton_euler.map_or("not determined".to_string(), fmt_num),
                format!("{:.1e}", u.relative_discrepancy),
            ]
        })
        .collect();
    Some(Table { header, rows })
}

/// How the equilibrium was found, the degrees of freedom, and its stability.
fn solver(o: &mut String, sol: &Solution) {
    // solver
    let s = &sol.solver;
    let _ = writeln!(o, "\nSolver");
    match s.method {
        Method::Newton => {
            let _ = writeln!(
                o,
                "  Newton's method (argmin), {} iteration{}: {}",
                s.iterations,
                if s.iterations == 1 { "" } else { "s" },
                s.stopping_reason
            );
            if !s.history.is_empty() {
                let h: Vec<String> = s.history.iter().map(|v| format!("{v:.1e}")).collect();
                let _ = writeln!(o, "  relative residual by iteration: {}", h.join(", "));
            }
        }
        _ => {
            let _ = writeln!(o, "  {}", s.stopping_reason);
        }
    }
    // the sparse engine does not estimate a condition number (0): it estimates the error
    let condition = if s.condition_number > 0.0 {
        format!("; condition number {:.3e}", s.condition_number)
    } else {
        String::new()
    };
    let condition = match s.error_estimate {
        // at round-off the step is the residual's round-off amplified by the conditioning
        Some(e)
            if e > s.tolerance && s.relative_residual <= crate::tolerances::ROUND_OFF_RESIDUAL =>
        {
            format!(
                "{condition}; estimated error {e:.1e} (one more Newton step's size: the residual's round-off times the conditioning)"
            )
        }
        Some(e) => format!("{condition}; estimated error {e:.1e} (one more Newton step's size)"),
        None => condition,
    };
    let _ = writeln!(
        o,
        "  final residual {:.3e} (relative {:.3e}, tolerance {:.1e}){condition}",
        s.residual, s.relative_residual, s.tolerance
    );
    let dof = &sol.degrees_of_freedom;
    let _ = write!(o, "  degrees of freedom: {}", dof.count);
    if dof.grubler != dof.count as i64 {
        let _ = write!(
            o,
            " (the Grübler count gives {}: redundant constraints {})",
            dof.grubler,
            dof.redundant.join(", ")
        );
    }
    if sol.deformation.is_some() {
        let _ = write!(
            o,
            " (the bodies' displacements, held by the elastic members' stiffness)"
        );
    }
    let _ = writeln!(o);
    let ev: Vec<String> = sol
        .stability
        .eigenvalues
        .iter()
        .map(|v| format!("{v:.4e}"))
        .collect();
    if sol.stability.kind == StabilityKind::Rigid {
        let _ = writeln!(
            o,
            "  a structure: no degree of freedom, so nothing moves and there is no stability to judge; the loads are carried by the reactions and member forces below"
        );
    } else if ev.is_empty() {
        // the sparse engine counts the signs of the saddle-point matrix's pivots instead
        let _ = writeln!(
            o,
            "  equilibrium: {} (from the inertia of the saddle-point matrix)",
            sol.stability.kind
        );
    } else {
        let _ = writeln!(
            o,
            "  equilibrium: {} (reduced stiffness eigenvalues {})",
            sol.stability.kind,
            ev.join(", ")
        );
    }
    if s.method == Method::Newton {
        let _ = writeln!(
            o,
            "  Newton finds the equilibrium the guess leads to; to look for another, change the coordinates' \"guess\""
        );
    }
}

/// The Newton–Euler cross-check: unknowns by both methods, reactions, body residuals.
fn cross_check(o: &mut String, sol: &Solution) {
    let cc = &sol.cross_check;
    // cross-check
    let _ = writeln!(
        o,
        "\nNewton–Euler cross-check: {} (max relative discrepancy {:.3e}, tolerance {:.1e})",
        if cc.agrees { "agrees" } else { "DISAGREES" },
        cc.max_relative_discrepancy,
        cc.tolerance
    );
    if let Some(tb) = unknown_check_table(sol) {
        table(o, &tb.header, &tb.rows);
        let _ = writeln!(o);
    }
    let header: Vec<String> = ["joint", "on", "Fx", "Fy", "|F|", "other", "by virtual work"]
        .map(String::from)
        .into();
    let rows: Vec<Vec<String>> = cc
        .reactions
        .iter()
        .map(|(n, r)| {
            let mut other = Vec::new();
            if let Some(v) = r.normal {
                other.push(format!("N = {}", fmt_num(v)));
            }
            if let Some(v) = r.axial {
                other.push(format!("axial = {}", fmt_num(v)));
            }
            if let Some(v) = r.moment {
                other.push(format!("M = {}", fmt_num(v)));
            }
            if !r.determined {
                other.push("indeterminate".to_string());
            }
            let vw: Vec<String> = r
                .by_virtual_work
                .iter()
                .map(|(c, v)| format!("{c} = {}", fmt_num(*v)))
                .collect();
            vec![
                n.clone(),
                r.on.clone(),
                fmt_num(r.fx),
                fmt_num(r.fy),
                fmt_num(r.magnitude),
                other.join(", "),
                vw.join(", "),
            ]
        })
        .collect();
    if !rows.is_empty() {
        table(o, &header, &rows);
    }
    let _ = writeln!(
        o,
        "  (a pin's reaction is the force on its first body; the second body gets the opposite)"
    );
    members(o, sol);
    if !cc.indeterminate.is_empty() {
        let degree = sol.degrees_of_freedom.redundant.len();
        let redundant = if degree > 0 {
            format!(
                " to degree {degree} ({} redundant: {})",
                if degree == 1 {
                    "one constraint is"
                } else {
                    "constraints are"
                },
                sol.degrees_of_freedom.redundant.join(", ")
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            o,
            "  statically indeterminate{redundant}: statics does not determine {} (values shown are the minimum-norm choice, one among many); the other reactions and members are determined. Remove a redundant constraint, or give the members a stiffness, to find them",
            cc.indeterminate.join(", ")
        );
    }
    let _ = writeln!(o);
    let header: Vec<String> = ["body", "ΣFx", "ΣFy", "ΣM", "relative"]
        .map(String::from)
        .into();
    let rows: Vec<Vec<String>> = cc
        .bodies
        .iter()
        .map(|(n, b)| {
            vec![
                n.clone(),
                format!("{:.1e}", b.fx),
                format!("{:.1e}", b.fy),
                format!("{:.1e}", b.moment),
                format!("{:.1e}", b.relative),
            ]
        })
        .collect();
    table(o, &header, &rows);
}

/// One joint's reaction by virtual work (released constraint) beside Newton–Euler.
/// Each distributed load's resultant and where it acts.
fn distributed_loads(o: &mut String, sol: &Solution) {
    if sol.distributed_loads.is_empty() {
        return;
    }
    let _ = writeln!(
        o,
        "\nDistributed loads (exact: the two end forces with the same resultant and moment)"
    );
    for (name, r) in &sol.distributed_loads {
        let _ = writeln!(
            o,
            "  {name} on {}: resultant ({}, {}), |R| = {}, acting at ({}, {})",
            r.body,
            fmt_num(r.force[0]),
            fmt_num(r.force[1]),
            fmt_num(r.force[0].hypot(r.force[1])),
            fmt_num(r.at[0]),
            fmt_num(r.at[1])
        );
    }
}

/// A reaction or member force by virtual work: the released mechanism's displacement table,
/// each load's work, and the one equation.
fn released_unknown(o: &mut String, name: &str, r: &crate::solution::Released) {
    let what = if r.component == "axial" {
        format!("Member {name} by virtual work: released (two equal and opposite forces along it at its ends; a bar's pin opened along it), moved by a unit shortening")
    } else {
        format!(
            "Reaction {name} by virtual work: {}'s {} constraint released, its point moved by a unit along the reaction",
            r.joint, r.component
        )
    };
    let _ = writeln!(o, "\n{what}");
    let header: Vec<String> = ["  load", "point", "δx", "δy", "δφ", "work"]
        .map(String::from)
        .to_vec();
    let mut rows = Vec::new();
    let mut shown: Vec<&str> = Vec::new();
    for d in &r.virtual_displacements {
        let get = |m: &indexmap::IndexMap<String, f64>| {
            m.get(name).map_or(String::new(), |v| fmt_num(*v))
        };
        // a load's work once, on its first row (a distributed load has two)
        let work = if shown.contains(&d.load.as_str()) {
            String::new()
        } else {
            shown.push(&d.load);
            r.terms.get(&d.load).map_or(String::new(), |w| fmt_num(*w))
        };
        rows.push(vec![
            format!("  {}", d.load),
            d.point.clone(),
            get(&d.dx),
            get(&d.dy),
            get(&d.dphi),
            work,
        ]);
    }
    if !rows.is_empty() {
        table(o, &header, &rows);
    }
    let sum: f64 = r.terms.values().sum();
    let _ = writeln!(
        o,
        "  δW = {name} · 1 + ({}) = 0   →   {name} = {}{}",
        fmt_num(sum),
        fmt_num(r.value),
        r.newton_euler
            .map_or(" (Newton–Euler: not determined)".to_string(), |v| format!(
                " (Newton–Euler: {})",
                fmt_num(v)
            ))
    );
}

/// How a structure with elastic members moves from its undeformed shape.
fn deformation(o: &mut String, sol: &Solution) {
    let Some(d) = &sol.deformation else {
        return;
    };
    let _ = writeln!(
        o,
        "\nDeformation (each body's displacement from the undeformed shape)"
    );
    let header: Vec<String> = ["  body", "dx", "dy", "rotation", "dx (small)", "dy (small)"]
        .map(String::from)
        .to_vec();
    let dash = || "—".to_string();
    let rows: Vec<Vec<String>> = d
        .displacements
        .iter()
        .map(|(n, e)| {
            let small = d.small_displacements.get(n);
            vec![
                format!("  {n}"),
                fmt_num(e.dx),
                fmt_num(e.dy),
                e.rotation.map_or_else(dash, fmt_num),
                small.map_or_else(dash, |s| fmt_num(s.dx)),
                small.map_or_else(dash, |s| fmt_num(s.dy)),
            ]
        })
        .collect();
    table(o, &header, &rows);
    let _ = writeln!(
        o,
        "  the largest displacement is {} of the length scale: the small-displacement answer (equilibrium on the undeformed shape) differs from the exact one by about that fraction",
        fmt_num(d.largest_relative)
    );
}

/// The members' axial forces, and the zero-force members by name.
fn members(o: &mut String, sol: &Solution) {
    if sol.members.is_empty() {
        return;
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "  members (axial force, tension positive)");
    let elastic = sol.deformation.is_some();
    let mut header: Vec<String> = ["  member", "kind", "force", "state"]
        .map(String::from)
        .to_vec();
    if elastic {
        header.extend(["small-displacement force", "stretch"].map(String::from));
    }
    let dash = || "—".to_string();
    let rows: Vec<Vec<String>> = sol
        .members
        .iter()
        .map(|(n, m)| {
            let mut row = vec![
                format!("  {n}"),
                m.kind.clone(),
                m.force.map_or_else(dash, fmt_num),
                match m.state {
                    crate::solution::MemberState::Tension => "tension",
                    crate::solution::MemberState::Compression => "compression",
                    crate::solution::MemberState::Zero => "zero",
                    crate::solution::MemberState::Indeterminate => "indeterminate",
                }
                .to_string(),
            ];
            if elastic {
                row.push(m.small_displacement.map_or_else(dash, fmt_num));
                row.push(m.stretch.map_or_else(dash, fmt_num));
            }
            row
        })
        .collect();
    table(o, &header, &rows);
    if elastic {
        let _ = writeln!(
            o,
            "  force: on the deformed shape (geometrically exact); small-displacement: on the undeformed shape (linear)"
        );
    }
    let zero: Vec<&str> = sol
        .members
        .iter()
        .filter(|(_, m)| m.state == crate::solution::MemberState::Zero)
        .map(|(n, _)| n.as_str())
        .collect();
    if !zero.is_empty() {
        let _ = writeln!(o, "  zero-force members: {}", zero.join(", "));
    }
}

fn released_reaction(o: &mut String, sol: &Solution, j: &str) {
    {
        if let Some(r) = sol.cross_check.reactions.get(j) {
            let _ = writeln!(
                o,
                "\nReaction at {j} (released constraint, by virtual work, beside Newton–Euler)"
            );
            for (c, v) in &r.by_virtual_work {
                let ne = r.components.get(c).copied();
                let _ = writeln!(
                    o,
                    "  {c}: virtual work {}, Newton–Euler {}",
                    fmt_num(*v),
                    ne.map_or("-".to_string(), fmt_num)
                );
            }
        }
    }
}

/// What the user should know.
fn warnings(o: &mut String, sol: &Solution) {
    if !sol.warnings.is_empty() {
        let _ = writeln!(o);
        for w in &sol.warnings {
            let _ = writeln!(o, "warning: {w}");
        }
    }
}
