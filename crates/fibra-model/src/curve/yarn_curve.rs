//! One yarn's center line: cleaned control points, Hermite segments, arc length and frames.
//!
//! How it works: raw points are cleaned (a point equal to its predecessor is dropped; a closed
//! curve's last point that repeats its first is dropped), then segment `i` runs from control
//! point `i` to `i + 1`, built from the four points `i−1 … i+2` by the Catmull-Rom rule. Open
//! curves use phantom end points `P₋₁ = 2P₀ − P₁` and `P_n = 2P_{n−1} − P_{n−2}`; closed curves wrap.
//! Arc length `s_i` from the curve start is integrated per segment in f64 and stored per point;
//! inside a segment `s(t)` is the cubic Hermite interpolant of `s_i`, `s_{i+1}` with the end
//! speeds |P'(0)|, |P'(1)| ([`segment_arc_length`]), which is exact at the ends and smooth, so
//! fiber phases stay continuous across segments (reference §6 pitfall 3). Frames are
//! rotation-minimizing, one normal per point ([`super::frame`]).
//!
//! Motion (reference §3.6): a curve built by [`YarnCurve::new`] is its own rest pose. A moved
//! copy ([`YarnCurve::posed`]) keeps the rest pose's cleaning (the same raw points are kept),
//! its arc lengths `s_i` and its end speeds (the slopes of `s(t)`), so a material point
//! `(segment, t)` keeps its yarn-space z, hence every fiber phase, whatever the curve does; its
//! frame normals are carried from the pose before ([`super::frame::transport_normals`]).
//! A still model is its own rest pose: nothing changes for it.

use super::arc_length::segment_arc_length;
use super::catmull_rom::{catmull_rom_segment, Parameterization};
use super::frame::{initial_normal, rotation_minimizing_normals, transport_normals, unit_tangent};
use super::hermite::Hermite;
use crate::ModelError;
use glam::Vec3;

/// A framed yarn center line.
#[derive(Clone, Debug)]
pub struct YarnCurve {
    /// Cleaned control points.
    pub points: Vec<Vec3>,
    /// Whether the curve is a closed loop.
    pub closed: bool,
    /// Knot spacing exponent (0 uniform, ½ centripetal, 1 chordal).
    pub alpha: f32,
    /// Arc length from the curve start at each control point; closed curves carry one extra
    /// entry, the loop length, for the point where the loop comes back.
    pub arc_length: Vec<f32>,
    /// Rotation-minimizing frame normal at each control point (closed: one extra, = the first).
    pub normals: Vec<Vec3>,
    /// Raw points dropped while cleaning (duplicates, a repeated closing point).
    pub dropped_points: usize,
    /// The index in the raw input of each cleaned point.
    pub kept: Vec<usize>,
    /// Per segment, the rest pose's end speeds |P'(0)|, |P'(1)| (world units): the slopes of
    /// the arc-length interpolant, fixed over an animation like `arc_length`.
    pub rest_speeds: Vec<[f32; 2]>,
}

/// A point on the curve with its frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveSample {
    pub position: Vec3,
    /// Unit tangent.
    pub tangent: Vec3,
    /// Unit normal ⟂ tangent (the yarn-space x axis).
    pub normal: Vec3,
    /// tangent × normal (the yarn-space y axis).
    pub binormal: Vec3,
    /// Arc length from the curve start.
    pub s: f32,
}

impl YarnCurve {
    /// Build a curve from raw points. `index` only names the curve in errors.
    pub fn new(
        raw: &[[f32; 3]],
        closed: bool,
        par: Parameterization,
        index: usize,
    ) -> Result<Self, ModelError> {
        let bad = |why: String| ModelError::BadCurve { index, why };
        if let Some(i) = raw.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(bad(format!("point {i} is not finite")));
        }
        let mut points: Vec<Vec3> = Vec::with_capacity(raw.len());
        let mut kept = Vec::with_capacity(raw.len());
        for (k, p) in raw.iter().enumerate() {
            let p = Vec3::from_array(*p);
            if points
                .last()
                .is_none_or(|q: &Vec3| (p - *q).length() > 1e-7 * (1.0 + p.abs().max_element()))
            {
                points.push(p);
                kept.push(k);
            }
        }
        if closed {
            while points.len() > 1
                && (points[points.len() - 1] - points[0]).length()
                    <= 1e-7 * (1.0 + points[0].abs().max_element())
            {
                points.pop();
                kept.pop();
            }
        }
        let min = if closed { 3 } else { 2 };
        if points.len() < min {
            return Err(bad(format!(
                "needs at least {min} distinct points, has {}",
                points.len()
            )));
        }
        let dropped_points = raw.len() - points.len();
        let mut curve = YarnCurve {
            points,
            closed,
            alpha: par.alpha(),
            arc_length: Vec::new(),
            normals: Vec::new(),
            dropped_points,
            kept,
            rest_speeds: Vec::new(),
        };
        curve.compute_arc_length_and_frames();
        Ok(curve)
    }

    /// This curve moved to the raw points `raw` (the same raw point count as the rest pose's):
    /// the rest pose's kept points, arc lengths and end speeds, and frame normals carried from
    /// this pose by [`transport_normals`] (reference §3.6). `index` only names the curve in
    /// errors.
    pub fn posed(&self, raw: &[[f32; 3]], index: usize) -> Result<YarnCurve, ModelError> {
        let bad = |why: String| ModelError::BadCurve { index, why };
        let expected = self.points.len() + self.dropped_points;
        if raw.len() != expected {
            return Err(bad(format!(
                "has {} control points, its rest pose {expected}",
                raw.len()
            )));
        }
        if let Some(i) = raw.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(bad(format!("point {i} is not finite")));
        }
        let mut curve = YarnCurve {
            points: self
                .kept
                .iter()
                .map(|&k| Vec3::from_array(raw[k]))
                .collect(),
            closed: self.closed,
            alpha: self.alpha,
            arc_length: self.arc_length.clone(),
            normals: Vec::new(),
            dropped_points: self.dropped_points,
            kept: self.kept.clone(),
            rest_speeds: self.rest_speeds.clone(),
        };
        let tangents = curve.point_tangents();
        let n = self.points.len();
        let mut normals = transport_normals(
            &self.points,
            &self.point_tangents(),
            &self.normals[..n],
            &curve.points,
            &tangents,
            self.closed,
        );
        if self.closed {
            normals.push(normals[0]);
        }
        curve.normals = normals;
        Ok(curve)
    }

    /// The unit tangent at each control point (the Catmull-Rom tangent, the chord where it
    /// vanishes).
    pub fn point_tangents(&self) -> Vec<Vec3> {
        let segs = self.segment_count();
        let mut tangents: Vec<Vec3> = (0..segs)
            .map(|i| {
                let h = self.segment(i);
                unit_tangent(h.m0, h.p1 - h.p0)
            })
            .collect();
        if !self.closed {
            let h = self.segment(segs - 1);
            tangents.push(unit_tangent(h.m1, h.p1 - h.p0));
        }
        tangents
    }

    /// Number of control points after cleaning.
    pub fn point_count(&self) -> usize {
        self.points.len()
    }

    /// Number of segments: n − 1 for open curves, n for closed ones.
    pub fn segment_count(&self) -> usize {
        if self.closed {
            self.points.len()
        } else {
            self.points.len() - 1
        }
    }

    /// Total length.
    pub fn length(&self) -> f32 {
        *self
            .arc_length
            .last()
            .expect("a curve has at least two points")
    }

    /// Control point `i`, wrapped for closed curves, phantom beyond the ends of open ones.
    pub fn control_point(&self, i: isize) -> Vec3 {
        let n = self.points.len() as isize;
        if self.closed {
            return self.points[i.rem_euclid(n) as usize];
        }
        if i < 0 {
            2.0 * self.points[0] - self.points[1]
        } else if i >= n {
            2.0 * self.points[(n - 1) as usize] - self.points[(n - 2) as usize]
        } else {
            self.points[i as usize]
        }
    }

    /// The four control points `i−1 … i+2` of segment `i` (the GPU patch).
    pub fn patch_points(&self, seg: usize) -> [Vec3; 4] {
        let i = seg as isize;
        [
            self.control_point(i - 1),
            self.control_point(i),
            self.control_point(i + 1),
            self.control_point(i + 2),
        ]
    }

    /// Segment `seg` in Hermite form.
    pub fn segment(&self, seg: usize) -> Hermite {
        let [a, b, c, d] = self.patch_points(seg);
        catmull_rom_segment(a, b, c, d, self.alpha)
    }

    /// Position, frame and arc length at parameter `t` ∈ [0, 1] of segment `seg`.
    pub fn sample(&self, seg: usize, t: f32) -> CurveSample {
        let h = self.segment(seg);
        let d = h.derivative(t);
        let tangent = unit_tangent(d, h.p1 - h.p0);
        let normal =
            super::frame::frame_normal(self.normals[seg], self.normals[seg + 1], tangent, t);
        let [v0, v1] = self.rest_speeds[seg];
        let s = segment_arc_length(t, self.arc_length[seg], self.arc_length[seg + 1], v0, v1);
        CurveSample {
            position: h.position(t),
            tangent,
            normal,
            binormal: tangent.cross(normal),
            s,
        }
    }

    fn compute_arc_length_and_frames(&mut self) {
        let n = self.points.len();
        let segs = self.segment_count();
        let mut s = Vec::with_capacity(segs + 1);
        let mut acc = 0.0f64;
        s.push(0.0f32);
        let mut speeds = Vec::with_capacity(segs);
        for i in 0..segs {
            let h = self.segment(i);
            acc += h.length();
            s.push(acc as f32);
            speeds.push([h.m0.length(), h.m1.length()]);
        }
        let tangents = self.point_tangents();
        let h0 = self.segment(0);
        let first = initial_normal(h0.m0, h0.second_derivative(0.0));
        let total = if self.closed { acc as f32 } else { 0.0 };
        let mut normals = rotation_minimizing_normals(
            &self.points,
            &tangents,
            first,
            self.closed,
            &s[..n],
            total,
        );
        if self.closed {
            normals.push(normals[0]);
        }
        self.arc_length = s;
        self.rest_speeds = speeds;
        self.normals = normals;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::TAU;

    fn circle(n: usize, repeat_first: bool) -> Vec<[f32; 3]> {
        let mut v: Vec<[f32; 3]> = (0..n)
            .map(|i| {
                let a = TAU * i as f32 / n as f32;
                [3.0 * a.cos(), 3.0 * a.sin(), 0.4 * (2.0 * a).sin()]
            })
            .collect();
        if repeat_first {
            v.push(v[0]);
        }
        v
    }

    #[test]
    fn closing_duplicate_and_zero_length_segments_are_dropped() {
        let mut raw = circle(24, true);
        raw.insert(5, raw[4]);
        let c = YarnCurve::new(&raw, true, Parameterization::Uniform, 0).unwrap();
        assert_eq!(c.point_count(), 24);
        assert_eq!(c.dropped_points, 2);
        assert_eq!(c.segment_count(), 24);
        assert_eq!(c.arc_length.len(), 25);
        assert_eq!(c.normals.len(), 25);
    }

    #[test]
    fn position_tangent_frame_and_arc_length_are_continuous_across_joins() {
        for closed in [false, true] {
            let c = YarnCurve::new(&circle(17, false), closed, Parameterization::Centripetal, 0)
                .unwrap();
            for seg in 0..c.segment_count() - 1 {
                let a = c.sample(seg, 1.0);
                let b = c.sample(seg + 1, 0.0);
                assert!((a.position - b.position).length() < 1e-5);
                assert!(
                    (a.tangent - b.tangent).length() < 1e-4,
                    "tangent at join {seg}"
                );
                assert!(
                    (a.normal - b.normal).length() < 1e-4,
                    "normal at join {seg}"
                );
                assert!((a.s - b.s).abs() < 1e-5);
            }
            if closed {
                let last = c.segment_count() - 1;
                let a = c.sample(last, 1.0);
                let b = c.sample(0, 0.0);
                assert!((a.position - b.position).length() < 1e-5, "seam position");
                assert!((a.tangent - b.tangent).length() < 1e-4, "seam tangent");
                assert!((a.normal - b.normal).length() < 1e-3, "seam normal");
            }
        }
    }

    #[test]
    fn frames_are_orthonormal_everywhere() {
        let c = YarnCurve::new(&circle(40, false), true, Parameterization::Uniform, 0).unwrap();
        for seg in 0..c.segment_count() {
            for k in 0..=8 {
                let f = c.sample(seg, k as f32 / 8.0);
                assert!((f.tangent.length() - 1.0).abs() < 1e-5);
                assert!((f.normal.length() - 1.0).abs() < 1e-5);
                assert!(f.tangent.dot(f.normal).abs() < 1e-5);
                assert!((f.binormal.length() - 1.0).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn arc_length_matches_a_dense_polyline() {
        let c = YarnCurve::new(&circle(30, false), false, Parameterization::Uniform, 0).unwrap();
        let mut dense = 0.0f64;
        for seg in 0..c.segment_count() {
            let h = c.segment(seg);
            for k in 0..1000 {
                dense += (h.position((k + 1) as f32 / 1000.0) - h.position(k as f32 / 1000.0))
                    .length() as f64;
            }
        }
        assert!((dense as f32 - c.length()).abs() < 1e-3 * c.length());
        // s(t) inside a segment tracks the true arc length closely.
        let h = c.segment(3);
        let mut acc = c.arc_length[3] as f64;
        for k in 0..100 {
            acc +=
                (h.position((k + 1) as f32 / 100.0) - h.position(k as f32 / 100.0)).length() as f64;
            let s = c.sample(3, (k + 1) as f32 / 100.0).s;
            assert!((s as f64 - acc).abs() < 2e-3, "k={k}");
        }
    }

    #[test]
    fn open_curves_use_phantom_points() {
        let c = YarnCurve::new(
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 1.0, 0.0]],
            false,
            Parameterization::Uniform,
            0,
        )
        .unwrap();
        assert_eq!(c.control_point(-1), Vec3::new(-1.0, 0.0, 0.0));
        assert_eq!(c.control_point(3), Vec3::new(3.0, 2.0, 0.0));
        assert_eq!(c.segment_count(), 2);
    }

    #[test]
    fn bad_curves_are_errors_not_panics() {
        assert!(YarnCurve::new(&[[0.0; 3]], false, Parameterization::Uniform, 7).is_err());
        assert!(
            YarnCurve::new(&[[0.0; 3], [0.0; 3]], false, Parameterization::Uniform, 7).is_err()
        );
        assert!(YarnCurve::new(
            &[[0.0; 3], [1.0, 0.0, 0.0], [0.0; 3]],
            true,
            Parameterization::Uniform,
            7
        )
        .is_err());
        let e = YarnCurve::new(
            &[[0.0; 3], [f32::NAN, 0.0, 0.0]],
            false,
            Parameterization::Uniform,
            7,
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "curve 7: point 1 is not finite");
        // A straight run and a cusp build without NaN.
        let c = YarnCurve::new(
            &[[0.0; 3], [0.0, 0.0, 1.0], [0.0, 0.0, 2.0], [0.0, 0.0, 1.0]],
            false,
            Parameterization::Uniform,
            0,
        )
        .unwrap();
        for seg in 0..c.segment_count() {
            for k in 0..=4 {
                let f = c.sample(seg, k as f32 / 4.0);
                assert!(f.normal.is_finite() && f.tangent.is_finite() && f.s.is_finite());
            }
        }
    }
}
