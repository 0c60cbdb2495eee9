//! The map's 3-D outputs: the boundary meshes of the reachable and feasible workspaces
//! (`reachable.stl`, `feasible.stl`, or `.ply` / `.glb`), their volumes by the divergence
//! theorem beside the voxel volumes, and `view_3d.png` (plus `--views N` orbiting views) —
//! for the seed robot and for a general cable robot alike.

use crate::error::{Error, Result};
use crate::io::outdir::OutputDir;
use crate::mesh::write::Scene;
use crate::mesh::{Mesh, MeshFormat, MeshRecord, MESHED};
use crate::render::view3d::{rasterize, render_view, Camera, Scene3d, ISO_AZIMUTH_DEG, VIEW_SIZE};
use serde::{Deserialize, Serialize};

/// The most orbiting views `--views` may ask for.
pub const MAX_VIEWS: usize = 360;

/// Triangles per grid point of a cross-section the size estimate allows for: a workspace's
/// surface crosses about 4 n² cubes of an n³ grid for a compact solid, each cut into about 4
/// triangles; the estimate takes 12 n² triangles per mesh (twice that for a ragged one).
const TRIANGLES_PER_PLANE_POINT: u64 = 24;
/// Bytes of one view PNG, generously.
const VIEW_PNG_BYTES: u64 = 2 << 20;

/// Bytes the 3-D outputs of an n³ map need on disk (both meshes and the views), estimated
/// before any work (see [`super::check_resources`]).
pub fn file_bytes(n: usize, format: MeshFormat, views: usize) -> u64 {
    let triangles = TRIANGLES_PER_PLANE_POINT * (n as u64).pow(2);
    2 * triangles * format.bytes_per_triangle() + (1 + views as u64) * VIEW_PNG_BYTES
}

/// `--views N`: N orbiting views besides `view_3d.png`.
pub fn check_views(views: usize) -> Result<()> {
    if views > MAX_VIEWS {
        return Err(Error::input(format!(
            "--views {views}: at most {MAX_VIEWS} views (one a degree)"
        )));
    }
    Ok(())
}

/// What `summary.json` says of the 3-D outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolidRecord {
    pub format: MeshFormat,
    pub reachable: MeshRecord,
    pub feasible: MeshRecord,
    /// The view images (`view_3d.png`, then `view_3d_000.png` …) and their azimuths, degrees.
    pub views: Vec<String>,
    pub view_azimuths_deg: Vec<f64>,
    /// What drew the views' surfaces: wgpu's render pipeline on the map's GPU, or the CPU
    /// rasterizer.
    pub view_renderer: String,
    pub note: String,
}

/// The volumes by the divergence theorem, beside `volumes_m3` (the voxel volumes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshVolumes {
    pub reachable: f64,
    pub feasible: f64,
}

/// What the meshes and the view show besides the workspaces.
pub struct Extras {
    pub anchors: Vec<(String, [f64; 3])>,
    pub leg_base: Option<[f64; 3]>,
    pub cylinder: Option<(f64, f64, f64)>,
    pub base_circle: Option<f64>,
    pub frame: ([f64; 3], [f64; 3]),
    pub title: String,
    /// The required acceleration, in words (`5 g`).
    pub accel: String,
}

/// Writes the meshes (unless `format` is none, or a workspace is empty: then a note) and the
/// views into `out`; the record for `summary.json`.
pub fn write(
    be: &mut dyn crate::backend::Backend,
    out: &OutputDir,
    format: MeshFormat,
    views: usize,
    meshes: &[Mesh; 2],
    extras: &Extras,
) -> Result<(SolidRecord, MeshVolumes)> {
    let mut markers = extras.anchors.clone();
    markers.extend(extras.leg_base.map(|p| ("leg base".to_string(), p)));
    let scene = Scene {
        markers,
        cylinder: extras.cylinder,
    };
    let files_of = |name: &str| format.extension().map(|ext| format!("{name}.{ext}"));
    // The mesh files are written on a thread of their own while the views are drawn.
    let write_meshes = || -> Result<()> {
        for (name, mesh) in MESHED.iter().zip(meshes) {
            if let (Some(f), false) = (files_of(name), mesh.is_empty()) {
                crate::mesh::write::write(&out.file(&f), format, mesh, name, &scene)?;
            }
        }
        Ok(())
    };
    let mut records: Vec<MeshRecord> = MESHED
        .iter()
        .zip(meshes)
        .map(|(name, mesh)| MeshRecord::of(name, mesh, files_of(name)))
        .collect();
    let [reachable, feasible] = meshes;
    let view = Scene3d {
        solid: feasible,
        glass: reachable,
        solid_label: format!("feasible (a = {})", extras.accel),
        glass_label: "reachable".into(),
        cylinder: extras.cylinder,
        base_circle: extras.base_circle,
        anchors: extras.anchors.clone(),
        leg_base: extras.leg_base,
        frame: extras.frame,
        title: extras.title.clone(),
    };
    let mut files = Vec::new();
    let mut azimuths = Vec::new();
    let gpu_name = (be.info().kind == crate::backend::BackendKind::Gpu).then(|| be.info().name);
    // A GPU whose render pipeline fails (a mesh beyond its buffer limits) leaves the view to
    // the CPU rasterizer, said on stderr and in the summary.
    let mut gpu_failed: Option<String> = None;
    let mut raster = |s: &Scene3d, c: &Camera, size: (usize, usize)| {
        if gpu_failed.is_none() {
            match be.rasterize_view(s, c, size) {
                Some(Ok(l)) => return Ok(l),
                Some(Err(e)) => {
                    eprintln!("wsmap: warning: view_3d.png: {e}; drawn by the CPU rasterizer");
                    gpu_failed = Some(e.to_string());
                }
                None => {}
            }
        }
        Ok(rasterize(s, c, size))
    };
    let mut draw = |file: String, az: f64| -> Result<()> {
        let rgb = render_view(&view, az, &mut raster)?;
        crate::render::save_png(&out.file(&file), &rgb, VIEW_SIZE)?;
        files.push(file);
        azimuths.push(az);
        Ok(())
    };
    std::thread::scope(|s| -> Result<()> {
        let meshes_written = s.spawn(write_meshes);
        draw("view_3d.png".into(), ISO_AZIMUTH_DEG)?;
        for i in 0..views {
            draw(
                format!("view_3d_{i:03}.png"),
                ISO_AZIMUTH_DEG + 360.0 * i as f64 / views as f64,
            )?;
        }
        meshes_written.join().expect("no mesh writer panics")
    })?;
    let renderer = match (gpu_name, gpu_failed) {
        (Some(_), Some(e)) => format!("CPU rasterizer (the GPU's render pipeline failed: {e})"),
        (Some(name), None) => format!("wgpu render pipeline (offscreen) on {name}"),
        (None, _) => "CPU rasterizer".to_string(),
    };
    let [r, f] = [records.remove(0), records.remove(0)];
    let volumes = MeshVolumes {
        reachable: r.volume_m3,
        feasible: f.volume_m3,
    };
    Ok((
        SolidRecord {
            format,
            reachable: r,
            feasible: f,
            views: files,
            view_azimuths_deg: azimuths,
            view_renderer: renderer,
            note: "the isosurfaces of the continuous margins (docs/MODEL.md §3), \
                between grid \
                points where a margin crosses zero; closed (capped on the faces \
                of the grid's cells where a workspace meets the box), outward, \
                one connected component after another; metres, wsmap's frame (z \
                down): (x, y, z) → (x, −y, −z) turns it z up; volume_m3 by the \
                divergence theorem, voxel_volume_m3 = points inside × cell volume"
                .into(),
        },
        volumes,
    ))
}
