//! Procedural meshes and the built-in object set, so that everything runs without external
//! data. All objects have z up and their origin on the body axis at half height.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::{Isometry3, Point3, Vector3};

use crate::PosedShape;
use crate::convex::ConvexPart;
use crate::mass::{MassProperties, mesh_mass_properties};
use crate::mesh::TriMesh;
use crate::object::{CollisionShape, DEFAULT_FRICTION, DEFAULT_RESTITUTION, ObjectModel};

/// Reverses the winding if the mesh encloses negative volume, so generators need not get every
/// orientation right by hand.
fn outward(mut mesh: TriMesh) -> TriMesh {
    if mesh.signed_volume() < 0.0 {
        mesh.flip_winding();
    }
    mesh
}

/// The six faces of a box whose corner `i` lies at the low (bit clear) or high (bit set) end of
/// x (bit 0), y (bit 1) and z (bit 2): each face a quad (a, b, c, d) counter-clockwise from
/// outside, in the order −z, +z, −y, +y, −x, +x.
pub const BOX_FACES: [[u32; 4]; 6] = [
    [0, 2, 3, 1],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 4, 6, 2],
    [1, 3, 7, 5],
];

/// Closed box centred at the origin (12 triangles).
pub fn mesh_cuboid(half_extents: Vector3<f64>) -> TriMesh {
    let h = half_extents;
    let vertices = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    let triangles = BOX_FACES
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    outward(TriMesh {
        vertices,
        triangles,
    })
}

/// Closed surface of revolution about z. `profile` lists `(radius, z)` points from one end to
/// the other; points with radius 0 become single pole vertices. The solid is on the left of the
/// profile walked in the (radius, z) half-plane, e.g. bottom pole → outer wall → top pole.
pub fn mesh_lathe(profile: &[(f64, f64)], segments: usize) -> TriMesh {
    let segments = segments.max(3);
    let mut vertices = Vec::new();
    // For each profile point: the index of its first vertex and whether it is a pole.
    let mut rings = Vec::with_capacity(profile.len());
    for &(r, z) in profile {
        if r <= 0.0 {
            rings.push((vertices.len() as u32, true));
            vertices.push(Point3::new(0.0, 0.0, z));
        } else {
            rings.push((vertices.len() as u32, false));
            for j in 0..segments {
                let a = TAU * j as f64 / segments as f64;
                vertices.push(Point3::new(r * a.cos(), r * a.sin(), z));
            }
        }
    }
    let at = |ring: (u32, bool), j: usize| {
        if ring.1 {
            ring.0
        } else {
            ring.0 + (j % segments) as u32
        }
    };
    let mut triangles = Vec::new();
    for w in rings.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        if lo.1 && hi.1 {
            continue;
        }
        for j in 0..segments {
            let (a, b, c, d) = (at(lo, j), at(lo, j + 1), at(hi, j + 1), at(hi, j));
            if !lo.1 {
                triangles.push([a, b, c]);
            }
            if !hi.1 {
                triangles.push([a, c, d]);
            }
        }
    }
    outward(TriMesh {
        vertices,
        triangles,
    })
}

/// UV sphere centred at the origin with `stacks` bands of latitude and `slices` of longitude.
pub fn mesh_sphere(radius: f64, stacks: usize, slices: usize) -> TriMesh {
    let stacks = stacks.max(2);
    let profile: Vec<(f64, f64)> = (0..=stacks)
        .map(|i| {
            let phi = PI * i as f64 / stacks as f64;
            let r = if i == 0 || i == stacks {
                0.0
            } else {
                radius * phi.sin()
            };
            (r, -radius * phi.cos())
        })
        .collect();
    mesh_lathe(&profile, slices)
}

/// Closed cylinder centred at the origin, axis z.
pub fn mesh_cylinder(radius: f64, half_height: f64, segments: usize) -> TriMesh {
    mesh_lathe(
        &[
            (0.0, -half_height),
            (radius, -half_height),
            (radius, half_height),
            (0.0, half_height),
        ],
        segments,
    )
}

/// Closed capsule centred at the origin, axis z (cylinder section of `half_height`).
pub fn mesh_capsule(radius: f64, half_height: f64, segments: usize) -> TriMesh {
    let cap = (segments / 4).max(2);
    let mut profile = Vec::new();
    for i in 0..=cap {
        let phi = FRAC_PI_2 * i as f64 / cap as f64;
        let r = if i == 0 { 0.0 } else { radius * phi.sin() };
        profile.push((r, -half_height - radius * phi.cos()));
    }
    for i in 0..=cap {
        let phi = FRAC_PI_2 * i as f64 / cap as f64;
        let r = if i == cap { 0.0 } else { radius * phi.cos() };
        profile.push((r, half_height + radius * phi.sin()));
    }
    mesh_lathe(&profile, segments)
}

/// Circle points of a tube cross-section on a torus arc in the xz-plane (arc around the y
/// axis, centred at the origin) at arc angle `angle`.
fn torus_ring(major: f64, minor: f64, angle: f64, tube_segments: usize) -> Vec<Point3<f64>> {
    let (c, s) = (angle.cos(), angle.sin());
    let centre = Vector3::new(major * c, 0.0, major * s);
    let radial = Vector3::new(c, 0.0, s);
    let binormal = Vector3::y();
    (0..tube_segments)
        .map(|k| {
            let b = TAU * k as f64 / tube_segments as f64;
            Point3::from(centre + (radial * b.cos() + binormal * b.sin()) * minor)
        })
        .collect()
}

/// Closed tube along a circular arc in the xz-plane, centred at the origin, from angle `from`
/// to `to` (radians, measured from +x towards +z), with flat end caps.
pub fn mesh_torus_arc(
    major: f64,
    minor: f64,
    from: f64,
    to: f64,
    arc_segments: usize,
    tube_segments: usize,
) -> TriMesh {
    let arc_segments = arc_segments.max(1);
    let tube_segments = tube_segments.max(3);
    let mut vertices = Vec::new();
    for i in 0..=arc_segments {
        let a = from + (to - from) * i as f64 / arc_segments as f64;
        vertices.extend(torus_ring(major, minor, a, tube_segments));
    }
    let idx = |i: usize, k: usize| (i * tube_segments + k % tube_segments) as u32;
    let mut triangles = Vec::new();
    for i in 0..arc_segments {
        for k in 0..tube_segments {
            let (a, b, c, d) = (idx(i, k), idx(i, k + 1), idx(i + 1, k + 1), idx(i + 1, k));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    // Caps: a centre vertex fanned to each end ring, wound opposite to each other.
    for (i, flip) in [(0, true), (arc_segments, false)] {
        let a = from + (to - from) * i as f64 / arc_segments as f64;
        let centre = vertices.len() as u32;
        vertices.push(Point3::new(major * a.cos(), 0.0, major * a.sin()));
        for k in 0..tube_segments {
            let (p, q) = (idx(i, k), idx(i, k + 1));
            triangles.push(if flip { [centre, q, p] } else { [centre, p, q] });
        }
    }
    outward(TriMesh {
        vertices,
        triangles,
    })
}

/// Names accepted by [`builtin_object`].
pub fn builtin_names() -> &'static [&'static str] {
    &["box", "cylinder", "sphere", "ball", "mug", "bottle"]
}

/// A built-in procedural object, or `None` for an unknown name.
///
/// | name | shape | mass | friction |
/// |---|---|---|---|
/// | `box` | 0.06 m cube | 0.1 kg | 0.5 |
/// | `cylinder` | r 0.035, h 0.12 (a can) | 0.25 kg | 0.5 |
/// | `sphere` | r 0.04 | 0.1 kg | 0.5 |
/// | `ball` | r 0.05 (IROS 2016 competition ball) | 1.0 kg | 1.0 |
/// | `mug` | hollow cylinder r 0.04, h 0.095, handle on +x | 0.15 kg | 0.5 |
/// | `bottle` | body r 0.035 h 0.16, conical shoulder, neck r 0.012 | 0.4 kg | 0.5 |
pub fn builtin_object(name: &str) -> Option<ObjectModel> {
    let object = match name {
        "box" => primitive_object(
            name,
            CollisionShape::Cuboid {
                half_extents: Vector3::repeat(0.03),
            },
            0.1,
            DEFAULT_FRICTION,
        ),
        "cylinder" => primitive_object(
            name,
            CollisionShape::Cylinder {
                half_height: 0.06,
                radius: 0.035,
            },
            0.25,
            DEFAULT_FRICTION,
        ),
        "sphere" => primitive_object(
            name,
            CollisionShape::Ball { radius: 0.04 },
            0.1,
            DEFAULT_FRICTION,
        ),
        // The IROS 2016 grasping competition specifies a high-friction ball.
        "ball" => primitive_object(name, CollisionShape::Ball { radius: 0.05 }, 1.0, 1.0),
        "mug" => mug(),
        "bottle" => bottle(),
        _ => return None,
    };
    Some(object)
}

// The `expect`s below run on constant geometry, every piece of which the tests build; they
// never see user input.

/// Visual tessellation of built-ins.
const SEGMENTS: usize = 48;

fn primitive_object(name: &str, shape: CollisionShape, mass: f64, friction: f64) -> ObjectModel {
    // Exact closed forms: the shape is the object.
    let properties = shape
        .mass_properties(mass)
        .expect("built-in primitives have valid dimensions");
    ObjectModel {
        name: name.to_string(),
        visual: shape
            .to_trimesh(SEGMENTS)
            .expect("built-in primitives tessellate"),
        collision: vec![(Isometry3::identity(), shape)],
        mass: properties,
        friction,
        restitution: DEFAULT_RESTITUTION,
        source: format!("builtin:{name}"),
    }
}

/// Mug dimensions (m).
mod mug_dims {
    pub const RADIUS: f64 = 0.04;
    pub const HEIGHT: f64 = 0.095;
    pub const WALL: f64 = 0.004;
    pub const BOTTOM: f64 = 0.006;
    /// Handle: a half torus in the xz-plane on the +x side.
    pub const HANDLE_MAJOR: f64 = 0.03;
    pub const HANDLE_MINOR: f64 = 0.006;
    /// The handle's arc centre sits inside the wall so its ends are embedded in it.
    pub const HANDLE_CENTRE_X: f64 = RADIUS - 0.5 * WALL;
    pub const WALL_SEGMENTS: usize = 16;
    pub const HANDLE_PIECES: usize = 6;
}

fn mug() -> ObjectModel {
    use mug_dims::*;
    let (hz, inner) = (HEIGHT / 2.0, RADIUS - WALL);
    let cup = mesh_lathe(
        &[
            (0.0, -hz),
            (RADIUS, -hz),
            (RADIUS, hz),
            (inner, hz),
            (inner, -hz + BOTTOM),
            (0.0, -hz + BOTTOM),
        ],
        SEGMENTS,
    );
    let handle_pose = Isometry3::translation(HANDLE_CENTRE_X, 0.0, 0.0);
    let handle = mesh_torus_arc(HANDLE_MAJOR, HANDLE_MINOR, -FRAC_PI_2, FRAC_PI_2, 24, 16)
        .transformed(&handle_pose);
    let visual = TriMesh::merged([&cup, &handle]);

    let mut collision = Vec::new();
    // Wall: a ring of convex sectors. Each takes its outer arc at three angles (so the chord
    // bulges less) and its inner arc at two, which keeps the sector convex.
    for k in 0..WALL_SEGMENTS {
        let a0 = TAU * k as f64 / WALL_SEGMENTS as f64;
        let a1 = TAU * (k + 1) as f64 / WALL_SEGMENTS as f64;
        let mut pts = Vec::new();
        for &z in &[-hz, hz] {
            for a in [a0, 0.5 * (a0 + a1), a1] {
                pts.push(Point3::new(RADIUS * a.cos(), RADIUS * a.sin(), z));
            }
            for a in [a0, a1] {
                pts.push(Point3::new(inner * a.cos(), inner * a.sin(), z));
            }
        }
        let part = ConvexPart::from_points(&pts).expect("wall sector is a solid");
        collision.push((Isometry3::identity(), CollisionShape::Convex(part)));
    }
    collision.push((
        Isometry3::translation(0.0, 0.0, -hz + BOTTOM / 2.0),
        CollisionShape::Cylinder {
            half_height: BOTTOM / 2.0,
            radius: inner,
        },
    ));
    // Handle: hulls of consecutive tube cross-sections along the arc.
    for i in 0..HANDLE_PIECES {
        let a0 = -FRAC_PI_2 + PI * i as f64 / HANDLE_PIECES as f64;
        let a1 = -FRAC_PI_2 + PI * (i + 1) as f64 / HANDLE_PIECES as f64;
        let mut pts = torus_ring(HANDLE_MAJOR, HANDLE_MINOR, a0, 12);
        pts.extend(torus_ring(HANDLE_MAJOR, HANDLE_MINOR, a1, 12));
        let part = ConvexPart::from_points(&pts)
            .expect("handle piece is a solid")
            .transformed(&handle_pose);
        collision.push((Isometry3::identity(), CollisionShape::Convex(part)));
    }
    let mass = 0.15;
    mesh_object("mug", visual, collision, mass)
}

fn bottle() -> ObjectModel {
    const R: f64 = 0.035;
    const BODY: f64 = 0.16;
    const SHOULDER: f64 = 0.04;
    const NECK_R: f64 = 0.012;
    const NECK: f64 = 0.03;
    let total = BODY + SHOULDER + NECK;
    let z0 = -total / 2.0;
    let (z_shoulder, z_neck, z_top) = (z0 + BODY, z0 + BODY + SHOULDER, z0 + total);
    let visual = mesh_lathe(
        &[
            (0.0, z0),
            (R, z0),
            (R, z_shoulder),
            (NECK_R, z_neck),
            (NECK_R, z_top),
            (0.0, z_top),
        ],
        SEGMENTS,
    );
    let ring = |r: f64, z: f64| {
        (0..32).map(move |k| {
            let a = TAU * k as f64 / 32.0;
            Point3::new(r * a.cos(), r * a.sin(), z)
        })
    };
    let shoulder: Vec<Point3<f64>> = ring(R, z_shoulder).chain(ring(NECK_R, z_neck)).collect();
    let collision = vec![
        (
            Isometry3::translation(0.0, 0.0, z0 + BODY / 2.0),
            CollisionShape::Cylinder {
                half_height: BODY / 2.0,
                radius: R,
            },
        ),
        (
            Isometry3::identity(),
            CollisionShape::Convex(
                ConvexPart::from_points(&shoulder).expect("shoulder frustum is a solid"),
            ),
        ),
        (
            Isometry3::translation(0.0, 0.0, z_neck + NECK / 2.0),
            CollisionShape::Cylinder {
                half_height: NECK / 2.0,
                radius: NECK_R,
            },
        ),
    ];
    mesh_object("bottle", visual, collision, 0.4)
}

/// An object whose mass properties come from its closed visual mesh.
fn mesh_object(name: &str, visual: TriMesh, collision: Vec<PosedShape>, mass: f64) -> ObjectModel {
    let properties: MassProperties = mesh_mass_properties(&visual, mass)
        .expect("built-in meshes are closed")
        .properties;
    ObjectModel {
        name: name.to_string(),
        visual,
        collision,
        mass: properties,
        friction: DEFAULT_FRICTION,
        restitution: DEFAULT_RESTITUTION,
        source: format!("builtin:{name}"),
    }
}
