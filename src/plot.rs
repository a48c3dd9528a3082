//! Plots as SVG, drawn by plotters: an equilibrium path (each unknown over the parameter,
//! stable solid, unstable dashed, singular positions and folds as vertical lines, changes of
//! stability as rings) and a potential-energy curve (minima filled, maxima open).

use crate::energy::EnergyCurve;
use crate::error::{Error, ErrorKind};
use crate::solution::StabilityKind;
use crate::sweep::{EventKind, Sweep};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Most lines a sweep's plot draws.
const PLOTTED: usize = 12;

/// Size of a plot, in pixels.
const SIZE: (u32, u32) = (820, 520);

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 111, 178),
    RGBColor(192, 57, 43),
    RGBColor(30, 132, 73),
    RGBColor(125, 60, 152),
    RGBColor(202, 111, 30),
    RGBColor(74, 74, 74),
];

fn failed(e: impl std::fmt::Display) -> Error {
    Error::new(
        ErrorKind::Invalid,
        "plot",
        format!("cannot draw the plot: {e}"),
    )
}

/// The range of `values`, padded by 8 % (a constant one by 10 % of its size). `robust` keeps
/// the 2nd to 98th percentile, so that the values near a singular position (which grow without
/// bound) do not flatten the rest.
fn range_of(values: &[f64], robust: bool) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (-1.0, 1.0);
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    let (lo, hi) = if robust && v.len() >= 20 {
        (at(0.02), at(0.98))
    } else {
        (v[0], v[v.len() - 1])
    };
    let pad = if hi > lo {
        0.08 * (hi - lo)
    } else {
        lo.abs().max(1.0) * 0.1
    };
    (lo - pad, hi + pad)
}

/// The smallest and largest of `values`.
fn extent(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        })
}

/// The chart of a plot on `root`: its title, ranges and axis names (an angle's in degrees).
fn chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: String,
    (x, y): ((f64, f64), (f64, f64)),
    (x_name, angle, y_name): (&str, bool, &str),
) -> Result<ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>, Error> {
    root.fill(&WHITE).map_err(failed)?;
    let unit = if angle { " (deg)" } else { "" };
    let mut c = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(failed)?;
    c.configure_mesh()
        .x_desc(format!("{x_name}{unit}"))
        .y_desc(y_name)
        .draw()
        .map_err(failed)?;
    Ok(c)
}

/// How the x axis shows the parameter: degrees for an angle.
fn x_of(angle: bool) -> impl Fn(f64) -> f64 {
    move |v| if angle { v.to_degrees() } else { v }
}

/// An equilibrium path as SVG.
///
/// # Errors
/// [`ErrorKind::Invalid`] when plotters cannot draw it (nothing solved).
pub fn sweep_svg(s: &Sweep) -> Result<String, Error> {
    let fx = x_of(s.angle);
    // the unknowns, then the members' forces: at most the first 12 lines, the rest in the CSV
    let names: Vec<&String> = s.columns().into_iter().take(PLOTTED).collect();
    let xs: Vec<f64> = s.rows.iter().map(|r| fx(r.value)).collect();
    let ys: Vec<f64> = s
        .rows
        .iter()
        .flat_map(|r| names.iter().filter_map(|n| r.value_of(n)))
        .collect();
    let (x0, x1) = extent(&xs);
    if x0.partial_cmp(&x1) != Some(std::cmp::Ordering::Less) || ys.is_empty() {
        return Err(failed("no equilibrium was found at any step"));
    }
    let (y0, y1) = range_of(&ys, true);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        let mut chart = chart(
            &root,
            format!("Equilibrium path over {}", s.parameter),
            ((x0, x1), (y0, y1)),
            (&s.parameter, s.angle, "unknowns and member forces"),
        )?;
        for (i, name) in names.iter().enumerate() {
            let col = PALETTE[i % PALETTE.len()];
            // runs of one branch and one stability, inside the y range
            let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
            let mut prev: Option<(usize, Option<StabilityKind>)> = None;
            for r in &s.rows {
                let Some(v) = r.value_of(name).filter(|v| *v >= y0 && *v <= y1) else {
                    prev = None;
                    continue;
                };
                let key = (r.branch, r.stability);
                if prev != Some(key) {
                    let stable = r.stability != Some(StabilityKind::Unstable);
                    // join the run to the last point of the previous one on the same branch
                    let joint = runs
                        .last()
                        .filter(|_| prev.is_some_and(|p| p.0 == r.branch))
                        .and_then(|run| run.1.last().copied());
                    runs.push((stable, joint.into_iter().collect()));
                    prev = Some(key);
                }
                if let Some(run) = runs.last_mut() {
                    run.1.push((fx(r.value), v));
                }
            }
            let mut labelled = false;
            for (stable, pts) in runs {
                let style = col.stroke_width(2);
                if stable {
                    let series = chart
                        .draw_series(LineSeries::new(pts, style))
                        .map_err(failed)?;
                    if !labelled {
                        series.label(name.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                        });
                        labelled = true;
                    }
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                        .map_err(failed)?;
                }
            }
        }
        for e in &s.events {
            let x = fx(e.at);
            match e.kind {
                EventKind::Singular | EventKind::Fold => {
                    let col = if e.kind == EventKind::Singular {
                        RED
                    } else {
                        BLACK
                    };
                    chart
                        .draw_series(DashedLineSeries::new(
                            vec![(x, y0), (x, y1)],
                            4,
                            4,
                            col.stroke_width(1),
                        ))
                        .map_err(failed)?;
                }
                EventKind::StabilityChange => {
                    let y = s
                        .rows
                        .iter()
                        .min_by(|a, b| (a.value - e.at).abs().total_cmp(&(b.value - e.at).abs()))
                        .and_then(|r| r.unknowns.values().next().copied())
                        .unwrap_or(y0);
                    chart
                        .draw_series(std::iter::once(Circle::new(
                            (x, y),
                            6,
                            BLACK.stroke_width(2),
                        )))
                        .map_err(failed)?;
                }
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(failed)?;
        root.present().map_err(failed)?;
    }
    Ok(out)
}

/// A potential-energy curve as SVG.
///
/// # Errors
/// [`ErrorKind::Invalid`] when plotters cannot draw it (the mechanism assembles nowhere).
pub fn energy_svg(e: &EnergyCurve) -> Result<String, Error> {
    let fx = x_of(e.angle);
    let pts: Vec<(f64, f64)> = e
        .rows
        .iter()
        .filter_map(|r| r.energy.map(|v| (fx(r.value), v)))
        .collect();
    if pts.len() < 2 {
        return Err(failed("the mechanism assembles at fewer than two samples"));
    }
    let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let (x0, x1) = extent(&xs);
    let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let (y0, y1) = range_of(&ys, false);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        let mut chart = chart(
            &root,
            format!("Potential energy V({})", e.coordinate),
            ((x0, x1), (y0, y1)),
            (&e.coordinate, e.angle, "V"),
        )?;
        // a gap where the mechanism does not assemble breaks the line
        let mut run = Vec::new();
        for r in &e.rows {
            match r.energy {
                Some(v) => run.push((fx(r.value), v)),
                None if !run.is_empty() => {
                    chart
                        .draw_series(LineSeries::new(
                            std::mem::take(&mut run),
                            PALETTE[0].stroke_width(2),
                        ))
                        .map_err(failed)?;
                }
                None => {}
            }
        }
        if !run.is_empty() {
            chart
                .draw_series(LineSeries::new(run, PALETTE[0].stroke_width(2)))
                .map_err(failed)?;
        }
        for x in &e.extrema {
            let at = (fx(x.value), x.energy);
            let style = if x.kind == "minimum" {
                PALETTE[2].filled()
            } else {
                PALETTE[1].stroke_width(2)
            };
            chart
                .draw_series(std::iter::once(Circle::new(at, 6, style)))
                .map_err(failed)?;
        }
        root.present().map_err(failed)?;
    }
    Ok(out)
}

/// The forced response: each coordinate's amplitude over the forcing frequency.
///
/// # Errors
/// Plotters' failure to draw.
pub fn response_svg(r: &crate::dynamics::forced::Response) -> Result<String, Error> {
    let xs: Vec<f64> = r.rows.iter().map(|row| row.omega).collect();
    let (x0, x1) = extent(&xs);
    let all: Vec<f64> = r
        .rows
        .iter()
        .flat_map(|row| row.amplitude.values().copied())
        .collect();
    let (_, y1) = range_of(&all, false);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        let mut chart = chart(
            &root,
            format!("Steady-state amplitude over {}", r.parameter),
            ((x0, x1), (0.0, y1.max(f64::MIN_POSITIVE))),
            (&r.parameter, false, "amplitude"),
        )?;
        for (i, c) in r.coordinates.iter().take(PLOTTED).enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    r.rows.iter().map(|row| (row.omega, row.amplitude[c])),
                    color.stroke_width(2),
                ))
                .map_err(failed)?
                .label(c.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(failed)?;
        root.present().map_err(failed)?;
    }
    Ok(out)
}
