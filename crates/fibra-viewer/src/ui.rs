//! The egui side panel and the performance overlay.
//!
//! How it works: [`panel`] draws every control from [`UiState`] and returns [`Action`]s for
//! what needs more than a flag flip (a cloth rebuild, a re-upload, a file). Rendering toggles
//! edit `UiState::settings` in place: the next frame simply draws with them. Yarn parameters
//! come from the [`crate::params::PARAMS`] table through [`crate::params::with_value`], the
//! same checked path `--set KEY=VALUE` takes.

use crate::params::{self, ParamKind, ParamSpec, PARAMS};
use crate::player::{Player, SPEEDS};
use crate::scene::YarnSetup;
use egui::{Color32, RichText};
use fibra_gl::RenderSettings;
use fibra_model::presets::PRESET_NAMES;
use std::path::PathBuf;

/// What the panel shows and edits.
#[derive(Clone, Debug)]
pub struct UiState {
    /// The yarn setup as the panel shows it (the cloth may still be building it).
    pub setup: YarnSetup,
    pub settings: RenderSettings,
    /// Per-curve colours, sRGB, cycled.
    pub colors: Vec<[f32; 3]>,
    pub model_text: String,
    pub yarn_text: String,
    pub vsync: bool,
    /// Redraw every frame (otherwise only on input and changes).
    pub continuous: bool,
    pub show_panel: bool,
    /// Screenshots at the window's size (else `shot_size` through the offscreen path).
    pub shot_window_size: bool,
    pub shot_size: (u32, u32),
    /// The last message and whether it is an error.
    pub message: Option<(String, bool)>,
    /// The animation's player, edited by the panel (`None`: a still).
    pub player: Option<Player>,
    /// Where the Record button writes (a PNG pattern, .gif or .mp4).
    pub record_path: String,
    /// A recording in progress: (frames done, frames in all).
    pub recording: Option<(u64, u64)>,
    /// The environment: `builtin:studio`, `builtin:overcast`, a file path, or empty for the
    /// classic light (what `--env` takes).
    pub env_spec: String,
    /// The file path typed for a file environment.
    pub env_file: String,
    /// `--env-rotate`, degrees.
    pub env_rotate: f32,
    /// `--env-scale`.
    pub env_scale: f32,
    /// `--env-lights`.
    pub env_lights: u32,
}

/// What the overlay shows.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    /// Wall time of drawing a frame (to the swap), smoothed, milliseconds.
    pub frame_ms: f64,
    /// Wall time between frames, smoothed, milliseconds (meaningful when redrawing
    /// continuously).
    pub interval_ms: f64,
    pub continuous: bool,
    /// GPU time of the yarn pass, milliseconds.
    pub yarn_gpu_ms: f64,
    /// GPU time of the blit and the panel, milliseconds.
    pub ui_gpu_ms: f64,
    /// `GL_PRIMITIVES_GENERATED` of the yarn pass: ribbon triangles, two per fiber segment.
    pub triangles: u64,
    pub patches: u32,
    pub cloth_bytes: usize,
    pub target_bytes: usize,
    pub size: (u32, u32),
    pub samples: u32,
    pub renderer: String,
    pub model: String,
    pub building: bool,
    pub build_ms: f64,
}

/// Changes that need the viewer, not just the next frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Rebuild the cloth with this setup (debounced).
    Yarn(YarnSetup),
    /// Re-upload with `UiState::colors`.
    Colors,
    Open(PathBuf),
    Reload,
    Screenshot,
    Frame,
    Reset,
    /// Apply `UiState::vsync`.
    Vsync,
    /// Record the animation's range to this file.
    Record(PathBuf),
    /// Apply the environment fields (`env_spec`, `env_rotate`, `env_scale`, `env_lights`).
    Environment,
}

/// The side panel; returns what it asks the viewer to do.
pub fn panel(ctx: &egui::Context, s: &mut UiState) -> Vec<Action> {
    let mut out = Vec::new();
    egui::SidePanel::left("fibra-panel")
        .resizable(true)
        .default_width(310.0)
        .show(ctx, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                model_section(ui, s, &mut out);
                playback_section(ui, s, &mut out);
                yarn_section(ui, s, &mut out);
                render_section(ui, s, &mut out);
                view_section(ui, s, &mut out);
                if let Some((text, is_error)) = &s.message {
                    let color = if *is_error {
                        Color32::LIGHT_RED
                    } else {
                        Color32::LIGHT_GREEN
                    };
                    ui.separator();
                    ui.colored_label(color, text);
                }
            });
        });
    out
}

fn model_section(ui: &mut egui::Ui, s: &mut UiState, out: &mut Vec<Action>) {
    ui.heading("Model");
    ui.horizontal(|ui| {
        let edit = ui.add(egui::TextEdit::singleline(&mut s.model_text).hint_text("path to .bcc"));
        let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.button("Open").clicked() || enter {
            out.push(Action::Open(PathBuf::from(s.model_text.trim())));
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Reload (R)").clicked() {
            out.push(Action::Reload);
        }
        ui.label("or drop a file on the window");
    });
}

/// Play, pause, step, the frame slider, speed, loop and the recording (animations only).
fn playback_section(ui: &mut egui::Ui, s: &mut UiState, out: &mut Vec<Action>) {
    let Some(p) = s.player.as_mut() else {
        return;
    };
    ui.separator();
    ui.heading("Animation");
    ui.horizontal(|ui| {
        if ui.button("⏮").on_hover_text("one frame back (,)").clicked() {
            p.step(-1);
        }
        let label = if p.playing { "Pause" } else { "Play" };
        if ui.button(label).on_hover_text("Space").clicked() {
            p.toggle();
        }
        if ui.button("⏭").on_hover_text("one frame on (.)").clicked() {
            p.step(1);
        }
        ui.checkbox(&mut p.looping, "loop");
    });
    let mut k = p.frame();
    let range = p.range.start..=p.range.end - 1;
    if ui
        .add(egui::Slider::new(&mut k, range).text("frame"))
        .changed()
    {
        p.seek(k);
    }
    egui::ComboBox::from_label("speed")
        .selected_text(format!("{}×", p.speed))
        .show_ui(ui, |ui| {
            for v in SPEEDS {
                ui.selectable_value(&mut p.speed, v, format!("{v}×"));
            }
        });
    ui.label(format!("{} fps at 1×", p.fps));
    match s.recording {
        Some((done, all)) => {
            ui.label(format!("recording frame {done} of {all}…"));
        }
        None => {
            ui.horizontal(|ui| {
                let hint = "out.mp4, out.gif or out/%04d.png";
                ui.add(egui::TextEdit::singleline(&mut s.record_path).hint_text(hint));
                if ui.button("Record").clicked() {
                    out.push(Action::Record(PathBuf::from(s.record_path.trim())));
                }
            });
        }
    }
}

fn yarn_section(ui: &mut egui::Ui, s: &mut UiState, out: &mut Vec<Action>) {
    ui.separator();
    ui.heading("Yarn");
    if let Some(spec) = yarn_type_picker(ui, s) {
        match fibra_io::cornell::load_yarn(&spec) {
            Ok(p) => {
                let mut next = s.setup.clone();
                next.params = p;
                out.push(Action::Yarn(next));
            }
            Err(e) => s.message = Some((e.to_string(), true)),
        }
    }
    let mut group = "";
    for spec in PARAMS {
        if spec.group != group {
            group = spec.group;
            ui.label(RichText::new(group).strong());
        }
        if let Some(v) = param_widget(ui, spec, &s.setup) {
            match params::with_value(&s.setup, spec, v) {
                Ok(next) => out.push(Action::Yarn(next)),
                Err(e) => s.message = Some((e.to_string(), true)),
            }
        }
    }
}

/// The preset list and the yarn-file field; returns the spec to load, if one was picked.
fn yarn_type_picker(ui: &mut egui::Ui, s: &mut UiState) -> Option<String> {
    let mut chosen = None;
    egui::ComboBox::from_label("preset")
        .selected_text(s.setup.params.name.clone())
        .show_ui(ui, |ui| {
            for name in PRESET_NAMES {
                let current = s.setup.params.name == name;
                if ui.selectable_label(current, name).clicked() {
                    chosen = Some(name.to_string());
                }
            }
        });
    ui.horizontal(|ui| {
        let hint = "preset, config.txt or .toml";
        ui.add(egui::TextEdit::singleline(&mut s.yarn_text).hint_text(hint));
        if ui.button("Load").clicked() {
            chosen = Some(s.yarn_text.trim().to_string());
        }
    });
    chosen
}

/// One parameter's control; returns the new value when the user changed it.
fn param_widget(ui: &mut egui::Ui, spec: &ParamSpec, setup: &YarnSetup) -> Option<f64> {
    let mut v = (spec.get)(setup);
    let changed = match spec.kind {
        ParamKind::Bool => {
            let mut b = v >= 0.5;
            let r = ui.checkbox(&mut b, spec.label).changed();
            v = f64::from(u8::from(b));
            r
        }
        ParamKind::Int { min, max } => {
            let range = f64::from(min)..=f64::from(max);
            let slider = egui::Slider::new(&mut v, range).integer().text(spec.label);
            ui.add(slider).on_hover_text(spec.key).changed()
        }
        ParamKind::Float { min, max, log } => {
            let slider = egui::Slider::new(&mut v, min..=max)
                .logarithmic(log)
                .clamping(egui::SliderClamping::Never)
                .text(spec.label);
            ui.add(slider).on_hover_text(spec.key).changed()
        }
    };
    changed.then_some(v)
}

fn render_section(ui: &mut egui::Ui, s: &mut UiState, out: &mut Vec<Action>) {
    ui.separator();
    ui.heading("Rendering");
    switches(ui, &mut s.settings);
    light_section(ui, s, out);
    detail_and_light(ui, &mut s.settings);
    if colours(ui, s) {
        out.push(Action::Colors);
    }
}

/// A checkbox per fiber type and per rendering component.
fn switches(ui: &mut egui::Ui, st: &mut RenderSettings) {
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut st.show_core, "core");
        ui.checkbox(&mut st.show_regular, "regular");
        ui.checkbox(&mut st.show_loop, "loop");
        ui.checkbox(&mut st.show_hair, "hair");
    });
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut st.ao, "AO");
        ui.checkbox(&mut st.lod, "LOD");
        ui.checkbox(&mut st.cull, "culling");
        ui.checkbox(&mut st.kajiya_kay, "Kajiya-Kay");
        ui.checkbox(&mut st.capped_flyaways, "capped flyaways")
            .on_hover_text(
            "close up, the loops and hairs of the fibers past the 64-isoline cap as real fibers",
        );
        ui.checkbox(&mut st.end_caps, "end caps").on_hover_text(
            "at a yarn's free end, the cores reach as far as their fibers' end seen at an angle",
        );
        ui.checkbox(&mut st.curved_tangents, "curved tangents").on_hover_text(
            "between a segment's vertices, the fibers' tangent turns as theirs do (off: blended linearly)",
        );
    });
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut st.shadows, "shadows")
            .on_hover_text("shadow map of the light, the plies' cores as occluders");
        ui.checkbox(&mut st.self_shadows, "self-shadows")
            .on_hover_text("Beer-Lambert attenuation inside each ply");
        ui.checkbox(&mut st.pbr, "PBR")
            .on_hover_text("the path tracer's hair BSDF (Chiang et al. 2016) per fiber");
    });
}

/// The environment picker (classic light, the built-ins or a file), its rotation, scale and
/// light count, and a checkbox per light component.
fn light_section(ui: &mut egui::Ui, s: &mut UiState, out: &mut Vec<Action>) {
    ui.label("light");
    let before = (s.env_spec.clone(), s.env_rotate, s.env_scale, s.env_lights);
    ui.horizontal_wrapped(|ui| {
        ui.radio_value(&mut s.env_spec, String::new(), "classic")
            .on_hover_text("one directional light, constant ambient, distance AO");
        ui.radio_value(&mut s.env_spec, "builtin:studio".to_string(), "studio");
        ui.radio_value(&mut s.env_spec, "builtin:overcast".to_string(), "overcast");
    });
    ui.horizontal(|ui| {
        let edit = ui
            .add(egui::TextEdit::singleline(&mut s.env_file).hint_text("environment .hdr / .exr"));
        let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui.button("Load").clicked() || enter) && !s.env_file.trim().is_empty() {
            s.env_spec = s.env_file.trim().to_string();
        }
    });
    if !s.env_spec.is_empty() {
        ui.add(egui::Slider::new(&mut s.env_rotate, -180.0..=180.0).text("rotation °"));
        ui.add(
            egui::Slider::new(&mut s.env_scale, 0.05..=20.0)
                .logarithmic(true)
                .text("scale"),
        );
        ui.add(egui::Slider::new(&mut s.env_lights, 1..=16).text("lights"));
    }
    if (s.env_spec.clone(), s.env_rotate, s.env_scale, s.env_lights) != before {
        out.push(Action::Environment);
    }
    let st = &mut s.settings;
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut st.diffuse, "diffuse");
        ui.checkbox(&mut st.specular, "specular");
        ui.checkbox(&mut st.ambient, "ambient");
        if st.environment.is_some() {
            ui.checkbox(&mut st.ao, "ambient table")
                .on_hover_text("the fiber-level ambient table (else unoccluded)");
        }
    });
}

/// Level-of-detail thresholds, the classic light's direction, and the colour mode.
fn detail_and_light(ui: &mut egui::Ui, st: &mut RenderSettings) {
    if st.self_shadows {
        ui.add(
            egui::Slider::new(&mut st.self_shadow_density, 0.0..=5.0).text("ply optical density"),
        );
    }
    ui.add(
        egui::Slider::new(&mut st.lod_width_px, 0.1..=8.0)
            .logarithmic(true)
            .text("ω_LoD px"),
    );
    ui.add(egui::Slider::new(&mut st.yarn_lod_px, 0.0..=10.0).text("yarn LOD px (0: off)"));
    ui.add(
        egui::Slider::new(&mut st.segment_px, 0.5..=20.0)
            .logarithmic(true)
            .text("segment px"),
    );
    ui.add(egui::Slider::new(&mut st.segment_bend_deg, 0.0..=90.0).text("segment bend ° (0: off)"));
    // The classic light's direction only: an environment replaces that light (its lights come
    // from the image, turned by the rotation slider), so the field would change nothing.
    if st.environment.is_none() {
        ui.label("light direction (world x, y, z)");
        ui.horizontal(|ui| {
            for c in 0..3 {
                ui.add(
                    egui::DragValue::new(&mut st.light_direction[c])
                        .speed(0.01)
                        .range(-1.0..=1.0),
                );
            }
        });
    }
    ui.label("colour by");
    ui.horizontal_wrapped(|ui| {
        ui.radio_value(&mut st.color_mode, 0, "yarn");
        ui.radio_value(&mut st.color_mode, 1, "fiber type");
        ui.radio_value(&mut st.color_mode, 2, "ply");
        ui.radio_value(&mut st.color_mode, 3, "LOD")
            .on_hover_text("red: cores only, green: full fibers, blue: whole-yarn ribbons");
    });
}

/// The per-curve colours; `true` when one changed.
fn colours(ui: &mut egui::Ui, s: &mut UiState) -> bool {
    ui.label("yarn colours (cycled over the curves)");
    let mut recolor = false;
    ui.horizontal_wrapped(|ui| {
        for c in s.colors.iter_mut() {
            let mut rgb = c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
            if ui.color_edit_button_srgb(&mut rgb).changed() {
                *c = rgb.map(|v| f32::from(v) / 255.0);
                recolor = true;
            }
        }
        if ui.small_button("+").clicked() {
            let last = s.colors.last().copied().unwrap_or([0.8, 0.5, 0.2]);
            s.colors.push(last);
            recolor = true;
        }
        if s.colors.len() > 1 && ui.small_button("−").clicked() {
            s.colors.pop();
            recolor = true;
        }
    });
    recolor
}

fn view_section(ui: &mut egui::Ui, s: &mut UiState, out: &mut Vec<Action>) {
    ui.separator();
    ui.heading("View");
    ui.horizontal(|ui| {
        if ui.button("Frame (F)").clicked() {
            out.push(Action::Frame);
        }
        if ui.button("Reset (Home)").clicked() {
            out.push(Action::Reset);
        }
    });
    ui.horizontal(|ui| {
        if ui.checkbox(&mut s.vsync, "vsync (V)").changed() {
            out.push(Action::Vsync);
        }
        ui.checkbox(&mut s.continuous, "redraw continuously");
    });
    ui.checkbox(&mut s.shot_window_size, "screenshot at window size");
    ui.add_enabled_ui(!s.shot_window_size, |ui| {
        ui.horizontal(|ui| {
            ui.add(egui::DragValue::new(&mut s.shot_size.0).range(16..=8192));
            ui.label("×");
            ui.add(egui::DragValue::new(&mut s.shot_size.1).range(16..=8192));
        });
    });
    if ui.button("Screenshot (P)").clicked() {
        out.push(Action::Screenshot);
    }
    ui.label(
        "left drag orbit · right/middle or shift drag pan · wheel zoom · arrows orbit · \
         shift+arrows pan · +/− zoom · Space play/pause · , . step · Tab panel · Esc quit",
    );
}

/// The performance overlay, top right.
pub fn overlay(ctx: &egui::Context, st: &Stats) {
    egui::Area::new(egui::Id::new("fibra-overlay"))
        .anchor(egui::Align2::RIGHT_TOP, [-8.0, 8.0])
        .interactable(false)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                let mb = |b: usize| b as f64 / 1e6;
                ui.monospace(format!("frame {:8.1} ms", st.frame_ms));
                if st.continuous && st.interval_ms > 0.0 {
                    ui.monospace(format!("{:.2} FPS", 1000.0 / st.interval_ms));
                }
                ui.monospace(format!("GPU yarn pass {:6.1} ms", st.yarn_gpu_ms));
                ui.monospace(format!("GPU blit+panel {:5.1} ms", st.ui_gpu_ms));
                ui.monospace(format!("patches {}", st.patches));
                ui.monospace(format!(
                    "fiber segments {} ({} triangles)",
                    st.triangles / 2,
                    st.triangles
                ));
                ui.monospace(format!(
                    "GPU memory {:.2} MB cloth + {:.1} MB framebuffer",
                    mb(st.cloth_bytes),
                    mb(st.target_bytes)
                ));
                ui.monospace(format!("{}×{} ×{} MSAA", st.size.0, st.size.1, st.samples));
                ui.monospace(format!("{} (built in {:.0} ms)", st.model, st.build_ms));
                if st.building {
                    ui.colored_label(Color32::YELLOW, "building the cloth…");
                }
                ui.small(&st.renderer);
            });
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(env_spec: &str) -> UiState {
        let mut settings = RenderSettings::default();
        if !env_spec.is_empty() {
            let env = fibra_light::Environment::from_spec(env_spec).expect("built-in environment");
            settings.environment =
                Some(fibra_light::split(&env, 8, fibra_light::world_from_env(1)));
        }
        UiState {
            setup: YarnSetup::default(),
            settings,
            colors: vec![[0.78, 0.33, 0.18]],
            model_text: String::new(),
            yarn_text: String::new(),
            vsync: true,
            continuous: false,
            show_panel: true,
            shot_window_size: true,
            shot_size: (640, 480),
            message: None,
            player: None,
            record_path: String::new(),
            recording: None,
            env_spec: env_spec.to_string(),
            env_file: String::new(),
            env_rotate: 0.0,
            env_scale: 1.0,
            env_lights: 8,
        }
    }

    /// Every text the panel paints in one frame (a screen tall enough that nothing scrolls
    /// out of view, as labels outside the clip rectangle are not painted).
    fn panel_texts(s: &mut UiState) -> Vec<String> {
        let ctx = egui::Context::default();
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1280.0, 8000.0),
            )),
            ..Default::default()
        };
        let out = ctx.run(input, |ctx| {
            panel(ctx, s);
        });
        out.shapes
            .iter()
            .filter_map(|c| match &c.shape {
                egui::Shape::Text(t) => Some(t.galley.text().to_string()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn the_light_direction_is_shown_for_the_classic_light_only() {
        let classic = panel_texts(&mut state(""));
        let studio = panel_texts(&mut state("builtin:studio"));
        let has = |texts: &[String], t: &str| texts.iter().any(|x| x.contains(t));
        // The picker is there under both lights; its environment sliders under the studio only.
        for texts in [&classic, &studio] {
            assert!(has(texts, "classic") && has(texts, "studio") && has(texts, "overcast"));
        }
        assert!(has(&studio, "rotation") && !has(&classic, "rotation"));
        assert!(has(&studio, "ambient table") && !has(&classic, "ambient table"));
        assert!(has(&classic, "light direction"), "{classic:?}");
        assert!(!has(&studio, "light direction"), "{studio:?}");
    }
}
