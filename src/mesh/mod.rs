//! Boundary meshes of the workspaces: the isosurfaces of continuous margins (docs/MODEL.md
//! §3's limits and §4's bounds, as distances from failing: [`crate::physics::workspace_margins`])
//! extracted plane by plane as the grid is computed ([`extract::Extractor`]), written as STL,
//! PLY or glTF ([`write`]), measured by the divergence theorem ([`Mesh::volume`]).

pub mod extract;
pub mod write;

pub(crate) use extract::{cross, dot, sub};
use serde::{Deserialize, Serialize};

pub use extract::Extractor;

/// The reachable and feasible meshes of a map, built as the grid's parts arrive (from any
/// thread, in any order: each extractor uses a plane once those below it are in).
pub struct WorkspaceMeshes {
    extractors: [std::sync::Mutex<Extractor>; 2],
    plane: usize,
}

/// The workspaces meshed, in [`WorkspaceMeshes`]' order.
pub const MESHED: [&str; 2] = ["reachable", "feasible"];

impl WorkspaceMeshes {
    pub fn new(grid: &crate::workspace::grid::Grid) -> WorkspaceMeshes {
        let ex = || Extractor::new(grid.origin, grid.step, grid.dims);
        WorkspaceMeshes {
            extractors: [std::sync::Mutex::new(ex()), std::sync::Mutex::new(ex())],
            plane: grid.dims[0] * grid.dims[1],
        }
    }

    /// Points `start..` of the two margins (whole planes).
    pub fn put(&self, start: usize, margins: [&[f64]; 2]) {
        assert!(start.is_multiple_of(self.plane) && margins[0].len().is_multiple_of(self.plane));
        for (e, m) in self.extractors.iter().zip(margins) {
            let mut e = e.lock().expect("no extractor panics holding the lock");
            for (n, plane) in m.chunks(self.plane).enumerate() {
                e.push_plane(start / self.plane + n, plane);
            }
        }
    }

    pub fn finish(self) -> [Mesh; 2] {
        self.extractors
            .map(|e| e.into_inner().expect("no extractor panicked").finish())
    }
}

/// A closed triangle mesh in metres, wsmap's frame (z down), triangles wound anticlockwise
/// seen from outside (normals point out of the workspace).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// The connected component of each triangle, 0.. in order of first appearance.
    pub component: Vec<u32>,
    pub components: usize,
    /// Grid points inside the region, and all the grid's points.
    pub inside_points: u64,
    pub grid_points: u64,
    /// Volume of one grid cell, m³.
    pub cell_volume: f64,
    /// The region meets the grid's box, where the mesh is capped.
    pub capped: bool,
    /// [`Mesh::vertex_normals`], made on first use (the files and every view share them).
    normals: std::sync::OnceLock<Vec<[f64; 3]>>,
}

impl Mesh {
    /// The enclosed volume, m³: Σ over triangles of (a · (b × c)) / 6, the divergence theorem
    /// for a closed surface (taken about the first vertex, for rounding).
    pub fn volume(&self) -> f64 {
        self.component_volumes().iter().sum()
    }

    /// The enclosed volume of each connected component, m³.
    pub fn component_volumes(&self) -> Vec<f64> {
        let mut v = vec![0.0; self.components];
        let Some(&o) = self.vertices.first() else {
            return v;
        };
        for (t, &c) in self.triangles.iter().zip(&self.component) {
            let [a, b, d] = t.map(|i| sub(self.vertices[i as usize], o));
            v[c as usize] += dot(a, cross(b, d)) / 6.0;
        }
        v
    }

    /// The voxel volume: grid points inside × the cell volume, m³.
    pub fn voxel_volume(&self) -> f64 {
        self.inside_points as f64 * self.cell_volume
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Every grid point is inside: the mesh is the grid's box of cells.
    pub fn fills_box(&self) -> bool {
        self.grid_points > 0 && self.inside_points == self.grid_points
    }

    /// Checks that the mesh is closed and consistently oriented (each edge in exactly two
    /// triangles, once in each direction) and has no degenerate triangle (repeated vertex or
    /// zero area); the first failure, in words.
    pub fn check(&self) -> Result<(), String> {
        let mut directed = std::collections::HashMap::<(u32, u32), u32>::new();
        for (n, t) in self.triangles.iter().enumerate() {
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return Err(format!("triangle {n} repeats a vertex: {t:?}"));
            }
            if self.area(n) <= 0.0 {
                return Err(format!("triangle {n} has zero area"));
            }
            for e in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *directed.entry(e).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &directed {
            if n != 1 {
                return Err(format!("edge {a}→{b} appears {n} times in one direction"));
            }
            if !directed.contains_key(&(b, a)) {
                return Err(format!("edge {a}–{b} is on one triangle only (a hole)"));
            }
        }
        Ok(())
    }

    /// Area of triangle `n`, m².
    pub fn area(&self, n: usize) -> f64 {
        let [a, b, c] = self.triangles[n].map(|i| self.vertices[i as usize]);
        let x = cross(sub(b, a), sub(c, a));
        0.5 * dot(x, x).sqrt()
    }

    /// Unit outward normal of triangle `n`.
    pub fn normal(&self, n: usize) -> [f64; 3] {
        let [a, b, c] = self.triangles[n].map(|i| self.vertices[i as usize]);
        unit(cross(sub(b, a), sub(c, a)))
    }

    /// Area-weighted vertex normals (for smooth shading), computed once from the finished mesh.
    pub fn vertex_normals(&self) -> &[[f64; 3]] {
        self.normals.get_or_init(|| {
            let mut n = vec![[0.0; 3]; self.vertices.len()];
            for t in &self.triangles {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                let w = cross(sub(b, a), sub(c, a));
                for &i in t {
                    for ax in 0..3 {
                        n[i as usize][ax] += w[ax];
                    }
                }
            }
            n.into_iter().map(unit).collect()
        })
    }

    /// The axis-aligned bounds of the vertices, `None` when empty.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let first = *self.vertices.first()?;
        Some(self.vertices.iter().fold((first, first), |(lo, hi), v| {
            (
                std::array::from_fn(|a| lo[a].min(v[a])),
                std::array::from_fn(|a| hi[a].max(v[a])),
            )
        }))
    }

    /// The triangles' indices grouped by component (component 0's first), each group in the
    /// order made: the order the files list them in, one solid after another.
    pub fn by_component(&self) -> Vec<std::ops::Range<usize>> {
        let mut counts = vec![0usize; self.components];
        for &c in &self.component {
            counts[c as usize] += 1;
        }
        let mut at = 0;
        counts
            .iter()
            .map(|&n| {
                at += n;
                at - n..at
            })
            .collect()
    }

    /// The triangles in component order (see [`Mesh::by_component`]).
    pub fn sorted_triangles(&self) -> Vec<[u32; 3]> {
        let mut order: Vec<usize> = (0..self.triangles.len()).collect();
        order.sort_by_key(|&n| self.component[n]);
        order.into_iter().map(|n| self.triangles[n]).collect()
    }
}

pub(crate) fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = dot(v, v).sqrt();
    if l > 0.0 {
        v.map(|x| x / l)
    } else {
        [0.0, 0.0, -1.0]
    }
}

/// The mesh file format (`--mesh`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MeshFormat {
    /// Binary STL, one file per workspace.
    #[default]
    Stl,
    /// Binary little-endian PLY with vertex normals.
    Ply,
    /// glTF 2.0 binary: the workspace, one node per component, with the anchors and the task
    /// cylinder as separate nodes.
    Glb,
    None,
}

impl MeshFormat {
    pub fn parse(text: &str) -> crate::Result<MeshFormat> {
        match text {
            "stl" => Ok(MeshFormat::Stl),
            "ply" => Ok(MeshFormat::Ply),
            "glb" => Ok(MeshFormat::Glb),
            "none" => Ok(MeshFormat::None),
            _ => Err(crate::Error::input(format!(
                "--mesh {text}: expected stl, ply, glb or none"
            ))),
        }
    }

    pub fn extension(self) -> Option<&'static str> {
        match self {
            MeshFormat::Stl => Some("stl"),
            MeshFormat::Ply => Some("ply"),
            MeshFormat::Glb => Some("glb"),
            MeshFormat::None => None,
        }
    }

    /// Bytes per triangle in the file (about 1/2 a vertex per triangle for the indexed ones).
    pub fn bytes_per_triangle(self) -> u64 {
        match self {
            MeshFormat::Stl => 50,
            MeshFormat::Ply => 13 + 12,
            MeshFormat::Glb => 12 + 12,
            MeshFormat::None => 0,
        }
    }
}

/// What `summary.json` says of one workspace's mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshRecord {
    /// The file, `null` when none was written (empty workspace, or `--mesh none`).
    pub file: Option<String>,
    pub triangles: usize,
    pub vertices: usize,
    pub components: usize,
    /// The enclosed volume (divergence theorem), m³, and each component's.
    pub volume_m3: f64,
    pub component_volumes_m3: Vec<f64>,
    /// The grid points inside × the cell volume, m³ (the `volumes_m3` of the results).
    pub voxel_volume_m3: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl MeshRecord {
    /// The record of `mesh` of the workspace `name`, written as `file` (if any).
    pub fn of(name: &str, mesh: &Mesh, file: Option<String>) -> MeshRecord {
        let note = if mesh.is_empty() {
            Some(format!(
                "the {name} workspace is empty on this grid: no mesh file is written"
            ))
        } else if mesh.fills_box() {
            Some(format!(
                "the {name} workspace fills the grid's whole box: its mesh is the box of the \
                    grid's cells (capped on every side), not a boundary of the workspace"
            ))
        } else if mesh.capped {
            Some(format!(
                "the {name} workspace meets the grid's box: the mesh is capped there, on the \
                    faces of the grid's cells (half a step beyond the outer points)"
            ))
        } else {
            None
        };
        let component_volumes = mesh.component_volumes();
        MeshRecord {
            file: if mesh.is_empty() { None } else { file },
            triangles: mesh.triangles.len(),
            vertices: mesh.vertices.len(),
            components: mesh.components,
            volume_m3: component_volumes.iter().sum(),
            component_volumes_m3: component_volumes,
            voxel_volume_m3: mesh.voxel_volume(),
            note,
        }
    }
}
