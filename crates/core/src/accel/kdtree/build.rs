//! SAH k-d tree construction in O(N log N) after Wald & Havran (2006).
//!
//! Each primitive contributes, per axis, a start and an end event at its box's faces (or one
//! planar event when the box is flat on that axis). One list, sorted once by (axis, position,
//! type), is swept to evaluate the SAH at every candidate plane; after the split, the events of
//! primitives on one side keep their order, and only the straddling primitives are clipped to
//! each child (perfect splits), given new events, sorted and merged in. No list is re-sorted
//! from scratch, hence O(N log N) overall.

use std::cmp::Ordering;
use std::time::Instant;

use glam::Vec3;

use super::{KdNode, KdParams, KdSplit, KdTree, REF_SLACK, REFS_PER_PRIMITIVE};
use crate::Primitive;
use crate::geometry::Aabb;

const END: u8 = 0;
const PLANAR: u8 = 1;
const START: u8 = 2;

#[derive(Clone, Copy, Debug)]
struct Event {
    pos: f32,
    prim: u32,
    axis: u8,
    kind: u8,
}

fn order(a: &Event, b: &Event) -> Ordering {
    (a.axis.cmp(&b.axis)).then(a.pos.total_cmp(&b.pos)).then(a.kind.cmp(&b.kind)).then(a.prim.cmp(&b.prim))
}

fn push_events(prim: u32, b: &Aabb, out: &mut Vec<Event>) {
    for axis in 0..3u8 {
        let (lo, hi) = (b.min[axis as usize], b.max[axis as usize]);
        if lo == hi {
            out.push(Event { pos: lo, prim, axis, kind: PLANAR });
        } else {
            out.push(Event { pos: lo, prim, axis, kind: START });
            out.push(Event { pos: hi, prim, axis, kind: END });
        }
    }
}

/// Each primitive of a node has exactly one start-or-planar event on axis 0.
fn node_prims(events: &[Event]) -> impl Iterator<Item = u32> + '_ {
    events.iter().filter(|e| e.axis == 0 && e.kind != END).map(|e| e.prim)
}

fn split_box(v: &Aabb, axis: usize, pos: f32) -> (Aabb, Aabb) {
    let (mut below, mut above) = (*v, *v);
    below.max[axis] = pos;
    above.min[axis] = pos;
    (below, above)
}

#[derive(Clone, Copy, PartialEq)]
enum Side {
    Both,
    Below,
    Above,
}

struct Plane {
    axis: usize,
    pos: f32,
    planar_below: bool,
    cost: f32,
}

struct Build<'a, P> {
    prims: &'a [P],
    params: &'a KdParams,
    max_depth: usize,
    /// References made by splits beyond one per primitive (straddlers listed on both sides).
    duplicates: u64,
    /// Most duplicates the tree may make ([`REFS_PER_PRIMITIVE`]); past it, nodes become leaves.
    budget: u64,
    /// Nodes made leaves because the budget was spent.
    stopped: usize,
    nodes: Vec<KdNode>,
    refs: Vec<u32>,
    side: Vec<Side>,
    depth: usize,
    sah: f64,
    root_area: f64,
}

impl<P: Primitive> KdTree<P> {
    /// Build over `prims`, reported with the ids `ids` (same length).
    pub fn build(prims: &[P], ids: &[u32], params: &KdParams) -> Self {
        assert_eq!(prims.len(), ids.len(), "one id per primitive");
        let start = Instant::now();
        let n = prims.len();
        let max_depth = params
            .max_depth
            .unwrap_or_else(|| (8.0 + 1.3 * (n.max(1) as f64).log2()).round() as usize)
            .min(super::MAX_DEPTH);
        let bounds = prims.iter().fold(Aabb::EMPTY, |b, p| b.union(p.bounds()));
        let mut b = Build {
            prims,
            params,
            max_depth,
            duplicates: 0,
            budget: REFS_PER_PRIMITIVE * n as u64 + REF_SLACK,
            stopped: 0,
            nodes: Vec::new(),
            refs: Vec::new(),
            side: vec![Side::Both; n],
            depth: 0,
            sah: 0.0,
            root_area: bounds.surface_area() as f64,
        };
        if n > 0 {
            let mut events = Vec::with_capacity(6 * n);
            for (i, p) in prims.iter().enumerate() {
                push_events(i as u32, &p.bounds(), &mut events);
            }
            events.sort_unstable_by(order);
            b.node(&bounds, events, 0);
        }
        KdTree {
            bounds,
            nodes: b.nodes,
            refs: b.refs,
            prims: prims.to_vec(),
            ids: ids.to_vec(),
            split: params.split,
            params: *params,
            depth: b.depth,
            sah_cost: b.sah,
            build_time: start.elapsed(),
            stopped_by_budget: b.stopped,
        }
    }
}

impl<P: Primitive> Build<'_, P> {
    fn area_weight(&self, v: &Aabb) -> f64 {
        if self.root_area > 0.0 { v.surface_area() as f64 / self.root_area } else { 1.0 }
    }

    fn leaf(&mut self, v: &Aabb, events: &[Event]) {
        let first = self.refs.len();
        self.refs.extend(node_prims(events));
        let count = self.refs.len() - first;
        self.sah += self.params.c_isect as f64 * count as f64 * self.area_weight(v);
        self.nodes.push(KdNode::leaf(first as u32, count as u32));
    }

    /// SAH cost of cutting `v` at `pos` on `axis` with `below` and `above` primitives.
    fn cost(&self, v: &Aabb, axis: usize, pos: f32, below: usize, above: usize) -> f32 {
        let (vb, va) = split_box(v, axis, pos);
        let inv = 1.0 / v.surface_area();
        let bonus = if below == 0 || above == 0 { self.params.empty_bonus } else { 1.0 };
        let p = self.params;
        bonus
            * (p.c_trav + p.c_isect * (vb.surface_area() * inv * below as f32 + va.surface_area() * inv * above as f32))
    }

    /// Sweep the sorted events, evaluating every plane strictly inside the node.
    fn best_plane(&self, v: &Aabb, events: &[Event], n: usize) -> Option<Plane> {
        if v.surface_area() <= 0.0 {
            return None;
        }
        let (mut below, mut above) = ([0usize; 3], [n; 3]);
        let mut best: Option<Plane> = None;
        let mut i = 0;
        while i < events.len() {
            let (axis, pos) = (events[i].axis, events[i].pos);
            let mut count = [0usize; 3]; // ending, planar, starting here
            for kind in [END, PLANAR, START] {
                while i < events.len() && events[i].axis == axis && events[i].pos == pos && events[i].kind == kind {
                    count[kind as usize] += 1;
                    i += 1;
                }
            }
            let k = axis as usize;
            above[k] -= count[PLANAR as usize] + count[END as usize];
            if v.min[k] < pos && pos < v.max[k] {
                let planar = count[PLANAR as usize];
                for planar_below in [true, false] {
                    let (nb, na) =
                        if planar_below { (below[k] + planar, above[k]) } else { (below[k], above[k] + planar) };
                    let cost = self.cost(v, k, pos, nb, na);
                    if best.as_ref().is_none_or(|b| cost < b.cost) {
                        best = Some(Plane { axis: k, pos, planar_below, cost });
                    }
                }
            }
            below[k] += count[START as usize] + count[PLANAR as usize];
        }
        best
    }

    fn node(&mut self, v: &Aabb, events: Vec<Event>, depth: usize) {
        self.depth = self.depth.max(depth);
        let n = node_prims(&events).count();
        if n == 0 || depth >= self.max_depth {
            return self.leaf(v, &events);
        }
        if self.duplicates > self.budget {
            self.stopped += 1;
            return self.leaf(v, &events);
        }
        let plane = match self.params.split {
            KdSplit::Sah => match self.best_plane(v, &events, n) {
                Some(p) if p.cost < self.params.c_isect * n as f32 => p,
                _ => return self.leaf(v, &events),
            },
            KdSplit::Median => {
                let axis = v.largest_axis();
                if n <= self.params.leaf_size || v.extent()[axis] <= 0.0 {
                    return self.leaf(v, &events);
                }
                Plane { axis, pos: v.centroid()[axis], planar_below: true, cost: 0.0 }
            }
        };

        // Classify: below only, above only, or straddling.
        for p in node_prims(&events).collect::<Vec<_>>() {
            self.side[p as usize] = Side::Both;
        }
        for e in events.iter().filter(|e| e.axis as usize == plane.axis) {
            let side = &mut self.side[e.prim as usize];
            match e.kind {
                END if e.pos <= plane.pos => *side = Side::Below,
                START if e.pos >= plane.pos => *side = Side::Above,
                PLANAR if e.pos < plane.pos || (e.pos == plane.pos && plane.planar_below) => *side = Side::Below,
                PLANAR => *side = Side::Above,
                _ => {}
            }
        }
        let (vb, va) = split_box(v, plane.axis, plane.pos);
        let mut below: Vec<Event> =
            events.iter().copied().filter(|e| self.side[e.prim as usize] == Side::Below).collect();
        let mut above: Vec<Event> =
            events.iter().copied().filter(|e| self.side[e.prim as usize] == Side::Above).collect();

        // Straddlers: clip to each child (perfect splits), new events sorted and merged in.
        let (mut new_below, mut new_above) = (Vec::new(), Vec::new());
        for p in node_prims(&events).filter(|&p| self.side[p as usize] == Side::Both) {
            for (child, out) in [(&vb, &mut new_below), (&va, &mut new_above)] {
                let pad = child.extent() * 1e-6 + Vec3::splat(f32::MIN_POSITIVE);
                let b = self.prims[p as usize].clipped_bounds(&Aabb::new(child.min - pad, child.max + pad));
                let b = Aabb::new(b.min.max(child.min), b.max.min(child.max));
                if !b.is_empty() {
                    push_events(p, &b, out);
                }
            }
        }
        let (count_below, count_above) = (
            node_prims(&below).count() + node_prims(&new_below).count(),
            node_prims(&above).count() + node_prims(&new_above).count(),
        );
        if count_below == n && count_above == n {
            // No separation at all (only possible for the median split): stop here.
            return self.leaf(v, &events);
        }
        self.duplicates += (count_below + count_above).saturating_sub(n) as u64;
        drop(events);
        new_below.sort_unstable_by(order);
        new_above.sort_unstable_by(order);
        below = merge(below, new_below);
        above = merge(above, new_above);

        self.sah += self.params.c_trav as f64 * self.area_weight(v);
        let at = self.nodes.len();
        self.nodes.push(KdNode::default());
        self.node(&vb, below, depth + 1);
        let above_index = self.nodes.len() as u32;
        self.node(&va, above, depth + 1);
        self.nodes[at] = KdNode::inner(plane.axis, plane.pos, above_index);
    }
}

/// Merge two event lists sorted by [`order`].
fn merge(a: Vec<Event>, b: Vec<Event>) -> Vec<Event> {
    if b.is_empty() {
        return a;
    }
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if order(&a[i], &b[j]) != Ordering::Greater {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Accel;
    use crate::accel::brute::BruteForce;
    use crate::geometry::Ray;
    use crate::mesh::scenes;

    #[test]
    fn overlapping_coplanar_triangles_stay_within_the_reference_budget() {
        // 1,000 large triangles overlapping in the plane z = 0 (without the budget: 38,627
        // references per triangle and most of a minute).
        let mut flat = scenes::soup(1000, 0.6, 11);
        flat.positions.iter_mut().for_each(|p| p.z = 0.0);
        let (tris, ids) = flat.triangles();
        let n = tris.len() as u64;
        let kd = KdTree::build(&tris, &ids, &KdParams::default());
        let stats = kd.stats();
        assert!(stats.primitive_references as u64 <= (REFS_PER_PRIMITIVE + 2) * n + REF_SLACK);
        assert!(kd.stopped_by_budget > 0 && stats.notes[0].contains("budget"), "{:?}", stats.notes);
        // Still exact: rays through the plane from both sides.
        let brute = BruteForce::new(tris.clone(), ids.clone());
        for k in 0..300 {
            let f = k as f32 / 300.0;
            let target = glam::Vec3::new(f, (f * 7.0).fract(), 0.0);
            let origin = glam::Vec3::new(0.5, 0.5, if k % 2 == 0 { 2.0 } else { -2.0 });
            let ray = Ray::new(origin, target - origin);
            assert_eq!(kd.closest_hit(&ray).map(|h| h.t), brute.closest_hit(&ray).map(|h| h.t), "ray {k}");
        }
        // An ordinary mesh never meets the budget.
        let soup = scenes::soup(2000, 0.05, 12);
        let (tris, ids) = soup.triangles();
        let kd = KdTree::build(&tris, &ids, &KdParams::default());
        assert!(kd.stopped_by_budget == 0 && kd.stats().notes.is_empty());
    }
}
