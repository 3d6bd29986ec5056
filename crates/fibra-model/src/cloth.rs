//! A cloth: yarn curves with one yarn type, scaled into the model's world units.
//!
//! How it works: the yarn model lives in *yarn units* (the fitted configs' units, a yarn radius
//! of about 0.04) and yarn space (z along the yarn). A yarn-level model lives in world units. A
//! cloth fixes the map between them: `yarn_scale` = world yarn radius / model yarn radius, where
//! the world yarn radius is given or estimated from the curves ([`crate::scale`]). Yarn-space
//! `z` of a point at arc length `s` on curve `c` is `s/yarn_scale + z_offset[c]`; the offset is
//! drawn per curve from the seed so that neighbouring yarns do not twist in lock step. A point
//! `(x, y, z)` in yarn space lands at `C(t) + yarn_scale·(x·N(t) + y·B(t))` in world space
//! (seed §4), with (N, B) the rotation-minimizing frame.

use crate::curve::{CurveSample, Parameterization, YarnCurve};
use crate::params::YarnParams;
use crate::scale::estimate_yarn_radius;
use crate::yarn::fiber_table::{FiberTable, PERIOD_TABLE_LEN};
use crate::yarn::noise::hash_u32;
use crate::yarn::YarnConsts;
use crate::ModelError;
use glam::Vec3;
use rayon::prelude::*;

/// How a cloth is built.
#[derive(Clone, Debug, PartialEq)]
pub struct ClothOptions {
    /// Seed of every random draw.
    pub seed: u64,
    /// The yarn radius in world units; `None` estimates it from the curves.
    pub yarn_radius: Option<f32>,
    /// Catmull-Rom knot spacing.
    pub parameterization: Parameterization,
}

impl Default for ClothOptions {
    fn default() -> Self {
        ClothOptions {
            seed: 1,
            yarn_radius: None,
            parameterization: Parameterization::Uniform,
        }
    }
}

/// Where a cloth's yarn radius came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RadiusSource {
    Given,
    Estimated,
    /// Nothing to estimate from (a lone yarn): the yarn type's own radius, scale 1.
    YarnUnits,
}

/// Yarn curves, a yarn type and the map between yarn units and world units.
#[derive(Clone, Debug)]
pub struct Cloth {
    pub curves: Vec<YarnCurve>,
    /// Index of each kept curve in the input (bad curves are skipped with a warning).
    pub source_index: Vec<usize>,
    pub params: YarnParams,
    pub consts: YarnConsts,
    pub table: FiberTable,
    /// The yarn radius in world units.
    pub yarn_radius: f32,
    pub radius_source: RadiusSource,
    /// World units per yarn unit.
    pub yarn_scale: f32,
    /// Yarn-space z at the start of each curve.
    pub z_offsets: Vec<f32>,
    /// What was skipped or assumed, one line each.
    pub warnings: Vec<String>,
    /// The seed every random draw came from.
    pub seed: u64,
}

/// The yarn radius a model would use: given, estimated, or the yarn type's own.
pub fn choose_yarn_radius(
    raw: &[(bool, &[[f32; 3]])],
    params: &YarnParams,
    given: Option<f32>,
) -> (f32, RadiusSource) {
    match given {
        Some(r) => (r, RadiusSource::Given),
        None => match estimate_yarn_radius(raw) {
            Some(e) => (e.radius, RadiusSource::Estimated),
            None => (params.yarn_radius(), RadiusSource::YarnUnits),
        },
    }
}

impl Cloth {
    /// Build a cloth from raw curves `(closed, points)`.
    pub fn new(
        raw: &[(bool, &[[f32; 3]])],
        params: YarnParams,
        opts: &ClothOptions,
    ) -> Result<Cloth, ModelError> {
        params.validate()?;
        if let Some(r) = opts.yarn_radius {
            if !r.is_finite() || r <= 0.0 {
                return Err(ModelError::BadParam(
                    "yarn_radius",
                    format!("must be a positive number, got {r}"),
                ));
            }
        }
        let mut warnings = Vec::new();
        let mut curves = Vec::new();
        let mut source_index = Vec::new();
        for (i, (closed, pts)) in raw.iter().enumerate() {
            match YarnCurve::new(pts, *closed, opts.parameterization, i) {
                Ok(c) => {
                    curves.push(c);
                    source_index.push(i);
                }
                Err(e) => warnings.push(format!("skipped {e}")),
            }
        }
        if curves.is_empty() {
            return Err(ModelError::BadCurve {
                index: 0,
                why: "the model has no usable curve".into(),
            });
        }
        if let Some(f) = FiberTable::flyaway_excess(&params) {
            warnings.push(format!(
                "yarn {}: its loop and hair densities need more flyaway periods than its fibers have (migration period α/s = {:.2}); making {:.0}% of them",
                params.name,
                params.migration_period(),
                100.0 * f
            ));
        }
        let (yarn_radius, radius_source) = choose_yarn_radius(raw, &params, opts.yarn_radius);
        if radius_source == RadiusSource::YarnUnits {
            warnings.push(format!("no neighbouring yarns to estimate a radius from: using the yarn type's own ({yarn_radius})"));
        }
        let yarn_scale = yarn_radius / params.yarn_radius();
        let period = if params.migration_period().is_finite() {
            params.migration_period()
        } else {
            params.fiber_pitch
        };
        let z_offsets = (0..curves.len())
            .map(|c| {
                let h = hash_u32(c as u32 ^ hash_u32(opts.seed as u32 ^ (opts.seed >> 32) as u32));
                (h >> 8) as f32 / 16_777_216.0 * PERIOD_TABLE_LEN as f32 * period
            })
            .collect();
        Ok(Cloth {
            consts: YarnConsts::new(&params),
            table: FiberTable::new(&params, opts.seed),
            params,
            curves,
            source_index,
            yarn_radius,
            radius_source,
            yarn_scale,
            z_offsets,
            warnings,
            seed: opts.seed,
        })
    }

    /// This cloth moved to the raw curves `raw` (the same curves and control point counts as
    /// its input): each curve [`YarnCurve::posed`] from this one, so the yarn-space z of every
    /// material point, the fiber and period tables, the yarn scale and the z offsets are this
    /// cloth's, and the frames are carried from it (reference §3.6). Chained frame after frame
    /// from a rest pose, the fibers stay on their yarns.
    pub fn posed(&self, raw: &[(bool, &[[f32; 3]])]) -> Result<Cloth, ModelError> {
        let inputs = self.source_index.last().map_or(0, |&i| i + 1);
        if raw.len() < inputs {
            return Err(ModelError::BadCurve {
                index: raw.len(),
                why: format!(
                    "missing: the rest pose has {inputs} curves, this pose {}",
                    raw.len()
                ),
            });
        }
        // Curve by curve in parallel (each is independent; the order of the result is kept).
        let curves = self
            .curves
            .par_iter()
            .zip(&self.source_index)
            .map(|(c, &i)| {
                let (closed, pts) = raw[i];
                if closed != c.closed {
                    return Err(ModelError::BadCurve {
                        index: i,
                        why: "is open in one pose and closed in the other".into(),
                    });
                }
                c.posed(pts, i)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Cloth {
            curves,
            source_index: self.source_index.clone(),
            params: self.params.clone(),
            consts: self.consts,
            table: self.table.clone(),
            yarn_radius: self.yarn_radius,
            radius_source: self.radius_source,
            yarn_scale: self.yarn_scale,
            z_offsets: self.z_offsets.clone(),
            warnings: Vec::new(),
            seed: self.seed,
        })
    }

    /// Yarn-space z at arc length `s` (world units) of curve `curve`.
    pub fn yarn_z(&self, curve: usize, s: f32) -> f32 {
        s / self.yarn_scale + self.z_offsets[curve]
    }

    /// World position of a yarn-space point `p` (x, y used; z is the sample's) at a curve sample.
    pub fn world_from_yarn(&self, at: &CurveSample, p: Vec3) -> Vec3 {
        at.position + self.yarn_scale * (p.x * at.normal + p.y * at.binormal)
    }

    /// A fiber's radius in world units.
    pub fn fiber_radius_world(&self) -> f32 {
        self.params.fiber_radius * self.yarn_scale
    }

    /// Total control points and segments over all curves.
    pub fn counts(&self) -> (usize, usize) {
        self.curves.iter().fold((0, 0), |(p, s), c| {
            (p + c.point_count(), s + c.segment_count())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::preset;

    #[test]
    fn scale_maps_the_yarn_radius_and_bad_curves_warn() {
        let a: Vec<[f32; 3]> = (0..20).map(|i| [i as f32 * 0.1, 0.0, 0.0]).collect();
        let bad = [[0.0f32, 0.0, 0.0]];
        let raw: Vec<(bool, &[[f32; 3]])> = vec![(false, &a), (false, &bad)];
        let opts = ClothOptions {
            yarn_radius: Some(0.2),
            ..Default::default()
        };
        let c = Cloth::new(&raw, preset("cotton1").unwrap(), &opts).unwrap();
        assert_eq!(c.curves.len(), 1);
        assert_eq!(c.warnings.len(), 1);
        assert!((c.yarn_scale * c.params.yarn_radius() - 0.2).abs() < 1e-6);
        let lone = Cloth::new(
            &raw[..1],
            preset("cotton1").unwrap(),
            &ClothOptions::default(),
        )
        .unwrap();
        assert_eq!(lone.radius_source, RadiusSource::YarnUnits);
        assert!((lone.yarn_scale - 1.0).abs() < 1e-6);
        assert!(Cloth::new(&raw[1..], preset("cotton1").unwrap(), &opts).is_err());
        let neg = ClothOptions {
            yarn_radius: Some(-1.0),
            ..Default::default()
        };
        assert!(Cloth::new(&raw, preset("cotton1").unwrap(), &neg).is_err());
    }
}
