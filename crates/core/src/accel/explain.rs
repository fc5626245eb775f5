//! A recorded query in words: one line per step with its numbers (slab intervals, entry
//! distances, split planes, tMax/tDelta, cull reasons), the best answer so far after each
//! step, and which hits are deferred by the hit-in-leaf rule of the space partitions. The
//! viewer shows these; it computes nothing itself.

use glam::Vec3;

use super::{Cull, Inspect, NodeKind, NodeRef, Step, Stop};
use crate::geometry::{Aabb, Ray};

/// What was queried.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Query {
    /// A ray (closest or any hit).
    Ray(Ray),
    /// A point (closest point).
    Point(Vec3),
}

/// One step explained.
#[derive(Clone, Debug, PartialEq)]
pub struct Explained {
    /// One line.
    pub text: String,
    /// More numbers, where the step has them (per-axis slabs, the DDA state).
    pub detail: Option<String>,
    /// The best answer after this step: hit distance t (rays) or distance (points); infinite
    /// while there is none.
    pub best: f32,
    /// A primitive hit found beyond the leaf or cell being searched: kept, but it only counts
    /// once the walk reaches the leaf that contains it.
    pub deferred: bool,
}

/// Per axis, the ray's unclipped entry and exit of the box's slab (Kay & Kajiya 1986): the
/// box is entered at the largest entry and left at the smallest exit.
pub fn slab_axes(b: &Aabb, ray: &Ray) -> [[f32; 2]; 3] {
    std::array::from_fn(|a| {
        let inv = ray.inv_direction[a];
        let (near, far) = if inv.is_sign_negative() { (b.max[a], b.min[a]) } else { (b.min[a], b.max[a]) };
        [(near - ray.origin[a]) * inv, (far - ray.origin[a]) * inv]
    })
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn kind(s: &dyn Inspect, node: NodeRef) -> String {
    match s.node_kind(node) {
        Some(NodeKind::Inner(n)) => format!("inner, {n} children"),
        Some(NodeKind::Split(a, p)) => format!("split {} = {p:.4}", AXES[a]),
        Some(NodeKind::Leaf(n)) => format!("leaf of {n} primitives"),
        Some(NodeKind::Empty) => "empty slot".into(),
        None => "?".into(),
    }
}

/// Explain every step of `steps`, a recording of `query` on `s`.
pub fn explain(steps: &[Step], s: &dyn Inspect, query: Query) -> Vec<Explained> {
    let ray = match query {
        Query::Ray(r) => Some(r),
        Query::Point(_) => None,
    };
    let mut best = f32::INFINITY;
    // Exit distance of the leaf or cell being searched, where the structure partitions space.
    let mut leaf_exit = f32::INFINITY;
    // Children found hit (or near enough) since the last node entered: the near/far order.
    let mut box_hits: Vec<(NodeRef, f32)> = Vec::new();
    // "triangle 12", "sphere 3": the primitive's kind and its id.
    let id = |slot: u32| {
        s.slot_shape(slot).map_or(format!("primitive in slot {slot}"), |(p, id)| format!("{} {id}", p.kind()))
    };
    steps
        .iter()
        .map(|step| {
            let mut detail = None;
            let mut deferred = false;
            let text = match *step {
                Step::Box { node, enter, exit } => {
                    if let (Some(r), Some(b)) = (ray, s.node_box(node)) {
                        let ax = slab_axes(&b, &r);
                        detail = Some(
                            (0..3)
                                .map(|a| format!("{}: [{:.4}, {:.4}]", AXES[a], ax[a][0], ax[a][1]))
                                .collect::<Vec<_>>()
                                .join("  "),
                        );
                    }
                    if enter <= exit {
                        box_hits.push((node, enter));
                    }
                    let verdict = if enter <= exit { "hit" } else { "no overlap" };
                    format!("slab test {node} ({}): [{enter:.4}, {exit:.4}] -> {verdict}", kind(s, node))
                }
                Step::BoxDistance { node, d2 } => {
                    box_hits.push((node, d2.sqrt()));
                    format!("distance to the box of {node}: {:.4}", d2.sqrt())
                }
                Step::Visit { node, enter, exit } => {
                    let partitions = matches!(node, NodeRef::Kd(_) | NodeRef::Octree(_) | NodeRef::Cell(_));
                    if ray.is_some() && partitions && matches!(s.node_kind(node), Some(NodeKind::Leaf(_))) {
                        leaf_exit = if exit.is_nan() {
                            match (ray, s.node_box(node)) {
                                (Some(r), Some(b)) => b.slab_interval(r.origin, r.inv_direction, r.t_min, r.t_max).1,
                                _ => f32::INFINITY,
                            }
                        } else {
                            exit
                        };
                    } else {
                        leaf_exit = f32::INFINITY;
                    }
                    let order = near_far(&box_hits, node, ray.is_some());
                    box_hits.clear();
                    match ray {
                        Some(_) if exit.is_nan() => format!("enter {node} ({}) at t = {enter:.4}{order}", kind(s, node)),
                        Some(_) => format!("enter {node} ({}) over t in [{enter:.4}, {exit:.4}]{order}", kind(s, node)),
                        None => format!("enter {node} ({}), box {:.4} away{order}", kind(s, node), enter.sqrt()),
                    }
                }
                Step::Split { node, t_plane, near, far } => {
                    let plane = kind(s, NodeRef::Kd(node));
                    match far {
                        Some(f) => format!(
                            "{plane} crossed at t = {t_plane:.4}: near side k-d node {near} first, far side {f} pushed"
                        ),
                        None if t_plane.is_infinite() => {
                            format!("{plane}: ray parallel to the plane, only k-d node {near}")
                        }
                        None => format!(
                            "{plane} crossed at t = {t_plane:.4}, outside this stretch: only k-d node {near}"
                        ),
                    }
                }
                Step::Cull { node, why } => {
                    box_hits.retain(|h| h.0 != node);
                    match why {
                        Cull::Missed => format!("skip {node}: the ray misses its box"),
                        Cull::Beyond { enter, best } => {
                            format!("prune {node}: entered at t = {enter:.4}, beyond the best hit t = {best:.4}")
                        }
                        Cull::Farther { d2, best } => format!(
                            "prune {node}: its box is {:.4} away, no nearer than the best {:.4}",
                            d2.sqrt(),
                            best.sqrt()
                        ),
                    }
                }
                Step::Prim { slot, t } => match t {
                    Some(t) => {
                        best = t;
                        deferred = t > leaf_exit;
                        if deferred {
                            format!(
                                "test {}: hit at t = {t:.4}, beyond this leaf (exit {leaf_exit:.4}): deferred until the leaf that holds it",
                                id(slot)
                            )
                        } else {
                            format!("test {}: hit at t = {t:.4}, the new best", id(slot))
                        }
                    }
                    None => format!("test {}: no hit nearer than {best:.4}", id(slot)),
                },
                Step::PrimDistance { slot, d2 } => {
                    let d = d2.sqrt();
                    if d < best {
                        best = d;
                        format!("measure {}: {d:.4} away, the new best", id(slot))
                    } else {
                        format!("measure {}: {d:.4} away", id(slot))
                    }
                }
                Step::Repeat { slot } => format!("{} already tested (mailbox): skipped", id(slot)),
                Step::Cell(v) => {
                    leaf_exit = v.t_exit;
                    let [x, y, z] = v.cell.to_array();
                    let next = (0..3).min_by(|&a, &b| v.t_next[a].total_cmp(&v.t_next[b])).unwrap_or(0);
                    let f = |a: [f32; 3]| format!("({:.4}, {:.4}, {:.4})", a[0], a[1], a[2]);
                    detail = Some(format!(
                        "tMax {}  tDelta {}: the next boundary is crossed along {}",
                        f(v.t_next),
                        f(v.t_delta),
                        AXES[next]
                    ));
                    let n = kind(s, NodeRef::Cell(v.cell.to_array()));
                    format!("walk cell ({x}, {y}, {z}) ({n}) over t in [{:.4}, {:.4}]", v.t_enter, v.t_exit)
                }
                Step::Stop(why) => match why {
                    Stop::AnyHit => "stop: any hit ends the query at the first hit found".into(),
                    Stop::HitInside { t, exit } => {
                        format!("stop: the hit t = {t:.4} lies inside this leaf (exit {exit:.4}); nothing later is nearer")
                    }
                    Stop::Exhausted if best.is_finite() => "stop: nothing left that could be nearer".into(),
                    Stop::Exhausted => "stop: nothing left to visit, no hit".into(),
                },
            };
            Explained { text, detail, best, deferred }
        })
        .collect()
}

/// When `entered` is the nearest of several children just found, how the others wait: pushed
/// with their entry distance (or box distance), searched later unless the best answer by then
/// is nearer.
fn near_far(hits: &[(NodeRef, f32)], entered: NodeRef, ray: bool) -> String {
    if hits.len() < 2 || !hits.iter().any(|h| h.0 == entered) {
        return String::new();
    }
    let unit = if ray { "t = " } else { "distance " };
    let others: Vec<String> =
        hits.iter().filter(|h| h.0 != entered).map(|(n, t)| format!("{n} at {unit}{t:.4}")).collect();
    format!(": the nearest of {} children; pushed for later: {}", hits.len(), others.join(", "))
}
