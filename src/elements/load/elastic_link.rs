//! An elastic link: a truss member that stretches. Written in the file as a `link` with a
//! `stiffness` (EA/L), it is a load, not a constraint: the tension k·(|AB| − L) at its ends,
//! L its unstretched length. A structure with elastic members moves by deforming them, which
//! is what solves a statically indeterminate structure: the sparse engine finds that
//! deformation in maximal coordinates (no coordinates are named).

use super::spring::SpringNum;
use super::{LoadDefKind, LoadKind, Refusal, Site};
use crate::elements::joint::{member_ends, member_marks};
use crate::elements::sketch::Mark;
use crate::elements::Actions;
use crate::error::{Error, ErrorKind};
use crate::expr::Expr;
use crate::format;
use crate::ids::PointId;
use crate::pose::Layout;
use crate::resolve::{Resolver, Values};
use crate::scalar::Scalar;

/// An elastic link, resolved.
#[derive(Debug, Clone)]
pub(crate) struct ElasticLink {
    a: PointId,
    b: PointId,
    k: Expr,
    length: Expr,
}

/// An elastic link's numbers: a spring at rest at the link's length.
#[derive(Debug, Clone)]
pub(crate) struct ElasticLinkNum(SpringNum);

/// Not a load of the file's `loads`: elastic links come from `joints` ([`from_link`]).
pub(super) fn from_file(
    _r: &mut Resolver,
    _l: &format::Load,
    _path: &str,
    _joints: &super::JointSites,
) -> Option<super::FromFile<ElasticLink>> {
    None
}

/// Resolves a `link` of the file's joints that has a `stiffness` (`path` is `joints[i]`):
/// its name (given, or `link{i+1}` as for a rigid link) and its resolved form. `None` when
/// the joint is not an elastic link.
pub(crate) fn from_link(
    r: &mut Resolver,
    j: &format::Joint,
    i: usize,
) -> Option<(String, Option<ElasticLink>)> {
    let format::Joint::Link {
        name,
        points,
        length,
        stiffness: Some(stiffness),
    } = j
    else {
        return None;
    };
    let path = crate::fmt::indexed("joints", i);
    let ends = member_ends(r, points, &path);
    let length = r.expr(length, format_args!("{path}.length"));
    let k = r.expr(stiffness, format_args!("{path}.stiffness"));
    let name = crate::resolve::item_name(name, "link", i);
    Some((
        name,
        ends.map(|(a, b)| ElasticLink { a, b, k, length }),
    ))
}

impl ElasticLink {
    /// The rigid link in its place (ends, length): what its structure would be with the member
    /// rigid.
    pub(crate) fn rigid(&self) -> crate::elements::joint::Kind {
        crate::elements::joint::rigid_link(self.a, self.b, self.length.clone())
    }
}

impl LoadDefKind for ElasticLink {
    type Num = ElasticLinkNum;
    const KIND: &'static str = "elastic link";

    fn instantiate(&self, v: &Values, path: &str, _unknown: bool) -> Result<ElasticLinkNum, Error> {
        let length = v.length(&self.length, format_args!("{path}.length"), "an elastic link")?;
        let k = v.num(&self.k, format_args!("{path}.stiffness"))?;
        if !(k > 0.0 && k.is_finite()) {
            return Err(Error::new(
                ErrorKind::Invalid,
                format!("{path}.stiffness"),
                format!("the stiffness EA/L is {k}; it must be positive"),
            )
            .hint("leave \"stiffness\" out for a rigid link"));
        }
        Ok(ElasticLinkNum(SpringNum::new(self.a, self.b, k, length)))
    }

    fn unknown_magnitude(&self) -> Result<(), Refusal> {
        Err((
            "an elastic member's force follows from its stretch: it cannot be an unknown (every member's force is in \"members\")",
            Some("leave it out of \"unknowns\"; a rigid link (no \"stiffness\") can be released as an unknown"),
        ))
    }
}

impl ElasticLinkNum {
    /// Its tension at p (positive when stretched).
    pub(crate) fn tension(&self, g: &Layout, p: &[f64]) -> f64 {
        self.0.tension(g, p)
    }

    /// Its stiffness EA/L.
    pub(crate) fn stiffness(&self) -> f64 {
        self.0.stiffness()
    }

    /// Its length |AB| at p.
    pub(crate) fn length(&self, g: &Layout, p: &[f64]) -> f64 {
        let (a, b) = self.ends();
        let d = crate::pose::sub(g.pos(b, p), g.pos(a, p));
        d[0].hypot(d[1])
    }

    /// Its two ends.
    pub(crate) fn ends(&self) -> (PointId, PointId) {
        self.0.ends()
    }
}

impl LoadKind for ElasticLinkNum {
    fn applied<S: Scalar>(&self, part: usize, g: &Layout, p: &[S], s: S) -> Actions<S> {
        self.0.applied(part, g, p, s)
    }

    fn potential<S: Scalar>(&self, part: usize, g: &Layout, p: &[S], s: S) -> S {
        self.0.potential(part, g, p, s)
    }

    fn scale(&self, part: usize, g: &Layout, p: &[f64], s: f64, pdot: &[f64]) -> f64 {
        self.0.scale(part, g, p, s, pdot)
    }

    fn sites(&self, part: usize, g: &Layout) -> Vec<Site> {
        self.0.sites(part, g)
    }

    /// A member, drawn as a rigid link is: a bar between pins (or a support).
    fn sketch(&self, _part: usize, g: &Layout, p: &[f64], _s: f64) -> Vec<Mark> {
        let (a, b) = self.ends();
        member_marks(g, p, a, b)
    }
}
