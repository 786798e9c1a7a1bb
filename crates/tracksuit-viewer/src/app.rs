//! [`ViewerApp`]: the eframe app: a control panel (playback, delay, toggles, the simulator's
//! trackers), a status panel (rates, frame times, trackers) and the 3D viewport.

use std::sync::Arc;
use std::time::Instant;

use egui::{Color32, Key, Sense, Vec2};
use glam::Vec3;
use tracksuit_engine::{EngineConfig, TrackerStatus};
use tracksuit_trackers::TrackerRole;

use crate::camera::OrbitCamera;
use crate::engine_worker::{CALIBRATION_WINDOW_SECS, Command, EngineWorker, Snapshot};
use crate::renderer::SceneGpu;
use crate::scene_builder::SceneBuilder;
use crate::screenshot::{FrameTimes, ScreenshotPlan, save_screenshot};
use crate::setup::BodyModelChoice;
use crate::viewer_state::{DROP_SECS, ViewerState};
use tracksuit_export::mannequin;

/// The viewport's background (the window's clear colour).
const VIEWPORT_BACKGROUND: Color32 = Color32::from_rgb(38, 40, 46);

/// Render frame times kept for the renderer's rate.
const RENDER_HISTORY: usize = 120;

/// The viewer.
pub struct ViewerApp {
    worker: EngineWorker,
    state: ViewerState,
    builder: SceneBuilder,
    source_name: String,
    simulated: bool,
    live: bool,
    notice: Option<String>,
    screenshot: Option<ScreenshotPlan>,
    frames_drawn: u64,
    render_times: Vec<Instant>,
    /// Time between drawn frames since the engine's first frame, milliseconds (kept for a
    /// screenshot run's report only).
    frame_intervals_ms: Vec<f32>,
    framed: bool,
    /// The body version whose mannequin is on the GPU.
    body_version: u64,
    /// The snapshot a screenshot run holds still while it captures (the frame captured and
    /// the positions written beside it are then of the same pose).
    frozen: Option<Snapshot>,
}

impl ViewerApp {
    /// The app over a running engine thread whose skeleton's mannequin `mesh` is uploaded to
    /// the GPU here; `notice` is shown at the top (e.g. "IK only: no body model").
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        worker: EngineWorker,
        setup: crate::ViewerSetup,
        screenshot: Option<ScreenshotPlan>,
    ) -> Self {
        if let Some(render_state) = &cc.wgpu_render_state {
            let mut scene = SceneGpu::new(&render_state.device, render_state.target_format);
            scene.set_mesh(&render_state.device, &setup.mesh, 1);
            render_state
                .renderer
                .write()
                .callback_resources
                .insert(scene);
        }
        let mut state = ViewerState::new(setup.config);
        if let Some(plan) = &screenshot {
            state.show_body = !plan.hide_body;
            state.show_truth = !plan.hide_ghost;
        }
        Self {
            worker,
            state,
            builder: SceneBuilder::new(&setup.skeleton, 1),
            source_name: setup.source_name,
            simulated: setup.simulated,
            live: setup.live,
            notice: setup.notice,
            screenshot,
            frames_drawn: 0,
            render_times: Vec::with_capacity(RENDER_HISTORY),
            frame_intervals_ms: Vec::new(),
            framed: false,
            body_version: 1,
            frozen: None,
        }
    }

    /// What the user set (e.g. to open with the latency plot shown).
    pub fn state_mut(&mut self) -> &mut ViewerState {
        &mut self.state
    }

    fn send(&self, command: Command) {
        self.worker.send(command);
    }

    fn keyboard(&mut self, ctx: &egui::Context, snapshot: Option<&Snapshot>) {
        let pressed = |key| ctx.input(|i| i.key_pressed(key));
        if pressed(Key::Space) {
            let command = self.state.toggle_playing();
            self.send(command);
        }
        if pressed(Key::ArrowRight) {
            self.state.playing = false;
            self.send(Command::Step(1));
        }
        if pressed(Key::ArrowLeft) {
            self.state.playing = false;
            self.send(Command::Step(-1));
        }
        if pressed(Key::CloseBracket) {
            let command = self.state.nudge_delay(true);
            self.send(command);
        }
        if pressed(Key::OpenBracket) {
            let command = self.state.nudge_delay(false);
            self.send(command);
        }
        if pressed(Key::F)
            && let Some(s) = snapshot
        {
            frame_character(&mut self.state.camera, s);
        }
        if pressed(Key::H) {
            self.state.show_help = !self.state.show_help;
        }
    }

    fn controls(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        ui.heading("tracksuit");
        ui.label(&self.source_name);
        if let Some(notice) = &self.notice {
            ui.colored_label(Color32::from_rgb(240, 170, 60), notice);
        }
        ui.separator();
        if !self.live {
            self.playback(ui, snapshot);
            ui.separator();
        }
        ui.label("delay (frames)");
        let mut delay = self.state.config.delay;
        if ui
            .add(egui::Slider::new(&mut delay, 1..=10).text("delay"))
            .changed()
        {
            let command = self.state.set_delay(delay);
            self.send(command);
        }
        ui.label(format!(
            "{:.0} ms behind the trackers",
            self.state.delay_ms()
        ));
        ui.horizontal(|ui| {
            ui.label("body model");
            let before = self.state.body_model;
            ui.radio_value(&mut self.state.body_model, BodyModelChoice::Int8, "int8");
            ui.radio_value(&mut self.state.body_model, BodyModelChoice::Fp32, "fp32");
            if self.state.body_model != before {
                self.send(Command::SetBodyModel(self.state.body_model));
            }
        });
        ui.separator();
        let before = self.state.config.clone();
        ui.checkbox(&mut self.state.config.foot_ik, "foot IK");
        ui.checkbox(&mut self.state.config.wrist_ik, "wrist IK");
        ui.checkbox(&mut self.state.config.reach_ik, "reach IK (head, shoulders)")
            .on_hover_text("the trunk bends so the head meets the head tracker; a shoulder swings when a wrist tracker is beyond the arm");
        ui.checkbox(&mut self.state.config.hands, "hands");
        ui.checkbox(&mut self.state.config.filter, "tracker filter");
        if self.state.config != before {
            self.send(Command::SetConfig(self.state.config.clone()));
        }
        ui.separator();
        self.calibration(ui, snapshot);
        ui.separator();
        self.simulator(ui, snapshot);
        ui.separator();
        if self.simulated {
            ui.checkbox(&mut self.state.show_truth, "true pose (blue ghost)");
        }
        if ui
            .checkbox(
                &mut self.state.show_ik_only,
                "IK only beside the network (magenta ghost)",
            )
            .changed()
        {
            self.send(Command::SetIkOnlyBeside(self.state.show_ik_only));
        }
        ui.checkbox(&mut self.state.show_trackers, "trackers");
        ui.checkbox(&mut self.state.show_body, "character");
        ui.checkbox(&mut self.state.follow, "camera follows");
        ui.label("H: keyboard help");
    }

    fn calibration(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        ui.label("the user's body");
        ui.horizontal(|ui| {
            if ui
                .button("calibrate from motion")
                .on_hover_text(format!(
                    "fit the segment lengths and tracker offsets to the last {CALIBRATION_WINDOW_SECS:.0} s of motion"
                ))
                .clicked()
            {
                self.send(Command::CalibrateFromMotion);
            }
            if ui.button("character").clicked() {
                self.send(Command::ResetCalibration);
            }
        });
        if let Some(s) = snapshot {
            ui.label(format!(
                "{:.0} s of motion in the window",
                s.calibration_window_secs
            ));
            for line in s.body.lines.iter() {
                ui.label(egui::RichText::new(line.trim_start()).small());
            }
        }
    }

    fn playback(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        ui.horizontal(|ui| {
            let label = if self.state.playing { "pause" } else { "play" };
            if ui.button(label).clicked() {
                let command = self.state.toggle_playing();
                self.send(command);
            }
            if ui.checkbox(&mut self.state.looping, "loop").changed() {
                self.send(Command::SetLooping(self.state.looping));
            }
        });
        if ui
            .add(egui::Slider::new(&mut self.state.speed, 0.1..=2.0).text("speed"))
            .changed()
        {
            self.send(Command::SetSpeed(self.state.speed));
        }
        if let Some(s) = snapshot {
            let mut secs = s.clip_secs;
            let end = s.clip_duration_secs.max(0.01);
            if ui
                .add(egui::Slider::new(&mut secs, 0.0..=end).text("time (s)"))
                .changed()
            {
                self.send(Command::Seek(secs));
            }
        }
    }

    fn simulator(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        if self.simulated {
            self.simulator_sliders(ui);
        }
        self.drop_buttons(ui, snapshot);
    }

    fn simulator_sliders(&mut self, ui: &mut egui::Ui) {
        ui.label("simulated trackers");
        let before = self.state.simulator;
        let sim = &mut self.state.simulator;
        ui.add(egui::Slider::new(&mut sim.noise_mm, 0.0..=30.0).text("noise (mm)"));
        ui.add(egui::Slider::new(&mut sim.noise_deg, 0.0..=10.0).text("noise (deg)"));
        ui.add(egui::Slider::new(&mut sim.offset_mm, 0.0..=50.0).text("offset (mm)"));
        ui.add(egui::Slider::new(&mut sim.offset_deg, 0.0..=20.0).text("offset (deg)"));
        if self.state.simulator != before {
            self.send(Command::SetSimulator(self.state.simulator));
        }
    }

    fn drop_buttons(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        ui.label(format!("drop a tracker for {DROP_SECS} s:"));
        ui.horizontal_wrapped(|ui| {
            for role in TrackerRole::ALL {
                let status =
                    snapshot.map_or(TrackerStatus::Lost, |s| s.frame.trackers[role.index()]);
                let text = egui::RichText::new(role.name()).color(status_color32(status));
                if ui.button(text).clicked() {
                    self.send(Command::DropTracker(role, DROP_SECS));
                }
            }
        });
    }

    fn status(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        let render_fps = rate(&self.render_times);
        let Some(s) = snapshot else {
            ui.label("waiting for the engine's first frame");
            return;
        };
        ui.horizontal(|ui| {
            ui.label(format!("engine {:.0} fps", s.engine_fps));
            ui.label(format!("renderer {render_fps:.0} fps"));
            let t = &s.frame.times;
            ui.label(format!(
                "frame {:.0} us (features {:.0}, body {:.0}, hands {:.0}, IK {:.0}, FK {:.0})",
                t.frame_us, t.features_us, t.body_us, t.hands_us, t.ik_us, t.fk_us
            ));
            ui.label(format!("delay {:.1} frames", s.frame.delay));
        });
        ui.horizontal(|ui| {
            for role in TrackerRole::ALL {
                let status = s.frame.trackers[role.index()];
                let age = s.reading_age_secs[role.index()];
                let text = match status {
                    TrackerStatus::Ok => format!("{} {}", role.name(), status_name(status)),
                    _ if age.is_finite() => {
                        format!("{} {} {age:.1} s", role.name(), status_name(status))
                    }
                    _ => format!("{} {}, never seen", role.name(), status_name(status)),
                };
                ui.colored_label(status_color32(status), text);
            }
            let foot = |planted: bool| if planted { "planted" } else { "free" };
            let [left, right] = s.frame.feet_planted;
            ui.label(format!("feet: left {}, right {}", foot(left), foot(right)));
        });
        ui.checkbox(&mut self.state.show_latency_plot, "latency plot")
            .on_hover_text("the stage times of the last 300 engine frames (costs about 10 ms a frame on a software renderer)");
        if self.state.show_latency_plot {
            latency_plot(ui, &s.stage_history);
        }
        if let Some(error) = &s.error {
            ui.colored_label(Color32::RED, format!("the engine stopped: {error}"));
        }
    }

    fn viewport(&mut self, ui: &mut egui::Ui, snapshot: Option<&Snapshot>) {
        let (rect, response) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        let shift = ui.input(|i| i.modifiers.shift);
        let delta = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Secondary)
            || (response.dragged_by(egui::PointerButton::Primary) && shift)
        {
            self.state.camera.pan(delta.x, delta.y);
        } else if response.dragged_by(egui::PointerButton::Primary) {
            self.state.camera.orbit(delta.x, delta.y);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            self.state.camera.zoom(scroll / 50.0);
        }
        let Some(s) = snapshot else {
            return;
        };
        let aspect = rect.width() / rect.height().max(1.0);
        let draw = self.builder.build(s, &self.state, aspect);
        ui.painter()
            .add(egui_wgpu::Callback::new_paint_callback(rect, draw));
        if self.state.show_help {
            help_overlay(ui, rect);
        }
        if let Some(plan) = &mut self.screenshot {
            plan.note_viewport(
                rect,
                ui.ctx().pixels_per_point(),
                &self.state.camera,
                s,
                self.builder.tracked(),
                self.builder.head_centre(s),
            );
        }
    }

    /// In a screenshot run: once the frames are drawn, holds the snapshot still for a frame,
    /// then asks for the capture.
    fn maybe_screenshot(&mut self, ctx: &egui::Context, snapshot: Option<&Snapshot>) {
        let Some(plan) = &mut self.screenshot else {
            return;
        };
        if self.frozen.is_none() {
            if self.frames_drawn >= plan.frames {
                self.frozen = snapshot.cloned();
            }
            return;
        }
        if plan.due(self.frames_drawn) {
            plan.set_frame_times(FrameTimes::of(&self.frame_intervals_ms));
            let plan = plan.clone();
            let close = ctx.clone();
            ctx.request_screenshot(move |image: Arc<egui::ColorImage>| {
                if let Err(e) = save_screenshot(&plan, &image) {
                    eprintln!("screenshot: {e}");
                }
                close.send_viewport_cmd(egui::ViewportCommand::Close);
            });
        }
    }
}

impl ViewerApp {
    /// Uploads the mannequin of the snapshot's body when it changed (a calibration).
    fn follow_body(&mut self, frame: &eframe::Frame, snapshot: &Snapshot) {
        if snapshot.body.version == self.body_version {
            return;
        }
        self.body_version = snapshot.body.version;
        let skeleton = &snapshot.body.skeleton;
        if let Some(render_state) = frame.wgpu_render_state()
            && let Some(scene) = render_state
                .renderer
                .write()
                .callback_resources
                .get_mut::<SceneGpu>()
        {
            scene.set_mesh(
                &render_state.device,
                &mannequin(skeleton),
                self.body_version,
            );
        }
        self.builder = SceneBuilder::new(skeleton, self.body_version);
    }
}

impl eframe::App for ViewerApp {
    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        VIEWPORT_BACKGROUND.to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let snapshot = match &self.frozen {
            Some(held) => Some(held.clone()),
            None => self.worker.latest(),
        };
        if let Some(s) = &snapshot {
            self.follow_body(frame, s);
        }
        if !self.framed
            && let Some(s) = &snapshot
        {
            frame_character(&mut self.state.camera, s);
            self.framed = true;
        }
        if self.state.follow
            && self.frozen.is_none()
            && let Some(pelvis) = snapshot.as_ref().and_then(|s| s.frame.joints_world.first())
        {
            self.state.camera.follow(pelvis.pos_world, 0.1);
        }
        self.keyboard(&ctx, snapshot.as_ref());
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(250.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui, snapshot.as_ref()));
            });
        egui::Panel::bottom("status").show(ui, |ui| self.status(ui, snapshot.as_ref()));
        // No fill: the window's clear colour is the viewport's background (one full-screen pass
        // less on a software renderer).
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.viewport(ui, snapshot.as_ref()));
        if snapshot.is_some() {
            self.frames_drawn += 1;
        }
        self.maybe_screenshot(&ctx, snapshot.as_ref());
        let now = Instant::now();
        if let (Some(last), true, true) = (
            self.render_times.last(),
            self.screenshot.is_some(),
            self.frames_drawn > 1,
        ) {
            self.frame_intervals_ms
                .push(now.duration_since(*last).as_secs_f32() * 1000.0);
        }
        if self.render_times.len() == RENDER_HISTORY {
            self.render_times.remove(0);
        }
        self.render_times.push(now);
        ctx.request_repaint();
    }
}

/// Points the camera at the character (its joints and trackers).
fn frame_character(camera: &mut OrbitCamera, snapshot: &Snapshot) {
    let mut points: Vec<Vec3> = snapshot
        .frame
        .joints_world
        .iter()
        .map(|j| j.pos_world)
        .collect();
    points.extend(snapshot.readings.iter().flatten().map(|r| r.pos_world));
    // The floor under the pelvis, so the feet are in the frame too.
    if let Some(pelvis) = points.first() {
        points.push(*pelvis * Vec3::new(1.0, 0.0, 1.0));
    }
    camera.frame(&points);
}

fn status_name(status: TrackerStatus) -> &'static str {
    match status {
        TrackerStatus::Ok => "live",
        TrackerStatus::Held => "held",
        TrackerStatus::Lost => "lost",
    }
}

fn status_color32(status: TrackerStatus) -> Color32 {
    match status {
        TrackerStatus::Ok => Color32::from_rgb(80, 200, 110),
        TrackerStatus::Held => Color32::from_rgb(240, 160, 40),
        TrackerStatus::Lost => Color32::from_rgb(230, 60, 60),
    }
}

/// Events a second over the kept times.
fn rate(times: &[Instant]) -> f32 {
    match (times.first(), times.last()) {
        (Some(a), Some(b)) if times.len() > 1 => {
            (times.len() - 1) as f32 / b.duration_since(*a).as_secs_f32().max(1e-6)
        }
        _ => 0.0,
    }
}

/// The engine's stage times over the last frames (microseconds), one line per stage.
fn latency_plot(ui: &mut egui::Ui, history: &[tracksuit_engine::StageTimes]) {
    use egui_plot::{Legend, Line, Plot, PlotPoints};
    type Stage = fn(&tracksuit_engine::StageTimes) -> f32;
    let stages: [(&str, Stage); 4] = [
        ("frame", |t| t.frame_us),
        ("body model", |t| t.body_us),
        ("IK", |t| t.ik_us),
        ("hands", |t| t.hands_us),
    ];
    Plot::new("latency")
        .height(110.0)
        .legend(Legend::default().position(egui_plot::Corner::LeftTop))
        .allow_scroll(false)
        .allow_zoom(false)
        .allow_drag(false)
        .y_axis_label("us")
        .include_y(0.0)
        .show_background(false)
        .show(ui, |plot| {
            for (name, stage) in stages {
                let points: PlotPoints = history
                    .iter()
                    .enumerate()
                    .map(|(k, t)| [k as f64, f64::from(stage(t))])
                    .collect();
                plot.line(Line::new(name, points));
            }
        });
}

fn help_overlay(ui: &mut egui::Ui, rect: egui::Rect) {
    let text = "space  play / pause\n<- ->  step a frame\n[ ]    delay - / +\nF      frame the character\nH      this help\n\ndrag: orbit   shift-drag or right-drag: pan   scroll: zoom";
    let painter = ui.painter_at(rect);
    let at = rect.left_top() + Vec2::new(16.0, 16.0);
    let galley = painter.layout_no_wrap(text.into(), egui::FontId::monospace(14.0), Color32::WHITE);
    painter.rect_filled(
        egui::Rect::from_min_size(at - Vec2::splat(8.0), galley.size() + Vec2::splat(16.0)),
        6.0,
        Color32::from_black_alpha(190),
    );
    painter.galley(at, galley, Color32::WHITE);
}

/// A default config for the viewer (the engine's, live at 30 Hz).
pub fn viewer_config() -> EngineConfig {
    EngineConfig {
        delay: 1,
        reach_ik: true,
        ..EngineConfig::default()
    }
}
