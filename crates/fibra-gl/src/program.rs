//! Shader programs: compile and link a set of stages, set uniforms, bind and check blocks.
//!
//! # How it works
//!
//! [`Program::new`] resolves each stage's entry file with [`ShaderSources::resolve`], compiles
//! it, and rewrites the driver log so that errors read `shaders/yarn/ply.glsl:17:5: error ...`.
//! Transform-feedback varyings, if any, are declared before linking (interleaved into buffer 0).
//! Uniforms are set with `glProgramUniform*` (GL 4.1), so the program need not be bound; their
//! locations are looked up once and cached by name.
//! Uniform-block layout checks live in [`crate::layout`].

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Arc;

use glow::HasContext;

use crate::{GlError, ResolvedShader, ShaderDefines, ShaderSources};

/// A programmable pipeline stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Vertex shader.
    Vertex,
    /// Tessellation control shader.
    TessControl,
    /// Tessellation evaluation shader.
    TessEvaluation,
    /// Geometry shader.
    Geometry,
    /// Fragment shader.
    Fragment,
}

impl Stage {
    /// The `glCreateShader` enum.
    pub fn gl_enum(self) -> u32 {
        match self {
            Stage::Vertex => glow::VERTEX_SHADER,
            Stage::TessControl => glow::TESS_CONTROL_SHADER,
            Stage::TessEvaluation => glow::TESS_EVALUATION_SHADER,
            Stage::Geometry => glow::GEOMETRY_SHADER,
            Stage::Fragment => glow::FRAGMENT_SHADER,
        }
    }

    /// A lower-case name for messages ("tessellation control").
    pub fn name(self) -> &'static str {
        match self {
            Stage::Vertex => "vertex",
            Stage::TessControl => "tessellation control",
            Stage::TessEvaluation => "tessellation evaluation",
            Stage::Geometry => "geometry",
            Stage::Fragment => "fragment",
        }
    }
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A value for [`Program::set_uniform`]. Matrices are column-major.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UniformValue {
    /// `float`
    F32(f32),
    /// `vec2`
    Vec2([f32; 2]),
    /// `vec3`
    Vec3([f32; 3]),
    /// `vec4`
    Vec4([f32; 4]),
    /// `int` (and samplers)
    I32(i32),
    /// `uint`
    U32(u32),
    /// `mat3`, column-major
    Mat3([f32; 9]),
    /// `mat4`, column-major
    Mat4([f32; 16]),
}

macro_rules! uniform_from {
    ($($t:ty => |$v:ident| $e:expr),* $(,)?) => {
        $(impl From<$t> for UniformValue {
            fn from($v: $t) -> UniformValue { $e }
        })*
    };
}

uniform_from! {
    f32 => |v| UniformValue::F32(v),
    [f32; 2] => |v| UniformValue::Vec2(v),
    [f32; 3] => |v| UniformValue::Vec3(v),
    [f32; 4] => |v| UniformValue::Vec4(v),
    i32 => |v| UniformValue::I32(v),
    u32 => |v| UniformValue::U32(v),
    glam::Vec2 => |v| UniformValue::Vec2(v.to_array()),
    glam::Vec3 => |v| UniformValue::Vec3(v.to_array()),
    glam::Vec4 => |v| UniformValue::Vec4(v.to_array()),
    glam::Mat3 => |v| UniformValue::Mat3(v.to_cols_array()),
    glam::Mat4 => |v| UniformValue::Mat4(v.to_cols_array()),
}

/// A linked program. Deleted on drop (drop it before its context).
pub struct Program {
    gl: Arc<glow::Context>,
    raw: glow::Program,
    stages: Vec<(Stage, String)>,
    locations: RefCell<HashMap<String, Option<glow::UniformLocation>>>,
}

impl Program {
    /// Builds a program from embedded shader files ([`ShaderSources::embedded`]).
    ///
    /// `stages` pairs each stage with its entry file (`"debug/ribbon.vert.glsl"`).
    /// `feedback_varyings` are captured interleaved into transform-feedback buffer 0.
    pub fn new(
        gl: &Arc<glow::Context>,
        stages: &[(Stage, &str)],
        defines: &ShaderDefines,
        feedback_varyings: Option<&[&str]>,
    ) -> Result<Program, GlError> {
        Self::with_sources(
            gl,
            &ShaderSources::embedded(),
            stages,
            defines,
            feedback_varyings,
        )
    }

    /// Like [`Program::new`], with another source map (tests, live-edited shaders).
    pub fn with_sources(
        gl: &Arc<glow::Context>,
        sources: &ShaderSources,
        stages: &[(Stage, &str)],
        defines: &ShaderDefines,
        feedback_varyings: Option<&[&str]>,
    ) -> Result<Program, GlError> {
        let resolved = stages
            .iter()
            .map(|&(stage, entry)| Ok((stage, sources.resolve(entry, defines)?)))
            .collect::<Result<Vec<_>, GlError>>()?;
        // SAFETY: glCreateProgram has no preconditions beyond a current context.
        let raw = unsafe { gl.create_program() }.map_err(|message| GlError::Create {
            what: "program",
            message,
        })?;
        let program = Program {
            gl: Arc::clone(gl),
            raw,
            stages: stages
                .iter()
                .map(|&(s, e)| (s, sources.display_path(e)))
                .collect(),
            locations: RefCell::new(HashMap::new()),
        };
        let mut shaders = Vec::new();
        let result = program.compile_and_link(&resolved, feedback_varyings, &mut shaders);
        for shader in shaders {
            // SAFETY: each shader was created by this context; once attached and linked (or
            // failed), deleting it only drops our name for it.
            unsafe { gl.delete_shader(shader) };
        }
        result.map(|()| program)
    }

    fn compile_and_link(
        &self,
        resolved: &[(Stage, ResolvedShader)],
        feedback_varyings: Option<&[&str]>,
        shaders: &mut Vec<glow::Shader>,
    ) -> Result<(), GlError> {
        let gl = &*self.gl;
        for (stage, source) in resolved {
            // SAFETY: plain object creation and compilation on the current context; the
            // shader name is valid until deleted by our caller.
            unsafe {
                let shader =
                    gl.create_shader(stage.gl_enum())
                        .map_err(|message| GlError::Create {
                            what: "shader",
                            message,
                        })?;
                shaders.push(shader);
                gl.shader_source(shader, &source.text);
                gl.compile_shader(shader);
                if !gl.get_shader_compile_status(shader) {
                    let log = source.rewrite_log(&gl.get_shader_info_log(shader));
                    return Err(GlError::Compile {
                        stage: *stage,
                        log: one_line(&log),
                        entry: source.file_name(0).unwrap_or("?").to_string(),
                    });
                }
                gl.attach_shader(self.raw, shader);
            }
        }
        // SAFETY: the program and its attached shaders belong to this context; varyings are
        // declared before linking as glTransformFeedbackVaryings requires.
        unsafe {
            if let Some(varyings) = feedback_varyings {
                gl.transform_feedback_varyings(self.raw, varyings, glow::INTERLEAVED_ATTRIBS);
            }
            gl.link_program(self.raw);
            if !gl.get_program_link_status(self.raw) {
                // Link logs rarely carry locations, and FILEIDs differ per stage: not rewritten.
                return Err(GlError::Link {
                    log: one_line(&gl.get_program_info_log(self.raw)),
                    stages: self.describe_stages(),
                });
            }
        }
        Ok(())
    }

    /// `vertex=shaders/a.vert.glsl, fragment=shaders/a.frag.glsl`.
    fn describe_stages(&self) -> String {
        let parts: Vec<String> = self
            .stages
            .iter()
            .map(|(s, p)| format!("{s}={p}"))
            .collect();
        parts.join(", ")
    }

    /// The context this program belongs to.
    pub fn gl(&self) -> &Arc<glow::Context> {
        &self.gl
    }

    /// The GL program name.
    pub fn raw(&self) -> glow::Program {
        self.raw
    }

    /// Makes this the current program (`glUseProgram`).
    pub fn bind(&self) {
        // SAFETY: the program is linked and belongs to this context.
        unsafe { self.gl.use_program(Some(self.raw)) };
    }

    /// The cached location of an active uniform.
    fn location(&self, name: &str) -> Option<glow::UniformLocation> {
        let mut cache = self.locations.borrow_mut();
        if let Some(loc) = cache.get(name) {
            return *loc;
        }
        // SAFETY: querying a location of a linked program has no other precondition.
        let loc = unsafe { self.gl.get_uniform_location(self.raw, name) };
        cache.insert(name.to_string(), loc);
        loc
    }

    /// Whether the linked program has an active uniform `name` (unused ones are dropped).
    pub fn has_uniform(&self, name: &str) -> bool {
        self.location(name).is_some()
    }

    /// Like [`Program::set_uniform`], but a uniform the compiler dropped (unused in this
    /// program's stages) is skipped instead of an error.
    pub fn set_uniform_if_used(
        &self,
        name: &str,
        value: impl Into<UniformValue>,
    ) -> Result<(), GlError> {
        if self.has_uniform(name) {
            self.set_uniform(name, value)?;
        }
        Ok(())
    }

    /// Sets the `float` array uniform `name` from `values`, element 0 on, in one call
    /// (`glProgramUniform1fv` at `name[0]`); skipped when the compiler dropped the array. The
    /// values past the array's active elements (the compiler may trim its unused tail) are
    /// ignored, as GL 4.5 §7.6.1 says.
    pub fn set_uniform_f32_array_if_used(&self, name: &str, values: &[f32]) -> Result<(), GlError> {
        let Some(loc) = self.location(&format!("{name}[0]")) else {
            return Ok(());
        };
        // SAFETY: `loc` is the first element of a float array of this linked program; a type
        // mismatch is a GL_INVALID_OPERATION, not undefined behaviour.
        unsafe {
            self.gl
                .program_uniform_1_f32_slice(self.raw, Some(&loc), values)
        };
        Ok(())
    }

    /// Sets a uniform by name, without binding the program (`glProgramUniform*`).
    pub fn set_uniform(&self, name: &str, value: impl Into<UniformValue>) -> Result<(), GlError> {
        let loc = self
            .location(name)
            .ok_or_else(|| GlError::UniformNotFound(name.to_string()))?;
        let (gl, p, l) = (&*self.gl, self.raw, Some(&loc));
        // SAFETY: `loc` is a location of this linked program; a type mismatch between the
        // value and the GLSL declaration is a GL_INVALID_OPERATION, not undefined behaviour.
        unsafe {
            match value.into() {
                UniformValue::F32(v) => gl.program_uniform_1_f32(p, l, v),
                UniformValue::Vec2([x, y]) => gl.program_uniform_2_f32(p, l, x, y),
                UniformValue::Vec3([x, y, z]) => gl.program_uniform_3_f32(p, l, x, y, z),
                UniformValue::Vec4([x, y, z, w]) => gl.program_uniform_4_f32(p, l, x, y, z, w),
                UniformValue::I32(v) => gl.program_uniform_1_i32(p, l, v),
                UniformValue::U32(v) => gl.program_uniform_1_u32(p, l, v),
                UniformValue::Mat3(m) => gl.program_uniform_matrix_3_f32_slice(p, l, false, &m),
                UniformValue::Mat4(m) => gl.program_uniform_matrix_4_f32_slice(p, l, false, &m),
            }
        }
        Ok(())
    }

    /// The index of an active uniform block.
    pub(crate) fn block_index(&self, block: &str) -> Result<u32, GlError> {
        // SAFETY: a query on a linked program of this context.
        unsafe { self.gl.get_uniform_block_index(self.raw, block) }
            .ok_or_else(|| GlError::BlockNotFound(block.to_string()))
    }

    /// Binds uniform block `block` to binding point `binding` (`glUniformBlockBinding`).
    pub fn bind_uniform_block(&self, block: &str, binding: u32) -> Result<(), GlError> {
        let index = self.block_index(block)?;
        // SAFETY: `index` is an active block of this program; an out-of-range binding is a
        // GL error, checked below.
        unsafe { self.gl.uniform_block_binding(self.raw, index, binding) };
        crate::check_gl_error(&self.gl, &format!("binding uniform block {block}"))
    }
}

impl Drop for Program {
    fn drop(&mut self) {
        // SAFETY: the program belongs to this context and is not used after this point.
        unsafe { self.gl.delete_program(self.raw) };
    }
}

impl std::fmt::Debug for Program {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Program({})", self.describe_stages())
    }
}

/// A multi-line driver log as one line (non-empty lines joined with " | ").
fn one_line(log: &str) -> String {
    let lines: Vec<&str> = log
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    lines.join(" | ")
}
