//! Samples along one yarn curve, shared by all fibers of that yarn.

use fibra_model::cloth::Cloth;
use fibra_model::curve::arc_length::segment_arc_length;
use glam::Vec3;
use rayon::prelude::*;

/// Where along the curve fibers are sampled: the same `(segment, t)` pairs the GPU tessellator
/// would use at the given number of segments per patch.
#[derive(Clone, Debug, Default)]
pub struct CurveSamples {
    pub position: Vec<Vec3>,
    pub normal: Vec<Vec3>,
    pub binormal: Vec<Vec3>,
    /// Yarn-space z at each sample.
    pub z: Vec<f32>,
}

impl CurveSamples {
    /// Sample curve `curve` of `cloth` with samples at most `step` yarn units apart: segment `i`
    /// gets `n_i = ⌈L_i / (step·yarn_scale)⌉` samples at `t = k/n_i`, and the curve's end point
    /// closes the list.
    pub fn new(cloth: &Cloth, curve: usize, step: f32) -> CurveSamples {
        let c = &cloth.curves[curve];
        let world_step = (step * cloth.yarn_scale).max(1e-9);
        let segs = c.segment_count();
        let per_seg: Vec<Vec<_>> = (0..segs)
            .into_par_iter()
            .map(|seg| {
                let len = c.arc_length[seg + 1] - c.arc_length[seg];
                let n = ((len / world_step).ceil() as usize).clamp(1, 1 << 20);
                let last = if seg + 1 == segs { n + 1 } else { n };
                // z(t) in the GPU's form: the arc-length Hermite on yarn-space z directly
                // (shaders/render/yarn.tese.glsl), so both evaluators round alike.
                let (z0, z1) = (
                    cloth.yarn_z(curve, c.arc_length[seg]),
                    cloth.yarn_z(curve, c.arc_length[seg + 1]),
                );
                // The rest pose's end speeds: z(t) of a material point is fixed in motion.
                let [v0, v1] = c.rest_speeds[seg].map(|v| v / cloth.yarn_scale);
                (0..last)
                    .map(|k| {
                        let t = k as f32 / n as f32;
                        (c.sample(seg, t), segment_arc_length(t, z0, z1, v0, v1))
                    })
                    .collect()
            })
            .collect();
        let total: usize = per_seg.iter().map(Vec::len).sum();
        let mut out = CurveSamples {
            position: Vec::with_capacity(total),
            normal: Vec::with_capacity(total),
            binormal: Vec::with_capacity(total),
            z: Vec::with_capacity(total),
        };
        for (s, z) in per_seg.into_iter().flatten() {
            out.position.push(s.position);
            out.normal.push(s.normal);
            out.binormal.push(s.binormal);
            out.z.push(z);
        }
        out
    }

    pub fn len(&self) -> usize {
        self.z.len()
    }

    pub fn is_empty(&self) -> bool {
        self.z.is_empty()
    }
}
