//! Loads, one file per kind. A kind's file owns:
//!
//! - `from_file`: its resolution from the problem file;
//! - [`LoadDefKind::instantiate`]: its numbers at one parameter instance (an unknown magnitude
//!   is the unit load there, scaled by the unknown's value `s` wherever it acts);
//! - [`LoadKind::applied`]: the forces at points and couples on bodies it applies at p, generic
//!   over the scalar: virtual work (f · ∂r/∂p, and its exact derivative through dual numbers),
//!   Newton–Euler, the checker and the displacement table all read it;
//! - [`LoadKind::potential`]: its potential energy, which `virtwork energy` draws and which
//!   tests compare −∂V/∂q with (the separate route); [`LoadKind::conservative`] says whether it
//!   has one;
//! - [`LoadKind::sketch`]: how it looks in a drawing;
//! - [`LoadKind::scale`]: the size of its terms, which tolerances are relative to.
//!
//! A load contributes one row to the virtual-work table, or one per part (gravity: one per body
//! with a mass). A new kind is its file, its variant in [`crate::format::Load`] and one line in
//! the `load_kinds!` list below.

use crate::elements::joint::Hinge;
use crate::elements::sketch::Mark;
use crate::elements::{Action, Actions};
use crate::error::{Error, ErrorKind};
use crate::format;
use crate::ids::{BodyId, PointId};
use crate::pose::{Accumulate, Layout};
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// Where a load's virtual displacement is read, for the table a student writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Site {
    /// A point's δx, δy.
    Point(PointId),
    /// A body's rotation δφ, relative to another body's (`against`: `None` is ground) when
    /// `relative`.
    Turn {
        body: BodyId,
        against: Option<BodyId>,
        relative: bool,
    },
}

/// Why a load's magnitude cannot be an unknown: the message and a hint.
pub(crate) type Refusal = (&'static str, Option<&'static str>);

/// The default refusal.
const ONLY_MAGNITUDES: Refusal = (
    "only a force's magnitude, a couple's moment or a tether's tension can be an unknown",
    None,
);

/// What the joints offer a load that sits at one (a torsion spring): names and hinges.
pub(crate) struct JointSites<'a> {
    pub(crate) names: Vec<&'a str>,
    pub(crate) hinges: Vec<Option<Hinge>>,
}

/// What every load kind's numeric instance answers. `part` is always below the length of
/// [`LoadKind::parts`].
pub(crate) trait LoadKind {
    /// Whether what it applies changes with the bodies' positions, not only with their angles
    /// (a spring's or a tether's force does; a fixed force, gravity and couples do not): the
    /// sparse engine differentiates its generalized force in the positions only when it does.
    const MOVES_WITH_POSITIONS: bool = true;
    /// Whether what it applies does not depend on p at all (a fixed force, gravity, a couple):
    /// its generalized force then changes only as its points turn with their bodies, which the
    /// sparse engine writes in closed form (`virtual_work::fixed_term_force`).
    const FIXED_IN_SPACE: bool = false;
    /// Its rows of the virtual-work table: `None` for a load that is one row; for gravity the
    /// body of each row.
    fn parts(&self) -> Vec<Option<BodyId>> {
        vec![None]
    }
    /// What it applies at p, its magnitude scaled by `s`.
    fn applied<S: Scalar>(&self, part: usize, g: &Layout, p: &[S], s: S) -> Actions<S>;
    /// Adds its generalized force f · ∂r/∂p at p (magnitude scaled by `s`) into `out`: by
    /// default from [`LoadKind::applied`]; a load whose actions are fixed in number writes it
    /// directly, with no allocation (what every Newton step of a large mechanism does).
    fn add_generalized<S: Scalar, A: Accumulate<S> + ?Sized>(
        &self,
        part: usize,
        g: &Layout,
        p: &[S],
        s: S,
        out: &mut A,
    ) {
        for action in self.applied(part, g, p, s) {
            match action {
                Action::Force(pt, f) => g.add_force(out, pt, f, p),
                Action::Couple(b, m) => g.add_couple(out, b, m),
            }
        }
    }
    /// Its potential energy at p (magnitude scaled by `s`).
    fn potential<S: Scalar>(&self, part: usize, g: &Layout, p: &[S], s: S) -> S;
    /// Whether [`LoadKind::potential`] is its potential energy (a pressure that turns with its
    /// bar has none).
    fn conservative(&self) -> bool {
        true
    }
    /// The scale of its term in Q along the motion ṗ: |load| · |∂r/∂q| summed over where it
    /// acts (`s` the magnitude factor, nonnegative). Never the term itself, which can vanish.
    fn scale(&self, part: usize, g: &Layout, p: &[f64], s: f64, pdot: &[f64]) -> f64;
    /// Where the report reads its virtual displacements.
    fn sites(&self, part: usize, g: &Layout) -> Vec<Site>;
    /// What it applies beyond [`LoadKind::applied`] when the bodies move at ṗ: a dashpot's
    /// resistance (nothing for every load that does not depend on the velocities).
    fn rate_applied(&self, _part: usize, _g: &Layout, _p: &[f64], _pdot: &[f64]) -> Vec<Action> {
        Vec::new()
    }
    /// How it looks in a drawing at p (magnitude scaled by `s`): by default an arrow for each
    /// force it applies and a curved arrow for each couple.
    fn sketch(&self, part: usize, g: &Layout, p: &[f64], s: f64) -> Vec<Mark> {
        self.applied(part, g, p, s)
            .into_iter()
            .map(|a| match a {
                Action::Force(pt, force) => Mark::Force {
                    at: g.pos(pt, p),
                    force,
                },
                Action::Couple(body, moment) => Mark::Couple { body, moment },
            })
            .collect()
    }
}

/// What every load kind's resolved form answers.
pub(crate) trait LoadDefKind {
    /// The numeric instance.
    type Num: LoadKind;
    /// The kind's name, as default names use it (`force2`).
    const KIND: &'static str;
    /// At most one per problem.
    const UNIQUE: bool = false;
    /// It can only pull (a tether): a negative magnitude means no equilibrium as posed.
    const PULLS_ONLY: bool = false;
    /// Its magnitude is a moment (a couple), not a force: it is measured against the loads'
    /// moments, not their forces.
    const MAGNITUDE_IS_MOMENT: bool = false;
    /// Its numbers; when `unknown`, its magnitude is the unit load.
    fn instantiate(&self, v: &Values, path: &str, unknown: bool) -> Result<Self::Num, Error>;
    /// Whether its magnitude may be an unknown, and if not, why.
    fn unknown_magnitude(&self) -> Result<(), Refusal> {
        Err(ONLY_MAGNITUDES)
    }
    /// Whether its magnitude is missing (then it must be an unknown).
    fn magnitude_missing(&self) -> bool {
        false
    }
    /// The point where it acts, when it acts at one (where an unknown magnitude is felt).
    fn point(&self) -> Option<PointId> {
        None
    }
}

/// The result of a kind's `from_file`: its optional name and its resolved form, or `None` when
/// resolution failed (the errors are in the resolver).
type FromFile<T> = (Option<String>, Option<T>);

/// The speed |ṙ| of a point along ṗ.
fn speed(g: &Layout, pt: PointId, p: &[f64], pdot: &[f64]) -> f64 {
    let v = g.velocity(pt, p, pdot);
    v[0].hypot(v[1])
}

macro_rules! load_kinds {
    ($($variant:ident => $module:ident :: $ty:ident),* $(,)?) => {
        $(mod $module;)*

        /// A resolved load of any kind.
        #[derive(Debug, Clone)]
        pub(crate) enum Kind {
            $($variant($module::$ty),)*
        }

        /// A load's numbers at one parameter instance, of any kind.
        #[derive(Debug, Clone)]
        pub(crate) enum Load {
            $($variant(<$module::$ty as LoadDefKind>::Num),)*
        }

        impl Kind {
            /// The kind's name, as default names use it (`force`).
            pub(crate) fn kind_name(&self) -> &'static str {
                match self {
                    $(Kind::$variant(_) => <$module::$ty as LoadDefKind>::KIND,)*
                }
            }

            /// Resolves a load of the file: its name (given or made) and its resolved form;
            /// `seen` counts the kinds that may occur once.
            pub(crate) fn from_file(
                r: &mut Resolver,
                l: &format::Load,
                i: usize,
                joints: &JointSites,
                seen: &mut Vec<&'static str>,
            ) -> (String, Option<Kind>) {
                let path = crate::fmt::indexed("loads", i);
                $(
                    if let Some((name, def)) = $module::from_file(r, l, &path, joints) {
                        let kind = <$module::$ty as LoadDefKind>::KIND;
                        if <$module::$ty as LoadDefKind>::UNIQUE {
                            if seen.contains(&kind) {
                                r.err(ErrorKind::Invalid, &path, format!("{kind} is given twice"));
                            }
                            seen.push(kind);
                        }
                        let name = crate::resolve::item_name(&name, kind, i);
                        return (name, def.map(Kind::$variant));
                    }
                )*
                // load_kinds! lists every variant of format::Load; should one be missing, say
                // so rather than panic
                r.err(ErrorKind::Invalid, &path, "this load kind is not supported by this build");
                (format!("load{}", i + 1), None)
            }

            /// See [`LoadDefKind::instantiate`].
            pub(crate) fn instantiate(
                &self,
                v: &Values,
                path: &str,
                unknown: bool,
            ) -> Result<Load, Error> {
                match self {
                    $(Kind::$variant(d) => d.instantiate(v, path, unknown).map(Load::$variant),)*
                }
            }

            /// See [`LoadDefKind::unknown_magnitude`].
            pub(crate) fn unknown_magnitude(&self) -> Result<(), Refusal> {
                match self {
                    $(Kind::$variant(d) => d.unknown_magnitude(),)*
                }
            }

            /// See [`LoadDefKind::magnitude_missing`].
            pub(crate) fn magnitude_missing(&self) -> bool {
                match self {
                    $(Kind::$variant(d) => d.magnitude_missing(),)*
                }
            }

            /// See [`LoadDefKind::point`].
            pub(crate) fn point(&self) -> Option<PointId> {
                match self {
                    $(Kind::$variant(d) => d.point(),)*
                }
            }

            /// See [`LoadDefKind::MAGNITUDE_IS_MOMENT`].
            pub(crate) fn magnitude_is_moment(&self) -> bool {
                match self {
                    $(Kind::$variant(_) => <$module::$ty as LoadDefKind>::MAGNITUDE_IS_MOMENT,)*
                }
            }

            /// See [`LoadDefKind::PULLS_ONLY`].
            pub(crate) fn pulls_only(&self) -> bool {
                match self {
                    $(Kind::$variant(_) => <$module::$ty as LoadDefKind>::PULLS_ONLY,)*
                }
            }
        }

        impl Load {
            /// See [`LoadKind::parts`].
            /// See [`LoadKind::MOVES_WITH_POSITIONS`].
            pub(crate) fn moves_with_positions(&self) -> bool {
                match self {
                    $(Load::$variant(_) => <<$module::$ty as LoadDefKind>::Num as LoadKind>::MOVES_WITH_POSITIONS,)*
                }
            }

            /// See [`LoadKind::FIXED_IN_SPACE`].
            pub(crate) fn fixed_in_space(&self) -> bool {
                match self {
                    $(Load::$variant(_) => <<$module::$ty as LoadDefKind>::Num as LoadKind>::FIXED_IN_SPACE,)*
                }
            }

            pub(crate) fn parts(&self) -> Vec<Option<BodyId>> {
                match self {
                    $(Load::$variant(l) => l.parts(),)*
                }
            }

            /// See [`LoadKind::add_generalized`].
            pub(crate) fn add_generalized<S: Scalar, A: Accumulate<S> + ?Sized>(
                &self,
                part: usize,
                g: &Layout,
                p: &[S],
                s: S,
                out: &mut A,
            ) {
                match self {
                    $(Load::$variant(l) => l.add_generalized(part, g, p, s, out),)*
                }
            }

            /// See [`LoadKind::applied`].
            pub(crate) fn applied<S: Scalar>(
                &self,
                part: usize,
                g: &Layout,
                p: &[S],
                s: S,
            ) -> Actions<S> {
                match self {
                    $(Load::$variant(l) => l.applied(part, g, p, s),)*
                }
            }

            /// See [`LoadKind::potential`].
            pub(crate) fn potential<S: Scalar>(&self, part: usize, g: &Layout, p: &[S], s: S) -> S {
                match self {
                    $(Load::$variant(l) => l.potential(part, g, p, s),)*
                }
            }

            /// See [`LoadKind::scale`].
            pub(crate) fn scale(
                &self,
                part: usize,
                g: &Layout,
                p: &[f64],
                s: f64,
                pdot: &[f64],
            ) -> f64 {
                match self {
                    $(Load::$variant(l) => l.scale(part, g, p, s, pdot),)*
                }
            }

            /// See [`LoadKind::sites`].
            pub(crate) fn sites(&self, part: usize, g: &Layout) -> Vec<Site> {
                match self {
                    $(Load::$variant(l) => l.sites(part, g),)*
                }
            }

            /// See [`LoadKind::conservative`].
            pub(crate) fn conservative(&self) -> bool {
                match self {
                    $(Load::$variant(l) => l.conservative(),)*
                }
            }

            /// See [`LoadKind::rate_applied`].
            pub(crate) fn rate_applied(
                &self,
                part: usize,
                g: &Layout,
                p: &[f64],
                pdot: &[f64],
            ) -> Vec<Action> {
                match self {
                    $(Load::$variant(l) => l.rate_applied(part, g, p, pdot),)*
                }
            }

            /// See [`LoadKind::sketch`].
            pub(crate) fn sketch(&self, part: usize, g: &Layout, p: &[f64], s: f64) -> Vec<Mark> {
                match self {
                    $(Load::$variant(l) => l.sketch(part, g, p, s),)*
                }
            }

        }
    };
}

load_kinds! {
    Force => force::Force,
    Couple => couple::Couple,
    Gravity => gravity::Gravity,
    Spring => spring::Spring,
    TorsionSpring => torsion_spring::TorsionSpring,
    Tether => tether::Tether,
    Distributed => distributed::Distributed,
    ElasticLink => elastic_link::ElasticLink,
    Dashpot => dashpot::Dashpot,
    TorsionDashpot => torsion_dashpot::TorsionDashpot,
}

pub(crate) use elastic_link::from_link as elastic_link_from_joint;

impl Load {
    /// A distributed load's resultant and the point of its bar where it acts, at p (`None` for
    /// every other kind).
    pub(crate) fn resultant(
        &self,
        g: &Layout,
        p: &[f64],
    ) -> Option<([f64; 2], [f64; 2], Option<BodyId>)> {
        match self {
            Load::Distributed(d) => {
                let (f, at) = d.resultant(g, p);
                Some((f, at, d.body(g)))
            }
            _ => None,
        }
    }

    /// An elastic link's tension at p, its stiffness and its length there (`None` for every
    /// other kind).
    pub(crate) fn elastic_member(&self, g: &Layout, p: &[f64]) -> Option<(f64, f64, f64)> {
        match self {
            Load::ElasticLink(e) => Some((e.tension(g, p), e.stiffness(), e.length(g, p))),
            _ => None,
        }
    }

    /// For a spring or a torsion spring (a stiffness times a difference of positions or
    /// angles): the force its value is known to within about ε times, k·L for a spring and
    /// k_θ·π/L for a torsion spring (L the length scale; positions carry a round-off of about
    /// ε·L, angles ε·π). At an equilibrium where it is at its rest length its force is
    /// round-off of this size, and the cross-check measures its discrepancies against it.
    /// `None` for every other kind (an elastic link has its own floor, by its length).
    pub(crate) fn round_off_scale(&self, l: f64) -> Option<f64> {
        match self {
            Load::Spring(s) => Some(s.stiffness().abs() * l),
            Load::TorsionSpring(t) => Some(t.stiffness().abs() * std::f64::consts::PI / l),
            _ => None,
        }
    }

    /// An elastic link's stiffness (`None` for every other kind).
    pub(crate) fn elastic_stiffness(&self) -> Option<f64> {
        match self {
            Load::ElasticLink(e) => Some(e.stiffness()),
            _ => None,
        }
    }

    /// An elastic link's ends (`None` for every other kind).
    pub(crate) fn member_ends(&self) -> Option<(PointId, PointId)> {
        match self {
            Load::ElasticLink(e) => Some(e.ends()),
            _ => None,
        }
    }
}

impl Kind {
    /// Whether it is an elastic link (a member that stretches).
    pub(crate) fn is_elastic_link(&self) -> bool {
        matches!(self, Kind::ElasticLink(_))
    }

    /// An elastic link as a rigid one (`None` for every other kind).
    pub(crate) fn as_rigid_link(&self) -> Option<crate::elements::joint::Kind> {
        match self {
            Kind::ElasticLink(e) => Some(e.rigid()),
            _ => None,
        }
    }

    /// An elastic link resolved from the joints (`None` when that failed).
    pub(crate) fn from_elastic_link(e: Option<elastic_link::ElasticLink>) -> Option<Kind> {
        e.map(Kind::ElasticLink)
    }
}
