//! The core-fiber texture: a ply's inner fibers baked into an image that the GPU maps onto one
//! camera-facing billboard per ply (the "core fiber" of Wu & Yuksel, I3D 2017; reference §3.3,
//! seed §7, §16).
//!
//! How it works: ply 0 of the yarn is taken straight, in its own untwisted frame
//! ([`fiber_point_in_ply`]: the model's fiber evaluator without ply offset and ply twist), with
//! only its inner fibers (`first_inner..m`, outermost first in the table) and with flyaways off.
//! Each fiber is a cylinder of radius `fiber_radius`. The camera looks along −y, so the image is
//! the orthographic projection onto the (x, z) plane: u = z/α over one fiber pitch α and
//! v = 0.5 + x/(2E) across, E = max(e_X, e_Y). Every subsample column (supersample² subsamples
//! per texel) is a plane z = const; in that plane a locally straight cylinder cuts an ellipse, and
//! the ray down −y at offset x hits it where the quadratic of [`cylinder_hit`] has its upper root.
//! The nearest hit (largest y) per subsample wins, and a texel averages its hit subsamples:
//! coverage is the hit fraction.
//!
//! Seamless in u: the fiber angle 2πz/α repeats every pitch, but the migration phase s·2πz/α does
//! only for a whole-number rate s. So the bake draws, over z ∈ [0, α), the path
//! `B(z) = (1 − w)·P(z) + w·P(z − α)` with w = smoothstep(z/α) ([`Setup::tile_point`]): P(z) and
//! P(z − α) lie at the same angle and differ only in their migration radius, so B is the fiber
//! with its radius cross-faded from the value one pitch back; B(α) = P(0) and, as w' = 0 at both
//! ends, B'(α) = B'(0): position and tangent meet across the seam exactly, and each fiber is drawn
//! once. For whole-number s, B = P. (Overlaying the pitches z ∈ [−α, 2α) modulo α instead would
//! draw each fiber three times at three radii and still leave a seam.) Texel columns are
//! independent and baked in parallel: the result is the same on any thread count.

use fibra_model::yarn::{
    fiber_point_in_yarn, FiberSample, FiberTable, PeriodSample, YarnConsts, PERIOD_TABLE_LEN,
};
use fibra_model::YarnParams;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Largest texture side accepted; larger requests are clamped (no panics on odd options).
pub const MAX_CORE_TEXTURE_SIDE: u32 = 4096;
/// Largest supersampling factor accepted per axis.
pub const MAX_CORE_SUPERSAMPLE: u32 = 16;

/// What to bake.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CoreTextureOptions {
    /// Texels along u (along the ply, one fiber pitch).
    pub width: u32,
    /// Texels along v (across the ply).
    pub height: u32,
    /// Fibers of the ply that the GPU draws as real fibers (the outermost ones); the texture
    /// holds fibers `first_inner..m`. Values ≥ m give an empty texture.
    pub first_inner: u32,
    /// Subsamples per texel along each axis (coverage has `supersample²` levels).
    pub supersample: u32,
}

impl Default for CoreTextureOptions {
    fn default() -> Self {
        CoreTextureOptions {
            width: 128,
            height: 64,
            // The released real-time renderer keeps the 20 outermost fibers per ply (reference §1.9).
            first_inner: 20,
            supersample: 4,
        }
    }
}

/// A baked core-fiber texture. Row-major, row 0 is v = 0, column 0 is u = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct CoreTexture {
    pub width: u32,
    pub height: u32,
    /// RGBA8: r,g = normal.xy·0.5+0.5, b = depth, a = coverage
    pub normal_depth_coverage: Vec<u8>,
    /// RGBA8: r,g = direction.xy·0.5+0.5 (unit, v then u), b = radial × coverage, a =
    /// coverage. The radial is premultiplied so that a mip level's b/a is the mean radial of
    /// the fibers it covers (empty texels, b = 0, would otherwise pull it toward the center
    /// and darken the distance AO of a distant core).
    pub direction_radial: Vec<u8>,
}

/// One texel decoded from the two images.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoreTexel {
    /// Fraction of the texel covered by fibers, 0..1.
    pub coverage: f32,
    /// Unit normal in the billboard frame (x = +v, y = +u, z toward the camera); z ≥ 0.
    pub normal: Vec3,
    /// Height of the hit toward the camera, 0..1 over [−E, E].
    pub depth: f32,
    /// Projected fiber tangent (v, u components, yarn units), unit.
    pub direction: Vec2,
    /// Distance of the hit fiber from the ply center, 0..1 over E.
    pub radial: f32,
}

/// The nearest hit of one subsample.
#[derive(Clone, Copy, Debug)]
struct Hit {
    /// y of the hit point (toward the camera); −∞ for none.
    y: f32,
    /// Normal in the billboard frame.
    n: Vec3,
    dir: Vec2,
    radial: f32,
}

const MISS: Hit = Hit {
    y: f32::NEG_INFINITY,
    n: Vec3::Z,
    dir: Vec2::Y,
    radial: 0.0,
};

/// Everything a column needs, resolved once.
struct Setup {
    c: YarnConsts,
    fibers: Vec<FiberSample>,
    regular: Vec<PeriodSample>,
    alpha: f32,
    half_width: f32,
    radius: f32,
    width: u32,
    height: u32,
    ss: u32,
}

/// Fiber `f` at z in its ply's untwisted frame: [`fiber_point_in_yarn`] (Zhao 2016 Eq. 2–3 and
/// the ellipse of §3.2, seed §2–3) with the ply offset and ply twist of Eq. (4) removed. It is
/// the model's own evaluator with R^ply = 0, an infinite ply pitch (ply twist angle 0) and ply
/// base angle 0 (ply 0): the short ellipse axis e_Y lies along x, the long e_X along y.
pub fn fiber_point_in_ply(c: &YarnConsts, f: &FiberSample, row: &[PeriodSample], z: f32) -> Vec3 {
    let flat = YarnConsts {
        ply_radius: 0.0,
        ply_pitch: f32::INFINITY,
        ..*c
    };
    let f0 = FiberSample { ply: 0, ..*f };
    fiber_point_in_yarn(&flat, &f0, row, z).p
}

/// Where the ray down −y at `dx` (from the axis point, in the plane z = const) first meets a
/// cylinder of radius `r` about unit axis `t` (t.z > 0): the upward offset `dy` and the outward
/// unit normal, or `None` on a miss. Points q = (dx, dy, 0) in the cylinder satisfy
/// |q|² − (q·t)² ≤ r² (distance to the axis), a quadratic a·dy² + b·dy + c ≤ 0 with
/// a = 1 − t_y², b = −2·dx·t_x·t_y, c = dx²(1 − t_x²) − r²; the nearest hit is its upper root.
fn cylinder_hit(dx: f32, t: Vec3, r: f32) -> Option<(f32, Vec3)> {
    let a = 1.0 - t.y * t.y;
    let b = -2.0 * dx * t.x * t.y;
    let c = dx * dx * (1.0 - t.x * t.x) - r * r;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 || a <= 0.0 {
        return None;
    }
    let dy = (-b + disc.sqrt()) / (2.0 * a);
    let q = Vec3::new(dx, dy, 0.0);
    let n = (q - q.dot(t) * t).try_normalize()?;
    Some((dy, n))
}

impl Setup {
    fn new(params: &YarnParams, table: &FiberTable, opts: &CoreTextureOptions) -> Self {
        let m = table.fibers_per_ply;
        let first = opts.first_inner.min(m);
        // Ply 0 is the first m fibers of the ply-major table.
        let fibers = table
            .fibers
            .iter()
            .take(m as usize)
            .skip(first as usize)
            .copied()
            .collect();
        let mut ss = opts.supersample.clamp(1, MAX_CORE_SUPERSAMPLE);
        let height = opts.height.clamp(1, MAX_CORE_TEXTURE_SIDE);
        // Bound the per-column scratch (ss × height·ss hits) to about 16 MiB.
        while ss > 1 && (ss * ss * height) as usize > (1 << 19) {
            ss -= 1;
        }
        Setup {
            c: YarnConsts::new(params),
            fibers,
            regular: vec![PeriodSample::REGULAR; PERIOD_TABLE_LEN],
            alpha: params.fiber_pitch,
            half_width: params.ellipse_long.max(params.ellipse_short),
            radius: params.fiber_radius,
            width: opts.width.clamp(1, MAX_CORE_TEXTURE_SIDE),
            height,
            ss,
        }
    }

    /// Whether the geometry can be rasterized at all (bad parameters give an empty texture).
    fn drawable(&self) -> bool {
        let ok = |v: f32| v.is_finite() && v > 0.0;
        !self.fibers.is_empty() && ok(self.alpha) && ok(self.half_width) && ok(self.radius)
    }

    /// The fiber's tileable path at z ∈ [0, α): its in-ply point with the migration radius
    /// cross-faded to that of one pitch back, `B(z) = (1 − w)·P(z) + w·P(z − α)` with
    /// w = 3u² − 2u³, u = z/α (see the module notes). Flyaways off: regular periods only.
    fn tile_point(&self, f: &FiberSample, z: f32) -> Vec3 {
        let u = z / self.alpha;
        let w = u * u * (3.0 - 2.0 * u);
        let p = fiber_point_in_ply(&self.c, f, &self.regular, z);
        let q = fiber_point_in_ply(&self.c, f, &self.regular, z - self.alpha);
        p.truncate().lerp(q.truncate(), w).extend(z)
    }

    /// Unit tangent of the tileable path at z by a central difference (the path is smooth).
    fn tangent(&self, f: &FiberSample, z: f32) -> Vec3 {
        let h = 1e-3 * self.alpha;
        (self.tile_point(f, z + h) - self.tile_point(f, z - h)).normalize_or_zero()
    }

    /// Draw fiber `f` at z into one subsample column (`col[row]`, row 0 at v = 0).
    fn splat(&self, f: &FiberSample, z: f32, col: &mut [Hit]) {
        let p = self.tile_point(f, z);
        let t = self.tangent(f, z);
        if t.z <= 0.0 {
            return;
        }
        // The cylinder's cut with the plane z = const reaches |dx| ≤ r·√(1 − t_y²)/t_z
        // (the discriminant of `cylinder_hit` is ≥ 0 exactly there).
        let reach = self.radius * (1.0 - t.y * t.y).max(0.0).sqrt() / t.z;
        let rows = col.len() as f32;
        let to_row = |x: f32| (x / (2.0 * self.half_width) + 0.5) * rows - 0.5;
        let lo = to_row(p.x - reach).ceil().max(0.0) as usize;
        let hi = to_row(p.x + reach).floor().min(rows - 1.0);
        if hi < 0.0 {
            return;
        }
        let dir = Vec2::new(t.x, t.z).normalize_or(Vec2::Y);
        let radial = (p.truncate().length() / self.half_width).min(1.0);
        for (r, slot) in col.iter_mut().enumerate().take(hi as usize + 1).skip(lo) {
            let x = ((r as f32 + 0.5) / rows - 0.5) * 2.0 * self.half_width;
            let Some((dy, n)) = cylinder_hit(x - p.x, t, self.radius) else {
                continue;
            };
            if p.y + dy > slot.y {
                *slot = Hit {
                    y: p.y + dy,
                    // Ply frame (x across, y to camera, z along) → billboard (x = v, y = u, z = camera).
                    n: Vec3::new(n.x, n.z, n.y),
                    dir,
                    radial,
                };
            }
        }
    }

    /// The nearest hits of the `ss` subsample columns of texel column `tu`, column-major.
    fn rasterize_texel_column(&self, tu: u32) -> Vec<Hit> {
        let rows = (self.height * self.ss) as usize;
        let mut hits = vec![MISS; rows * self.ss as usize];
        let sub_cols = (self.width * self.ss) as f32;
        for (s, col) in hits.chunks_mut(rows).enumerate() {
            let z = ((tu * self.ss) as f32 + s as f32 + 0.5) / sub_cols * self.alpha;
            for f in &self.fibers {
                self.splat(f, z, col);
            }
        }
        hits
    }

    /// Resolve texel (tu, tv) from the column's hits: the two RGBA8 texels.
    fn resolve(&self, hits: &[Hit], tv: u32) -> ([u8; 4], [u8; 4]) {
        let rows = (self.height * self.ss) as usize;
        let (mut n, mut dir) = (Vec3::ZERO, Vec2::ZERO);
        let (mut depth, mut radial, mut count) = (0.0f32, 0.0f32, 0u32);
        for s in 0..self.ss as usize {
            for r in (tv * self.ss) as usize..((tv + 1) * self.ss) as usize {
                let h = &hits[s * rows + r];
                if h.y > f32::NEG_INFINITY {
                    n += h.n;
                    dir += h.dir;
                    depth += (h.y / self.half_width * 0.5 + 0.5).clamp(0.0, 1.0);
                    radial += h.radial;
                    count += 1;
                }
            }
        }
        if count == 0 {
            return ([128, 128, 0, 0], [128, 128, 0, 0]);
        }
        let k = count as f32;
        let n = n.normalize_or(Vec3::Z);
        let dir = dir.normalize_or(Vec2::Y);
        let a = unorm(k / (self.ss * self.ss) as f32);
        (
            [snorm(n.x), snorm(n.y), unorm(depth / k), a],
            [
                snorm(dir.x),
                snorm(dir.y),
                unorm(radial / (self.ss * self.ss) as f32),
                a,
            ],
        )
    }
}

fn unorm(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

fn snorm(x: f32) -> u8 {
    unorm(x * 0.5 + 0.5)
}

/// Bake the core-fiber texture of ply 0 of `table` (the texture is shared by all plies).
/// Options are clamped to 1..=[`MAX_CORE_TEXTURE_SIDE`] texels and
/// 1..=[`MAX_CORE_SUPERSAMPLE`] subsamples; `first_inner ≥ m` or non-positive α, ellipse or
/// fiber radius give a texture with zero coverage. Deterministic on any thread count.
pub fn bake_core_texture(
    params: &YarnParams,
    table: &FiberTable,
    opts: &CoreTextureOptions,
) -> CoreTexture {
    let s = Setup::new(params, table, opts);
    let (w, h) = (s.width as usize, s.height as usize);
    let empty = ([128u8, 128, 0, 0], [128u8, 128, 0, 0]);
    let columns: Vec<Vec<([u8; 4], [u8; 4])>> = (0..s.width)
        .into_par_iter()
        .map(|tu| {
            if !s.drawable() {
                return vec![empty; h];
            }
            let hits = s.rasterize_texel_column(tu);
            (0..s.height).map(|tv| s.resolve(&hits, tv)).collect()
        })
        .collect();
    let mut ndc = vec![0u8; w * h * 4];
    let mut dr = vec![0u8; w * h * 4];
    for (tu, col) in columns.iter().enumerate() {
        for (tv, (a, b)) in col.iter().enumerate() {
            let i = (tv * w + tu) * 4;
            ndc[i..i + 4].copy_from_slice(a);
            dr[i..i + 4].copy_from_slice(b);
        }
    }
    CoreTexture {
        width: s.width,
        height: s.height,
        normal_depth_coverage: ndc,
        direction_radial: dr,
    }
}

impl CoreTexture {
    /// Mean coverage over all texels, 0..1.
    pub fn mean_coverage(&self) -> f32 {
        let n = (self.width * self.height).max(1) as f32;
        let sum: u64 = self
            .normal_depth_coverage
            .chunks_exact(4)
            .map(|t| t[3] as u64)
            .sum();
        sum as f32 / (255.0 * n)
    }

    /// Texel (`col` along u, `row` along v) decoded; `None` outside the image.
    pub fn texel(&self, col: u32, row: u32) -> Option<CoreTexel> {
        if col >= self.width || row >= self.height {
            return None;
        }
        let i = ((row * self.width + col) * 4) as usize;
        let a = self.normal_depth_coverage.get(i..i + 4)?;
        let b = self.direction_radial.get(i..i + 4)?;
        let sn = |x: u8| x as f32 / 255.0 * 2.0 - 1.0;
        let (nx, ny) = (sn(a[0]), sn(a[1]));
        Some(CoreTexel {
            coverage: a[3] as f32 / 255.0,
            normal: Vec3::new(nx, ny, (1.0 - nx * nx - ny * ny).max(0.0).sqrt()),
            depth: a[2] as f32 / 255.0,
            direction: Vec2::new(sn(b[0]), sn(b[1])),
            radial: if b[3] == 0 {
                0.0
            } else {
                (b[2] as f32 / b[3] as f32).min(1.0)
            },
        })
    }

    /// An opaque RGBA8 picture of the texture for looking at it (width × height, row 0 = v = 0):
    /// the fibers Lambert-shaded from their normals by a light at the upper left of the camera,
    /// darkened with depth, over black where the coverage is 0.
    pub fn to_png_rgba(&self) -> Vec<u8> {
        let light = Vec3::new(-0.4, 0.5, 0.77).normalize();
        let mut out = Vec::with_capacity((self.width * self.height * 4) as usize);
        for row in 0..self.height {
            for col in 0..self.width {
                let g = self.texel(col, row).map_or(0.0, |t| {
                    let shade = 0.2 + 0.8 * t.normal.dot(light).max(0.0);
                    t.coverage * shade * (0.4 + 0.6 * t.depth)
                });
                let v = unorm(g);
                out.extend_from_slice(&[v, v, v, 255]);
            }
        }
        out
    }
}

/// Baked textures by (parameters, seed, options).
fn cache() -> &'static Mutex<HashMap<String, Arc<CoreTexture>>> {
    static CACHE: OnceLock<Mutex<HashMap<String, Arc<CoreTexture>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// [`bake_core_texture`] through an in-memory cache keyed by (the parameters' debug text,
/// `seed`, `opts`); `table` must be the table of `params` and `seed`. Later calls with the same
/// key share one texture.
pub fn cached_core_texture(
    params: &YarnParams,
    seed: u64,
    table: &FiberTable,
    opts: &CoreTextureOptions,
) -> Arc<CoreTexture> {
    let key = format!("{params:?}|{seed}|{opts:?}");
    let lock = |m: &'static Mutex<_>| m.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(t) = lock(cache()).get(&key) {
        return Arc::clone(t);
    }
    // Bake outside the lock: other yarn types can bake at the same time.
    let t = Arc::new(bake_core_texture(params, table, opts));
    Arc::clone(lock(cache()).entry(key).or_insert(t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use fibra_model::presets::preset;
    use fibra_model::yarn::helix::twist_angle;
    use fibra_model::yarn::ply::{ply_base_angle, ply_to_yarn};

    #[test]
    fn in_ply_points_are_the_yarn_points_without_offset_and_twist() {
        // With flyaways on, so loop and hair periods are compared too.
        let p = preset("rayon4").unwrap();
        let c = YarnConsts::new(&p);
        let t = FiberTable::new(&p, 3);
        assert_eq!(ply_base_angle(0, c.ply_count), 0.0);
        for j in (0..p.fibers_per_ply).step_by(7) {
            let (f, row) = t.fiber(0, j);
            for k in 0..400 {
                let z = k as f32 * 0.01 - 2.0;
                let q = fiber_point_in_ply(&c, f, row, z);
                let twist = twist_angle(z, c.ply_pitch, c.ply_clockwise);
                let back = ply_to_yarn(q.truncate(), 0.0, c.ply_radius, twist);
                let y = fiber_point_in_yarn(&c, f, row, z).p;
                assert!((back - y.truncate()).length() < 1e-6, "fiber {j} z {z}");
                assert_eq!(q.z, z);
            }
        }
    }

    #[test]
    fn cylinder_hits_face_the_camera_and_are_perpendicular_to_the_axis() {
        let r = 0.01;
        for t in [
            Vec3::Z,
            Vec3::new(0.3, 0.2, 0.9),
            Vec3::new(-0.5, -0.4, 0.6),
        ] {
            let t = t.normalize();
            let reach = r * (1.0 - t.y * t.y).sqrt() / t.z;
            let mut hits = 0;
            for k in -20..=20 {
                let dx = k as f32 / 20.0 * reach * 1.2;
                match cylinder_hit(dx, t, r) {
                    Some((dy, n)) => {
                        hits += 1;
                        assert!(dx.abs() <= reach * 1.0001, "hit beyond the reach");
                        assert!((n.length() - 1.0).abs() < 1e-5 && n.dot(t).abs() < 1e-5);
                        assert!(n.y >= -1e-6, "the nearest hit faces +y: {n}");
                        // The hit point lies on the cylinder.
                        let q = Vec3::new(dx, dy, 0.0);
                        assert!(((q - q.dot(t) * t).length() - r).abs() < 1e-6);
                    }
                    None => assert!(dx.abs() >= reach * 0.9999, "miss inside the reach {dx}"),
                }
            }
            assert!(hits >= 30);
        }
    }

    #[test]
    fn the_tile_path_meets_itself_across_the_seam() {
        // rayon1 (s = 1.9) and silk2 (s = 1.2): migration is not periodic in α.
        for name in ["rayon1", "silk2"] {
            let p = preset(name).unwrap();
            let t = FiberTable::new(&p, 2);
            let s = Setup::new(&p, &t, &CoreTextureOptions::default());
            let (a, eps) = (p.fiber_pitch, 1e-6 * p.fiber_pitch);
            let mut moved = 0.0f32;
            for f in &s.fibers {
                let (p0, p1) = (s.tile_point(f, 0.0), s.tile_point(f, a));
                assert!((p0 - p1).truncate().length() < 1e-6, "{name}: position");
                let (t0, t1) = (s.tangent(f, eps), s.tangent(f, a - eps));
                assert!((t0 - t1).length() < 2e-3, "{name}: tangent {t0} vs {t1}");
                // The raw model path misses itself by more than a fiber width: the cross-fade works.
                let raw = |z| fiber_point_in_ply(&s.c, f, &s.regular, z).truncate();
                moved = moved.max((raw(0.0) - raw(a)).length());
            }
            assert!(moved > p.fiber_radius, "{name}: {moved}");
        }
    }

    #[test]
    fn odd_options_are_clamped_not_panics() {
        let p = preset("silk1").unwrap();
        let t = FiberTable::new(&p, 1);
        let o = CoreTextureOptions {
            width: 0,
            height: 0,
            first_inner: 0,
            supersample: 0,
        };
        let tex = bake_core_texture(&p, &t, &o);
        assert_eq!((tex.width, tex.height), (1, 1));
        assert_eq!(tex.normal_depth_coverage.len(), 4);
        let mut bad = p.clone();
        bad.fiber_pitch = f32::NAN;
        let tex = bake_core_texture(&bad, &t, &CoreTextureOptions::default());
        assert_eq!(tex.mean_coverage(), 0.0);
    }
}
