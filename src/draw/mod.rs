//! Drawings of a solved problem, as SVG: the mechanism at its equilibrium to scale (y up),
//! with its joints, loads and coordinates; the Newton–Euler reactions; free-body diagrams; the
//! virtual displacement field of a coordinate.
//!
//! Each joint and load kind says what it looks like (its sketch, in marks); this
//! module lays the marks out and renders them. Every drawn element is a group with a `class`
//! (`body`, `joint`, `load`, `reaction`, `coordinate`, `displacement`, `label`, `legend`) and a
//! `data-name` (the file's name for it). Force arrows end at the point the force acts on and
//! their lengths are proportional to the magnitudes, clamped to a readable range (the legend
//! says so).

mod canvas;
mod parts;

use crate::elements::sketch::Extent;
use crate::error::{quoted_list, Error, ErrorKind};
use crate::ids::PointId;
use crate::model::{Instance, Model};
use crate::solution::Solution;
use canvas::Canvas;

pub(crate) use canvas::escape;

/// What to draw besides the mechanism and its loads.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DrawOptions {
    /// The Newton–Euler reactions of the supports, as arrows in a second colour.
    pub reactions: bool,
    /// Free-body diagrams instead of the mechanism: one body's, or every body's.
    pub fbd: Option<Fbd>,
    /// The virtual displacement field of this coordinate: at each loaded point the arrow
    /// ∂r/∂q·δq.
    pub displacements: Option<String>,
}

/// Which free-body diagrams to draw.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Fbd {
    /// One body's, by name.
    Body(String),
    /// Every body's, side by side.
    All,
}

/// A drawing and how model coordinates map onto it.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// The SVG document.
    pub svg: String,
    /// The map from model coordinates to the picture's pixels.
    pub view: View,
}

/// The map from model coordinates (y up) to the pixels of the picture (y down, origin at the
/// top-left corner; the SVG's width and height are its size in pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Pixels per unit of length.
    pub scale: f64,
    /// The SVG's view box: x, y of its top-left corner, width, height.
    pub view_box: [f64; 4],
}

impl View {
    /// Where a point of the model lands in the picture, in pixels from its top-left corner
    /// (for the mechanism drawing; the panels of `--fbd all` are moved apart).
    pub fn to_pixel(&self, at: [f64; 2]) -> [f64; 2] {
        [
            at[0] * self.scale - self.view_box[0],
            -at[1] * self.scale - self.view_box[1],
        ]
    }
}

/// Colours of the drawing's parts.
pub(crate) mod colour {
    pub(crate) const BODY: &str = "#4a4a4a";
    pub(crate) const JOINT: &str = "#111111";
    pub(crate) const LOAD: &str = "#c0392b";
    pub(crate) const REACTION: &str = "#1f6fb2";
    pub(crate) const COORDINATE: &str = "#1e8449";
    pub(crate) const DISPLACEMENT: &str = "#7d3c98";
}

/// Longest force arrow, in pixels (the largest force drawn).
pub(crate) const ARROW_MAX: f64 = 90.0;
/// Shortest force arrow, in pixels: smaller forces are drawn this long.
pub(crate) const ARROW_MIN: f64 = 18.0;
/// The size of the mechanism's larger side, in pixels.
const SIZE: f64 = 520.0;

/// The solved problem as the drawing sees it: the numbers at the solution's parameters, the
/// positions p, and the scales.
pub(crate) struct Ctx<'a> {
    pub(crate) model: &'a Model,
    pub(crate) inst: Instance,
    pub(crate) sol: &'a Solution,
    pub(crate) p: Vec<f64>,
    /// Pixels per unit length.
    pub(crate) scale: f64,
    /// The largest force drawn (sets the arrows' lengths).
    pub(crate) force_max: f64,
    /// The part of the picture tracks and curves span: the points, grown by 30 % of their
    /// size.
    pub(crate) view: Extent,
    /// Each body's points.
    pub(crate) points_of: Vec<Vec<PointId>>,
}

impl Ctx<'_> {
    /// Model coordinates to pixels (y down).
    pub(crate) fn px(&self, at: [f64; 2]) -> [f64; 2] {
        [at[0] * self.scale, -at[1] * self.scale]
    }

    /// The length in pixels of the arrow of a force of size `f`.
    pub(crate) fn arrow_length(&self, f: f64) -> f64 {
        if self.force_max > 0.0 {
            (ARROW_MAX * f / self.force_max).clamp(ARROW_MIN, ARROW_MAX)
        } else {
            ARROW_MIN
        }
    }
}

/// Draws a solved problem.
///
/// # Errors
/// [`ErrorKind::Invalid`] for a body (`--fbd`) or coordinate (`--displacements`) that the
/// problem does not have, or a solution that is not this problem's.
pub(crate) fn draw(model: &Model, sol: &Solution, opts: &DrawOptions) -> Result<Drawing, Error> {
    let ctx = context(model, sol, opts)?;
    let mut c = Canvas::default();
    match &opts.fbd {
        Some(which) => {
            let bodies: Vec<usize> = match which {
                Fbd::All => (0..model.bodies.len()).collect(),
                Fbd::Body(name) => vec![body_index(model, name)?],
            };
            parts::free_bodies(&mut c, &ctx, &bodies);
        }
        None => {
            if let Some(q) = &opts.displacements {
                if !model.coords.iter().any(|c| &c.name == q) {
                    return Err(Error::new(
                        ErrorKind::Invalid,
                        "displacements",
                        format!("unknown coordinate \"{q}\""),
                    )
                    .hint(format!(
                        "coordinates are {}",
                        quoted_list(model.coords.iter().map(|c| c.name.as_str()))
                    )));
                }
            }
            parts::mechanism(&mut c, &ctx, opts);
        }
    }
    parts::legend(&mut c, &ctx, opts);
    let attrs = format!(" class=\"virtwork-drawing\" data-scale=\"{}\"", ctx.scale);
    let (svg, view_box) = c.finish(16.0, &attrs);
    Ok(Drawing {
        svg,
        view: View {
            scale: ctx.scale,
            view_box,
        },
    })
}

fn body_index(model: &Model, name: &str) -> Result<usize, Error> {
    model
        .bodies
        .iter()
        .position(|b| b.name == name)
        .ok_or_else(|| {
            Error::new(
                ErrorKind::Invalid,
                "fbd",
                format!("unknown body \"{name}\""),
            )
            .hint(format!(
                "bodies are {}, or --fbd all",
                quoted_list(model.bodies.iter().map(|b| b.name.as_str()))
            ))
        })
}

/// The numbers of the solution: parameters, positions, scales (the arrows' scale from the
/// forces `opts` draws).
fn context<'a>(model: &'a Model, sol: &'a Solution, opts: &DrawOptions) -> Result<Ctx<'a>, Error> {
    let fbd = opts.fbd.is_some();
    let foreign = || {
        Error::new(
            ErrorKind::Invalid,
            "",
            "this solution is not one of this problem's (its parameters or bodies differ)",
        )
    };
    let params = model
        .params
        .iter()
        .map(|p| sol.parameters.get(&p.name).copied().ok_or_else(foreign))
        .collect::<Result<Vec<f64>, Error>>()?;
    let inst = model.instantiate(&params)?;
    if model
        .bodies
        .iter()
        .any(|b| !sol.poses.contains_key(&b.name))
    {
        return Err(foreign());
    }
    let p = model.positions(&sol.poses);
    let g = &inst.layout;
    let pts: Vec<[f64; 2]> = (0..model.points.len())
        .map(|i| g.pos(PointId::new(i), &p))
        .collect();
    let e = Extent::around(&pts, 0.0);
    let size = (e.x[1] - e.x[0]).max(e.y[1] - e.y[0]);
    let view = Extent::around(&pts, 0.3 * size.max(inst.length_scale));
    let mut points_of = vec![Vec::new(); model.bodies.len()];
    for i in 0..model.points.len() {
        if let Some(b) = g.body_of(PointId::new(i)) {
            points_of[b.index()].push(PointId::new(i));
        }
    }
    let scale = if size > 0.0 && size.is_finite() {
        SIZE / size
    } else {
        SIZE / inst.length_scale.max(1e-9)
    };
    let cc = &sol.cross_check;
    let force_max = cc
        .applied
        .iter()
        .map(|a| a.force[0].hypot(a.force[1]))
        // the reactions drawn: a free body shows its joints' internal forces, the mechanism
        // with --reactions only the supports' (a member's force is not an arrow there)
        .chain(
            cc.reactions
                .values()
                .filter(|r| fbd || (opts.reactions && r.second.is_none()))
                .map(|r| r.fx.hypot(r.fy)),
        )
        .filter(|f| f.is_finite())
        .fold(0.0, f64::max);
    Ok(Ctx {
        model,
        inst,
        sol,
        p,
        scale,
        force_max,
        view,
        points_of,
    })
}
