//! The exact reference's fibers: every fiber of every yarn swept on the CPU into line-strip
//! batches for [`fibra_gl::fiber_lines::FiberLines`].
//!
//! How it works: the sweep is `fibra_gen::generate`'s, step for step (the same curve samples
//! at the yarn type's `z_step`, the same `fiber_point_in_yarn`, the same world mapping and the
//! same cuts at hair ends), so the polylines are bit-for-bit the ones every exporter writes
//! (a test checks it). What `generate`'s sink does not carry is added per vertex: the period
//! kind (regular, loop, hair), the ply, the offset from the ply center in ply half-widths
//! (world; its length is the radial position the yarn pass's AO reads, its direction what its
//! self-shadows read), the offset from the yarn axis and the axis' tangent (where the ambient
//! table reads under an environment; `render/yarn_eval.glsl` sets the same for a real fiber)
//! and a tangent by central differences of the polyline itself.

use anyhow::Result;
use fibra_gen::CurveSamples;
use fibra_gl::fiber_lines::{FiberLineBatch, FiberLineVertex};
use fibra_model::cloth::Cloth;
use fibra_model::yarn::flyaway::segment_breaks;
use fibra_model::yarn::{fiber_point_in_yarn, ply_center_in_yarn, PeriodKind};
use glam::Vec3;

/// What the sweep produced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SweepStats {
    pub polylines: u64,
    pub vertices: u64,
    pub segments: u64,
}

/// One swept point before its tangent is known.
struct Point {
    world: Vec3,
    z: f32,
    kind: u8,
    offset: Vec3,
    yarn_offset: Vec3,
    yarn_tangent: Vec3,
}

/// Move `points` into `batch` as one strip (tangents by central differences); fewer than two
/// points are dropped, as `generate` drops them.
fn flush(
    points: &mut Vec<Point>,
    ply: u8,
    curve: u32,
    batch: &mut FiberLineBatch,
    st: &mut SweepStats,
) {
    if points.len() >= 2 {
        let n = points.len();
        let strip: Vec<FiberLineVertex> = (0..n)
            .map(|i| {
                let t = points[(i + 1).min(n - 1)].world - points[i.saturating_sub(1)].world;
                let p = &points[i];
                FiberLineVertex::new(p.world, p.z, t, p.kind, ply, p.offset, curve)
                    .with_yarn_frame(p.yarn_offset, p.yarn_tangent)
            })
            .collect();
        batch.push_strip(&strip);
        st.polylines += 1;
        st.vertices += n as u64;
        st.segments += n as u64 - 1;
    }
    points.clear();
}

/// Sweep every fiber of `cloth` and hand batches of about `batch_vertices` vertices to `emit`,
/// in (curve, ply, fiber) order.
pub fn sweep(
    cloth: &Cloth,
    batch_vertices: usize,
    mut emit: impl FnMut(&FiberLineBatch) -> Result<()>,
) -> Result<SweepStats> {
    let t = &cloth.table;
    let half = cloth.params.ellipse_long.max(cloth.params.ellipse_short);
    let mut batch = FiberLineBatch::default();
    let mut st = SweepStats::default();
    let mut points = Vec::new();
    for curve in 0..cloth.curves.len() {
        let s = CurveSamples::new(cloth, curve, cloth.params.z_step);
        for ply in 0..t.ply_count {
            for j in 0..t.fibers_per_ply {
                let (f, row) = t.fiber(ply, j);
                let mut prev: Option<(i32, PeriodKind)> = None;
                for k in 0..s.len() {
                    let q = fiber_point_in_yarn(&cloth.consts, f, row, s.z[k]);
                    if let Some((period, kind)) = prev {
                        if segment_breaks(period, q.period, kind == PeriodKind::Hair) {
                            flush(&mut points, ply as u8, curve as u32, &mut batch, &mut st);
                        }
                    }
                    prev = Some((q.period, q.kind));
                    let world = s.position[k]
                        + cloth.yarn_scale * (q.p.x * s.normal[k] + q.p.y * s.binormal[k]);
                    let d = q.p - ply_center_in_yarn(&cloth.consts, ply, s.z[k]);
                    let (n, b) = (s.normal[k], s.binormal[k]);
                    points.push(Point {
                        world,
                        z: s.z[k],
                        kind: 1 + q.kind as u8,
                        offset: (d.x * n + d.y * b) / half,
                        // The frame is (N, B, T = N × B): B = T × N (fibra-model yarn_curve).
                        yarn_offset: (q.p.x * n + q.p.y * b) / half,
                        yarn_tangent: n.cross(b),
                    });
                }
                flush(&mut points, ply as u8, curve as u32, &mut batch, &mut st);
                if batch.vertices.len() >= batch_vertices {
                    emit(&batch)?;
                    batch.clear();
                }
            }
        }
    }
    if !batch.is_empty() {
        emit(&batch)?;
    }
    Ok(st)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fibra_gl::fiber_lines::{RESTART, YARN_OFFSET_RANGE};
    use fibra_model::cloth::ClothOptions;
    use fibra_model::presets::preset;

    fn cloth() -> Cloth {
        let a: Vec<[f32; 3]> = (0..5)
            .map(|i| [i as f32 * 0.3, 0.1 * (i as f32).sin(), 0.0])
            .collect();
        let b: Vec<[f32; 3]> = (0..4).map(|i| [0.0, 0.4, i as f32 * 0.3]).collect();
        let p = preset("cotton2").unwrap();
        let opts = ClothOptions {
            yarn_radius: Some(0.1),
            seed: 2,
            ..Default::default()
        };
        Cloth::new(&[(false, &a[..]), (false, &b[..])], p, &opts).unwrap()
    }

    #[test]
    fn polylines_are_exactly_the_generators() {
        let c = cloth();
        let mut expected: Vec<Vec<[f32; 3]>> = Vec::new();
        fibra_gen::generate(&c, &Default::default(), &|_, _| {}, |p, _| {
            expected.push(p.to_vec());
            Ok::<(), ()>(())
        })
        .unwrap();
        let mut got: Vec<Vec<[f32; 3]>> = Vec::new();
        let mut kinds = [0usize; 4];
        let st = sweep(&c, 500, |b| {
            for strip in b.indices.split(|&i| i == RESTART) {
                got.push(
                    strip
                        .iter()
                        .map(|&i| b.vertices[i as usize].position)
                        .collect(),
                );
            }
            for v in &b.vertices {
                kinds[v.info[0] as usize] += 1;
                assert!(v.info[1] < 3 && v.curve < 2.0);
            }
            Ok(())
        })
        .unwrap();
        assert!(
            expected.len() > 48,
            "hair ends cut some fibers: {}",
            expected.len()
        );
        assert_eq!(got, expected);
        assert_eq!(st.polylines as usize, expected.len());
        assert_eq!(kinds[0], 0, "no core vertices");
        assert!(kinds[1] > 0 && kinds[2] + kinds[3] > 0, "{kinds:?}");
    }

    #[test]
    fn tangents_follow_the_polyline_and_radials_stay_in_the_ply() {
        let c = cloth();
        sweep(&c, usize::MAX, |b| {
            let strip: Vec<u32> = b.indices.split(|&i| i == RESTART).next().unwrap().to_vec();
            let (a, z) = (b.vertices[strip[1] as usize], b.vertices[strip[2] as usize]);
            let d = Vec3::from_array(z.position) - Vec3::from_array(a.position);
            let t = Vec3::new(
                a.tangent[0] as f32,
                a.tangent[1] as f32,
                a.tangent[2] as f32,
            );
            assert!(t.normalize().dot(d.normalize()) > 0.9);
            let regular: Vec<u8> = b
                .vertices
                .iter()
                .filter(|v| v.info[0] == 1)
                .map(|v| v.info[2])
                .collect();
            let inside = regular.iter().filter(|&&r| r < 255).count();
            assert!(inside as f64 > 0.9 * regular.len() as f64);
            // The yarn frame: the offset from the axis lies across the axis, within a few ply
            // half-widths for regular fibers, and the axis runs about along the fiber.
            let unit = |c: [i16; 4]| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) / 32767.0;
            let mut across = 0;
            for v in b.vertices.iter().filter(|v| v.info[0] == 1) {
                let (o, ty) = (
                    unit(v.yarn_offset) * YARN_OFFSET_RANGE,
                    unit(v.yarn_tangent),
                );
                assert!((ty.length() - 1.0).abs() < 1e-3);
                assert!(o.dot(ty).abs() < 1e-3 * YARN_OFFSET_RANGE, "{o} · {ty}");
                assert!(o.length() < 4.0, "{o}");
                assert!(unit(v.tangent).dot(ty) > 0.5);
                across += usize::from(o.length() > 0.2);
            }
            assert!(across > 0, "fibers lie off the axis");
            Ok(())
        })
        .unwrap();
    }
}
