//! Boundary meshes against analytic solids: closed, oriented, no degenerate triangles, one
//! component per solid, volumes converging to the analytic ones with the grid; files read
//! back by independent readers (stl_io, ply-rs, gltf).

use wsmap::mesh::{Extractor, Mesh, MeshFormat};

/// The margin `f` sampled on an n³ grid over [lo, hi]³, streamed plane by plane in the order
/// given by `order` (a permutation of the planes: the CPU map hands them over out of order).
fn extract(f: impl Fn([f64; 3]) -> f64, lo: f64, hi: f64, n: usize, reverse: bool) -> Mesh {
    let step = (hi - lo) / (n - 1) as f64;
    let mut ex = Extractor::new([lo; 3], [step; 3], [n; 3]);
    let planes: Vec<usize> = if reverse {
        (0..n).rev().collect()
    } else {
        (0..n).collect()
    };
    for z in planes {
        let plane: Vec<f64> = (0..n * n)
            .map(|g| {
                let (i, j) = (g % n, g / n);
                f([
                    lo + i as f64 * step,
                    lo + j as f64 * step,
                    lo + z as f64 * step,
                ])
            })
            .collect();
        ex.push_plane(z, &plane);
    }
    ex.finish()
}

fn sphere(c: [f64; 3], r: f64) -> impl Fn([f64; 3]) -> f64 {
    move |p| r - ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
}

#[test]
fn sphere_mesh_is_closed_oriented_and_its_volume_converges() {
    let r: f64 = 0.7;
    let exact = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let mut errors = Vec::new();
    for n in [12, 24, 48, 96] {
        let m = extract(sphere([0.05, -0.03, 0.02], r), -1.0, 1.0, n, n == 24);
        m.check().unwrap_or_else(|e| panic!("grid {n}: {e}"));
        assert_eq!(m.components, 1, "grid {n}");
        assert!(!m.capped);
        // Euler characteristic of a sphere: V − E + F = 2.
        let (v, f) = (m.vertices.len() as i64, m.triangles.len() as i64);
        assert_eq!(v - 3 * f / 2 + f, 2, "grid {n}");
        let vol = m.volume();
        assert!(vol > 0.0, "outward orientation gives a positive volume");
        errors.push((vol - exact).abs() / exact);
        // Every vertex on the sphere to within the grid's interpolation error.
        let h = 2.0 / (n - 1) as f64;
        for p in &m.vertices {
            let d = sphere([0.05, -0.03, 0.02], r)(*p);
            assert!(
                d.abs() < 0.1 * h,
                "grid {n}: vertex {p:?} {d} from the sphere"
            );
        }
        // Normals point away from the centre.
        for t in 0..m.triangles.len() {
            let nrm = m.normal(t);
            let a = m.vertices[m.triangles[t][0] as usize];
            let out = [a[0] - 0.05, a[1] + 0.03, a[2] - 0.02];
            assert!(nrm[0] * out[0] + nrm[1] * out[1] + nrm[2] * out[2] > 0.0);
        }
    }
    // Second-order convergence: each doubling cuts the error by well over 2.
    for w in errors.windows(2) {
        assert!(w[1] < w[0] / 2.5, "volume errors {errors:?}");
    }
    assert!(errors[3] < 2e-3, "volume errors {errors:?}");
}

#[test]
fn a_solid_cut_by_the_box_is_capped_on_the_cells_faces() {
    // A sphere of radius 1.3 about the origin in the box [-1, 1]³: cut on all six faces.
    for n in [9, 33] {
        let m = extract(sphere([0.0; 3], 1.3), -1.0, 1.0, n, false);
        m.check().unwrap();
        assert!(m.capped);
        assert_eq!(m.components, 1);
        // The caps lie on the cells' box, half a step beyond the outer points.
        let h = 2.0 / (n - 1) as f64;
        let (lo, hi) = m.bounds().unwrap();
        for a in 0..3 {
            assert!((lo[a] + 1.0 + h / 2.0).abs() < 1e-12, "{lo:?}");
            assert!((hi[a] - 1.0 - h / 2.0).abs() < 1e-12, "{hi:?}");
        }
    }
}

#[test]
fn a_full_box_is_the_box_of_cells_and_an_empty_one_has_no_triangles() {
    let n = 7;
    let m = extract(|_| 1.0, 0.0, 1.0, n, false);
    m.check().unwrap();
    assert!(m.fills_box() && m.capped);
    let h = 1.0 / (n - 1) as f64;
    // The box of cells with its edges and corners chamfered by half a cell: between the
    // inner box (side 1) and the cells' box (side 1 + h).
    let v = m.volume();
    assert!(v > 1.0 && v < (1.0 + h).powi(3), "{v}");
    assert!((m.voxel_volume() - (n as f64 * h).powi(3)).abs() < 1e-12);

    let e = extract(|_| -1.0, 0.0, 1.0, n, false);
    assert!(e.is_empty() && e.components == 0 && e.volume() == 0.0);
    // Zero and NaN are outside.
    let z = extract(|_| f64::NAN, 0.0, 1.0, n, false);
    assert!(z.is_empty());
}

#[test]
fn two_separate_solids_are_two_components() {
    let a = sphere([-0.5, 0.0, 0.0], 0.3);
    let b = sphere([0.5, 0.1, 0.0], 0.25);
    let m = extract(|p| a(p).max(b(p)), -1.0, 1.0, 81, false);
    m.check().unwrap();
    assert_eq!(m.components, 2);
    let mut v = m.component_volumes();
    v.sort_by(f64::total_cmp);
    let exact = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    assert!((v[0] - exact(0.25)).abs() / exact(0.25) < 0.02, "{v:?}");
    assert!((v[1] - exact(0.3)).abs() / exact(0.3) < 0.02, "{v:?}");
    // The files list the components one after the other.
    let ranges = m.by_component();
    assert_eq!(ranges.len(), 2);
    assert_eq!(ranges[1].end, m.triangles.len());
}

#[test]
fn a_margin_nearly_zero_at_grid_points_gives_no_degenerate_triangles() {
    // A plane through grid points: the margin is zero or ±tiny at many points.
    let m = extract(
        |p| {
            let v = 0.25 - p[2] + 1e-14 * p[0];
            let r = 0.6 - p[0].abs().max(p[1].abs());
            v.min(r)
        },
        -1.0,
        1.0,
        17,
        false,
    );
    m.check().unwrap();
    for t in 0..m.triangles.len() {
        assert!(m.area(t) > 1e-12);
    }
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = tempfile::tempdir().unwrap().keep();
    d.join(name)
}

#[test]
fn stl_ply_and_glb_read_back_with_independent_readers() {
    let m = extract(sphere([0.1, 0.0, 0.0], 0.6), -1.0, 1.0, 25, false);
    let scene = wsmap::mesh::write::Scene {
        markers: vec![
            ("A1".into(), [0.3, 0.0, 0.0]),
            ("leg base".into(), [0.0; 3]),
        ],
        cylinder: Some((0.2, 0.1, 0.4)),
    };
    // STL: stl_io reads it; its indexed mesh is closed (validate) with our triangle count.
    let stl = tmp("s.stl");
    wsmap::mesh::write::write(&stl, MeshFormat::Stl, &m, "feasible", &scene).unwrap();
    let mut f = std::fs::File::open(&stl).unwrap();
    let read = stl_io::read_stl(&mut f).unwrap();
    assert_eq!(read.faces.len(), m.triangles.len());
    assert_eq!(read.vertices.len(), m.vertices.len());
    // stl_io's check (no holes, one winding, no face under f32::EPSILON in area) in
    // millimetres, as a CAD tool imports it (its area limit is absolute).
    let mut mm = read.clone();
    mm.vertices
        .iter_mut()
        .for_each(|v| *v = stl_io::Vertex::new([v[0] * 1e3, v[1] * 1e3, v[2] * 1e3]));
    mm.validate().unwrap();
    // Its normals agree with the winding (outward).
    for face in &read.faces {
        let [a, b, c] = face.vertices.map(|i| read.vertices[i]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let d = n[0] * face.normal[0] + n[1] * face.normal[1] + n[2] * face.normal[2];
        assert!(d > 0.0);
    }

    // PLY: ply-rs reads its header and elements.
    let ply = tmp("s.ply");
    wsmap::mesh::write::write(&ply, MeshFormat::Ply, &m, "feasible", &scene).unwrap();
    let mut f = std::fs::File::open(&ply).unwrap();
    let parser = ply_rs::parser::Parser::<ply_rs::ply::DefaultElement>::new();
    let p = parser.read_ply(&mut f).unwrap();
    assert_eq!(p.payload["vertex"].len(), m.vertices.len());
    assert_eq!(p.payload["face"].len(), m.triangles.len());

    // glTF: the gltf crate reads and validates it; a node per component, marker and the
    // cylinder under the root node that turns the frame z up.
    let glb = tmp("s.glb");
    wsmap::mesh::write::write(&glb, MeshFormat::Glb, &m, "feasible", &scene).unwrap();
    let g = gltf::Gltf::from_slice(&std::fs::read(&glb).unwrap()).unwrap();
    let blob = g.blob.clone().unwrap();
    let doc = g.document;
    let names: Vec<String> = doc
        .nodes()
        .filter_map(|n| n.name().map(String::from))
        .collect();
    for want in [
        "wsmap frame (z down)",
        "feasible workspace, component 1",
        "A1",
        "leg base",
        "task cylinder",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
    }
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    let reader = prim.reader(|_| Some(&blob[..]));
    assert_eq!(reader.read_positions().unwrap().count(), m.vertices.len());
    assert_eq!(
        reader.read_indices().unwrap().into_u32().count(),
        3 * m.triangles.len()
    );
}
