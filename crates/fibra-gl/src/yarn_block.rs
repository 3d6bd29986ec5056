//! The yarn uniform block: one `#[repr(C)]` struct that is also the GLSL declaration.
//!
//! "One fact, one place": the field list below generates both the Rust struct and the GLSL
//! `layout(std140) uniform YarnBlock { … } yarn;` text, and the GPU tests check the offsets GL
//! reports against the Rust layout. Only 4-byte scalars are used, so std140 and `repr(C)` agree
//! field by field; the block is padded to 16 bytes.

use fibra_model::cloth::Cloth;

macro_rules! glsl_type {
    (f32) => {
        "float"
    };
    (u32) => {
        "uint"
    };
}

macro_rules! std140_block {
    ($(#[$m:meta])* $name:ident, $glsl_name:literal, $instance:literal, { $($(#[$fm:meta])* $field:ident : $ty:ident),* $(,)? }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name { $($(#[$fm])* pub $field: $ty),* }

        impl $name {
            /// The GLSL declaration of this block.
            pub const GLSL: &'static str = concat!(
                "layout(std140) uniform ", $glsl_name, " {\n",
                $("    ", glsl_type!($ty), " ", stringify!($field), ";\n",)*
                "} ", $instance, ";\n"
            );
            /// Field names with their byte offsets in the Rust struct.
            pub fn offsets() -> Vec<(&'static str, usize)> {
                vec![$((stringify!($field), std::mem::offset_of!($name, $field))),*]
            }
        }
    };
}

std140_block!(
    /// Yarn-model constants of `fibra_model::yarn::YarnConsts` plus the cloth's world scale.
    YarnBlock, "YarnBlock", "yarn", {
    ply_count: u32,
    fibers_per_ply: u32,
    ply_radius: f32,
    ply_pitch: f32,
    ply_clockwise: u32,
    fiber_pitch: f32,
    fiber_clockwise: u32,
    ellipse_long: f32,
    ellipse_short: f32,
    rho_min: f32,
    rho_max: f32,
    migration_rate: f32,
    hair_noise: f32,
    /// World units per yarn unit.
    yarn_scale: f32,
    /// Fiber radius, world units.
    fiber_radius: f32,
    /// Catmull-Rom knot exponent (0 uniform, ½ centripetal, 1 chordal).
    knot_alpha: f32,
    /// Real fibers per ply the GPU draws at full detail (outermost first).
    real_fibers_per_ply: u32,
    /// Half-width of a ply (max ellipse semi-axis), yarn units.
    ply_half_width: f32,
    /// Half-width of the core billboard at full detail, yarn units.
    core_half_width: f32,
    /// Half-width of the whole yarn, yarn units (the yarn-level LOD ribbon).
    yarn_half_width: f32,
});

const _: () = assert!(std::mem::size_of::<YarnBlock>().is_multiple_of(16));

/// The most isolines one patch may have (GL_MAX_TESS_GEN_LEVEL is 64 on every driver we know).
pub const MAX_ISOLINES: u32 = 64;

/// Real fibers per ply the GPU can draw: K cores plus K·n fibers within [`MAX_ISOLINES`].
pub fn max_real_fibers_per_ply(ply_count: u32, fibers_per_ply: u32) -> u32 {
    ((MAX_ISOLINES - ply_count) / ply_count).min(fibers_per_ply)
}

impl YarnBlock {
    pub fn new(cloth: &Cloth) -> YarnBlock {
        let c = &cloth.consts;
        let p = &cloth.params;
        let real = max_real_fibers_per_ply(p.ply_count, p.fibers_per_ply);
        // The core stands for the inner fibers: its half-width reaches the outermost inner fiber.
        let inner_r = cloth.table.fibers.get(real as usize).map_or(0.0, |f| f.r);
        let half = p.ellipse_long.max(p.ellipse_short);
        YarnBlock {
            ply_count: c.ply_count,
            fibers_per_ply: p.fibers_per_ply,
            ply_radius: c.ply_radius,
            ply_pitch: c.ply_pitch,
            ply_clockwise: c.ply_clockwise as u32,
            fiber_pitch: c.fiber_pitch,
            fiber_clockwise: c.fiber_clockwise as u32,
            ellipse_long: c.ellipse_long,
            ellipse_short: c.ellipse_short,
            rho_min: c.rho_min,
            rho_max: c.rho_max,
            migration_rate: c.migration_rate,
            hair_noise: c.hair_noise,
            yarn_scale: cloth.yarn_scale,
            fiber_radius: cloth.fiber_radius_world(),
            knot_alpha: cloth.curves.first().map_or(0.0, |cv| cv.alpha),
            real_fibers_per_ply: real,
            ply_half_width: half,
            core_half_width: (inner_r * c.rho_max * half).max(0.3 * half),
            yarn_half_width: p.yarn_radius(),
        }
    }

    /// The ply's optical density for the physically based model's surround, per ply
    /// half-width (self_shadow's unit), from the yarn model instead of the fitted
    /// self_shadow_density: N fibers of radius r_f spread over the ply's elliptic
    /// cross-section (area π a b) stop rays across them at μ = N · 2 r_f / (π a b) (each
    /// fiber's shadow is 2 r_f wide; Beer-Lambert for randomly placed opaque fibers), so
    /// σ = μ a = 2 N r_f / (π b), a = the ply's half-width, b its shorter semi-axis. The
    /// shaders' `pbr_ply_density` uniform (yarn.frag.glsl), set once per draw.
    pub fn ply_optical_density(&self) -> f32 {
        let r_f = self.fiber_radius / self.yarn_scale.max(1e-9);
        let b = self.ellipse_short.min(self.ellipse_long).max(1e-9);
        2.0 * self.fibers_per_ply as f32 * r_f / (std::f32::consts::PI * b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ply_optical_density_follows_the_fibers_in_a_ply() {
        let pts: Vec<[f32; 3]> = (0..4).map(|i| [i as f32 * 0.3, 0.0, 0.0]).collect();
        let p = fibra_model::presets::preset("cotton1").unwrap();
        let cloth = |p: fibra_model::params::YarnParams| {
            Cloth::new(
                &[(false, &pts[..])],
                p,
                &fibra_model::cloth::ClothOptions::default(),
            )
            .unwrap()
        };
        let base = YarnBlock::new(&cloth(p.clone())).ply_optical_density();
        // cotton1: 75 fibers of radius 0.0012 over a ply whose short semi-axis is 0.0200.
        assert!(
            (base - 2.0 * 75.0 * 0.0012 / (std::f32::consts::PI * 0.0200419)).abs() < 1e-3 * base
        );
        let mut thick = p.clone();
        thick.fiber_radius *= 2.0;
        let mut sparse = p;
        sparse.fibers_per_ply /= 3;
        assert!(YarnBlock::new(&cloth(thick)).ply_optical_density() > 1.9 * base);
        assert!(YarnBlock::new(&cloth(sparse)).ply_optical_density() < 0.4 * base);
    }

    #[test]
    fn glsl_declaration_lists_every_field_in_order() {
        let names: Vec<&str> = YarnBlock::offsets().iter().map(|(n, _)| *n).collect();
        let mut at = 0;
        for n in &names {
            let i = YarnBlock::GLSL[at..]
                .find(&format!(" {n};"))
                .expect("field declared")
                + at;
            at = i;
        }
        assert!(YarnBlock::GLSL.starts_with("layout(std140) uniform YarnBlock {"));
        for (i, (_, off)) in YarnBlock::offsets().iter().enumerate() {
            assert_eq!(*off, 4 * i, "4-byte scalars are packed like std140");
        }
    }

    #[test]
    fn real_fibers_fit_in_64_isolines() {
        assert_eq!(max_real_fibers_per_ply(3, 75), 20);
        assert_eq!(max_real_fibers_per_ply(2, 150), 31);
        assert_eq!(max_real_fibers_per_ply(2, 10), 10);
        for k in 1..=16 {
            assert!(k + k * max_real_fibers_per_ply(k, 1000) <= MAX_ISOLINES);
        }
    }
}
