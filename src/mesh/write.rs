//! The mesh files: binary STL, binary little-endian PLY and glTF 2.0 binary (`.glb`), all in
//! metres in wsmap's frame (z down; the `.glb`'s root node turns it z up for viewers). Each
//! lists its triangles one connected component after another.

use super::{Mesh, MeshFormat};
use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// What the `.glb` carries besides the workspace: the anchors (winch points), the leg's base
/// and the task cylinder, each a node of its own.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Named points (`A1` …, `leg base`), m.
    pub markers: Vec<(String, [f64; 3])>,
    /// The task cylinder: radius, top z and bottom z (z down), m; axis on z.
    pub cylinder: Option<(f64, f64, f64)>,
}

/// Writes `mesh` as `format` to `path` (`name` goes into the file's header or node names).
/// STL and PLY are streamed to the file (no second copy of the mesh in memory); the `.glb`'s
/// binary chunk is assembled first (its header states the lengths).
pub fn write(
    path: &Path,
    format: MeshFormat,
    mesh: &Mesh,
    name: &str,
    scene: &Scene,
) -> Result<()> {
    if format == MeshFormat::None {
        return Ok(());
    }
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut f = std::io::BufWriter::with_capacity(1 << 20, file);
    match format {
        MeshFormat::Stl => stl(&mut f, mesh, name),
        MeshFormat::Ply => ply(&mut f, mesh, name),
        _ => f.write_all(&glb(mesh, name, scene)),
    }
    .and_then(|()| f.flush())
    .map_err(|e| Error::io(path, e))
}

fn f32s(out: &mut Vec<u8>, v: [f64; 3]) {
    for x in v {
        out.extend_from_slice(&(x as f32).to_le_bytes());
    }
}

fn put_f32s(out: &mut impl Write, v: [f64; 3]) -> std::io::Result<()> {
    for x in v {
        out.write_all(&(x as f32).to_le_bytes())?;
    }
    Ok(())
}

/// Binary STL: an 80-byte header (not starting with `solid`, which would read as ASCII), the
/// triangle count, and per triangle its normal, three corners and a zero attribute.
pub fn stl(out: &mut impl Write, mesh: &Mesh, name: &str) -> std::io::Result<()> {
    let tris = mesh.sorted_triangles();
    let mut head = format!("wsmap {name} workspace, metres, z down").into_bytes();
    head.resize(80, b' ');
    out.write_all(&head)?;
    out.write_all(&(tris.len() as u32).to_le_bytes())?;
    for t in &tris {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        put_f32s(
            out,
            super::unit(super::cross(super::sub(b, a), super::sub(c, a))),
        )?;
        for p in [a, b, c] {
            put_f32s(out, p)?;
        }
        out.write_all(&0u16.to_le_bytes())?;
    }
    Ok(())
}

/// Binary little-endian PLY with vertex normals.
pub fn ply(out: &mut impl Write, mesh: &Mesh, name: &str) -> std::io::Result<()> {
    let tris = mesh.sorted_triangles();
    let head = format!(
        "ply\nformat binary_little_endian 1.0\ncomment wsmap {name} \
            workspace, metres, z down, \
            {} connected components\nelement vertex {}\nproperty float \
            x\nproperty float y\nproperty float z\nproperty float \
            nx\nproperty float ny\nproperty float nz\nelement face \
            {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.components,
        mesh.vertices.len(),
        tris.len()
    );
    out.write_all(head.as_bytes())?;
    for (p, n) in mesh.vertices.iter().zip(mesh.vertex_normals()) {
        put_f32s(out, *p)?;
        put_f32s(out, *n)?;
    }
    for t in &tris {
        out.write_all(&[3])?;
        for i in t {
            out.write_all(&(*i as i32).to_le_bytes())?;
        }
    }
    Ok(())
}

/// Geometry gathered into one binary buffer: views and accessors as glTF lists them.
#[derive(Default)]
struct GlbBuffer {
    bin: Vec<u8>,
    views: Vec<serde_json::Value>,
    accessors: Vec<serde_json::Value>,
}

impl GlbBuffer {
    /// A VEC3 float accessor of `v` (with the min/max glTF requires of positions).
    fn vec3(&mut self, v: &[[f64; 3]]) -> usize {
        let at = self.bin.len();
        for p in v {
            f32s(&mut self.bin, *p);
        }
        let (lo, hi) = v.iter().fold(
            ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            |(lo, hi), p| {
                (
                    std::array::from_fn(|a| lo[a].min(p[a] as f32)),
                    std::array::from_fn(|a| hi[a].max(p[a] as f32)),
                )
            },
        );
        self.views.push(serde_json::json!({
            "buffer": 0, "byteOffset": at, "byteLength": 12 * v.len(), "target": 34962
        }));
        self.accessors.push(serde_json::json!({
            "bufferView": self.views.len() - 1, "componentType": 5126, "count": v.len(),
            "type": "VEC3", "min": lo, "max": hi
        }));
        self.accessors.len() - 1
    }

    /// A SCALAR u32 index accessor.
    fn indices(&mut self, tris: &[[u32; 3]]) -> usize {
        let at = self.bin.len();
        for t in tris {
            for i in t {
                self.bin.extend_from_slice(&i.to_le_bytes());
            }
        }
        self.views.push(serde_json::json!({
            "buffer": 0, "byteOffset": at, "byteLength": 12 * tris.len(), "target": 34963
        }));
        self.accessors.push(serde_json::json!({
            "bufferView": self.views.len() - 1, "componentType": 5125,
            "count": 3 * tris.len(), "type": "SCALAR"
        }));
        self.accessors.len() - 1
    }
}

/// glTF 2.0 binary: a root node `wsmap frame (z down)` turning wsmap's frame z up (+90° about
/// x: glTF's y is wsmap's −z), under it one node per connected component of the workspace,
/// one per marker (a small octahedron) and one for the task cylinder.
pub fn glb(mesh: &Mesh, name: &str, scene: &Scene) -> Vec<u8> {
    use serde_json::json;
    let mut buf = GlbBuffer::default();
    let mut meshes = Vec::new();
    let mut nodes = vec![json!({})];
    let mut children = Vec::new();
    let materials = json!([
        {"name": format!("{name} workspace"), "pbrMetallicRoughness":
            {"baseColorFactor": [0.2, 0.55, 0.85, 1.0], "metallicFactor": 0.0},
            "doubleSided": false},
        {"name": "task cylinder", "pbrMetallicRoughness":
            {"baseColorFactor": [0.95, 0.6, 0.1, 0.5], "metallicFactor": 0.0},
            "alphaMode": "BLEND", "doubleSided": true},
        {"name": "markers", "pbrMetallicRoughness":
            {"baseColorFactor": [0.8, 0.1, 0.1, 1.0], "metallicFactor": 0.0}}
    ]);
    if !mesh.is_empty() {
        let pos = buf.vec3(&mesh.vertices);
        let nor = buf.vec3(mesh.vertex_normals());
        let sorted = mesh.sorted_triangles();
        for (c, range) in mesh.by_component().into_iter().enumerate() {
            let idx = buf.indices(&sorted[range]);
            meshes.push(
                json!({"name": format!("{name} component {}", c + 1), "primitives": [
                    {"attributes": {"POSITION": pos, "NORMAL": nor}, "indices": idx, "material": 0}
                ]}),
            );
            nodes.push(json!({"name": format!("{name} workspace, component \
                {}", c + 1), "mesh": meshes.len() - 1}));
            children.push(nodes.len() - 1);
        }
    }
    if let Some((r, top, bottom)) = scene.cylinder {
        let (v, t) = cylinder_mesh(r, top, bottom, 64);
        let pos = buf.vec3(&v);
        let idx = buf.indices(&t);
        meshes.push(json!({"name": "task cylinder", "primitives": [
            {"attributes": {"POSITION": pos}, "indices": idx, "material": 1}]}));
        nodes.push(json!({"name": "task cylinder", "mesh": meshes.len() - 1}));
        children.push(nodes.len() - 1);
    }
    if !scene.markers.is_empty() {
        let size = mesh
            .bounds()
            .map(|(lo, hi)| (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max) * 0.015)
            .unwrap_or(0.01)
            .max(1e-3);
        let (v, t) = octahedron(size);
        let pos = buf.vec3(&v);
        let idx = buf.indices(&t);
        meshes.push(json!({"name": "marker", "primitives": [
            {"attributes": {"POSITION": pos}, "indices": idx, "material": 2}]}));
        let marker = meshes.len() - 1;
        for (label, p) in &scene.markers {
            nodes.push(json!({"name": label, "mesh": marker, "translation": p.map(|x| x as f32)}));
            children.push(nodes.len() - 1);
        }
    }
    let h = std::f64::consts::FRAC_1_SQRT_2;
    nodes[0] =
        json!({"name": "wsmap frame (z down)", "rotation": [h, 0.0, 0.0, h], "children": children});
    while !buf.bin.len().is_multiple_of(4) {
        buf.bin.push(0);
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": format!("wsmap {}", env!("CARGO_PKG_VERSION")),
                  "extras": {"units": "metres", "frame": "wsmap's (z down); the root node turns \
                      it z up"}},
        "scene": 0,
        "scenes": [{"name": format!("wsmap {name} workspace"), "nodes": [0]}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "buffers": [{"byteLength": buf.bin.len()}],
        "bufferViews": buf.views,
        "accessors": buf.accessors,
    });
    let mut text = serde_json::to_vec(&doc).expect("a JSON value serialises");
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + buf.bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(buf.bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&buf.bin);
    out
}

/// A closed cylinder about the z axis from z = `top` to `bottom`, `n` sides, outward.
pub fn cylinder_mesh(r: f64, top: f64, bottom: f64, n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut v = vec![[0.0, 0.0, top], [0.0, 0.0, bottom]];
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        let (s, c) = a.sin_cos();
        v.push([r * c, r * s, top]);
        v.push([r * c, r * s, bottom]);
    }
    let mut t = Vec::new();
    let ring = |i: usize| (2 + 2 * (i % n)) as u32;
    for i in 0..n {
        let (a, b) = (ring(i), ring(i + 1));
        // z points down: the top cap faces −z, the bottom +z; sides outward.
        t.push([0, b, a]);
        t.push([1, a + 1, b + 1]);
        t.push([a, b, a + 1]);
        t.push([b, b + 1, a + 1]);
    }
    orient_outward(&v, &mut t);
    (v, t)
}

/// An octahedron of half-diagonal `s` about the origin.
fn octahedron(s: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let v = vec![
        [s, 0.0, 0.0],
        [-s, 0.0, 0.0],
        [0.0, s, 0.0],
        [0.0, -s, 0.0],
        [0.0, 0.0, s],
        [0.0, 0.0, -s],
    ];
    let mut t = Vec::new();
    for x in [0u32, 1] {
        for y in [2u32, 3] {
            for z in [4u32, 5] {
                t.push([x, y, z]);
            }
        }
    }
    orient_outward(&v, &mut t);
    (v, t)
}

/// Winds each triangle of a convex solid so that its normal points away from the centroid.
fn orient_outward(v: &[[f64; 3]], t: &mut [[u32; 3]]) {
    let n = v.len() as f64;
    let c: [f64; 3] = std::array::from_fn(|a| v.iter().map(|p| p[a]).sum::<f64>() / n);
    for tri in t.iter_mut() {
        let [a, b, d] = tri.map(|i| v[i as usize]);
        let nrm = super::cross(super::sub(b, a), super::sub(d, a));
        if super::dot(nrm, super::sub(a, c)) < 0.0 {
            tri.swap(1, 2);
        }
    }
}
