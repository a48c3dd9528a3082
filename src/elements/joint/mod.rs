//! Joints, one file per kind. A joint locks some directions of relative motion; each locked
//! direction is one constraint [`Row`] for the kinematics and one reaction [`Component`] for
//! Newton–Euler and the report (rapier's locked axes). A kind's file owns:
//!
//! - `from_file`: its resolution from the problem file (names, expressions, its own checks);
//! - `instantiate`: its numbers at one parameter instance;
//! - [`JointKind::rows`]: its constraint rows (their exact derivatives come from [`Row`]);
//! - [`JointKind::place`]: how it places a body for the initial guess;
//! - [`JointKind::unit_reactions`] and [`JointKind::reaction`]: its free-body columns for
//!   Newton–Euler, from the geometry alone, and the reaction read off their values;
//! - [`JointKind::released`]: a released row's multiplier as the component's value.
//! - [`JointKind::sketch`]: how it looks in a drawing ([`crate::elements::sketch`]).
//!
//! A new kind is its file, its variant in [`crate::format::Joint`] (the file format) and one
//! line in the `joint_kinds!` list below.

use crate::elements::row::Row;
use crate::elements::sketch::{Extent, Mark};
use crate::elements::{Action, Actions};
use crate::error::Error;
use crate::format;
use crate::ids::{BodyId, PointId};
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};

/// A direction a joint locks: one constraint row, one reaction component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Component {
    /// The x component of a force.
    X,
    /// The y component of a force.
    Y,
    /// A force along a track's or curve's normal.
    Normal,
    /// A moment (a locked rotation).
    Moment,
    /// A link's axial force, tension positive.
    Axial,
}

impl Component {
    /// The name in results and messages: `x`, `y`, `normal`, `moment`, `axial`.
    pub(crate) const fn name(self) -> &'static str {
        match self {
            Component::X => "x",
            Component::Y => "y",
            Component::Normal => "normal",
            Component::Moment => "moment",
            Component::Axial => "axial",
        }
    }
}

/// The points a joint holds: one or two.
pub(crate) type Points = smallvec::SmallVec<[PointId; 2]>;

/// A hinge: a revolute joint, where a torsion spring may sit and where the report names points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Hinge {
    /// A body point pinned to ground.
    Ground(PointId),
    /// Two bodies' points pinned together.
    Bodies(PointId, PointId),
}

/// A joint's reaction, read off its components' values: the force (and moment) it exerts on
/// its first body, where, and where the opposite force acts on the second.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ReactionParts {
    pub(crate) fx: f64,
    pub(crate) fy: f64,
    pub(crate) moment: Option<f64>,
    pub(crate) normal: Option<f64>,
    pub(crate) axial: Option<f64>,
    /// The point of the first body where it acts.
    pub(crate) site: PointId,
    /// The second body's point, which gets the opposite force (pins, links between bodies).
    pub(crate) other: Option<PointId>,
}

impl ReactionParts {
    /// A force (x, y components) on the first body at `site`, the opposite on the second at
    /// `other`: the reaction of a joint that locks x and y (pivots, pins, welds).
    pub(crate) fn force(
        value: &dyn Fn(Component) -> Option<f64>,
        site: PointId,
        other: Option<PointId>,
    ) -> ReactionParts {
        ReactionParts {
            fx: value(Component::X).unwrap_or(0.0),
            fy: value(Component::Y).unwrap_or(0.0),
            moment: None,
            normal: None,
            axial: None,
            site,
            other,
        }
    }
}

/// Placing bodies for the initial guess: what is placed so far and where.
pub(crate) struct Placement<'a> {
    pub(crate) layout: &'a Layout,
    pub(crate) p: &'a mut [f64],
    pub(crate) placed: &'a mut [bool],
    /// Each body's angle guess (from its `guess` or an angle coordinate).
    pub(crate) angles: &'a [Option<f64>],
    /// The value of an x (axis 0) or y (axis 1) coordinate of a point, if one is given.
    pub(crate) coordinate: &'a dyn Fn(PointId, usize) -> Option<f64>,
}

impl Placement<'_> {
    /// The body of a point that is not placed yet.
    pub(crate) fn unplaced(&self, pt: PointId) -> Option<BodyId> {
        self.layout.body_of(pt).filter(|b| !self.placed[b.index()])
    }

    /// Whether a point's body is placed (ground is).
    pub(crate) fn is_placed(&self, pt: PointId) -> bool {
        self.layout
            .body_of(pt)
            .is_none_or(|b| self.placed[b.index()])
    }

    /// A body's angle guess (0 without one).
    pub(crate) fn angle(&self, b: BodyId) -> f64 {
        self.angles[b.index()].unwrap_or(0.0)
    }

    /// Where a point sits now.
    pub(crate) fn pos(&self, pt: PointId) -> [f64; 2] {
        self.layout.pos(pt, self.p)
    }

    /// Places body `b` at `angle` with its point `pt` at `at`.
    pub(crate) fn put(&mut self, b: BodyId, angle: f64, pt: PointId, at: [f64; 2]) {
        let o = self.layout.offset(b);
        let rho = self.layout.local(pt);
        if self.layout.angle_col(b).is_some() {
            let r = crate::pose::rotate(angle, rho);
            self.p[o] = at[0] - r[0];
            self.p[o + 1] = at[1] - r[1];
            self.p[o + 2] = angle;
        } else {
            self.p[o] = at[0];
            self.p[o + 1] = at[1];
        }
        self.placed[b.index()] = true;
    }
}

/// What every joint kind's numeric instance answers.
pub(crate) trait JointKind {
    /// Its constraint rows, each with the reaction component it carries.
    fn rows(&self, g: &Layout) -> Vec<(Row, Component)>;
    /// Places a body that this joint fixes relative to one already placed; true if it did.
    fn place(&self, s: &mut Placement) -> bool;
    /// The free-body column of each component: what a unit value of it applies to the bodies,
    /// from the joint's geometry at p.
    fn unit_reactions(&self, g: &Layout, p: &[f64]) -> UnitReactions;
    /// The reaction read off its components' values (absent components are 0).
    fn reaction(
        &self,
        value: &dyn Fn(Component) -> Option<f64>,
        g: &Layout,
        p: &[f64],
    ) -> ReactionParts;
    /// The value of component `c` from the multiplier μ of its released row (the reaction by
    /// virtual work, in the row's own scaling).
    fn released(&self, _c: Component, mu: f64, _g: &Layout, _p: &[f64]) -> f64 {
        mu
    }
    /// A length that sets the problem's scale (a link's), or 0.
    fn length_scale(&self) -> f64 {
        0.0
    }
    /// How it looks in a drawing at p; `view` is the part of the picture a track or a curve
    /// may span.
    fn sketch(&self, g: &Layout, p: &[f64], view: &Extent) -> Vec<Mark>;
}

/// What every joint kind's resolved form answers.
pub(crate) trait JointDefKind {
    /// The numeric instance.
    type Num: JointKind;
    /// The name of the kind, as results and default names use it (`pivot`).
    const KIND: &'static str;
    /// Whether the joint's name may stand for its points in messages ("check δx_B"); a
    /// slider's may not: it names a track, along which its point moves.
    const NAMES_ITS_POINTS: bool = true;
    /// Its numbers at one parameter instance; `path` is its JSON path.
    fn instantiate(&self, v: &Values, path: &str, name: &str) -> Result<Self::Num, Error>;
    /// The points it holds, first point first.
    fn points(&self) -> Points;
    /// Whether it is a hinge, and between what.
    fn hinge(&self) -> Option<Hinge> {
        None
    }
}

/// The result of a kind's `from_file`: its optional name and its resolved form, or `None` when
/// resolution failed (the errors are in the resolver).
type FromFile<T> = (Option<String>, Option<T>);

macro_rules! joint_kinds {
    ($($variant:ident => $module:ident :: $ty:ident),* $(,)?) => {
        $(mod $module;)*

        /// A resolved joint of any kind.
        #[derive(Debug, Clone)]
        pub(crate) enum Kind {
            $($variant($module::$ty),)*
        }

        /// A joint's numbers at one parameter instance, of any kind.
        #[derive(Debug, Clone)]
        pub(crate) enum Joint {
            $($variant(<$module::$ty as JointDefKind>::Num),)*
        }

        impl Kind {
            /// Resolves a joint of the file: its name (given or made, as `pin2`) and its
            /// resolved form (`None` when it failed; the errors are in the resolver).
            pub(crate) fn from_file(
                r: &mut Resolver,
                j: &format::Joint,
                i: usize,
            ) -> (String, Option<Kind>) {
                let path = crate::fmt::indexed("joints", i);
                $(
                    if let Some((name, def)) = $module::from_file(r, j, &path) {
                        let name = crate::resolve::item_name(
                            &name,
                            <$module::$ty as JointDefKind>::KIND,
                            i,
                        );
                        return (name, def.map(Kind::$variant));
                    }
                )*
                // joint_kinds! lists every variant of format::Joint (a unit test resolves each);
                // should one be missing, say so rather than panic
                r.err(
                    crate::error::ErrorKind::Invalid,
                    &path,
                    "this joint kind is not supported by this build",
                );
                (format!("joint{}", i + 1), None)
            }

            /// Its numbers at one parameter instance.
            pub(crate) fn instantiate(
                &self,
                v: &Values,
                path: &str,
                name: &str,
            ) -> Result<Joint, Error> {
                match self {
                    $(Kind::$variant(d) => d.instantiate(v, path, name).map(Joint::$variant),)*
                }
            }

            /// The points it holds, first point first.
            pub(crate) fn points(&self) -> Points {
                match self {
                    $(Kind::$variant(d) => d.points(),)*
                }
            }

            /// See [`JointDefKind::NAMES_ITS_POINTS`].
            pub(crate) fn names_its_points(&self) -> bool {
                match self {
                    $(Kind::$variant(_) => <$module::$ty as JointDefKind>::NAMES_ITS_POINTS,)*
                }
            }

            /// Whether it is a hinge, and between what.
            pub(crate) fn hinge(&self) -> Option<Hinge> {
                match self {
                    $(Kind::$variant(d) => d.hinge(),)*
                }
            }
        }

        impl Joint {
            /// See [`JointKind::rows`].
            pub(crate) fn rows(&self, g: &Layout) -> Vec<(Row, Component)> {
                match self {
                    $(Joint::$variant(j) => j.rows(g),)*
                }
            }

            /// See [`JointKind::place`].
            pub(crate) fn place(&self, s: &mut Placement) -> bool {
                match self {
                    $(Joint::$variant(j) => j.place(s),)*
                }
            }

            /// See [`JointKind::unit_reactions`].
            pub(crate) fn unit_reactions(
                &self,
                g: &Layout,
                p: &[f64],
            ) -> UnitReactions {
                match self {
                    $(Joint::$variant(j) => j.unit_reactions(g, p),)*
                }
            }

            /// See [`JointKind::reaction`].
            pub(crate) fn reaction(
                &self,
                value: &dyn Fn(Component) -> Option<f64>,
                g: &Layout,
                p: &[f64],
            ) -> ReactionParts {
                match self {
                    $(Joint::$variant(j) => j.reaction(value, g, p),)*
                }
            }

            /// See [`JointKind::released`].
            pub(crate) fn released(&self, c: Component, mu: f64, g: &Layout, p: &[f64]) -> f64 {
                match self {
                    $(Joint::$variant(j) => j.released(c, mu, g, p),)*
                }
            }

            /// See [`JointKind::length_scale`].
            pub(crate) fn length_scale(&self) -> f64 {
                match self {
                    $(Joint::$variant(j) => j.length_scale(),)*
                }
            }

            /// See [`JointKind::sketch`].
            pub(crate) fn sketch(&self, g: &Layout, p: &[f64], view: &Extent) -> Vec<Mark> {
                match self {
                    $(Joint::$variant(j) => j.sketch(g, p, view),)*
                }
            }

            /// The kind's name (`pivot`).
            pub(crate) fn kind(&self) -> &'static str {
                match self {
                    $(Joint::$variant(_) => <$module::$ty as JointDefKind>::KIND,)*
                }
            }
        }
    };
}

joint_kinds! {
    Pivot => pivot::Pivot,
    Pin => pin::Pin,
    Slider => slider::Slider,
    Link => link::Link,
    Curve => curve::Curve,
    Weld => weld::Weld,
}

pub(crate) use link::{member_ends, member_marks, rigid_link};

/// A pair of point forces, equal and opposite: +f at `a`, −f at `b`.
pub(crate) fn opposite(a: PointId, b: PointId, f: [f64; 2]) -> Actions {
    smallvec::smallvec![Action::Force(a, f), Action::Force(b, [-f[0], -f[1]])]
}

/// A joint's free-body columns: each component with what a unit value of it applies (at most
/// three components, kept inline).
pub(crate) type UnitReactions = smallvec::SmallVec<[(Component, Actions); 3]>;
