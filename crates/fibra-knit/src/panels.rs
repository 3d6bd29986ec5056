//! Garment panels (UV islands) and the seams between them.
//!
//! How it works: two triangles are in one panel when they share an edge in UV (the same two
//! corners, each the same UV coordinate at the same position: writers that repeat UVs per face
//! still join, and islands stacked on each other in UV, as mirrored sleeves often are, do not);
//! union-find over those edges gives the panels.
//! Positions are welded by exact coordinate (glTF and some OBJ writers duplicate a vertex on
//! each side of a seam): a welded edge whose two triangles do not share it in UV is a seam
//! (between two panels, or the two sides of one panel's cut, as along a sleeve), and one with a
//! single triangle is an open boundary (a hem, a cuff, a neckline).

use fibra_model::mesh::TriMesh;
use std::collections::HashMap;

/// Panels of a mesh: which triangles each holds, and the seam edges.
#[derive(Clone, Debug)]
pub struct Panels {
    /// Panel of each triangle (`u32::MAX` for a skipped one).
    pub of_tri: Vec<u32>,
    /// Triangles of each panel, in mesh order.
    pub tris: Vec<Vec<u32>>,
    /// Welded position index of each mesh position.
    pub weld: Vec<u32>,
    /// Seam edges: welded position indices `(a, b)` with a < b, and the two triangles.
    pub seams: Vec<([u32; 2], [u32; 2])>,
}

/// An edge in UV: both corners as (UV coordinate bits, welded position).
type UvEdge = ([u32; 3], [u32; 3]);

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[parent[x as usize] as usize];
        parent[x as usize] = p;
        x = p;
    }
    x
}

/// Welded index of every position: equal coordinates share the lowest index.
pub fn weld_positions(positions: &[[f32; 3]]) -> Vec<u32> {
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // +0.0 and −0.0 are one position.
            let key = p.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
            *first.entry(key).or_insert(i as u32)
        })
        .collect()
}

/// The panels of `mesh` over the triangles where `keep` is true.
pub fn find_panels(mesh: &TriMesh, keep: &[bool]) -> Panels {
    let n = mesh.tris.len();
    let weld = weld_positions(&mesh.positions);
    // UV corners keyed by coordinate as well as index: writers that duplicate UVs per face
    // still share coordinates inside an island.
    let uv_key = |i: u32| mesh.uvs[i as usize].map(|c| if c == 0.0 { 0 } else { c.to_bits() });
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let mut uv_edges: HashMap<UvEdge, u32> = HashMap::with_capacity(3 * n);
    let mut pos_edges: HashMap<[u32; 2], Vec<(u32, UvEdge)>> = HashMap::with_capacity(3 * n);
    for (t, _) in keep.iter().enumerate().filter(|(_, &k)| k) {
        let (p, u) = (mesh.tris[t], mesh.uv_tris[t]);
        for k in 0..3 {
            let (a, b) = (k, (k + 1) % 3);
            let (pa, pb) = (weld[p[a] as usize], weld[p[b] as usize]);
            let corner = |ui: u32, pi: u32| {
                let k = uv_key(ui);
                [k[0], k[1], pi]
            };
            let (ka, kb) = (corner(u[a], pa), corner(u[b], pb));
            let key = if ka <= kb { (ka, kb) } else { (kb, ka) };
            match uv_edges.get(&key) {
                Some(&other) => {
                    let (x, y) = (find(&mut parent, t as u32), find(&mut parent, other));
                    if x != y {
                        parent[x.max(y) as usize] = x.min(y);
                    }
                }
                None => {
                    uv_edges.insert(key, t as u32);
                }
            }
            let e = if pa < pb { [pa, pb] } else { [pb, pa] };
            pos_edges.entry(e).or_default().push((t as u32, key));
        }
    }
    let mut of_tri = vec![u32::MAX; n];
    let mut ids: HashMap<u32, u32> = HashMap::new();
    let mut tris: Vec<Vec<u32>> = Vec::new();
    for t in 0..n {
        if !keep[t] {
            continue;
        }
        let root = find(&mut parent, t as u32);
        let next = ids.len() as u32;
        let id = *ids.entry(root).or_insert(next);
        if id as usize == tris.len() {
            tris.push(Vec::new());
        }
        tris[id as usize].push(t as u32);
        of_tri[t] = id;
    }
    // A seam: two triangles share the edge in space but not in UV (two panels, or the two
    // sides of one panel's cut, as a sleeve's).
    let mut seams: Vec<([u32; 2], [u32; 2])> = pos_edges
        .into_iter()
        .filter(|(_, ts)| ts.len() == 2 && ts[0].1 != ts[1].1)
        .map(|(e, ts)| (e, [ts[0].0, ts[1].0]))
        .collect();
    seams.sort_unstable();
    Panels {
        of_tri,
        tris,
        weld,
        seams,
    }
}
