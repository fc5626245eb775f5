//! The 3D DDA walk (Amanatides & Woo 1987): the cells a ray crosses, in order, each with the
//! interval of t it spends there. Queries and the viewer's voxel-walk display share it.

use glam::{IVec3, UVec3};

use super::Grid;
use crate::geometry::Ray;

/// One cell on a ray's walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellVisit {
    /// The cell.
    pub cell: UVec3,
    /// Where the ray enters it.
    pub t_enter: f32,
    /// Where it leaves (or the walk ends).
    pub t_exit: f32,
    /// The DDA's tMax per axis on entering the cell: where the ray crosses the next cell
    /// boundary on that axis (infinite on an axis it never steps along). The smallest decides
    /// the next cell.
    pub t_next: [f32; 3],
    /// The DDA's tDelta per axis: the t it takes to cross one cell on that axis.
    pub t_delta: [f32; 3],
}

/// Iterator over the cells a ray crosses between its entry into the grid and `t_max`.
#[derive(Clone, Debug)]
pub struct GridWalk {
    cell: IVec3,
    res: IVec3,
    step: IVec3,
    t_next: [f32; 3],
    t_delta: [f32; 3],
    t: f32,
    t_end: f32,
    done: bool,
}

impl<P> Grid<P> {
    /// The walk of `ray` up to `t_max` (empty when the ray misses the grid).
    pub fn walk(&self, ray: &Ray, t_max: f32) -> GridWalk {
        let none = GridWalk {
            cell: IVec3::ZERO,
            res: IVec3::ONE,
            step: IVec3::ZERO,
            t_next: [f32::INFINITY; 3],
            t_delta: [f32::INFINITY; 3],
            t: 0.0,
            t_end: 0.0,
            done: true,
        };
        if self.cell_count() == 0 || !ray.is_valid() {
            return none;
        }
        let Some((t0, t1)) = self.bounds.slab(ray, t_max) else {
            return none;
        };
        let cell = self.cell_of(ray.at(t0)).as_ivec3();
        let res = self.res.as_ivec3();
        let mut walk = GridWalk { cell, res, t: t0, t_end: t1, done: false, ..none };
        for a in 0..3 {
            let d = ray.direction[a];
            // One cell on this axis: the slab test already confines the ray, never step.
            if res[a] == 1 || d == 0.0 {
                continue;
            }
            let size = self.cell_size[a];
            let lo = self.bounds.min[a];
            let (step, boundary) =
                if d > 0.0 { (1, lo + (cell[a] + 1) as f32 * size) } else { (-1, lo + cell[a] as f32 * size) };
            walk.step[a] = step;
            walk.t_next[a] = (boundary - ray.origin[a]) / d;
            walk.t_delta[a] = size / d.abs();
        }
        walk
    }
}

impl Iterator for GridWalk {
    type Item = CellVisit;

    fn next(&mut self) -> Option<CellVisit> {
        if self.done {
            return None;
        }
        let axis = if self.t_next[0] <= self.t_next[1] && self.t_next[0] <= self.t_next[2] {
            0
        } else if self.t_next[1] <= self.t_next[2] {
            1
        } else {
            2
        };
        let leave = self.t_next[axis];
        let visit = CellVisit {
            cell: self.cell.as_uvec3(),
            t_enter: self.t,
            t_exit: leave.min(self.t_end),
            t_next: self.t_next,
            t_delta: self.t_delta,
        };
        if leave > self.t_end {
            self.done = true;
        } else {
            self.cell[axis] += self.step[axis];
            if self.cell[axis] < 0 || self.cell[axis] >= self.res[axis] {
                self.done = true;
            }
            self.t = leave.max(self.t);
            self.t_next[axis] += self.t_delta[axis];
        }
        Some(visit)
    }
}
