//! [`MapMethod`]: the route or routes of a map, and its name in `grid.toml`.

use crate::stability::curve::Method;

/// The route or routes of a map: one eigenvalue route, or the Floquet route checked point by
/// point against the Hill route (`both`: the table's ζ is Floquet's, with Hill's ζ beside it and
/// the points where they differ by more than
/// [`ROUTE_AGREEMENT`](crate::stability::curve::ROUTE_AGREEMENT) marked).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapMethod {
    /// The Floquet route.
    Floquet,
    /// The Hill route.
    Hill,
    /// The Floquet route, checked against the Hill route.
    Both,
}

impl MapMethod {
    /// The route whose ζ fills the table, the figures and the critical speeds.
    pub fn primary(self) -> Method {
        match self {
            MapMethod::Floquet | MapMethod::Both => Method::Floquet,
            MapMethod::Hill => Method::Hill,
        }
    }

    /// The route every point is checked against, if any.
    pub fn check(self) -> Option<Method> {
        (self == MapMethod::Both).then_some(Method::Hill)
    }

    /// The name in `grid.toml`, `map.json` and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MapMethod::Floquet => "floquet",
            MapMethod::Hill => "hill",
            MapMethod::Both => "both",
        }
    }

    /// The name in figure titles.
    pub fn label(self) -> &'static str {
        match self {
            MapMethod::Floquet => "Floquet",
            MapMethod::Hill => "Hill",
            MapMethod::Both => "Floquet, checked by Hill",
        }
    }
}

impl From<Method> for MapMethod {
    fn from(m: Method) -> MapMethod {
        match m {
            Method::Floquet => MapMethod::Floquet,
            Method::Hill => MapMethod::Hill,
        }
    }
}

/// (De)serialises a [`MapMethod`] by its [`MapMethod::name`].
pub(super) mod method_name {
    use super::MapMethod;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(m: &MapMethod, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(m.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<MapMethod, D::Error> {
        let text = String::deserialize(d)?;
        [MapMethod::Floquet, MapMethod::Hill, MapMethod::Both]
            .into_iter()
            .find(|m| m.name() == text)
            .ok_or_else(|| {
                serde::de::Error::custom(format!("unknown method `{text}` (floquet, hill or both)"))
            })
    }
}
