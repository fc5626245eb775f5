use std::time::Instant;

use glam::{UVec3, Vec3};
use rayon::prelude::*;

use super::{Grid, GridParams, MAX_CELLS, REF_SLACK, REFS_PER_PRIMITIVE};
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
        let asked = match params.resolution {
            Some(r) => UVec3::from_array(r).max(UVec3::ONE),
            None => resolution_for(&bounds, prims.len(), params.density),
        };
        let budget = REFS_PER_PRIMITIVE * prims.len() as u64 + REF_SLACK;
        let mut grid = Grid::<P>::empty(bounds, asked);
        // Coarsen by 4/5 per axis until the cells and the primitives' box cells fit.
        while grid.res.as_u64vec3().element_product() > MAX_CELLS || box_cells(&grid, prims) > budget {
            let res = (grid.res.as_vec3() * 0.8).as_uvec3().max(UVec3::ONE);
            grid = Grid::empty(bounds, if res == grid.res { UVec3::ONE } else { res });
        }
        grid.coarsened_from = (grid.res != asked).then_some(asked);
        grid.prims = prims.to_vec();
        grid.ids = ids.to_vec();
        let (res, cell_size) = (grid.res, grid.cell_size);
        let cells = if prims.is_empty() { 0 } else { res.as_u64vec3().element_product() as usize };

        // (cell, primitive) pairs in primitive order, then a stable counting sort by cell.
        let pad = pad(cell_size);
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

    /// A grid of `res` cells over `bounds`, holding nothing yet.
    fn empty(bounds: Aabb, res: UVec3) -> Self {
        let extent = if bounds.is_empty() { Vec3::ZERO } else { bounds.extent() };
        let cell_size = extent / res.as_vec3();
        let inv_cell_size = Vec3::select(cell_size.cmpgt(Vec3::ZERO), cell_size.recip(), Vec3::ZERO);
        Grid {
            bounds,
            res,
            cell_size,
            inv_cell_size,
            cell_start: Vec::new(),
            cell_prims: Vec::new(),
            prims: Vec::new(),
            ids: Vec::new(),
            build_time: Default::default(),
            coarsened_from: None,
        }
    }
}

/// The widening of cells and boxes in the build (a millionth of a cell).
fn pad(cell_size: Vec3) -> Vec3 {
    cell_size * 1e-6 + Vec3::splat(f32::MIN_POSITIVE)
}

/// The cells the primitives' (widened) boxes cover: an upper bound on the references the build
/// would list, in O(N).
fn box_cells<P: Primitive>(grid: &Grid<P>, prims: &[P]) -> u64 {
    let pad = pad(grid.cell_size);
    prims
        .par_iter()
        .map(|p| {
            let b = p.bounds();
            let (lo, hi) = (grid.cell_of(b.min - pad), grid.cell_of(b.max + pad));
            (hi - lo + UVec3::ONE).as_u64vec3().element_product()
        })
        .sum()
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

    /// Brute force's closest hits on rays through the scene's box from outside, compared.
    fn agrees_with_brute_force(grid: &Grid<crate::geometry::Triangle>, mesh: &crate::mesh::Mesh) {
        use crate::accel::Accel;
        use crate::accel::brute::BruteForce;
        let (tris, ids) = mesh.triangles();
        let brute = BruteForce::new(tris, ids);
        let b = mesh.vertex_bounds();
        for k in 0..200 {
            let f = k as f32 / 200.0;
            let target = b.min + (b.max - b.min) * Vec3::new(f, (f * 7.0).fract(), (f * 13.0).fract());
            let origin = b.centroid() + (b.max - b.min) * Vec3::new(1.5, 0.7, -1.1);
            let ray = crate::geometry::Ray::new(origin, target - origin);
            let (g, w) = (grid.closest_hit(&ray), brute.closest_hit(&ray));
            assert_eq!(g.map(|h| h.t), w.map(|h| h.t), "ray {k}");
        }
    }

    #[test]
    fn references_stay_within_the_budget_on_identical_triangles_and_absurd_resolutions() {
        use crate::accel::Accel;
        use crate::mesh::scenes;
        let n = 20_000;
        let budget = (REFS_PER_PRIMITIVE * n as u64 + REF_SLACK) as usize;
        // 20,000 copies of one large triangle: every cell its box covers would list all of them.
        let mut same = scenes::soup(1, 10.0, 3);
        same.faces = vec![same.faces[0]; n];
        same.kept = (0..n as u32).collect();
        let (tris, ids) = same.triangles();
        let grid = Grid::build(&tris, &ids, &GridParams::default());
        let stats = grid.stats();
        assert!(stats.primitive_references <= budget, "{}", stats.primitive_references);
        assert!(grid.coarsened_from.is_some() && stats.notes[0].contains("instead of"), "{:?}", stats.notes);
        agrees_with_brute_force(&grid, &same);
        // A resolution of 2^24 cells along one axis on an ordinary soup.
        let soup = scenes::soup(n, 0.05, 4);
        let (tris, ids) = soup.triangles();
        let grid = Grid::build(&tris, &ids, &GridParams { resolution: Some([1 << 24, 1, 1]), ..GridParams::default() });
        assert!(grid.stats().primitive_references <= budget && grid.coarsened_from.is_some());
        agrees_with_brute_force(&grid, &soup);
        // The default grid of an ordinary soup is not touched.
        let grid = Grid::build(&tris, &ids, &GridParams::default());
        assert!(grid.coarsened_from.is_none() && grid.stats().notes.is_empty());
    }
}
