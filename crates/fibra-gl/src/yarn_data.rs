//! What the GPU holds of a cloth: control points, patch indices, and the fiber tables.
//!
//! How it works: each yarn segment is one 4-control-point patch `P_{i−1} P_i P_{i+1} P_{i+2}`
//! (reference §3.2). Per curve the vertex buffer holds the control points with one padding point
//! before and two after, so every patch is four consecutive vertices and no patch spans two
//! curves: open curves get the phantom points `2P₀ − P₁` and `2P_{n−1} − P_{n−2}`, closed curves
//! the wrapped points. Per control point the CPU stores what the GPU cannot derive locally:
//! yarn-space z (arc length from the curve start, scaled, plus the curve's offset) and the
//! rotation-minimizing frame normal (no global up vector, no Frenet flips), and the rest pose's
//! end speeds of the segments on either side (the slopes of z(t) inside a segment); an open
//! curve's padding points hold the speeds [`FREE_END_SPEED`], so that the evaluation stage
//! knows the yarn's free ends (the cores' end caps, `render/yarn.geom.glsl`). Over an
//! animation z and the speeds are the rest pose's (reference §3.6): only positions and normals
//! change from frame to frame ([`YarnData::control_points`]). The random per-fiber
//! parameters and the per-period table (seed §8: loop radii in a texture, so loops need no
//! branch) are drawn once on the CPU ([`fibra_model::yarn::FiberTable`]) and uploaded as textures.

use fibra_model::cloth::Cloth;
use fibra_model::yarn::{PeriodKind, PERIOD_TABLE_LEN};
use glam::Vec3;

/// The speeds of an open curve's padding points (no segment starts or ends there, so no
/// speed is read from them): a negative mark that says the curve ends freely next to them.
pub const FREE_END_SPEED: f32 = -1.0;

/// One control point as the vertex shader reads it (40 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuControlPoint {
    pub position: [f32; 3],
    /// Yarn-space z at this point.
    pub z: f32,
    /// Rotation-minimizing frame normal.
    pub normal: [f32; 3],
    /// Index of the curve (for colours).
    pub curve: f32,
    /// Rest-pose speeds |P'| in yarn units per unit t: at the start of the segment that begins
    /// here, and at the end of the segment that ends here (the arc-length slopes of
    /// `curve/arc_length.glsl`).
    pub speeds: [f32; 2],
}

/// The CPU-side arrays uploaded for a cloth.
#[derive(Clone, Debug, Default)]
pub struct YarnData {
    pub vertices: Vec<GpuControlPoint>,
    /// Four vertex indices per patch.
    pub indices: Vec<u32>,
    /// `RGBA32UI`, `fibers × 2`: row 0 (r, θ, θ⁽⁰⁾ as float bits, period offset), row 1 (noise seed, ply).
    pub fiber_table: Vec<u32>,
    /// `RGBA32F`, `PERIOD_TABLE_LEN × fibers`: (kind, radius, θ_span, 0).
    pub period_table: Vec<f32>,
    pub fibers: u32,
    /// Bounds of the control points.
    pub bounds: (Vec3, Vec3),
}

impl YarnData {
    /// The vertex buffer of `cloth` (what changes from frame to frame) and its bounds.
    pub fn control_points(cloth: &Cloth) -> (Vec<GpuControlPoint>, (Vec3, Vec3)) {
        let mut vertices = Vec::new();
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for (ci, c) in cloth.curves.iter().enumerate() {
            let segs = c.segment_count();
            // Vertex j holds control point j − 1, for j = 0 ..= segs + 2.
            for j in 0..(segs as isize + 3) {
                let i = j - 1;
                let p = c.control_point(i);
                lo = lo.min(p);
                hi = hi.max(p);
                // Arc length and frame exist for points 0 ..= segs (closed: segs = n, the copy of P₀).
                let k = i.clamp(0, segs as isize) as usize;
                let speed = |seg: isize, end: usize| {
                    if (0..segs as isize).contains(&seg) {
                        c.rest_speeds[seg as usize][end] / cloth.yarn_scale
                    } else if c.closed {
                        0.0
                    } else {
                        FREE_END_SPEED
                    }
                };
                vertices.push(GpuControlPoint {
                    position: p.to_array(),
                    z: cloth.yarn_z(ci, c.arc_length[k]),
                    normal: c.normals[k].to_array(),
                    curve: ci as f32,
                    speeds: [speed(i, 0), speed(i - 1, 1)],
                });
            }
        }
        (vertices, (lo, hi))
    }

    pub fn new(cloth: &Cloth) -> YarnData {
        let (vertices, bounds) = Self::control_points(cloth);
        let mut d = YarnData {
            fibers: cloth.table.fibers.len() as u32,
            vertices,
            bounds,
            ..Default::default()
        };
        let mut base = 0u32;
        for c in &cloth.curves {
            let segs = c.segment_count() as u32;
            for s in 0..segs {
                d.indices
                    .extend_from_slice(&[base + s, base + s + 1, base + s + 2, base + s + 3]);
            }
            base += segs + 3;
        }
        let t = &cloth.table;
        let mut row1 = Vec::new();
        for f in &t.fibers {
            d.fiber_table.extend_from_slice(&[
                f.r.to_bits(),
                f.theta.to_bits(),
                f.theta0.to_bits(),
                f.period_offset,
            ]);
            row1.extend_from_slice(&[f.noise_seed, f.ply, 0, 0]);
        }
        d.fiber_table.extend(row1);
        for p in &t.periods {
            let kind = match p.kind {
                PeriodKind::Regular => 0.0,
                PeriodKind::Loop => 1.0,
                PeriodKind::Hair => 2.0,
            };
            d.period_table
                .extend_from_slice(&[kind, p.radius, p.theta_span, 0.0]);
        }
        d
    }

    pub fn patch_count(&self) -> u32 {
        (self.indices.len() / 4) as u32
    }

    /// Bytes of buffers and textures this cloth occupies on the GPU (before the core texture).
    pub fn gpu_bytes(&self) -> usize {
        self.vertices.len() * std::mem::size_of::<GpuControlPoint>()
            + self.indices.len() * 4
            + self.fiber_table.len() * 4
            + self.period_table.len() * 4
    }
}

const _: () = assert!(
    PERIOD_TABLE_LEN.is_power_of_two(),
    "the GLSL period lookup masks with LEN − 1"
);

#[cfg(test)]
mod tests {
    use super::*;
    use fibra_model::cloth::ClothOptions;
    use fibra_model::presets::preset;

    #[test]
    fn patches_cover_every_segment_and_stay_in_their_curve() {
        let open: Vec<[f32; 3]> = (0..6).map(|i| [i as f32 * 0.2, 0.0, 0.0]).collect();
        let closed: Vec<[f32; 3]> = (0..8)
            .map(|i| {
                let a = i as f32 * std::f32::consts::TAU / 8.0;
                [a.cos(), a.sin() + 3.0, 0.0]
            })
            .collect();
        let raw: Vec<(bool, &[[f32; 3]])> = vec![(false, &open), (true, &closed)];
        let cloth = Cloth::new(
            &raw,
            preset("cotton1").unwrap(),
            &ClothOptions {
                yarn_radius: Some(0.1),
                ..Default::default()
            },
        )
        .unwrap();
        let d = YarnData::new(&cloth);
        assert_eq!(d.patch_count(), 5 + 8);
        assert_eq!(d.vertices.len(), (5 + 3) + (8 + 3));
        for (pi, patch) in d.indices.chunks(4).enumerate() {
            let curves: Vec<f32> = patch
                .iter()
                .map(|&i| d.vertices[i as usize].curve)
                .collect();
            assert!(
                curves.iter().all(|&c| c == curves[0]),
                "patch {pi} spans two curves"
            );
        }
        // Open: phantom points; closed: wrap-around, and z continues past the seam.
        assert_eq!(d.vertices[0].position, [-0.2, 0.0, 0.0]);
        let c1 = 8; // first vertex of the closed curve
        assert_eq!(
            d.vertices[c1].position,
            cloth.curves[1].points[7].to_array()
        );
        assert_eq!(
            d.vertices[c1 + 9].position,
            cloth.curves[1].points[0].to_array()
        );
        assert!(d.vertices[c1 + 9].z > d.vertices[c1 + 8].z);
        // The speeds each patch reads (its second point's first, its third point's second)
        // are real; an open curve's padding points mark its free ends (the first patch's
        // first point, the last patch's fourth), a closed curve's do not.
        let speeds = |v: u32| d.vertices[v as usize].speeds;
        for patch in d.indices.chunks(4) {
            assert!(speeds(patch[1])[0] > 0.0 && speeds(patch[2])[1] > 0.0);
        }
        let last_open = &d.indices[4 * 4..5 * 4];
        assert_eq!(speeds(d.indices[0])[0], FREE_END_SPEED);
        assert_eq!(speeds(last_open[3])[0], FREE_END_SPEED);
        let first_closed = &d.indices[5 * 4..6 * 4];
        let last_closed = &d.indices[12 * 4..13 * 4];
        assert_eq!(speeds(first_closed[0])[0], 0.0);
        assert_eq!(speeds(last_closed[3])[0], 0.0);
        assert_eq!(d.fiber_table.len(), 225 * 8);
        assert_eq!(d.period_table.len(), 225 * PERIOD_TABLE_LEN * 4);
    }
}
