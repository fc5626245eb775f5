use super::{BvhAccel, MAX_DEPTH};
use crate::Primitive;

impl<P: Primitive> BvhAccel<P> {
    /// Check the tree's invariants: every primitive in exactly one leaf, children inside their
    /// parent's box, primitives inside their leaf's box, child indices in range and after their
    /// parent, depth within [`MAX_DEPTH`]. A debugging tool the tests use; returns the first
    /// violation found.
    pub fn validate(&self) -> Result<(), String> {
        let nodes = &self.bvh.nodes;
        if nodes.is_empty() {
            return if self.prims.is_empty() { Ok(()) } else { Err("primitives but no nodes".into()) };
        }
        let mut seen = vec![false; self.prims.len()];
        let mut stack = vec![(0usize, 0usize)];
        while let Some((i, depth)) = stack.pop() {
            let node = nodes.get(i).ok_or(format!("node {i} out of range"))?;
            let b = node.bounds();
            if depth >= MAX_DEPTH {
                return Err(format!("node {i} at depth {depth}"));
            }
            if node.is_leaf() {
                let range = node.index as usize..(node.index + node.count) as usize;
                if range.end > self.prims.len() {
                    return Err(format!("leaf {i} references {range:?} of {}", self.prims.len()));
                }
                for k in range {
                    if std::mem::replace(&mut seen[k], true) {
                        return Err(format!("primitive slot {k} in two leaves"));
                    }
                    let pb = self.prims[k].bounds();
                    if !(b.contains(pb.min) && b.contains(pb.max)) {
                        return Err(format!("primitive slot {k} outside leaf {i}"));
                    }
                }
            } else {
                let second = node.index as usize;
                if second <= i + 1 || second >= nodes.len() {
                    return Err(format!("interior {i} has second child {second}"));
                }
                for child in [i + 1, second] {
                    let cb = nodes[child].bounds();
                    if !(b.contains(cb.min) && b.contains(cb.max)) {
                        return Err(format!("child {child} outside parent {i}"));
                    }
                    stack.push((child, depth + 1));
                }
            }
        }
        match seen.iter().position(|s| !s) {
            Some(k) => Err(format!("primitive slot {k} in no leaf")),
            None => Ok(()),
        }
    }
}
