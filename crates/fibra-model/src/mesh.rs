//! A triangle mesh with a UV unwrap: the garment a knit is laid on (plain data, no I/O).
//!
//! Positions and UVs are indexed separately, as in OBJ and as a UV unwrap needs: a mesh
//! vertex on a seam has one position and one UV per side of the seam. Two triangles that share
//! an edge's UV corners belong to the same UV island (garment panel); two that share only its
//! position corners meet along a seam.

/// A triangle mesh whose every corner has a position index and a UV index.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions in model units.
    pub positions: Vec<[f32; 3]>,
    /// Texture coordinates (UV).
    pub uvs: Vec<[f32; 2]>,
    /// Triangles: position index of each corner.
    pub tris: Vec<[u32; 3]>,
    /// Triangles: UV index of each corner; the same length as `tris`, or empty when the mesh
    /// has no UVs (then `uvs` is empty too).
    pub uv_tris: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Check indices and coordinates: every index in range, every coordinate finite.
    /// `Err` says what is wrong (the first problem found).
    pub fn validate(&self) -> Result<(), String> {
        if self.tris.is_empty() {
            return Err("the mesh has no triangles".into());
        }
        if !self.uv_tris.is_empty() && self.uv_tris.len() != self.tris.len() {
            return Err(format!(
                "{} triangles but {} UV triangles",
                self.tris.len(),
                self.uv_tris.len()
            ));
        }
        if let Some(i) = self
            .positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(format!(
                "vertex {i} has a non-finite coordinate {:?}",
                self.positions[i]
            ));
        }
        if let Some(i) = self
            .uvs
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(format!("UV {i} is not finite {:?}", self.uvs[i]));
        }
        let (np, nu) = (self.positions.len(), self.uvs.len());
        for (t, p) in self.tris.iter().enumerate() {
            if p.iter().any(|&i| i as usize >= np) {
                return Err(format!(
                    "triangle {t} names a vertex past the {np} there are"
                ));
            }
        }
        for (t, u) in self.uv_tris.iter().enumerate() {
            if u.iter().any(|&i| i as usize >= nu) {
                return Err(format!("triangle {t} names a UV past the {nu} there are"));
            }
        }
        Ok(())
    }

    /// Whether every triangle has UVs.
    pub fn has_uvs(&self) -> bool {
        !self.uv_tris.is_empty()
    }

    /// Surface area in model units².
    pub fn area(&self) -> f64 {
        self.tris
            .iter()
            .map(|t| {
                let [a, b, c] =
                    t.map(|i| glam::DVec3::from(self.positions[i as usize].map(f64::from)));
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// Axis-aligned bounds of the positions (min, max); zeros for an empty mesh.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        if self.positions.is_empty() {
            return ([0.0; 3], [0.0; 3]);
        }
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}
