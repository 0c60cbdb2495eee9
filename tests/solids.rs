//! The map's 3-D outputs as a user gets them: the boundary meshes (read back by stl_io, held
//! against the voxel volumes at 128³), `--mesh ply|glb|none`, `--views N`, an empty and a
//! box-filling workspace, and `view_3d.png` read back (its colours, legend and markers) — drawn
//! by wgpu's render pipeline on the GPU (lavapipe in CI) and by the CPU rasterizer, the same
//! picture.

mod common;
use common::{ok, refused, wsmap};
use std::path::Path;

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

fn stl_triangles(path: &Path) -> stl_io::IndexedMesh {
    let mut f = std::fs::File::open(path).unwrap();
    stl_io::read_stl(&mut f).unwrap()
}

/// The main job at 128³ (the README's default grid): both meshes closed and oriented (stl_io's
/// check, in millimetres), their volumes by the divergence theorem within 1 % of the voxel
/// volumes (0.3 % and 0.7 % here; the voxel volume's own error shrinks as 1/n).
#[test]
fn main_job_meshes_are_closed_and_agree_with_the_voxel_volumes_at_128() {
    let tmp = tempfile::tempdir().unwrap();
    ok(&wsmap(
        &[
            "--k",
            "1300",
            "--ls",
            "0.6",
            "--backend",
            "cpu",
            "--slice-res",
            "16",
        ],
        tmp.path(),
    ));
    let dir = tmp.path().join("outputs/k1300_ls0.6");
    let s = summary(&dir);
    let r = &s["results"];
    for name in ["reachable", "feasible"] {
        let m = &r["meshes"][name];
        assert_eq!(m["file"], format!("{name}.stl"));
        let voxel = r["volumes_m3"][name].as_f64().unwrap();
        let mesh = r["mesh_volumes_m3"][name].as_f64().unwrap();
        assert_eq!(m["voxel_volume_m3"].as_f64().unwrap(), voxel);
        assert!(
            ((mesh - voxel) / voxel).abs() < 0.01,
            "{name}: mesh {mesh} voxel {voxel}"
        );
        assert_eq!(m["components"], 1, "{name}");
        let read = stl_triangles(&dir.join(format!("{name}.stl")));
        assert_eq!(read.faces.len() as u64, m["triangles"].as_u64().unwrap());
        let mut mm = read.clone();
        for v in mm.vertices.iter_mut() {
            *v = stl_io::Vertex::new([v[0] * 1e3, v[1] * 1e3, v[2] * 1e3]);
        }
        mm.validate().unwrap();
        // Read back, the STL's own volume (f32 corners) is the summary's.
        let vol: f64 = read
            .faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.vertices.map(|i| read.vertices[i].0.map(f64::from));
                (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]))
                    / 6.0
            })
            .sum();
        assert!(
            ((vol - mesh) / mesh).abs() < 1e-5,
            "{name}: {vol} vs {mesh}"
        );
    }
    assert_eq!(r["meshes"]["views"][0], "view_3d.png");
    assert_eq!(r["meshes"]["view_renderer"], "CPU rasterizer");
}

#[test]
fn mesh_formats_views_and_none() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], out: &str| {
        let mut a = vec![
            "--grid",
            "24",
            "--slice-res",
            "16",
            "--backend",
            "cpu",
            "-o",
            out,
        ];
        a.extend_from_slice(extra);
        ok(&wsmap(&a, tmp.path()));
        tmp.path().join(out)
    };
    let ply = run(&["--mesh", "ply"], "ply");
    let mut f = std::fs::File::open(ply.join("feasible.ply")).unwrap();
    let p = ply_rs::parser::Parser::<ply_rs::ply::DefaultElement>::new()
        .read_ply(&mut f)
        .unwrap();
    let s = summary(&ply);
    assert_eq!(
        p.payload["face"].len() as u64,
        s["results"]["meshes"]["feasible"]["triangles"]
            .as_u64()
            .unwrap()
    );
    let glb = run(&["--mesh", "glb", "--views", "3"], "glb");
    let g = gltf::Gltf::from_slice(&std::fs::read(glb.join("reachable.glb")).unwrap()).unwrap();
    let names: Vec<&str> = g.document.nodes().filter_map(|n| n.name()).collect();
    for want in ["B1", "B2", "B3", "leg base", "task cylinder"] {
        assert!(names.contains(&want), "{want} not in {names:?}");
    }
    let s = summary(&glb);
    assert_eq!(
        s["results"]["meshes"]["views"],
        serde_json::json!([
            "view_3d.png",
            "view_3d_000.png",
            "view_3d_001.png",
            "view_3d_002.png"
        ])
    );
    assert_eq!(
        s["results"]["meshes"]["view_azimuths_deg"],
        serde_json::json!([45.0, 45.0, 165.0, 285.0])
    );
    for v in ["view_3d_000.png", "view_3d_001.png", "view_3d_002.png"] {
        assert!(glb.join(v).is_file());
    }
    let none = run(&["--mesh", "none"], "none");
    let files = common::entries(&none);
    assert!(!files.iter().any(|f| f.ends_with(".stl")), "{files:?}");
    assert!(files.contains(&"view_3d.png".to_string()));
    let s = summary(&none);
    assert!(s["results"]["meshes"]["feasible"]["file"].is_null());
    assert!(
        s["results"]["mesh_volumes_m3"]["feasible"]
            .as_f64()
            .unwrap()
            > 0.0
    );

    refused(
        &wsmap(&["--mesh", "obj"], tmp.path()),
        "--mesh obj: expected stl, ply, glb or none",
    );
    refused(
        &wsmap(&["--views", "361"], tmp.path()),
        "--views 361: at most 360",
    );
    assert!(!tmp.path().join("outputs").exists());
}

#[test]
fn an_empty_workspace_writes_no_mesh_and_a_full_box_is_capped() {
    let tmp = tempfile::tempdir().unwrap();
    // 1000 g is feasible nowhere.
    ok(&wsmap(
        &[
            "--grid",
            "16",
            "--slice-res",
            "16",
            "--backend",
            "cpu",
            "--accel",
            "1000g",
            "-o",
            "e",
        ],
        tmp.path(),
    ));
    let dir = tmp.path().join("e");
    assert!(!dir.join("feasible.stl").exists());
    assert!(dir.join("reachable.stl").exists());
    let s = summary(&dir);
    let f = &s["results"]["meshes"]["feasible"];
    assert!(f["file"].is_null());
    assert_eq!(f["triangles"], 0);
    assert!(f["note"]
        .as_str()
        .unwrap()
        .contains("feasible workspace is empty"));
    // A box well inside the reachable workspace: every point reachable, the mesh the box of
    // cells, said so.
    ok(&wsmap(
        &[
            "--grid",
            "9",
            "--slice-res",
            "16",
            "--backend",
            "cpu",
            "--box",
            "-0.05,0.05,-0.05,0.05,0.75,0.85",
            "-o",
            "b",
        ],
        tmp.path(),
    ));
    let s = summary(&tmp.path().join("b"));
    let r = &s["results"]["meshes"]["reachable"];
    assert!(
        r["note"]
            .as_str()
            .unwrap()
            .contains("fills the grid's whole box"),
        "{r}"
    );
    let read = stl_triangles(&tmp.path().join("b/reachable.stl"));
    let (lo, hi) = read
        .vertices
        .iter()
        .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), v| {
            (
                std::array::from_fn(|a| lo[a].min(v[a])),
                std::array::from_fn(|a| hi[a].max(v[a])),
            )
        });
    // Capped on the cells' faces: half a step (0.0125 / 2 m) beyond the outer points.
    assert!(
        (lo[0] + 0.05625).abs() < 1e-6
            && (hi[0] - 0.05625).abs() < 1e-6
            && (lo[2] - 0.74375).abs() < 1e-6,
        "{lo:?} {hi:?}"
    );
}

/// A general robot's map gets meshes and a view too (the cable camera, whose reachable
/// workspace meets the box's sides).
#[test]
fn a_general_robot_map_has_meshes_and_a_view() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/cable_camera.toml");
    ok(&wsmap(
        &[
            "--config",
            cfg,
            "--grid",
            "24",
            "--slice-res",
            "16",
            "--backend",
            "cpu",
            "--box",
            "-2,2,-1.5,1.5,0.05,3",
            "-o",
            "g",
        ],
        tmp.path(),
    ));
    let dir = tmp.path().join("g");
    let s = summary(&dir);
    for name in ["reachable", "feasible"] {
        let m = &s["results"]["meshes"][name];
        let read = stl_triangles(&dir.join(format!("{name}.stl")));
        assert_eq!(read.faces.len() as u64, m["triangles"].as_u64().unwrap());
        let voxel = s["results"]["volumes_m3"][name].as_f64().unwrap();
        let mesh = s["results"]["mesh_volumes_m3"][name].as_f64().unwrap();
        assert!(
            ((mesh - voxel) / voxel).abs() < 0.1,
            "{name}: {mesh} {voxel}"
        );
    }
    assert!(dir.join("view_3d.png").is_file());
}

/// The PNG read back: the size, the feasible surface's green and the reachable one's
/// translucent orange in the picture, the legend's swatches at their places, the winch points'
/// red markers where the camera projects them, and text in the title band.
fn check_view_png(path: &Path) {
    use wsmap::render::colormap::CATEGORY_COLOURS;
    let img = image::open(path).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), wsmap::render::view3d::VIEW_SIZE);
    let px = |x: u32, y: u32| img.get_pixel(x, y).0;
    let (mut green, mut orange) = (0, 0);
    for p in img.pixels() {
        let [r, g, b] = p.0.map(i32::from);
        if g > r + 40 && g > b + 20 {
            green += 1;
        }
        if r > g + 20 && g > b + 20 && r > 150 {
            orange += 1;
        }
    }
    assert!(green > 20_000, "feasible surface: {green} green pixels");
    assert!(orange > 5_000, "reachable surface: {orange} orange pixels");
    // Legend swatches (view3d's layout: x = width − 230, rows 30 px apart from y = 110).
    let lx = wsmap::render::view3d::VIEW_SIZE.0 - 230;
    assert_eq!(px(lx + 12, 119), CATEGORY_COLOURS[2]);
    let glass = px(lx + 12, 149);
    assert!(glass[0] > glass[1] && glass[1] > glass[2], "{glass:?}");
    // Dark text in the title band and in the legend's label column.
    let dark = |x0: u32, y0: u32, x1: u32, y1: u32| {
        (x0..x1)
            .flat_map(|x| (y0..y1).map(move |y| (x, y)))
            .filter(|&(x, y)| px(x, y).iter().all(|&c| c < 90))
            .count()
    };
    assert!(dark(20, 10, 500, 34) > 300, "title");
    assert!(dark(lx + 32, 110, lx + 220, 300) > 300, "legend labels");
}

#[test]
fn view_3d_png_shows_the_workspaces_legend_and_markers() {
    let tmp = tempfile::tempdir().unwrap();
    ok(&wsmap(
        &[
            "--grid",
            "48",
            "--slice-res",
            "16",
            "--backend",
            "cpu",
            "-o",
            "v",
        ],
        tmp.path(),
    ));
    let path = tmp.path().join("v/view_3d.png");
    check_view_png(&path);
    // The winch points' red markers (three, and the legend's).
    let img = image::open(&path).unwrap().to_rgb8();
    let red = img
        .pixels()
        .filter(|p| p.0[0] > 180 && p.0[1] < 60 && p.0[2] < 70)
        .count();
    assert!(
        red > 3 * 50,
        "three winch markers and the legend's: {red} red pixels"
    );
}

/// The same picture from wgpu's render pipeline (lavapipe in CI) as from the CPU rasterizer.
#[test]
fn gpu_and_cpu_draw_the_same_view() {
    let Some(_) = common::gpu_or_skip("the 3-D view's render pipeline") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    for b in ["cpu", "gpu"] {
        ok(&wsmap(
            &["--grid", "40", "--slice-res", "16", "--backend", b, "-o", b],
            tmp.path(),
        ));
    }
    let s = summary(&tmp.path().join("gpu"));
    assert!(s["results"]["meshes"]["view_renderer"]
        .as_str()
        .unwrap()
        .starts_with("wgpu render pipeline"));
    check_view_png(&tmp.path().join("gpu/view_3d.png"));
    let a = image::open(tmp.path().join("cpu/view_3d.png"))
        .unwrap()
        .to_rgb8();
    let b = image::open(tmp.path().join("gpu/view_3d.png"))
        .unwrap()
        .to_rgb8();
    let differ = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| {
            p.0.iter()
                .zip(q.0)
                .any(|(&x, y)| (x as i32 - y as i32).abs() > 24)
        })
        .count();
    let total = (a.width() * a.height()) as usize;
    assert!(
        differ * 100 < total,
        "{differ} of {total} pixels differ by more than 24 levels"
    );
}
