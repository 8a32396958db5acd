//! Indexed triangle meshes in f64.

use std::collections::HashMap;

use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::MeshError;

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Smallest coordinates.
    pub mins: Point3<f64>,
    /// Largest coordinates.
    pub maxs: Point3<f64>,
}

impl Aabb {
    /// The box spanned by `points`, or `None` if there are none.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point3<f64>>) -> Option<Aabb> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let mut aabb = Aabb {
            mins: first,
            maxs: first,
        };
        for p in it {
            aabb.mins = aabb.mins.inf(p);
            aabb.maxs = aabb.maxs.sup(p);
        }
        Some(aabb)
    }

    /// Centre of the box.
    pub fn center(&self) -> Point3<f64> {
        nalgebra::center(&self.mins, &self.maxs)
    }

    /// Edge lengths along x, y, z.
    pub fn extents(&self) -> Vector3<f64> {
        self.maxs - self.mins
    }

    /// Half the edge lengths.
    pub fn half_extents(&self) -> Vector3<f64> {
        self.extents() * 0.5
    }

    /// Length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        self.extents().norm()
    }

    /// Whether `p` lies inside or on the box, with a tolerance.
    pub fn contains(&self, p: &Point3<f64>, tolerance: f64) -> bool {
        (0..3).all(|i| p[i] >= self.mins[i] - tolerance && p[i] <= self.maxs[i] + tolerance)
    }
}

/// Counts of edge defects, from [`TriMesh::edge_report`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EdgeReport {
    /// Number of distinct undirected edges.
    pub edges: usize,
    /// Edges used by exactly one triangle (holes).
    pub boundary: usize,
    /// Edges used by more than two triangles.
    pub non_manifold: usize,
    /// Edges used by two triangles that traverse it in the same direction (flipped winding).
    pub misoriented: usize,
    /// Edges traversed a different number of times in each direction. Zero exactly when the
    /// surface is closed and consistently oriented, possibly with non-manifold edges (where
    /// several sheets meet); that is what volume integration needs.
    pub unbalanced: usize,
}

impl EdgeReport {
    /// Closed and consistently oriented (non-manifold edges allowed): encloses a volume that
    /// the divergence theorem measures correctly.
    pub fn is_closed(&self) -> bool {
        self.edges > 0 && self.unbalanced == 0
    }

    /// Closed, two-manifold and consistently oriented.
    pub fn is_watertight(&self) -> bool {
        self.is_closed() && self.boundary == 0 && self.non_manifold == 0 && self.misoriented == 0
    }
}

/// An indexed triangle mesh. Triangles are counter-clockwise seen from outside.
///
/// The fields are public so meshes can be built freely; [`TriMesh::validate`] (or
/// [`TriMesh::new`]) checks the invariants that the algorithms in this crate rely on, and every
/// public algorithm validates its input rather than panicking.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<Point3<f64>>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// The vertices as `[x, y, z]` arrays.
    pub fn vertex_arrays(&self) -> Vec<[f64; 3]> {
        self.vertices.iter().map(|v| [v.x, v.y, v.z]).collect()
    }

    /// A validated mesh.
    pub fn new(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Result<TriMesh, MeshError> {
        let mesh = TriMesh {
            vertices,
            triangles,
        };
        mesh.validate()?;
        Ok(mesh)
    }

    /// Checks: at least one vertex and triangle, all vertices finite, all indices in range.
    pub fn validate(&self) -> Result<(), MeshError> {
        if self.vertices.is_empty() {
            return Err(MeshError::NoVertices);
        }
        if self.triangles.is_empty() {
            return Err(MeshError::NoTriangles);
        }
        if self.vertices.len() > u32::MAX as usize {
            return Err(MeshError::Degenerate {
                reason: format!("{} vertices do not fit u32 indices", self.vertices.len()),
            });
        }
        for (index, v) in self.vertices.iter().enumerate() {
            if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
                return Err(MeshError::NonFiniteVertex {
                    index,
                    x: v.x,
                    y: v.y,
                    z: v.z,
                });
            }
        }
        let n = self.vertices.len();
        for (t, tri) in self.triangles.iter().enumerate() {
            for &i in tri {
                if i as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle: t,
                        index: i,
                        vertex_count: n,
                    });
                }
            }
        }
        Ok(())
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Bounding box of the vertices (including unused ones), `None` for an empty mesh.
    pub fn aabb(&self) -> Option<Aabb> {
        Aabb::from_points(&self.vertices)
    }

    /// The three corners of triangle `i`. Panics if `i` or its indices are out of range, like
    /// slice indexing; validated meshes never are.
    pub fn triangle_points(&self, i: usize) -> [Point3<f64>; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }

    /// Area-weighted normal of triangle `i` (length = 2 × area).
    fn triangle_cross(&self, i: usize) -> Vector3<f64> {
        let [a, b, c] = self.triangle_points(i);
        (b - a).cross(&(c - a))
    }

    /// Area of triangle `i`.
    pub fn triangle_area(&self, i: usize) -> f64 {
        0.5 * self.triangle_cross(i).norm()
    }

    /// Unit normal of triangle `i`, `None` if it is degenerate.
    pub fn triangle_normal(&self, i: usize) -> Option<Vector3<f64>> {
        self.triangle_cross(i).try_normalize(0.0)
    }

    /// Total surface area. Requires valid indices.
    pub fn surface_area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|i| self.triangle_area(i))
            .sum()
    }

    /// Signed enclosed volume (divergence theorem); positive for an outward-oriented closed mesh.
    /// Meaningless for an open mesh. Requires valid indices.
    pub fn signed_volume(&self) -> f64 {
        // Relative to a point near the mesh, so that far-from-origin meshes keep precision.
        let origin = self
            .aabb()
            .map(|b| b.center())
            .unwrap_or_else(Point3::origin);
        self.triangles
            .iter()
            .map(|&[a, b, c]| {
                let a = self.vertices[a as usize] - origin;
                let b = self.vertices[b as usize] - origin;
                let c = self.vertices[c as usize] - origin;
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// Applies a rigid transform in place.
    pub fn transform(&mut self, pose: &Isometry3<f64>) {
        for v in &mut self.vertices {
            *v = pose * *v;
        }
    }

    /// A rigidly transformed copy.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> TriMesh {
        let mut m = self.clone();
        m.transform(pose);
        m
    }

    /// Scales each axis in place. A mirroring scale (odd number of negative factors) also
    /// reverses the winding so that normals keep pointing outwards.
    pub fn scale(&mut self, scale: &Vector3<f64>) {
        for v in &mut self.vertices {
            *v = Point3::from(v.coords.component_mul(scale));
        }
        if scale.x * scale.y * scale.z < 0.0 {
            self.flip_winding();
        }
    }

    /// Reverses the orientation of every triangle.
    pub fn flip_winding(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// Appends another mesh (no welding).
    pub fn append(&mut self, other: &TriMesh) {
        let offset = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
    }

    /// Concatenation of several meshes (no welding).
    pub fn merged<'a>(meshes: impl IntoIterator<Item = &'a TriMesh>) -> TriMesh {
        let mut out = TriMesh::default();
        for m in meshes {
            out.append(m);
        }
        out
    }

    /// A weld tolerance suited to this mesh: 1e-6 of its bounding-box diagonal, which merges
    /// copies of a vertex written with f32 rounding but never distinct features.
    pub fn default_weld_epsilon(&self) -> f64 {
        self.aabb().map(|b| b.diagonal() * 1e-6).unwrap_or(0.0)
    }

    /// Merges vertices closer than `epsilon` (0 merges only exact duplicates), drops triangles
    /// that collapse to a segment or point as a result, and drops unused vertices. Requires
    /// valid indices and finite vertices.
    pub fn welded(&self, epsilon: f64) -> TriMesh {
        let remap = weld_map(&self.vertices, epsilon);
        // Representatives keep their own position so the result does not depend on averaging.
        let kept = TriMesh {
            vertices: self.vertices.clone(),
            triangles: self
                .triangles
                .iter()
                .filter(|t| {
                    let r = t.map(|i| remap[i as usize]);
                    r[0] != r[1] && r[1] != r[2] && r[0] != r[2]
                })
                .copied()
                .collect(),
        };
        kept.welded_with_map(&remap)
    }

    /// Drops vertices no triangle uses, renumbering the rest in first-use order.
    pub fn without_unused_vertices(&self) -> TriMesh {
        self.welded_with_map(&(0..self.vertices.len()).collect::<Vec<_>>())
    }

    fn welded_with_map(&self, remap: &[usize]) -> TriMesh {
        let mut vertices = Vec::new();
        let mut new_index = vec![u32::MAX; self.vertices.len()];
        let triangles = self
            .triangles
            .iter()
            .map(|t| {
                t.map(|i| {
                    let r = remap[i as usize];
                    if new_index[r] == u32::MAX {
                        new_index[r] = vertices.len() as u32;
                        vertices.push(self.vertices[r]);
                    }
                    new_index[r]
                })
            })
            .collect();
        TriMesh {
            vertices,
            triangles,
        }
    }

    /// Splits the mesh into parts connected through shared vertices, after welding with
    /// [`TriMesh::default_weld_epsilon`]. Parts are ordered by their first triangle in the
    /// welded mesh. Requires a valid mesh.
    pub fn connected_components(&self) -> Vec<TriMesh> {
        let welded = self.welded(self.default_weld_epsilon());
        let n = welded.vertices.len();
        let mut uf = UnionFind::new(n);
        for t in &welded.triangles {
            uf.union(t[0] as usize, t[1] as usize);
            uf.union(t[0] as usize, t[2] as usize);
        }
        let mut part_of_root: HashMap<usize, usize> = HashMap::new();
        let mut parts: Vec<Vec<[u32; 3]>> = Vec::new();
        for t in &welded.triangles {
            let root = uf.find(t[0] as usize);
            let idx = *part_of_root.entry(root).or_insert_with(|| {
                parts.push(Vec::new());
                parts.len() - 1
            });
            parts[idx].push(*t);
        }
        parts
            .iter()
            .map(|triangles| submesh(&welded.vertices, triangles))
            .collect()
    }

    /// Edge statistics after welding with [`TriMesh::default_weld_epsilon`]. Requires a valid
    /// mesh.
    pub fn edge_report(&self) -> EdgeReport {
        let welded = self.welded(self.default_weld_epsilon());
        edge_report_of(&welded.triangles)
    }

    /// Closed, two-manifold and consistently oriented (after welding). Requires a valid mesh.
    pub fn is_watertight(&self) -> bool {
        self.edge_report().is_watertight()
    }
}

/// The mesh made of `triangles` (indices into `vertices`) with only the vertices they use,
/// renumbered in first-use order. Cost is proportional to the triangles, not the vertices.
pub(crate) fn submesh(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> TriMesh {
    let mut new_index: HashMap<u32, u32> = HashMap::with_capacity(triangles.len());
    let mut out = TriMesh {
        vertices: Vec::new(),
        triangles: Vec::with_capacity(triangles.len()),
    };
    for t in triangles {
        let mapped = t.map(|i| {
            *new_index.entry(i).or_insert_with(|| {
                out.vertices.push(vertices[i as usize]);
                (out.vertices.len() - 1) as u32
            })
        });
        out.triangles.push(mapped);
    }
    out
}

/// Edge statistics of an already-welded triangle list.
pub(crate) fn edge_report_of(triangles: &[[u32; 3]]) -> EdgeReport {
    // (min, max) -> (uses going min->max, uses going max->min)
    let mut edges: HashMap<(u32, u32), (u32, u32)> = HashMap::with_capacity(triangles.len() * 2);
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let e = edges.entry((a.min(b), a.max(b))).or_default();
            if a < b {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    let mut report = EdgeReport {
        edges: edges.len(),
        ..Default::default()
    };
    for &(fwd, bwd) in edges.values() {
        if fwd != bwd {
            report.unbalanced += 1;
        }
        match fwd + bwd {
            1 => report.boundary += 1,
            2 if fwd != 1 => report.misoriented += 1,
            2 => {}
            _ => report.non_manifold += 1,
        }
    }
    report
}

/// For each vertex, the index of the vertex it is merged into (itself for representatives).
/// Greedy clustering on a grid of cell size `epsilon`: a vertex joins the first earlier
/// representative within `epsilon`, so the result is deterministic.
pub(crate) fn weld_map(vertices: &[Point3<f64>], epsilon: f64) -> Vec<usize> {
    let mut remap = Vec::with_capacity(vertices.len());
    if !epsilon.is_finite() || epsilon <= 0.0 {
        let mut seen: HashMap<[u64; 3], usize> = HashMap::with_capacity(vertices.len());
        for (i, v) in vertices.iter().enumerate() {
            // +0.0 normalises -0.0 so both zeros weld.
            let key = [v.x + 0.0, v.y + 0.0, v.z + 0.0].map(f64::to_bits);
            remap.push(*seen.entry(key).or_insert(i));
        }
        return remap;
    }
    let cell = |x: f64| (x / epsilon).floor() as i64;
    // Each cell's representatives as a list threaded through `next` (in insertion order), the
    // map holding its first and last: a few bytes per vertex instead of a vector per cell.
    const END: u32 = u32::MAX;
    let mut grid: HashMap<[i64; 3], (u32, u32)> = HashMap::with_capacity(vertices.len());
    let mut next: Vec<u32> = vec![END; vertices.len()];
    let eps2 = epsilon * epsilon;
    for (i, v) in vertices.iter().enumerate() {
        let c = [cell(v.x), cell(v.y), cell(v.z)];
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(&(first, _)) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        let mut r = first;
                        while r != END {
                            if (vertices[r as usize] - v).norm_squared() <= eps2 {
                                found = Some(r as usize);
                                break 'search;
                            }
                            r = next[r as usize];
                        }
                    }
                }
            }
        }
        match found {
            Some(r) => remap.push(r),
            None => {
                grid.entry(c)
                    .and_modify(|(_, last)| {
                        next[*last as usize] = i as u32;
                        *last = i as u32;
                    })
                    .or_insert((i as u32, i as u32));
                remap.push(i);
            }
        }
    }
    remap
}

/// Disjoint-set forest with path halving.
pub(crate) struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
        }
    }

    pub(crate) fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    pub(crate) fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller index as root keeps results independent of union order.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi] = lo;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_soup() -> TriMesh {
        // Two triangles of a unit square with duplicated corner vertices.
        TriMesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(1.0, 1.0, 0.0),
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 1.0, 1e-12),
                Point3::new(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [3, 4, 5]],
        }
    }

    #[test]
    fn weld_merges_near_duplicates() {
        let m = quad_soup();
        assert_eq!(m.welded(1e-9).vertices.len(), 4);
        assert_eq!(m.welded(0.0).vertices.len(), 5);
        assert_eq!(m.connected_components().len(), 1);
        assert!((m.surface_area() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn validation_rejects_bad_meshes() {
        let mut m = quad_soup();
        m.triangles.push([0, 1, 99]);
        assert!(matches!(
            m.validate(),
            Err(MeshError::IndexOutOfRange { index: 99, .. })
        ));
        let mut m = quad_soup();
        m.vertices[2].y = f64::NAN;
        assert!(matches!(
            m.validate(),
            Err(MeshError::NonFiniteVertex { index: 2, .. })
        ));
        assert_eq!(TriMesh::default().validate(), Err(MeshError::NoVertices));
    }

    #[test]
    fn edge_report_detects_holes() {
        let r = quad_soup().edge_report();
        assert_eq!(r.edges, 5);
        assert_eq!(r.boundary, 4);
        assert!(!r.is_watertight());
    }
}
