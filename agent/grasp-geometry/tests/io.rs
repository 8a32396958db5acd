//! Mesh file round trips and error reporting.

mod common;

use common::{TempDir, ascii_stl, binary_stl, box_triangles};
use grasp_geometry::builtin::BOX_FACES;
use grasp_geometry::{GeometryError, MeshError, TriMesh, load_mesh, save_obj, save_stl};
use nalgebra::{Point3, Vector3};

fn one() -> Vector3<f64> {
    Vector3::repeat(1.0)
}

fn assert_unit_box(m: &TriMesh, lo: [f64; 3], hi: [f64; 3]) {
    assert_eq!(m.triangles.len(), 12);
    assert_eq!(
        m.vertices.len(),
        8,
        "STL corners must be merged into 8 vertices"
    );
    let b = m.aabb().unwrap();
    for i in 0..3 {
        assert!((b.mins[i] - lo[i]).abs() < 1e-6 && (b.maxs[i] - hi[i]).abs() < 1e-6);
    }
    assert!(m.is_watertight());
    let v = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    assert!((m.signed_volume() - v).abs() < 1e-6 * v);
}

#[test]
fn binary_stl_round_trip() {
    let dir = TempDir::new("io");
    let tris = box_triangles([0.0, 0.0, 0.0], [0.1, 0.2, 0.3]);
    let p = dir.write("box.stl", binary_stl(b"grasp test", &tris));
    assert_unit_box(&load_mesh(&p, one()).unwrap(), [0.0; 3], [0.1, 0.2, 0.3]);
    // Our own writer reads back identically.
    let m = load_mesh(&p, one()).unwrap();
    let q = dir.join("copy.stl");
    save_stl(&q, &m).unwrap();
    assert_eq!(load_mesh(&q, one()).unwrap(), m);
}

#[test]
fn binary_stl_whose_header_starts_with_solid() {
    // Common in the wild; a naive reader takes it for ASCII and fails.
    let dir = TempDir::new("io");
    let tris = box_triangles([0.0; 3], [1.0; 3]);
    let p = dir.write(
        "solid.stl",
        binary_stl(b"solid exported by some CAD tool", &tris),
    );
    assert_unit_box(&load_mesh(&p, one()).unwrap(), [0.0; 3], [1.0; 3]);
}

#[test]
fn ascii_stl_round_trip_and_scale() {
    let dir = TempDir::new("io");
    let tris = box_triangles([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]);
    let p = dir.write("box.STL", ascii_stl(&tris)); // upper-case extension
    let m = load_mesh(&p, Vector3::new(0.5, 1.0, 2.0)).unwrap();
    assert_unit_box(&m, [-0.5, -1.0, -2.0], [0.5, 1.0, 2.0]);
    // A mirroring scale keeps the mesh outward-facing.
    let mirrored = load_mesh(&p, Vector3::new(-1.0, 1.0, 1.0)).unwrap();
    assert!(mirrored.signed_volume() > 0.0);
}

#[test]
fn obj_polygons_are_triangulated_and_models_merged() {
    let dir = TempDir::new("io");
    // A unit cube as six quads split over two named objects, plus a texture coordinate and a
    // material reference that must not matter.
    let text = "\
mtllib missing.mtl
v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1
vt 0 0
o first
usemtl none
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5
o second
f 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6
";
    let p = dir.write("cube.Obj", text);
    let m = load_mesh(&p, one()).unwrap();
    assert_eq!(m.triangles.len(), 12);
    assert!((m.signed_volume() - 1.0).abs() < 1e-9);
    assert!(m.is_watertight());
    let q = dir.join("copy.obj");
    save_obj(&q, &m).unwrap();
    let back = load_mesh(&q, one()).unwrap();
    assert!((back.signed_volume() - 1.0).abs() < 1e-9);
}

fn ply_cube_header(format: &str, vertex_type: &str, extra: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment made by a test\nelement vertex 8\n\
         property {vertex_type} x\nproperty {vertex_type} y\nproperty {vertex_type} z\n\
         property uchar red\nelement face 6\nproperty list uchar int vertex_indices\n\
         {extra}end_header\n"
    )
}

/// The unit cube's corners, corner `i` at the bits of `i` as [`BOX_FACES`] numbers them.
fn cube_vertices() -> [[f64; 3]; 8] {
    std::array::from_fn(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64])
}

#[test]
fn ply_ascii() {
    let dir = TempDir::new("io");
    let mut text = ply_cube_header(
        "ascii",
        "float",
        "element edge 1\nproperty int vertex1\nproperty int vertex2\n",
    );
    for v in cube_vertices() {
        text += &format!("{} {} {} 255\n", v[0], v[1], v[2]);
    }
    for q in BOX_FACES {
        text += &format!("4 {} {} {} {}\n", q[0], q[1], q[2], q[3]);
    }
    text += "0 1\n";
    let m = load_mesh(dir.write("cube.ply", text), one()).unwrap();
    assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12));
    assert!((m.signed_volume() - 1.0).abs() < 1e-12);
    assert!(m.is_watertight());
}

fn ply_binary(little: bool) -> Vec<u8> {
    let format = if little {
        "binary_little_endian"
    } else {
        "binary_big_endian"
    };
    let mut bytes = ply_cube_header(format, "double", "").into_bytes();
    for v in cube_vertices() {
        for c in v {
            bytes.extend(if little {
                c.to_le_bytes()
            } else {
                c.to_be_bytes()
            });
        }
        bytes.push(7);
    }
    for q in BOX_FACES {
        bytes.push(4);
        for i in q.map(|i| i as i32) {
            bytes.extend(if little {
                i.to_le_bytes()
            } else {
                i.to_be_bytes()
            });
        }
    }
    bytes
}

#[test]
fn ply_binary_little_and_big_endian() {
    let dir = TempDir::new("io");
    for little in [true, false] {
        let m = load_mesh(dir.write("cube.ply", ply_binary(little)), one()).unwrap();
        assert_eq!(m.triangles.len(), 12);
        assert!((m.signed_volume() - 1.0).abs() < 1e-12, "little={little}");
    }
}

/// The error must be an `Err` naming the file.
fn assert_err_names(path: &std::path::Path, r: Result<TriMesh, GeometryError>) -> GeometryError {
    let e = r.expect_err("expected an error");
    let msg = e.to_string();
    assert!(
        msg.contains(&path.display().to_string()),
        "error {msg:?} does not name {}",
        path.display()
    );
    assert_eq!(e.path(), path);
    e
}

#[test]
fn missing_file_and_unknown_extension() {
    let dir = TempDir::new("io");
    let missing = dir.join("nope.stl");
    let e = assert_err_names(&missing, load_mesh(&missing, one()));
    assert!(matches!(e, GeometryError::NotFound { .. }));
    let missing_odd = dir.join("nope.xyz");
    assert!(matches!(
        assert_err_names(&missing_odd, load_mesh(&missing_odd, one())),
        GeometryError::NotFound { .. }
    ));
    let odd = dir.write("mesh.3ds", "MM");
    assert!(matches!(
        assert_err_names(&odd, load_mesh(&odd, one())),
        GeometryError::UnknownExtension { .. }
    ));
    // Collada is read: an empty document is malformed, not unknown.
    let empty = dir.write("mesh.dae", "<COLLADA/>");
    assert!(matches!(
        assert_err_names(&empty, load_mesh(&empty, one())),
        GeometryError::Malformed { .. }
    ));
    let noext = dir.write("mesh", "solid x\nendsolid x\n");
    assert!(matches!(
        assert_err_names(&noext, load_mesh(&noext, one())),
        GeometryError::UnknownExtension { .. }
    ));
    // A directory is unreadable as a file.
    let sub = dir.join("folder.stl");
    std::fs::create_dir_all(&sub).unwrap();
    assert!(matches!(
        assert_err_names(&sub, load_mesh(&sub, one())),
        GeometryError::Io { .. }
    ));
}

#[test]
fn malformed_files_are_errors_naming_the_file() {
    let dir = TempDir::new("io");
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty.stl", vec![]),
        ("truncated.stl", binary_stl(b"x", &box_triangles([0.0; 3], [1.0; 3]))[..300].to_vec()),
        ("garbage.stl", b"solid x\n facet normal banana\n".to_vec()),
        ("bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n".to_vec()),
        ("words.obj", b"v zero one two\nf 1 1 1\n".to_vec()),
        ("nomagic.ply", b"hello\nend_header\n".to_vec()),
        ("noheader.ply", b"ply\nformat ascii 1.0\n".to_vec()),
        (
            "short.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0\n"
                .to_vec(),
        ),
        (
            "badindex.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"
                .to_vec(),
        ),
        (
            "negindex.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n"
                .to_vec(),
        ),
        (
            "noz.ply",
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n".to_vec(),
        ),
        (
            "hugecount.ply",
            b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0"
                .to_vec(),
        ),
    ];
    for (name, bytes) in cases {
        let p = dir.write(name, bytes);
        let e = assert_err_names(&p, load_mesh(&p, one()));
        assert!(
            matches!(
                e,
                GeometryError::Malformed { .. } | GeometryError::InvalidMesh { .. }
            ),
            "{name}: unexpected {e:?}"
        );
    }
}

#[test]
fn no_triangles_and_nan_vertices_are_errors() {
    let dir = TempDir::new("io");
    let p = dir.write("empty.obj", "# nothing here\nv 0 0 0\n");
    assert!(matches!(
        assert_err_names(&p, load_mesh(&p, one())),
        GeometryError::InvalidMesh {
            source: MeshError::NoTriangles | MeshError::NoVertices,
            ..
        }
    ));
    let p = dir.write("zero.stl", binary_stl(b"x", &[]));
    assert!(matches!(
        assert_err_names(&p, load_mesh(&p, one())),
        GeometryError::InvalidMesh { .. }
    ));
    let mut tris = box_triangles([0.0; 3], [1.0; 3]);
    tris[3][1] = [f32::NAN, 0.0, 0.0];
    for (name, bytes) in [
        ("nan.stl", binary_stl(b"x", &tris)),
        ("nan_ascii.stl", ascii_stl(&tris).into_bytes()),
        (
            "nan.obj",
            b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(),
        ),
        (
            "inf.obj",
            b"v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(),
        ),
    ] {
        let p = dir.write(name, bytes);
        let e = assert_err_names(&p, load_mesh(&p, one()));
        // stl_io's ASCII reader refuses NaN itself; everything else reaches validation.
        let ok = match &e {
            GeometryError::InvalidMesh {
                source: MeshError::NonFiniteVertex { .. },
                ..
            } => true,
            GeometryError::Malformed { message, .. } => {
                name == "nan_ascii.stl" && message.contains("NaN")
            }
            _ => false,
        };
        assert!(ok, "{name}: {e:?}");
    }
    // Zero and NaN scales are rejected up front.
    let ok = dir.write(
        "ok.stl",
        binary_stl(b"x", &box_triangles([0.0; 3], [1.0; 3])),
    );
    for bad in [
        Vector3::new(0.0, 1.0, 1.0),
        Vector3::new(f64::NAN, 1.0, 1.0),
    ] {
        assert!(matches!(
            assert_err_names(&ok, load_mesh(&ok, bad)),
            GeometryError::InvalidParameter { .. }
        ));
    }
}

#[test]
fn save_rejects_invalid_meshes() {
    let dir = TempDir::new("io");
    let bad = TriMesh {
        vertices: vec![Point3::origin()],
        triangles: vec![[0, 1, 2]],
    };
    assert!(save_stl(dir.join("bad.stl"), &bad).is_err());
    assert!(!dir.join("bad.stl").exists());
}
