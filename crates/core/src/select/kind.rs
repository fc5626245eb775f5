use std::fmt;
use std::str::FromStr;

use crate::accel::bvh::Builder;
use crate::accel::kdtree::KdSplit;

/// A structure [`super::build`] can make: the one list of names and families that the CLI, the
/// viewer, the GPU crate and the tests share (instead of name strings matched in each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// BVH, binned SAH.
    BvhSah,
    /// BVH, full-sweep SAH.
    BvhSweep,
    /// BVH, object-median split.
    BvhMedian,
    /// BVH, spatial-median (midpoint) split.
    BvhMidpoint,
    /// k-d tree, SAH.
    KdSah,
    /// k-d tree, spatial median.
    KdMedian,
    /// Uniform grid.
    Grid,
    /// Octree.
    Octree,
    /// Brute force: every primitive, no structure (the reference).
    Brute,
}

/// Which kind of structure, for what traverses and inspects it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Family {
    /// Bounding volume hierarchies (every BVH builder).
    Bvh,
    /// k-d trees.
    KdTree,
    /// The uniform grid.
    Grid,
    /// The octree.
    Octree,
    /// No structure.
    Brute,
}

impl Family {
    /// What users call it, for messages.
    pub fn label(self) -> &'static str {
        match self {
            Family::Bvh => "BVH",
            Family::KdTree => "k-d tree",
            Family::Grid => "uniform grid",
            Family::Octree => "octree",
            Family::Brute => "brute force",
        }
    }
}

impl Kind {
    /// Every real structure, in table order (brute force excluded).
    pub const STRUCTURES: [Kind; 8] = [
        Kind::BvhSah,
        Kind::BvhSweep,
        Kind::BvhMedian,
        Kind::BvhMidpoint,
        Kind::KdSah,
        Kind::KdMedian,
        Kind::Grid,
        Kind::Octree,
    ];

    /// The `--accel` name.
    pub fn name(self) -> &'static str {
        match self {
            Kind::BvhSah | Kind::BvhSweep | Kind::BvhMedian | Kind::BvhMidpoint => self.builder().unwrap().label(),
            Kind::KdSah => "kd-sah",
            Kind::KdMedian => "kd-median",
            Kind::Grid => "grid",
            Kind::Octree => "octree",
            Kind::Brute => "brute",
        }
    }

    /// Its family.
    pub fn family(self) -> Family {
        match self {
            Kind::BvhSah | Kind::BvhSweep | Kind::BvhMedian | Kind::BvhMidpoint => Family::Bvh,
            Kind::KdSah | Kind::KdMedian => Family::KdTree,
            Kind::Grid => Family::Grid,
            Kind::Octree => Family::Octree,
            Kind::Brute => Family::Brute,
        }
    }

    /// True for the BVH builders.
    pub fn is_bvh(self) -> bool {
        self.family() == Family::Bvh
    }

    /// The BVH builder, for the BVH kinds.
    pub fn builder(self) -> Option<Builder> {
        match self {
            Kind::BvhSah => Some(Builder::BinnedSah),
            Kind::BvhSweep => Some(Builder::SweepSah),
            Kind::BvhMedian => Some(Builder::ObjectMedian),
            Kind::BvhMidpoint => Some(Builder::SpatialMedian),
            _ => None,
        }
    }

    /// The k-d split rule, for the k-d kinds.
    pub fn kd_split(self) -> Option<KdSplit> {
        match self {
            Kind::KdSah => Some(KdSplit::Sah),
            Kind::KdMedian => Some(KdSplit::Median),
            _ => None,
        }
    }

    /// The names [`Kind::from_str`] takes, for messages.
    pub fn names() -> String {
        let mut names: Vec<&str> = Kind::STRUCTURES.iter().map(|k| k.name()).collect();
        names.push(Kind::Brute.name());
        names.join(", ")
    }
}

impl FromStr for Kind {
    type Err = String;
    fn from_str(name: &str) -> Result<Self, String> {
        Kind::STRUCTURES
            .into_iter()
            .chain([Kind::Brute])
            .find(|k| k.name() == name)
            .ok_or_else(|| format!("unknown structure '{name}' (expected one of: {})", Kind::names()))
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_families_agree() {
        for k in Kind::STRUCTURES.into_iter().chain([Kind::Brute]) {
            assert_eq!(k.name().parse::<Kind>(), Ok(k));
            assert_eq!(k.is_bvh(), k.builder().is_some());
            assert_eq!(k.family() == Family::KdTree, k.kd_split().is_some());
        }
        let e = "bvh".parse::<Kind>().unwrap_err();
        assert!(e.contains("bvh-sah") && e.contains("brute"), "{e}");
    }
}
