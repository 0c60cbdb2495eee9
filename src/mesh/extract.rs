//! Marching tetrahedra over a margin field streamed plane by plane: the surface where the
//! margin crosses zero, placed between grid points by linear interpolation, closed where the
//! region meets the grid's box, oriented outward.
//!
//! Each cube of eight neighbouring grid points is cut into the six tetrahedra of its main
//! diagonal (Kuhn's triangulation: every cube the same way, so the faces of neighbouring cubes
//! are cut alike and the pieces of surface meet edge to edge). A tetrahedron whose four corners
//! do not share a sign holds one triangle (one corner apart from three) or two (two and two).
//! A vertex is one edge's crossing, made once and shared by every tetrahedron around that
//! edge, so the surface is closed by construction: each of its edges lies in one face shared
//! by exactly two tetrahedra.
//!
//! The grid is surrounded by a layer of points outside the region (the *pad*); an edge from a
//! pad point to an inside grid point is crossed at its midpoint, which is always on the face
//! of the grid's cells (half a step beyond the outer points: the box whose cells the voxel
//! volume counts), so the workspace is capped there.
//!
//! Memory: two planes of values and their edges' vertex numbers, plus the surface itself.

use super::Mesh;
use crate::physics::MARGIN_CEILING;

/// Crossings are kept at least this fraction of an edge from its ends, so that no two vertices
/// of a triangle coincide (no degenerate triangles, none thinner than about 1 % of a cell even
/// in f32) when a margin is nearly zero at a grid point; the surface moves by at most 1 % of a
/// step there.
const END_GAP: f64 = 1e-2;

/// Marker of a pad point (outside the region, and not a grid point).
const PAD: f64 = f64::NEG_INFINITY;

/// The six tetrahedra of a cube, each as four corner masks (bit 0: +x, bit 1: +y, bit 2: +z)
/// along a monotone path from corner 0 to corner 7.
const TETS: [[u8; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];

/// The triangles of one tetrahedron for one pattern of inside corners: up to two, each as the
/// three edges (inside corner, outside corner) its vertices lie on, wound outward.
#[derive(Clone, Copy, Default)]
struct Case {
    n: usize,
    tris: [[(u8, u8); 3]; 2],
}

/// [`Case`]s by tetrahedron and pattern (bit b: corner b of the tetrahedron inside). The
/// winding is topological: a triangle cut from a tetrahedron keeps its orientation for every
/// position of its vertices along their edges (an affine map of the unit case, whose normal's
/// component along the inside-to-outside direction is a sum of positive terms), so it is
/// worked out once, with the vertices at the edges' midpoints.
fn cases() -> &'static [[Case; 16]; 6] {
    static CASES: std::sync::OnceLock<[[Case; 16]; 6]> = std::sync::OnceLock::new();
    CASES.get_or_init(|| {
        std::array::from_fn(|t| {
            std::array::from_fn(|mask| {
                let tet = TETS[t];
                let i: Vec<u8> = (0..4)
                    .filter(|b| mask >> b & 1 == 1)
                    .map(|b| tet[b])
                    .collect();
                let o: Vec<u8> = (0..4)
                    .filter(|b| mask >> b & 1 == 0)
                    .map(|b| tet[b])
                    .collect();
                let mut c = Case::default();
                let tris: Vec<[(u8, u8); 3]> = match i.len() {
                    1 => vec![[(i[0], o[0]), (i[0], o[1]), (i[0], o[2])]],
                    3 => vec![[(i[0], o[0]), (i[1], o[0]), (i[2], o[0])]],
                    2 => {
                        let q = [(i[0], o[0]), (i[0], o[1]), (i[1], o[1]), (i[1], o[0])];
                        vec![[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
                    }
                    _ => vec![],
                };
                let corner =
                    |m: u8| -> [f64; 3] { std::array::from_fn(|a| f64::from((m >> a) & 1)) };
                let centre = |cs: &[u8]| -> [f64; 3] {
                    std::array::from_fn(|a| {
                        cs.iter().map(|&m| corner(m)[a]).sum::<f64>() / cs.len() as f64
                    })
                };
                let out_dir = sub(centre(&o), centre(&i));
                for (n, tri) in tris.into_iter().enumerate() {
                    let p = tri.map(|(a, b)| {
                        let (pa, pb) = (corner(a), corner(b));
                        std::array::from_fn(|x| 0.5 * (pa[x] + pb[x]))
                    });
                    let nrm = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                    c.tris[n] = if dot(nrm, out_dir) > 0.0 {
                        tri
                    } else {
                        [tri[0], tri[2], tri[1]]
                    };
                    c.n = n + 1;
                }
                c
            })
        })
    })
}

/// An edge's slot that holds no vertex yet.
const NONE: u32 = u32::MAX;
/// The edge arrays: in the lower plane, in the upper plane, across the layer.
const LOWER: usize = 0;
const UPPER: usize = 1;
const CROSS: usize = 2;

/// The streaming extractor: planes z = 0, 1, … of the margin (x fastest) go in through
/// [`Extractor::push_plane`] in any order; each is used as soon as the planes below it are
/// in, and [`Extractor::finish`] returns the mesh.
pub struct Extractor {
    origin: [f64; 3],
    step: [f64; 3],
    dims: [usize; 3],
    /// Padded plane size: (nx + 2) × (ny + 2).
    px: usize,
    py: usize,
    /// The padded plane below the next layer (values) and its in-plane edges' vertices
    /// (x, y and xy diagonal).
    lower: Vec<f64>,
    lower_edges: Vec<u32>,
    upper_edges: Vec<u32>,
    cross_edges: Vec<u32>,
    /// The slots of each edge array that hold a vertex (reset before the array is reused).
    touched: [Vec<u32>; 3],
    /// 1 where the lower plane's point is inside, and whether each row has such a point.
    lower_in: Vec<u8>,
    lower_rows: Vec<bool>,
    /// Padded index of `lower` (0 is the pad below z = 0).
    lower_k: usize,
    /// Planes received ahead of their turn.
    pending: std::collections::BTreeMap<usize, Vec<f64>>,
    inside: u64,
    mesh: Mesh,
    parent: Vec<u32>,
}

impl Extractor {
    /// An extractor for a grid of `dims` points at `origin + i·step`.
    pub fn new(origin: [f64; 3], step: [f64; 3], dims: [usize; 3]) -> Extractor {
        let (px, py) = (dims[0] + 2, dims[1] + 2);
        Extractor {
            origin,
            step,
            dims,
            px,
            py,
            lower: vec![PAD; px * py],
            lower_edges: vec![NONE; px * py * 3],
            upper_edges: vec![NONE; px * py * 3],
            cross_edges: vec![NONE; px * py * 4],
            touched: Default::default(),
            lower_in: vec![0; px * py],
            lower_rows: vec![false; py],
            lower_k: 0,
            pending: Default::default(),
            inside: 0,
            mesh: Mesh::default(),
            parent: Vec::new(),
        }
    }

    /// Plane `z` of the margin (`nx · ny` values, x fastest): positive inside, negative
    /// outside. Zero counts as outside; NaN as outside.
    pub fn push_plane(&mut self, z: usize, values: &[f64]) {
        assert_eq!(values.len(), self.dims[0] * self.dims[1]);
        assert!(z < self.dims[2], "plane {z} beyond the grid");
        self.pending.insert(z, values.to_vec());
        while let Some(next) = self.pending.remove(&self.lower_k) {
            // `lower_k` is the padded index of the lower plane, so grid plane lower_k is next.
            let upper = self.padded(&next);
            self.layer(&upper);
            self.lower = upper;
        }
    }

    /// The mesh, once every plane is in (the pad above the last plane closes it).
    pub fn finish(mut self) -> Mesh {
        assert!(
            self.pending.is_empty() && self.lower_k == self.dims[2],
            "planes missing: {} of {} used",
            self.lower_k,
            self.dims[2]
        );
        let pad = vec![PAD; self.px * self.py];
        self.layer(&pad);
        self.mesh.inside_points = self.inside;
        self.mesh.grid_points = self.dims.iter().map(|&d| d as u64).product();
        self.mesh.cell_volume = self.step.iter().product();
        let mut roots = std::collections::HashMap::new();
        let mut component = Vec::with_capacity(self.mesh.triangles.len());
        for t in &self.mesh.triangles {
            let r = find(&mut self.parent, t[0]);
            let next = roots.len() as u32;
            component.push(*roots.entry(r).or_insert(next));
        }
        self.mesh.components = roots.len();
        self.mesh.component = component;
        self.mesh
    }

    fn padded(&mut self, values: &[f64]) -> Vec<f64> {
        let [nx, ny, _] = self.dims;
        let mut p = vec![PAD; self.px * self.py];
        for j in 0..ny {
            for i in 0..nx {
                let v = values[j * nx + i];
                let v = if v > 0.0 { v } else { v.min(0.0) };
                // NaN (no value) is outside, as is zero.
                let v = if v.is_nan() { 0.0 } else { v };
                self.inside += u64::from(v > 0.0);
                p[(j + 1) * self.px + i + 1] = v;
            }
        }
        p
    }

    /// The cubes between `self.lower` (padded index `lower_k`) and `upper`.
    fn layer(&mut self, upper: &[f64]) {
        let (px, py) = (self.px, self.py);
        // Only the slots used last time are cleared (the arrays are a plane each).
        for &s in &self.touched[CROSS] {
            self.cross_edges[s as usize] = NONE;
        }
        for &s in &self.touched[UPPER] {
            self.upper_edges[s as usize] = NONE;
        }
        self.touched[CROSS].clear();
        self.touched[UPPER].clear();
        let upper_in: Vec<u8> = upper.iter().map(|&v| u8::from(v > 0.0)).collect();
        let upper_rows: Vec<bool> = upper_in.chunks(px).map(|r| r.contains(&1)).collect();
        let k = self.lower_k;
        let (li, ui) = (&self.lower_in, &upper_in);
        let mut cubes = Vec::new();
        for j in 0..py - 1 {
            if !(self.lower_rows[j] || self.lower_rows[j + 1] || upper_rows[j] || upper_rows[j + 1])
            {
                continue;
            }
            for i in 0..px - 1 {
                let q = j * px + i;
                let mask = li[q]
                    | li[q + 1] << 1
                    | li[q + px] << 2
                    | li[q + px + 1] << 3
                    | ui[q] << 4
                    | ui[q + 1] << 5
                    | ui[q + px] << 6
                    | ui[q + px + 1] << 7;
                if mask != 0 && mask != 0xff {
                    cubes.push((i, j));
                }
            }
        }
        for (i, j) in cubes {
            let at = |c: u8| (j + ((c >> 1) & 1) as usize) * px + i + (c & 1) as usize;
            let v: [f64; 8] = std::array::from_fn(|c| {
                let c = c as u8;
                if c & 4 == 0 {
                    self.lower[at(c)]
                } else {
                    upper[at(c)]
                }
            });
            for t in 0..TETS.len() {
                self.tetrahedron(&v, t, [i, j, k]);
            }
        }
        std::mem::swap(&mut self.lower_edges, &mut self.upper_edges);
        self.touched.swap(LOWER, UPPER);
        self.lower_in = upper_in;
        self.lower_rows = upper_rows;
        self.lower_k += 1;
    }

    fn tetrahedron(&mut self, v: &[f64; 8], t: usize, cube: [usize; 3]) {
        let tet = TETS[t];
        let mask = (0..4).fold(0, |m, b| m | (usize::from(v[tet[b] as usize] > 0.0) << b));
        let case = &cases()[t][mask];
        for tri in &case.tris[..case.n] {
            let ids = tri.map(|(a, b)| self.vertex(v, a, b, cube));
            union(&mut self.parent, ids[0], ids[1]);
            union(&mut self.parent, ids[0], ids[2]);
            self.mesh.triangles.push(ids);
        }
    }

    /// The vertex on the edge between corners `a` and `b` of `cube` (made on first use).
    fn vertex(&mut self, v: &[f64; 8], a: u8, b: u8, cube: [usize; 3]) -> u32 {
        let (lo, hi) = if a & b == a { (a, b) } else { (b, a) };
        debug_assert_eq!(lo & hi, lo, "Kuhn edges join a corner to one above it");
        let d = hi ^ lo;
        let (i, j) = (
            cube[0] + (lo & 1) as usize,
            cube[1] + ((lo >> 1) & 1) as usize,
        );
        let cell = j * self.px + i;
        let (array, at) = match (d & 4 != 0, lo & 4 != 0) {
            (true, _) => (CROSS, cell * 4 + (d - 4) as usize),
            (false, false) => (LOWER, cell * 3 + (d - 1) as usize),
            (false, true) => (UPPER, cell * 3 + (d - 1) as usize),
        };
        let slot = match array {
            CROSS => &mut self.cross_edges[at],
            LOWER => &mut self.lower_edges[at],
            _ => &mut self.upper_edges[at],
        };
        if *slot != NONE {
            return *slot;
        }
        let id = self.mesh.vertices.len() as u32;
        *slot = id;
        self.touched[array].push(at as u32);
        let (va, vb) = (v[lo as usize], v[hi as usize]);
        let t = if va == PAD || vb == PAD {
            self.mesh.capped = true;
            0.5
        } else if va.abs().max(vb.abs()) >= MARGIN_CEILING {
            // An unbounded margin beside a bounded one: a jump, not a slope.
            0.5
        } else {
            let t = va / (va - vb);
            if t.is_nan() {
                0.5
            } else {
                t.clamp(END_GAP, 1.0 - END_GAP)
            }
        };
        let k = cube[2] + ((lo >> 2) & 1) as usize;
        let base = [i, j, k];
        let p: [f64; 3] = std::array::from_fn(|ax| {
            let at = base[ax] as f64 - 1.0 + t * ((d >> ax) & 1) as f64;
            self.origin[ax] + at * self.step[ax]
        });
        self.mesh.vertices.push(p);
        self.parent.push(id);
        id
    }
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
