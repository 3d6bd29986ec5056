//! glTF 2.0 meshes in a pose: node transforms, morph targets and skins, still or animated.
//!
//! How it works: [`Gltf`] holds a parsed document and its buffers. [`Gltf::mesh_at`] walks the
//! default scene (always in the same order, so every pose has the same vertices and
//! triangles) and places every triangle primitive's vertices:
//! - morph targets (glTF 2.0 §3.7.2.2): `p = p₀ + Σᵢ wᵢ · Δpᵢ`, the weights from the node's
//!   animated or default `weights`, else the mesh's, else zero;
//! - skinning (§3.7.3): `p' = Σₖ w_k · J(j_k) · p` with the joint matrix
//!   `J(j) = world(joint j) · inverseBindMatrix(j)` (the skinned node's own transform is
//!   ignored, as the specification says); a mesh without a skin goes through its node's world
//!   transform.
//!
//! An animation (the file's first) is a set of channels, each a sampler of key times and values
//! for one node's translation, rotation, scale or morph weights; at time `t` a channel's value is
//! held before the first key and after the last, and between keys interpolated linearly
//! (rotations by normalized spherical interpolation, §3.11) or held (`STEP`). `CUBICSPLINE`
//! samplers are refused in one line. Without an animation the pose is the file's still one.

use crate::IoError;
use fibra_model::mesh::TriMesh;
use glam::{Mat4, Quat, Vec3};
use std::path::{Path, PathBuf};

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Property {
    Translation,
    Rotation,
    Scale,
    Weights,
}

/// One animation channel: key times and, per key, `width` values.
#[derive(Clone, Debug)]
struct Channel {
    node: usize,
    property: Property,
    times: Vec<f32>,
    values: Vec<f32>,
    width: usize,
    step: bool,
}

impl Channel {
    /// The value at time `t`.
    fn sample(&self, t: f32) -> Vec<f32> {
        let key = |k: usize| &self.values[k * self.width..(k + 1) * self.width];
        let n = self.times.len();
        if t <= self.times[0] || n == 1 {
            return key(0).to_vec();
        }
        if t >= self.times[n - 1] {
            return key(n - 1).to_vec();
        }
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let (a, b) = (key(k), key(k + 1));
        if self.step {
            return a.to_vec();
        }
        let u = (t - self.times[k]) / (self.times[k + 1] - self.times[k]);
        if self.property == Property::Rotation {
            let qa = Quat::from_slice(a).normalize();
            let qb = Quat::from_slice(b).normalize();
            return qa.slerp(qb, u).normalize().to_array().to_vec();
        }
        a.iter().zip(b).map(|(x, y)| x + (y - x) * u).collect()
    }
}

/// A glTF file ready to be posed.
pub struct Gltf {
    path: PathBuf,
    doc: gltf::Document,
    buffers: Vec<Vec<u8>>,
    channels: Vec<Channel>,
    /// The animation's first and last key times, seconds (`None`: not animated).
    pub span: Option<(f32, f32)>,
}

impl Gltf {
    /// Read a `.gltf` or `.glb` with its buffers and its first animation, checked.
    pub fn open(path: &Path) -> Result<Gltf, IoError> {
        let bad = |why: String| IoError::format(path, why);
        let g =
            gltf::Gltf::open(path).map_err(|e| bad(format!("not a readable glTF file ({e})")))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut buffers = Vec::new();
        for b in g.document.buffers() {
            let data = match b.source() {
                gltf::buffer::Source::Bin => g
                    .blob
                    .clone()
                    .ok_or_else(|| bad("buffer 0 is the GLB blob, but there is none".into()))?,
                gltf::buffer::Source::Uri(uri) => {
                    crate::mesh::buffer_from_uri(uri, dir).map_err(bad)?
                }
            };
            if data.len() < b.length() {
                return Err(bad(format!(
                    "buffer {} holds {} bytes, {} declared",
                    b.index(),
                    data.len(),
                    b.length()
                )));
            }
            buffers.push(data);
        }
        let mut out = Gltf {
            path: path.to_path_buf(),
            doc: g.document,
            buffers,
            channels: Vec::new(),
            span: None,
        };
        out.read_animation().map_err(bad)?;
        Ok(out)
    }

    fn read_animation(&mut self) -> Result<(), String> {
        let Some(anim) = self.doc.animations().next() else {
            return Ok(());
        };
        let buffers = &self.buffers;
        let mut channels = Vec::new();
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for (c, ch) in anim.channels().enumerate() {
            let what = format!("animation 0, channel {c}");
            let step = match ch.sampler().interpolation() {
                gltf::animation::Interpolation::Linear => false,
                gltf::animation::Interpolation::Step => true,
                gltf::animation::Interpolation::CubicSpline => {
                    return Err(format!(
                        "{what}: CUBICSPLINE interpolation is not supported (export with LINEAR or STEP)"
                    ))
                }
            };
            let reader = ch.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
            let times: Vec<f32> = reader
                .read_inputs()
                .ok_or_else(|| format!("{what}: no key times"))?
                .collect();
            use gltf::animation::util::ReadOutputs as O;
            let (property, values, width): (Property, Vec<f32>, usize) = match reader
                .read_outputs()
                .ok_or_else(|| format!("{what}: no key values"))?
            {
                O::Translations(v) => (Property::Translation, v.flatten().collect(), 3),
                O::Rotations(v) => (Property::Rotation, v.into_f32().flatten().collect(), 4),
                O::Scales(v) => (Property::Scale, v.flatten().collect(), 3),
                O::MorphTargetWeights(v) => {
                    let v: Vec<f32> = v.into_f32().collect();
                    let w = v.len() / times.len().max(1);
                    (Property::Weights, v, w.max(1))
                }
            };
            if times.is_empty() {
                return Err(format!("{what}: no key times"));
            }
            if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] <= w[0]) {
                return Err(format!("{what}: key times must be finite and increasing"));
            }
            if values.len() != times.len() * width {
                return Err(format!(
                    "{what}: {} key values for {} key times of {width} values each",
                    values.len(),
                    times.len()
                ));
            }
            if values.iter().any(|v| !v.is_finite()) {
                return Err(format!("{what}: a key value is not a finite number"));
            }
            let node = ch.target().node();
            if property == Property::Weights {
                let targets = node
                    .mesh()
                    .and_then(|m| m.primitives().next())
                    .map_or(0, |p| p.morph_targets().len());
                if width != targets {
                    return Err(format!(
                        "{what}: {width} morph weights per key, node {}'s mesh has {targets} morph targets",
                        node.index()
                    ));
                }
            }
            lo = lo.min(times[0]);
            hi = hi.max(times[times.len() - 1]);
            channels.push(Channel {
                node: node.index(),
                property,
                times,
                values,
                width,
                step,
            });
        }
        if channels.is_empty() {
            return Err("animation 0 has no channels".into());
        }
        self.channels = channels;
        self.span = Some((lo, hi));
        Ok(())
    }

    /// Node `i`'s local transform and morph weights at time `t` (`None`: the still pose).
    fn local(&self, node: &gltf::Node, t: Option<f32>) -> (Mat4, Option<Vec<f32>>) {
        let (tr, rot, sc) = node.transform().decomposed();
        let (mut tr, mut rot, mut sc) = (Vec3::from(tr), Quat::from_array(rot), Vec3::from(sc));
        let mut weights = node.weights().map(|w| w.to_vec());
        if let Some(t) = t {
            for c in self.channels.iter().filter(|c| c.node == node.index()) {
                let v = c.sample(t);
                match c.property {
                    Property::Translation => tr = Vec3::from_slice(&v),
                    Property::Rotation => rot = Quat::from_slice(&v).normalize(),
                    Property::Scale => sc = Vec3::from_slice(&v),
                    Property::Weights => weights = Some(v),
                }
            }
        }
        (Mat4::from_scale_rotation_translation(sc, rot, tr), weights)
    }

    /// The mesh of the default scene at time `t` (`None`: the still pose), checked.
    pub fn mesh_at(&self, t: Option<f32>) -> Result<TriMesh, IoError> {
        let bad = |why: String| IoError::format(&self.path, why);
        let scene = self
            .doc
            .default_scene()
            .or_else(|| self.doc.scenes().next());
        // World matrices and weights of every node of the scene, parents first.
        let n = self.doc.nodes().len();
        let mut world = vec![Mat4::IDENTITY; n];
        let mut weights: Vec<Option<Vec<f32>>> = vec![None; n];
        let mut order = Vec::new();
        let mut stack: Vec<(gltf::Node, Mat4)> = match &scene {
            Some(s) => s.nodes().map(|nd| (nd, Mat4::IDENTITY)).collect(),
            None => Vec::new(),
        };
        let mut seen = vec![false; n];
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut seen[node.index()], true) {
                return Err(bad(format!(
                    "node {} is reached twice (a cycle)",
                    node.index()
                )));
            }
            let (local, w) = self.local(&node, t);
            let m = parent * local;
            world[node.index()] = m;
            weights[node.index()] = w;
            for child in node.children() {
                stack.push((child, m));
            }
            order.push(node);
        }
        let mut out = TriMesh::default();
        let mut all_uv = true;
        for node in order {
            let Some(mesh) = node.mesh() else { continue };
            let w = weights[node.index()]
                .clone()
                .or_else(|| mesh.weights().map(|w| w.to_vec()));
            let joints: Option<Vec<Mat4>> = match node.skin() {
                Some(skin) => {
                    let r = skin.reader(|b| self.buffers.get(b.index()).map(|v| v.as_slice()));
                    let ibm: Vec<Mat4> = r
                        .read_inverse_bind_matrices()
                        .map(|m| m.map(|c| Mat4::from_cols_array_2d(&c)).collect())
                        .unwrap_or_default();
                    let js: Vec<Mat4> = skin
                        .joints()
                        .enumerate()
                        .map(|(k, j)| {
                            world[j.index()] * ibm.get(k).copied().unwrap_or(Mat4::IDENTITY)
                        })
                        .collect();
                    Some(js)
                }
                None => None,
            };
            for prim in mesh.primitives() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    continue;
                }
                let reader = prim.reader(|b| self.buffers.get(b.index()).map(|v| v.as_slice()));
                let Some(pos) = reader.read_positions() else {
                    continue;
                };
                let mut p: Vec<Vec3> = pos.map(Vec3::from).collect();
                let count = p.len();
                let name = mesh.name().unwrap_or("");
                if let Some(w) = &w {
                    for (i, (dp, _, _)) in reader.read_morph_targets().enumerate() {
                        let wi = w.get(i).copied().unwrap_or(0.0);
                        let Some(dp) = dp else { continue };
                        let dp: Vec<[f32; 3]> = dp.collect();
                        if dp.len() != count {
                            return Err(bad(format!(
                                "mesh `{name}`: morph target {i} has {} positions, the primitive {count}",
                                dp.len()
                            )));
                        }
                        if wi != 0.0 {
                            for (q, d) in p.iter_mut().zip(dp) {
                                *q += wi * Vec3::from(d);
                            }
                        }
                    }
                }
                match &joints {
                    Some(js) => {
                        let (Some(ji), Some(wt)) = (reader.read_joints(0), reader.read_weights(0))
                        else {
                            return Err(bad(format!(
                                "mesh `{name}` is skinned but has no JOINTS_0 and WEIGHTS_0"
                            )));
                        };
                        let ji: Vec<[u16; 4]> = ji.into_u16().collect();
                        let wt: Vec<[f32; 4]> = wt.into_f32().collect();
                        if ji.len() != count || wt.len() != count {
                            return Err(bad(format!(
                                "mesh `{name}`: {} joint and {} weight entries for {count} vertices",
                                ji.len(),
                                wt.len()
                            )));
                        }
                        for (v, q) in p.iter_mut().enumerate() {
                            let mut m = Mat4::ZERO;
                            for k in 0..4 {
                                let j = ji[v][k] as usize;
                                let wk = wt[v][k];
                                if wk == 0.0 {
                                    continue;
                                }
                                let jm = js.get(j).ok_or_else(|| {
                                    bad(format!(
                                        "mesh `{name}`: vertex {v} names joint {j}, the skin has {}",
                                        js.len()
                                    ))
                                })?;
                                m += *jm * wk;
                            }
                            *q = m.transform_point3(*q);
                        }
                    }
                    None => {
                        let m = world[node.index()];
                        p.iter_mut().for_each(|q| *q = m.transform_point3(*q));
                    }
                }
                let base = out.positions.len() as u32;
                out.positions.extend(p.iter().map(|q| q.to_array()));
                let uv: Option<Vec<[f32; 2]>> = reader
                    .read_tex_coords(0)
                    .map(|t| t.into_f32().map(|[u, v]| [u, 1.0 - v]).collect());
                match uv {
                    Some(uv) if uv.len() == count => out.uvs.extend(uv),
                    _ => all_uv = false,
                }
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..count as u32).collect(),
                };
                for tri in idx.chunks_exact(3) {
                    if tri.iter().any(|&i| i as usize >= count) {
                        return Err(bad(format!(
                            "mesh `{name}`: an index is past the {count} vertices of its primitive"
                        )));
                    }
                    out.tris.push([tri[0] + base, tri[1] + base, tri[2] + base]);
                }
            }
        }
        if all_uv {
            out.uv_tris = out.tris.clone();
        } else {
            out.uvs.clear();
        }
        if out.positions.iter().flatten().any(|c| !c.is_finite()) {
            return Err(bad("a posed vertex is not a finite number".into()));
        }
        Ok(out)
    }
}

/// glTF files made in code, for the tests of this crate and of `fibra`: accessors packed into
/// one buffer, a morphing plane and a bending skinned strip.
#[doc(hidden)]
pub mod testfile {
    use glam::{Quat, Vec3};
    use std::path::{Path, PathBuf};

    /// One buffer of accessors, with their JSON.
    #[derive(Default)]
    pub struct Builder {
        pub bin: Vec<u8>,
        views: Vec<String>,
        accessors: Vec<String>,
    }

    fn components(ty: &str) -> usize {
        match ty {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            _ => 16,
        }
    }

    impl Builder {
        fn view(&mut self, bytes: &[u8]) -> usize {
            let off = self.bin.len();
            self.bin.extend_from_slice(bytes);
            while !self.bin.len().is_multiple_of(4) {
                self.bin.push(0);
            }
            self.views.push(format!(
                r#"{{"buffer":0,"byteOffset":{off},"byteLength":{}}}"#,
                bytes.len()
            ));
            self.views.len() - 1
        }

        /// Floats of type `ty` (min and max written, as positions and key times need).
        pub fn f32s(&mut self, data: &[f32], ty: &str) -> usize {
            let c = components(ty);
            let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
            let v = self.view(&bytes);
            let (mut lo, mut hi) = (vec![f32::MAX; c], vec![f32::MIN; c]);
            for (i, x) in data.iter().enumerate() {
                lo[i % c] = lo[i % c].min(*x);
                hi[i % c] = hi[i % c].max(*x);
            }
            self.accessors.push(format!(
                r#"{{"bufferView":{v},"componentType":5126,"count":{},"type":"{ty}","min":{lo:?},"max":{hi:?}}}"#,
                data.len() / c
            ));
            self.accessors.len() - 1
        }

        /// Unsigned shorts of type `ty` (indices, joints).
        pub fn u16s(&mut self, data: &[u16], ty: &str) -> usize {
            let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
            let v = self.view(&bytes);
            self.accessors.push(format!(
                r#"{{"bufferView":{v},"componentType":5123,"count":{},"type":"{ty}"}}"#,
                data.len() / components(ty)
            ));
            self.accessors.len() - 1
        }

        /// The whole file: `rest` holds scenes, nodes, meshes, skins, animations; the buffer
        /// is the file `uri` beside it.
        pub fn json(&self, rest: &str, uri: &str) -> String {
            format!(
                r#"{{"asset":{{"version":"2.0"}},"scene":0,{rest},"buffers":[{{"uri":"{uri}","byteLength":{}}}],"bufferViews":[{}],"accessors":[{}]}}"#,
                self.bin.len(),
                self.views.join(","),
                self.accessors.join(",")
            )
        }
    }

    /// A `2 × 1` plane (times `scale`) whose one morph target lifts it by `dz = lift · x`;
    /// `weights` are its keys at t = 0 and 1 s.
    pub fn morphing_plane(
        dir: &Path,
        sampler: &str,
        weights: &[f32],
        scale: f32,
        lift: f32,
    ) -> std::io::Result<PathBuf> {
        let mut b = Builder::default();
        let (p, uv, idx) = grid(9, 5, 2.0 * scale, scale);
        let dz: Vec<f32> = p.chunks(3).flat_map(|q| [0.0, 0.0, lift * q[0]]).collect();
        let (pa, ua, ia, da) = (
            b.f32s(&p, "VEC3"),
            b.f32s(&uv, "VEC2"),
            b.u16s(&idx, "SCALAR"),
            b.f32s(&dz, "VEC3"),
        );
        let times = b.f32s(&[0.0, 1.0], "SCALAR");
        let w = b.f32s(weights, "SCALAR");
        let rest = format!(
            r#""scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":{pa},"TEXCOORD_0":{ua}}},"indices":{ia},"targets":[{{"POSITION":{da}}}]}}],"weights":[0]}}],
"animations":[{{"channels":[{{"sampler":0,"target":{{"node":0,"path":"weights"}}}}],"samplers":[{{"input":{times},"output":{w},"interpolation":"{sampler}"}}]}}]"#
        );
        std::fs::write(dir.join("plane.bin"), &b.bin)?;
        let path = dir.join("plane.gltf");
        std::fs::write(&path, b.json(&rest, "plane.bin"))?;
        Ok(path)
    }

    /// A strip along x (length 2, width 0.25, times `scale`) skinned to two joints: joint 1 at
    /// x = 1 turns by 90° about y from t = 0 to 1 s (the far end rises to z = 1); vertices left
    /// of x = 1 follow joint 0, right of it joint 1, the last column `joint_of_last`.
    pub fn bending_strip(dir: &Path, joint_of_last: u16, scale: f32) -> std::io::Result<PathBuf> {
        let mut b = Builder::default();
        let (p, uv, idx) = grid(17, 3, 2.0 * scale, 0.25 * scale);
        let joints: Vec<u16> = p
            .chunks(3)
            .flat_map(|q| {
                let j = if q[0] > (1.0 + 1e-4) * scale { 1 } else { 0 };
                let j = if q[0] > 1.99 * scale {
                    joint_of_last
                } else {
                    j
                };
                [j, 0, 0, 0]
            })
            .collect();
        let weights: Vec<f32> = p.chunks(3).flat_map(|_| [1.0, 0.0, 0.0, 0.0]).collect();
        let (pa, ua, ia) = (
            b.f32s(&p, "VEC3"),
            b.f32s(&uv, "VEC2"),
            b.u16s(&idx, "SCALAR"),
        );
        let (ja, wa) = (b.u16s(&joints, "VEC4"), b.f32s(&weights, "VEC4"));
        let mut ibm = glam::Mat4::IDENTITY.to_cols_array().to_vec();
        ibm.extend(glam::Mat4::from_translation(Vec3::new(-scale, 0.0, 0.0)).to_cols_array());
        let ibm = b.f32s(&ibm, "MAT4");
        let times = b.f32s(&[0.0, 1.0], "SCALAR");
        let q = Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
        let rot = b.f32s(&[0.0, 0.0, 0.0, 1.0, q.x, q.y, q.z, q.w], "VEC4");
        let rest = format!(
            r#""scenes":[{{"nodes":[0,2]}}],
"nodes":[{{"children":[1]}},{{"translation":[{scale},0,0]}},{{"mesh":0,"skin":0}}],
"skins":[{{"joints":[0,1],"inverseBindMatrices":{ibm}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":{pa},"TEXCOORD_0":{ua},"JOINTS_0":{ja},"WEIGHTS_0":{wa}}},"indices":{ia}}}]}}],
"animations":[{{"channels":[{{"sampler":0,"target":{{"node":1,"path":"rotation"}}}}],"samplers":[{{"input":{times},"output":{rot}}}]}}]"#
        );
        std::fs::write(dir.join("strip.bin"), &b.bin)?;
        let path = dir.join("strip.gltf");
        std::fs::write(&path, b.json(&rest, "strip.bin"))?;
        Ok(path)
    }

    /// A grid of `nx × ny` vertices over `[0, w] × [0, h]` at z = 0: positions, UVs, indices.
    pub fn grid(nx: usize, ny: usize, w: f32, h: f32) -> (Vec<f32>, Vec<f32>, Vec<u16>) {
        let (mut p, mut uv, mut idx) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..ny {
            for i in 0..nx {
                let (u, v) = (i as f32 / (nx - 1) as f32, j as f32 / (ny - 1) as f32);
                p.extend([u * w, v * h, 0.0]);
                uv.extend([u, 1.0 - v]);
            }
        }
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let a = (j * nx + i) as u16;
                let (b, c, d) = (a + 1, a + nx as u16 + 1, a + nx as u16);
                idx.extend([a, b, c, a, c, d]);
            }
        }
        (p, uv, idx)
    }
}

#[cfg(test)]
mod tests {
    use super::testfile::{bending_strip, morphing_plane};
    use super::*;

    #[test]
    fn morph_weights_are_interpolated_between_keys() {
        let dir = tempfile::tempdir().unwrap();
        let g = Gltf::open(&morphing_plane(dir.path(), "LINEAR", &[0.0, 1.0], 1.0, 1.0).unwrap())
            .unwrap();
        assert_eq!(g.span, Some((0.0, 1.0)));
        let still = g.mesh_at(None).unwrap();
        assert!(
            still.positions.iter().all(|p| p[2] == 0.0),
            "default weight 0"
        );
        for (t, w) in [(0.0, 0.0), (0.25, 0.25), (1.0, 1.0), (3.0, 1.0)] {
            let m = g.mesh_at(Some(t)).unwrap();
            assert_eq!(
                (m.tris.len(), m.uvs.len()),
                (still.tris.len(), still.uvs.len())
            );
            for p in &m.positions {
                assert!((p[2] - w * p[0]).abs() < 1e-6, "t {t}: {p:?}");
            }
        }
        let g = Gltf::open(&morphing_plane(dir.path(), "STEP", &[0.0, 1.0], 1.0, 1.0).unwrap())
            .unwrap();
        let m = g.mesh_at(Some(0.9)).unwrap();
        assert!(
            m.positions.iter().all(|p| p[2] == 0.0),
            "STEP holds the key"
        );
    }

    #[test]
    fn a_skinned_strip_bends_at_its_joint() {
        let dir = tempfile::tempdir().unwrap();
        let g = Gltf::open(&bending_strip(dir.path(), 1, 1.0).unwrap()).unwrap();
        let rest = g.mesh_at(None).unwrap();
        let t0 = g.mesh_at(Some(0.0)).unwrap();
        for (a, b) in rest.positions.iter().zip(&t0.positions) {
            assert!(
                (Vec3::from(*a) - Vec3::from(*b)).length() < 1e-6,
                "bind pose"
            );
        }
        let bent = g.mesh_at(Some(1.0)).unwrap();
        for (a, b) in rest.positions.iter().zip(&bent.positions) {
            let (a, b) = (Vec3::from(*a), Vec3::from(*b));
            // Right of the joint: turned 90° about y around x = 1, the far end up to z = 1.
            let want = if a.x > 1.0 + 1e-4 {
                Vec3::new(1.0, a.y, a.x - 1.0)
            } else {
                a
            };
            assert!((b - want).length() < 1e-5, "{a} -> {b}, want {want}");
        }
        // Half way: 45°.
        let half = g.mesh_at(Some(0.5)).unwrap();
        let end = Vec3::from(half.positions[16]);
        let s = std::f32::consts::FRAC_1_SQRT_2;
        assert!((end - Vec3::new(1.0 + s, 0.0, s)).length() < 1e-5, "{end}");
    }

    #[test]
    fn bad_animation_data_is_one_line() {
        let dir = tempfile::tempdir().unwrap();
        let cases: [(&str, &[f32], &str); 3] = [
            ("CUBICSPLINE", &[0.0; 6], "CUBICSPLINE"),
            ("LINEAR", &[0.0, 1.0, 2.0, 3.0], "morph weights"),
            ("LINEAR", &[0.0, f32::NAN], "finite"),
        ];
        for (sampler, weights, want) in cases {
            let path = morphing_plane(dir.path(), sampler, weights, 1.0, 1.0).unwrap();
            let e = Gltf::open(&path)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(e.contains(want) && !e.contains('\n'), "{want}: {e}");
            assert!(e.ends_with(&path.display().to_string()), "{e}");
        }
        // A vertex naming a joint the skin does not have: refused when posed.
        let g = Gltf::open(&bending_strip(dir.path(), 7, 1.0).unwrap()).unwrap();
        let e = g.mesh_at(Some(0.5)).unwrap_err().to_string();
        assert!(e.contains("names joint 7, the skin has 2"), "{e}");
    }
}
