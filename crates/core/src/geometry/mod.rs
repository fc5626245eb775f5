//! Rays, boxes and the primitives rays are tested against.
//!
//! Everything is `f32` and glam; exactness matters at the edges (±0.0 direction components, rays
//! lying in a box face), so the tests in each file pin those cases by name.

mod aabb;
mod closest4;
#[cfg(target_arch = "x86_64")]
mod closest8;
mod exact;
mod frame;
mod mt4;
#[cfg(target_arch = "x86_64")]
mod mt8;
mod mt_terms;
mod overlap;
mod plane;
mod ray;
mod sphere;
mod splat;
mod triangle;
mod watertight4;
#[cfg(target_arch = "x86_64")]
mod watertight8;

pub use aabb::Aabb;
pub use closest4::{Closest, Closest4};
#[cfg(target_arch = "x86_64")]
pub use closest8::{Closest8, closest_points_pair};
pub use exact::cross_exact;
pub use frame::{UnitFrame, distance, distance_squared};
pub use mt_terms::{MtTerms, MtVerdict};
pub use mt4::{Mt4, Mt4Ray};
#[cfg(target_arch = "x86_64")]
pub use mt8::mt_intersect_pair;
pub use overlap::{clip_triangle_bounds, triangle_box_overlap};
pub use plane::Plane;
pub use ray::Ray;
pub use sphere::Sphere;
pub use splat::Splat8;
pub use triangle::{Triangle, WatertightRay, WatertightTriangle};
pub use watertight4::{Hits, Hits4, LANES, Watertight4, Watertight4Ray};
#[cfg(target_arch = "x86_64")]
pub use watertight8::{Hits8, intersect_pair, nearest8};

/// A conservative widening factor for slab-test exit distances: `1 + 2·γ(3)` with
/// `γ(n) = n·ε / (1 - n·ε)`, as in pbrt-v4 (Pharr, Jakob & Humphreys, *Physically Based
/// Rendering*, 4th ed., §6.8.1). Rounding can otherwise make a ray that grazes a box edge miss
/// the box of a triangle it really hits.
pub const SLAB_EXIT_WIDEN: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);
