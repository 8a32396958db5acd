//! The object of a request as a validated, outward-wound triangle mesh.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Unit, Vector3};

use crate::error::{MeshDegeneracy, RequestError};
use crate::sampling::{SamplingError, SurfaceSamples, sample_surface};
use crate::types::ObjectGeometry;

/// A mesh thinner than this fraction of its longest extent, across its flattest direction,
/// is flat. Rounding leaves ~1e-16 on an exactly planar mesh; a 1 mm sheet 100 mm wide is
/// 1e-2.
const FLAT_TOLERANCE: f64 = 1e-9;

/// Vertices further than this from the origin (m) are rejected: no graspable object is
/// that large, and the collision checks run in `f32`.
pub const MAX_COORDINATE: f64 = 1e3;

/// A validated object mesh in the object frame: finite vertices, triangles in range, some
/// area, not flat, and wound so that its triangle normals point outward (a mesh with a
/// negative signed volume is turned inside out on reading).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectMesh {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[usize; 3]>,
    area: f64,
    surface_centroid: Point3<f64>,
    lower: Point3<f64>,
    upper: Point3<f64>,
}

impl ObjectMesh {
    /// Validates `object` and reads it.
    ///
    /// # Errors
    /// In this order: no vertices or no triangles, a non-finite vertex (the first, by
    /// index), a vertex further than [`MAX_COORDINATE`] from the origin, a triangle naming a missing vertex, no area, all vertices in one plane.
    pub fn new(object: &ObjectGeometry) -> Result<Self, RequestError> {
        if object.vertices.is_empty() || object.triangles.is_empty() {
            return Err(RequestError::EmptyMesh {
                vertices: object.vertices.len(),
                triangles: object.triangles.len(),
            });
        }
        if let Some(index) = object
            .vertices
            .iter()
            .position(|v| !v.iter().all(|c| c.is_finite()))
        {
            return Err(RequestError::NonFiniteVertex {
                index,
                vertex: object.vertices[index],
            });
        }
        if let Some(index) = object
            .vertices
            .iter()
            .position(|v| v.iter().any(|c| c.abs() > MAX_COORDINATE))
        {
            return Err(RequestError::VertexTooFar {
                index,
                vertex: object.vertices[index],
                limit: MAX_COORDINATE,
            });
        }
        let vertex_count = object.vertices.len();
        for (triangle, corners) in object.triangles.iter().enumerate() {
            if let Some(&vertex) = corners.iter().find(|&&v| v as usize >= vertex_count) {
                return Err(RequestError::VertexOutOfRange {
                    triangle,
                    vertex,
                    vertex_count,
                });
            }
        }
        let vertices: Vec<Point3<f64>> = object.vertices.iter().map(|&v| v.into()).collect();
        let mut triangles: Vec<[usize; 3]> = object
            .triangles
            .iter()
            .map(|t| t.map(|i| i as usize))
            .collect();

        let mut area = 0.0;
        let mut weighted = Vector3::zeros();
        let mut signed_volume = 0.0;
        for t in &triangles {
            let [a, b, c] = t.map(|i| vertices[i].coords);
            let doubled = (b - a).cross(&(c - a)).norm();
            area += doubled / 2.0;
            weighted += (a + b + c) * (doubled / 6.0);
            signed_volume += a.dot(&b.cross(&c)) / 6.0;
        }
        if !(area > 0.0 && area.is_finite()) {
            return Err(RequestError::DegenerateMesh(MeshDegeneracy::NoArea));
        }
        if is_flat(&vertices) {
            return Err(RequestError::DegenerateMesh(MeshDegeneracy::Flat));
        }
        if signed_volume < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let (mut lower, mut upper) = (vertices[0], vertices[0]);
        for v in &vertices {
            lower = lower.inf(v);
            upper = upper.sup(v);
        }
        Ok(Self {
            vertices,
            triangles,
            area,
            surface_centroid: Point3::from(weighted / area),
            lower,
            upper,
        })
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// The triangles, wound counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// Total surface area, m².
    pub fn area(&self) -> f64 {
        self.area
    }

    /// The area-weighted centroid of the surface (what the mean of many surface samples
    /// tends to).
    pub fn surface_centroid(&self) -> Point3<f64> {
        self.surface_centroid
    }

    /// The lowest and highest corners of the axis-aligned box around the vertices.
    pub fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        (self.lower, self.upper)
    }

    /// The largest `v · direction` over the vertices: how far the object reaches along
    /// `direction` from the origin.
    pub fn support(&self, direction: &Unit<Vector3<f64>>) -> f64 {
        self.vertices
            .iter()
            .map(|v| v.coords.dot(direction))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The point on the line through `through` along `approach` that lies `clearance` before
    /// the object's extent against the approach: where a palm approaching along `approach`
    /// stops short of the object.
    pub fn standoff(
        &self,
        through: &Point3<f64>,
        approach: &Unit<Vector3<f64>>,
        clearance: f64,
    ) -> Point3<f64> {
        let reach = self.support(&-*approach) + through.coords.dot(approach);
        through - approach.into_inner() * (reach + clearance)
    }

    /// `count` surface points with their outward normals, area-weighted, reproducibly for
    /// `seed` (see [`sample_surface`]).
    pub fn sample(&self, count: usize, seed: u64) -> SurfaceSamples {
        match sample_surface(&self.vertices, &self.triangles, count, seed) {
            Ok(samples) => samples,
            // Ruled out by `new`: the mesh is finite, in range and has area.
            Err(SamplingError::NoArea)
            | Err(SamplingError::NonFiniteVertex { .. })
            | Err(SamplingError::VertexOutOfRange { .. }) => SurfaceSamples {
                points: Vec::new(),
                normals: Vec::new(),
            },
        }
    }
}

/// Whether all `vertices` lie in one plane, up to [`FLAT_TOLERANCE`].
pub(crate) fn is_flat(vertices: &[Point3<f64>]) -> bool {
    let n = vertices.len() as f64;
    let mean = vertices.iter().map(|v| v.coords).sum::<Vector3<f64>>() / n;
    let covariance = vertices
        .iter()
        .map(|v| (v.coords - mean) * (v.coords - mean).transpose())
        .sum::<Matrix3<f64>>()
        / n;
    let eigen = SymmetricEigen::new(covariance);
    let extent = |axis: Vector3<f64>| {
        let (low, high) = vertices.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| {
            let s = v.coords.dot(&axis);
            (lo.min(s), hi.max(s))
        });
        high - low
    };
    let extents: Vec<f64> = (0..3)
        .map(|i| extent(eigen.eigenvectors.column(i).into_owned()))
        .collect();
    let longest = extents.iter().copied().fold(0.0, f64::max);
    let thinnest = extents.iter().copied().fold(f64::MAX, f64::min);
    thinnest <= FLAT_TOLERANCE * longest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube, wound outward (or inward).
    fn cube(inward: bool) -> ObjectGeometry {
        let vertices = (0..8)
            .map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64])
            .collect();
        let triangles = grasp_geometry::builtin::BOX_FACES
            .iter()
            .flat_map(|&[a, b, c, d]| {
                if inward {
                    [[a, c, b], [a, d, c]]
                } else {
                    [[a, b, c], [a, c, d]]
                }
            })
            .collect();
        ObjectGeometry {
            name: "cube".into(),
            vertices,
            triangles,
        }
    }

    #[test]
    fn a_cube_reads_with_its_area_centroid_and_outward_normals() {
        for inward in [false, true] {
            let mesh = ObjectMesh::new(&cube(inward)).unwrap();
            assert!((mesh.area() - 6.0).abs() < 1e-12);
            assert!((mesh.surface_centroid() - Point3::new(0.5, 0.5, 0.5)).norm() < 1e-12);
            assert_eq!(mesh.support(&Vector3::x_axis()), 1.0);
            let samples = mesh.sample(200, 3);
            for (p, n) in samples.points.iter().zip(&samples.normals) {
                // Outward: the normal points away from the centre.
                assert!(
                    (p - Point3::new(0.5, 0.5, 0.5)).dot(n) > 0.0,
                    "inward {inward}"
                );
            }
        }
    }

    #[test]
    fn bad_meshes_are_named() {
        let mut empty = cube(false);
        empty.triangles.clear();
        assert_eq!(
            ObjectMesh::new(&empty),
            Err(RequestError::EmptyMesh {
                vertices: 8,
                triangles: 0
            })
        );
        let mut nan = cube(false);
        nan.vertices[5][2] = f64::NAN;
        assert!(matches!(
            ObjectMesh::new(&nan),
            Err(RequestError::NonFiniteVertex { index: 5, .. })
        ));
        let mut out_of_range = cube(false);
        out_of_range.triangles[3][1] = 8;
        assert_eq!(
            ObjectMesh::new(&out_of_range),
            Err(RequestError::VertexOutOfRange {
                triangle: 3,
                vertex: 8,
                vertex_count: 8
            })
        );
        let mut point = cube(false);
        point.vertices.iter_mut().for_each(|v| *v = [0.1, 0.2, 0.3]);
        assert_eq!(
            ObjectMesh::new(&point),
            Err(RequestError::DegenerateMesh(MeshDegeneracy::NoArea))
        );
        let mut flat = cube(false);
        flat.vertices.iter_mut().for_each(|v| v[2] = 0.5);
        assert_eq!(
            ObjectMesh::new(&flat),
            Err(RequestError::DegenerateMesh(MeshDegeneracy::Flat))
        );
    }
}
