//! Built-in UV-mapped surfaces, so the knitter has input without a file (tests, demos):
//! a plane, an open cylinder (a sleeve), a sphere and a torus, in metres, Y up, each with the
//! unwrap a modeller would give it (the cylinder and torus cut along a seam, the sphere a
//! latitude-longitude map, stretched toward its poles).

use fibra_model::mesh::TriMesh;
use std::f64::consts::TAU;

/// Which built-in surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuiltIn {
    /// 0.2 × 0.2 m in the XY plane, facing +Z.
    Plane,
    /// Radius 0.06 m, 0.3 m long along Y, facing out (a sleeve); one seam along its length.
    Cylinder,
    /// Radius 0.12 m; latitude-longitude UVs, poles cut off at ±70° (the unwrap's stretch there
    /// is no garment's).
    Sphere,
    /// Major radius 0.15 m, minor 0.05 m, about Y; seams around both circles.
    Torus,
}

impl BuiltIn {
    pub const ALL: [BuiltIn; 4] = [
        BuiltIn::Plane,
        BuiltIn::Cylinder,
        BuiltIn::Sphere,
        BuiltIn::Torus,
    ];

    pub fn name(self) -> &'static str {
        match self {
            BuiltIn::Plane => "plane",
            BuiltIn::Cylinder => "cylinder",
            BuiltIn::Sphere => "sphere",
            BuiltIn::Torus => "torus",
        }
    }

    pub fn from_name(s: &str) -> Option<BuiltIn> {
        BuiltIn::ALL
            .into_iter()
            .find(|b| b.name().eq_ignore_ascii_case(s))
    }

    /// The surface as a triangle mesh, `n` quads along its first parameter and proportionally
    /// many along the second.
    pub fn mesh(self, n: usize) -> TriMesh {
        let n = n.max(4);
        match self {
            BuiltIn::Plane => grid(n, n, (false, false), |u, v| {
                ([0.2 * (u - 0.5), 0.2 * (v - 0.5), 0.0], [0.2 * u, 0.2 * v])
            }),
            BuiltIn::Cylinder => {
                let (r, l) = (0.06, 0.3);
                let rows = ((n as f64) * l / (TAU * r)).ceil() as usize;
                grid(n, rows, (true, false), |u, v| {
                    let a = TAU * u;
                    // u runs around, v along: facing out (u × v along the outward normal).
                    (
                        [r * a.sin(), l * (v - 0.5), r * a.cos()],
                        [TAU * r * u, l * v],
                    )
                })
            }
            BuiltIn::Sphere => {
                let r = 0.12;
                let lat0 = 70f64.to_radians();
                grid(n, n / 2, (true, false), |u, v| {
                    let (lon, lat) = (TAU * u, -lat0 + 2.0 * lat0 * v);
                    (
                        [
                            r * lat.cos() * lon.sin(),
                            r * lat.sin(),
                            r * lat.cos() * lon.cos(),
                        ],
                        [TAU * r * u, 2.0 * lat0 * r * v],
                    )
                })
            }
            BuiltIn::Torus => {
                let (big, small) = (0.15, 0.05);
                let m = ((n as f64) * small / big).ceil().max(4.0) as usize;
                grid(n, m, (true, true), |u, v| {
                    let (a, b) = (TAU * u, TAU * v);
                    let ring = big + small * b.cos();
                    (
                        [ring * a.sin(), small * b.sin(), ring * a.cos()],
                        [TAU * big * u, TAU * small * v],
                    )
                })
            }
        }
    }
}

/// A (nu × nv)-quad grid over `f(u, v) → (position, uv)`, u and v in [0, 1]. With `wrap_u`
/// (`wrap_v`), the last column's (row's) positions are the first's: one position, two UVs, a
/// seam.
fn grid(
    nu: usize,
    nv: usize,
    (wrap_u, wrap_v): (bool, bool),
    f: impl Fn(f64, f64) -> ([f64; 3], [f64; 2]),
) -> TriMesh {
    let mut m = TriMesh::default();
    let cols_p = if wrap_u { nu } else { nu + 1 };
    let rows_p = if wrap_v { nv } else { nv + 1 };
    for j in 0..=nv {
        for i in 0..=nu {
            let (p, uv) = f(i as f64 / nu as f64, j as f64 / nv as f64);
            if i < cols_p && j < rows_p {
                m.positions.push(p.map(|c| c as f32));
            }
            m.uvs.push(uv.map(|c| c as f32));
        }
    }
    let pid = |i: usize, j: usize| ((j % rows_p) * cols_p + i % cols_p) as u32;
    let uid = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
    for j in 0..nv {
        for i in 0..nu {
            let quad = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            for tri in [[0, 1, 2], [0, 2, 3]] {
                m.tris.push(tri.map(|k| pid(quad[k].0, quad[k].1)));
                m.uv_tris.push(tri.map(|k| uid(quad[k].0, quad[k].1)));
            }
        }
    }
    m
}
