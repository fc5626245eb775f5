use std::time::Instant;

use glam::{UVec3, Vec3};
use rayon::prelude::*;

use super::{Grid, GridParams, MAX_CELLS};
use crate::Primitive;
use crate::geometry::Aabb;

/// Cells per axis for `n` primitives in `bounds`: about `density · n` cells, as cubic as the box
/// allows (axes of zero extent get one cell and are left out of the shaping).
pub fn resolution_for(bounds: &Aabb, n: usize, density: f32) -> UVec3 {
    if bounds.is_empty() || n == 0 {
        return UVec3::ONE;
    }
    let e = bounds.extent();
    let axes: Vec<usize> = (0..3).filter(|&a| e[a] > 0.0).collect();
    if axes.is_empty() {
        return UVec3::ONE;
    }
    let volume: f64 = axes.iter().map(|&a| e[a] as f64).product();
    let cells = (density.max(1e-3) as f64 * n as f64).min(MAX_CELLS as f64);
    let per_unit = (cells / volume).powf(1.0 / axes.len() as f64);
    let mut res = UVec3::ONE;
    for &a in &axes {
        res[a] = ((e[a] as f64 * per_unit).round() as u32).clamp(1, 1 << 12);
    }
    res
}

impl<P: Primitive> Grid<P> {
    /// Build over `prims`, reported with the ids `ids` (same length).
    ///
    /// Each primitive is listed in every cell its box touches whose (slightly widened) box it
    /// really overlaps. The widening, a millionth of a cell, makes cells conservative against
    /// rounding in the walk, so a hit on a cell boundary is found from either side.
    pub fn build(prims: &[P], ids: &[u32], params: &GridParams) -> Self {
        assert_eq!(prims.len(), ids.len(), "one id per primitive");
        let start = Instant::now();
        let bounds = prims.iter().fold(Aabb::EMPTY, |b, p| b.union(p.bounds()));
        let res = match params.resolution {
            Some(r) => UVec3::from_array(r).max(UVec3::ONE),
            None => resolution_for(&bounds, prims.len(), params.density),
        };
        assert!(res.as_u64vec3().element_product() <= MAX_CELLS, "at most {MAX_CELLS} cells");
        let extent = if bounds.is_empty() { Vec3::ZERO } else { bounds.extent() };
        let cell_size = extent / res.as_vec3();
        let inv_cell_size = Vec3::select(cell_size.cmpgt(Vec3::ZERO), cell_size.recip(), Vec3::ZERO);
        let mut grid = Grid {
            bounds,
            res,
            cell_size,
            inv_cell_size,
            cell_start: Vec::new(),
            cell_prims: Vec::new(),
            prims: prims.to_vec(),
            ids: ids.to_vec(),
            build_time: Default::default(),
        };
        let cells = if prims.is_empty() { 0 } else { res.as_u64vec3().element_product() as usize };

        // (cell, primitive) pairs in primitive order, then a stable counting sort by cell.
        let pad = cell_size * 1e-6 + Vec3::splat(f32::MIN_POSITIVE);
        let pairs: Vec<(u32, u32)> = prims
            .par_iter()
            .enumerate()
            .with_min_len(256)
            .flat_map_iter(|(i, p)| {
                let b = p.bounds();
                let (lo, hi) = (grid.cell_of(b.min - pad), grid.cell_of(b.max + pad));
                let grid = &grid;
                (lo.z..=hi.z).flat_map(move |z| {
                    (lo.y..=hi.y).flat_map(move |y| {
                        (lo.x..=hi.x).filter_map(move |x| {
                            let c = UVec3::new(x, y, z);
                            let cb = grid.cell_box(c);
                            p.overlaps(&Aabb::new(cb.min - pad, cb.max + pad))
                                .then(|| (grid.cell_index(c) as u32, i as u32))
                        })
                    })
                })
            })
            .collect();
        let mut counts = vec![0u32; cells + 1];
        for &(c, _) in &pairs {
            counts[c as usize + 1] += 1;
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut fill = counts.clone();
        let mut cell_prims = vec![0u32; pairs.len()];
        for &(c, p) in &pairs {
            cell_prims[fill[c as usize] as usize] = p;
            fill[c as usize] += 1;
        }
        grid.cell_start = counts;
        grid.cell_prims = cell_prims;
        grid.build_time = start.elapsed();
        grid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolution_follows_density_and_shape() {
        let b = Aabb::new(Vec3::ZERO, Vec3::new(4.0, 2.0, 1.0));
        let r = resolution_for(&b, 1000, 8.0); // 8000 cells: 40 × 20 × 10
        assert_eq!(r, UVec3::new(40, 20, 10));
        let flat = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0));
        assert_eq!(resolution_for(&flat, 50, 2.0), UVec3::new(10, 1, 10));
        assert_eq!(resolution_for(&Aabb::EMPTY, 0, 2.0), UVec3::ONE);
    }
}
