//! The viewer's panels: simulation controls, live gains, the co-worker,
//! overlays and cameras on the left; the timeline and live plots at the
//! bottom; the 3-D view in the middle.
//!
//! The panels read the [`Session`] and return [`Actions`]: commands for
//! the session and requests for the window (camera moves, screenshots).
//! They never change the world themselves.

use egui::{Color32, RichText};
use egui_plot::{Line, LineStyle, Plot, PlotPoints};
use glam::Vec2;

use crate::control::StrategyKind;
use crate::control::TaskState;
use crate::geometry::GeometryLevel;
use crate::render::Overlays;
use crate::session::{AfterDrag, Command, Session};

/// What the user asked for in one frame.
#[derive(Debug, Default)]
pub struct Actions {
    /// Commands for the session, in order.
    pub commands: Vec<Command>,
    /// Write a screenshot.
    pub screenshot: bool,
    /// Switch to camera `i` of [`UiState::cameras`].
    pub camera: Option<usize>,
    /// Back to the first camera.
    pub reset_camera: bool,
    /// Orbit by this mouse motion (px).
    pub orbit: Vec2,
    /// Pan by this mouse motion (px).
    pub pan: Vec2,
    /// Zoom by this many notches.
    pub zoom: f32,
    /// Shift-drag released: where (px from the 3-D view's top-left).
    pub drag_to: Option<Vec2>,
    /// Shift-drag in progress: the pointer (px from the view's top-left).
    pub dragging: Option<Vec2>,
    /// Size of the 3-D view (px).
    pub view_size: [u32; 2],
    /// Close the window.
    pub quit: bool,
}

/// What the panels remember between frames.
#[derive(Debug, Clone)]
pub struct UiState {
    /// What the co-worker does after a drag.
    pub after_drag: AfterDrag,
    /// Overlays (applied to the renderer each frame).
    pub overlays: Overlays,
    /// Camera names (presets on keys 1–9).
    pub cameras: Vec<String>,
    /// The camera shown, or `None` once the user has moved it.
    pub camera: Option<usize>,
    /// A message and the wall time until which it shows.
    pub status: Option<(String, std::time::Instant)>,
    /// Adapter description.
    pub adapter: String,
    /// Displayed frames per second (smoothed).
    pub fps: f64,
    /// What the current primary-button drag does, fixed when it starts.
    pub drag_mode: Option<DragMode>,
}

/// What a primary-button drag in the 3-D view does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DragMode {
    /// Orbit the camera.
    Orbit,
    /// Move the co-worker (Shift held when the drag began).
    CoWorker,
}

const RED: Color32 = Color32::from_rgb(255, 90, 80);
const AMBER: Color32 = Color32::from_rgb(255, 175, 60);
const GREEN: Color32 = Color32::from_rgb(120, 220, 140);
const BLUE: Color32 = Color32::from_rgb(110, 170, 255);
const VIOLET: Color32 = Color32::from_rgb(190, 150, 255);

fn distance_colour(d: f64, d0: f64) -> Color32 {
    if d <= 0.0 {
        RED
    } else if d < d0 {
        AMBER
    } else {
        GREEN
    }
}

/// Lay out every panel; `view` is the 3-D view's texture and `view_size`
/// the size it was rendered at.
pub fn draw(ui: &mut egui::Ui, session: &Session, state: &mut UiState, view: Option<egui::TextureId>) -> Actions {
    let mut actions = Actions::default();
    keys(ui, state, &mut actions);
    egui::Panel::left("controls").resizable(false).exact_size(300.0).show(ui, |ui| {
        // A solid scroll bar: the floating one shows only under the mouse,
        // and a window shorter than the panel then hides its last rows.
        ui.spacing_mut().scroll = egui::style::ScrollStyle::solid();
        egui::ScrollArea::vertical().show(ui, |ui| side_panel(ui, session, state, &mut actions));
    });
    egui::Panel::bottom("timeline").resizable(false).exact_size(205.0).show(ui, |ui| {
        bottom_panel(ui, session, &mut actions);
    });
    egui::CentralPanel::no_frame().show(ui, |ui| view_panel(ui, session, state, view, &mut actions));
    actions
}

fn keys(ui: &egui::Ui, state: &UiState, a: &mut Actions) {
    if ui.ctx().egui_wants_keyboard_input() {
        return;
    }
    ui.input(|i| {
        let shift = i.modifiers.shift;
        if i.key_pressed(egui::Key::Space) {
            a.commands.push(Command::TogglePause);
        }
        if i.key_pressed(egui::Key::N) || i.key_pressed(egui::Key::ArrowRight) {
            a.commands.push(Command::Step);
        }
        if i.key_pressed(egui::Key::R) {
            if shift {
                a.commands.push(Command::Restart);
            } else {
                a.reset_camera = true;
            }
        }
        if i.key_pressed(egui::Key::P) || i.key_pressed(egui::Key::F12) {
            a.screenshot = true;
        }
        if i.key_pressed(egui::Key::Q) && i.modifiers.command {
            a.quit = true;
        }
        let numbers = [
            egui::Key::Num1,
            egui::Key::Num2,
            egui::Key::Num3,
            egui::Key::Num4,
            egui::Key::Num5,
            egui::Key::Num6,
            egui::Key::Num7,
            egui::Key::Num8,
            egui::Key::Num9,
        ];
        for (k, key) in numbers.iter().enumerate().take(state.cameras.len()) {
            if i.key_pressed(*key) {
                a.camera = Some(k);
            }
        }
    });
}

fn heading(ui: &mut egui::Ui, text: &str) {
    ui.add_space(6.0);
    ui.label(RichText::new(text).strong().size(14.0));
    ui.separator();
}

fn side_panel(ui: &mut egui::Ui, session: &Session, state: &mut UiState, a: &mut Actions) {
    let world = session.world();
    let frame = session.frame();
    let scenario = session.scenario();
    ui.add_space(4.0);
    ui.label(RichText::new(&scenario.name).strong().size(15.0));
    if !scenario.description.is_empty() {
        ui.label(RichText::new(&scenario.description).small());
    }

    heading(ui, "Simulation");
    egui::Grid::new("sim state").num_columns(2).spacing([12.0, 3.0]).show(ui, |ui| {
        ui.label("time");
        ui.label(RichText::new(format!("{:.2} s", frame.time)).monospace());
        ui.end_row();
        ui.label("state");
        let colour = if frame.state == TaskState::Avoid { AMBER } else { BLUE };
        ui.label(RichText::new(frame.state.name().replace('_', " ").to_uppercase()).monospace().color(colour));
        ui.end_row();
        ui.label("d_min");
        ui.label(
            RichText::new(format!("{:.3} m", frame.proximity.distance))
                .monospace()
                .color(distance_colour(frame.proximity.distance, frame.d0)),
        );
        ui.end_row();
        ui.label("S_p margin").on_hover_text(
            "d_min − S_p: distance beyond the ISO/TS 15066 protective separation distance ([safety]); \
             negative when the separation is too small",
        );
        let colour = if frame.ssm.margin < 0.0 { RED } else { VIOLET };
        ui.label(RichText::new(format!("{:.3} m", frame.ssm.margin)).monospace().color(colour));
        ui.end_row();
        ui.label("f_rep");
        ui.label(RichText::new(format!("{:.3} m/s", frame.terms.f_rep)).monospace());
        ui.end_row();
        ui.label("TCP speed");
        ui.label(RichText::new(format!("{:.3} m/s", frame.tcp_velocity.length())).monospace());
        ui.end_row();
        if world.model().task().pick_place_config().is_some() {
            ui.label("cycles");
            ui.label(RichText::new(frame.cycles.to_string()).monospace());
            ui.end_row();
        }
    });
    ui.add_space(4.0);
    ui.horizontal(|ui| {
        let label = if session.paused() { "Run" } else { "Pause" };
        if ui.button(label).on_hover_text("Space").clicked() {
            a.commands.push(Command::TogglePause);
        }
        if ui.button("Step").on_hover_text("N or →: one control step").clicked() {
            a.commands.push(Command::Step);
        }
        if ui.button("Restart").on_hover_text("Shift+R: from t = 0, keeping your gains").clicked() {
            a.commands.push(Command::Restart);
        }
    });
    let mut speed = session.speed();
    let slider = egui::Slider::new(&mut speed, 0.1..=10.0)
        .logarithmic(true)
        .text("speed ×")
        .max_decimals(2)
        .clamping(egui::SliderClamping::Edits);
    if ui.add(slider).changed() && speed != session.speed() {
        a.commands.push(Command::SetSpeed(speed));
    }

    heading(ui, "Controller (from the next step)");
    // The live gains (while scrubbing, `world` is a snapshot).
    let p = session.live_params();
    // `Edits`: a value from the scenario outside the range, or with more
    // decimals, is shown as it is and never rewritten by merely drawing.
    let slider = |ui: &mut egui::Ui, value: f64, range: std::ops::RangeInclusive<f64>, text: &str, hint: &str| {
        let mut v = value;
        let slider = egui::Slider::new(&mut v, range).text(text).max_decimals(3).clamping(egui::SliderClamping::Edits);
        let changed = ui.add(slider).on_hover_text(hint).changed();
        (changed && v != value).then_some(v)
    };
    if let Some(v) = slider(ui, p.d0, 0.1..=2.0, "d0 (m)", "activation distance of the repulsion") {
        a.commands.push(Command::SetD0(v));
    }
    if let Some(v) = slider(ui, p.k_rep, 0.0..=3.0, "k_rep (m/s)", "repulsion gain; 0 turns avoidance off") {
        a.commands.push(Command::SetKRep(v));
    }
    if let Some(v) = slider(ui, p.kp.x, 0.1..=5.0, "Kp (1/s)", "attraction gain on every axis") {
        a.commands.push(Command::SetKp(v));
    }
    if let Some(v) = slider(ui, p.ki.x, 0.0..=2.0, "Ki (1/s²)", "integral gain on every axis") {
        a.commands.push(Command::SetKi(v));
    }
    if let Some(v) = slider(ui, p.lambda, 0.01..=0.5, "λ (m)", "damping of the least-squares inverse") {
        a.commands.push(Command::SetLambda(v));
    }
    if let Some(v) = slider(ui, p.kp_rot, 0.0..=5.0, "kp_rot (1/s)", "tool orientation hold; 0 = the paper's law") {
        a.commands.push(Command::SetKpRot(v));
    }
    let live_strategy = session.live_strategy();
    let mut strategy = live_strategy;
    egui::ComboBox::from_label("strategy")
        .selected_text(strategy.name())
        .show_ui(ui, |ui| {
            for k in StrategyKind::ALL {
                ui.selectable_value(&mut strategy, k, k.name());
            }
        })
        .response
        .on_hover_text(
            "paper: the closest point; multi_point: every link; ssm_scaling: slow down and stop by the \
             ISO/TS 15066 margin; predictive: anticipate the co-worker's approach",
        );
    if strategy != live_strategy {
        a.commands.push(Command::SetStrategy(strategy));
    }
    let live_level = session.live_geometry_level();
    let mut level = live_level;
    egui::ComboBox::from_label("distance geometry")
        .selected_text(match level {
            GeometryLevel::Capsules => "capsules",
            GeometryLevel::Exact => "exact",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut level, GeometryLevel::Capsules, "capsules");
            ui.selectable_value(&mut level, GeometryLevel::Exact, "exact");
        });
    if level != live_level {
        a.commands.push(Command::SetGeometry(level));
    }
    if ui.button("Scenario's gains").clicked() {
        let c = &scenario.controller;
        a.commands.extend([
            Command::SetD0(c.d0),
            Command::SetKRep(c.k_rep),
            Command::SetKp(c.kp.x),
            Command::SetKi(c.ki.x),
            Command::SetLambda(c.lambda),
            Command::SetKpRot(c.kp_rot),
            Command::SetGeometry(scenario.geometry),
            Command::SetStrategy(scenario.strategy),
        ]);
    }

    heading(ui, "Co-worker");
    ui.label(RichText::new("Shift + drag on the floor, release where the co-worker should walk to.").small());
    ui.horizontal(|ui| {
        ui.label("then");
        ui.radio_value(&mut state.after_drag, AfterDrag::Stay, "stays");
        ui.radio_value(&mut state.after_drag, AfterDrag::Continue, "walks back and continues");
    });

    heading(ui, "Overlays");
    let o = &mut state.overlays;
    ui.horizontal_wrapped(|ui| {
        ui.checkbox(&mut o.distance, "distance");
        ui.checkbox(&mut o.envelope, "d0 envelope");
        ui.checkbox(&mut o.trail, "TCP trail");
        ui.checkbox(&mut o.trajectory, "trajectory");
        ui.checkbox(&mut o.hud, "HUD");
        ui.checkbox(&mut o.proxies, "collision capsules");
        ui.checkbox(&mut o.perception, "perception (sensors, points)");
    });

    heading(ui, "Camera");
    ui.horizontal_wrapped(|ui| {
        for (i, name) in state.cameras.iter().enumerate() {
            let selected = state.camera == Some(i);
            if ui.selectable_label(selected, format!("{} {name}", i + 1)).clicked() {
                a.camera = Some(i);
            }
        }
    });
    ui.label(RichText::new("Drag: orbit · right/middle drag: pan · wheel: zoom · R: reset").small());
    ui.add_space(6.0);
    if ui.button("Screenshot (P)").clicked() {
        a.screenshot = true;
    }
    if let Some((text, until)) = &state.status {
        if std::time::Instant::now() < *until {
            ui.label(RichText::new(text).small().color(GREEN));
        } else {
            state.status = None;
        }
    }
    ui.add_space(8.0);
    ui.label(RichText::new(format!("{:.1} frames/s · {}", state.fps, state.adapter)).small());
}

fn bottom_panel(ui: &mut egui::Ui, session: &Session, a: &mut Actions) {
    let (len, cursor) = session.history();
    ui.add_space(4.0);
    ui.horizontal(|ui| {
        ui.label("timeline");
        if len > 0 {
            let mut i = cursor.unwrap_or(len - 1);
            let t = session.history_time(i).unwrap_or(0.0);
            ui.spacing_mut().slider_width = (ui.available_width() - 190.0).max(100.0);
            let slider = egui::Slider::new(&mut i, 0..=len - 1).show_value(false);
            if ui.add(slider).on_hover_text("drag back through the recorded history").changed() {
                a.commands.push(Command::Scrub(i));
            }
            ui.label(RichText::new(format!("{t:7.2} s")).monospace());
            if cursor.is_some()
                && ui.button("Resume here").on_hover_text("continue the simulation from this moment").clicked()
            {
                a.commands.push(Command::Resume);
            }
        } else {
            ui.label(RichText::new("(history appears as the simulation runs)").weak());
        }
    });
    let live = session.live();
    let now = live.back().map_or(0.0, |s| s.t);
    let points = |f: &dyn Fn(&crate::session::LiveSample) -> f64| -> Vec<[f64; 2]> {
        live.iter().map(|s| [s.t, f(s)]).collect()
    };
    let width = (ui.available_width() - 16.0) / 3.0;
    let height = ui.available_height() - 26.0;
    // `top`: the least y range shown, so a flat zero line is not blown up.
    let plot = |id: &str, top: f64| {
        Plot::new(id)
            .width(width)
            .height(height)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            // The last LIVE_SECONDS, or 0..LIVE_SECONDS until that much has
            // run (no stretch of negative time).
            .include_x((now - crate::session::LIVE_SECONDS).max(0.0))
            .include_x(now.max(crate::session::LIVE_SECONDS))
            .include_y(0.0)
            .include_y(top)
            // Marks at powers of 5 (…, 0.2, 1, 5, …): with powers of 10, a
            // range up to 0.6 in a plot this short labels only its 0.
            .y_grid_spacer(egui_plot::log_grid_spacer(5))
            .x_axis_label("t (s)")
    };
    ui.horizontal(|ui| {
        let titled = |ui: &mut egui::Ui, title: &str, add: &dyn Fn(&mut egui::Ui)| {
            ui.vertical(|ui| {
                ui.label(RichText::new(title).small());
                add(ui);
            });
        };
        titled(ui, "d_min (green), d0 (red, dashed) and S_p (violet), m", &|ui| {
            plot("d_min", 1.0).show(ui, |p| {
                p.line(Line::new("d_min", PlotPoints::from(points(&|s| s.d_min))).color(GREEN).width(1.5));
                p.line(Line::new("S_p", PlotPoints::from(points(&|s| s.s_p))).color(VIOLET).width(1.0));
                p.line(
                    Line::new("d0", PlotPoints::from(points(&|s| s.d0))).color(RED).style(LineStyle::dashed_loose()),
                );
            });
        });
        titled(ui, "TCP speed, m/s", &|ui| {
            plot("speed", 0.2).show(ui, |p| {
                p.line(Line::new("TCP speed", PlotPoints::from(points(&|s| s.speed))).color(BLUE).width(1.5));
            });
        });
        titled(ui, "repulsion f_rep, m/s", &|ui| {
            plot("f_rep", 0.5).show(ui, |p| {
                p.line(Line::new("f_rep", PlotPoints::from(points(&|s| s.f_rep))).color(AMBER).width(1.5));
            });
        });
    });
}

fn view_panel(
    ui: &mut egui::Ui,
    session: &Session,
    state: &mut UiState,
    view: Option<egui::TextureId>,
    a: &mut Actions,
) {
    let size = ui.available_size();
    let ppp = ui.ctx().pixels_per_point();
    a.view_size = [((size.x * ppp).round() as u32).max(16), ((size.y * ppp).round() as u32).max(16)];
    let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    match view {
        Some(id) => {
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            painter.image(id, rect, uv, Color32::WHITE);
        }
        None => {
            painter.rect_filled(rect, 0.0, Color32::from_gray(40));
        }
    }
    let shift = ui.input(|i| i.modifiers.shift);
    let delta = response.drag_delta() * ppp;
    let delta = Vec2::new(delta.x, delta.y);
    let to_view = |p: egui::Pos2| {
        let px = (p - rect.min) * ppp;
        Vec2::new(px.x, px.y)
    };
    if response.drag_started_by(egui::PointerButton::Primary) {
        state.drag_mode = Some(if shift { DragMode::CoWorker } else { DragMode::Orbit });
    }
    if response.dragged_by(egui::PointerButton::Primary) {
        match state.drag_mode {
            Some(DragMode::CoWorker) => {
                if let Some(p) = response.interact_pointer_pos() {
                    a.dragging = Some(to_view(p));
                    painter.circle_stroke(p, 10.0, egui::Stroke::new(2.5, AMBER));
                    painter.circle_filled(p, 3.0, AMBER);
                }
            }
            _ => a.orbit += delta,
        }
    }
    if response.drag_stopped_by(egui::PointerButton::Primary) {
        if state.drag_mode == Some(DragMode::CoWorker)
            && let Some(p) = response.interact_pointer_pos().or_else(|| response.hover_pos())
        {
            a.drag_to = Some(to_view(p));
        }
        state.drag_mode = None;
    }
    if response.dragged_by(egui::PointerButton::Secondary) || response.dragged_by(egui::PointerButton::Middle) {
        a.pan += delta;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            a.zoom += scroll / 50.0;
        }
    }
    // Corner notes: scrubbing, paused.
    let (_, cursor) = session.history();
    let note = match (cursor, session.paused()) {
        (Some(_), _) => Some(format!(
            "HISTORY  t = {:.2} s   (Resume here, below, continues from this moment)",
            session.frame().time
        )),
        (None, true) => Some("PAUSED  (Space)".to_string()),
        _ => None,
    };
    if let Some(text) = note {
        let galley = painter.layout_no_wrap(text, egui::FontId::proportional(14.0), Color32::WHITE);
        let pos = rect.center_top() + egui::vec2(-galley.size().x / 2.0, 10.0);
        painter.rect_filled(
            egui::Rect::from_min_size(pos, galley.size()).expand2(egui::vec2(8.0, 4.0)),
            4.0,
            Color32::from_rgba_unmultiplied(20, 24, 30, 200),
        );
        painter.galley(pos, galley, Color32::WHITE);
    }
    if let Some(name) = state.camera.and_then(|i| state.cameras.get(i)) {
        let galley = painter.layout_no_wrap(name.clone(), egui::FontId::proportional(12.0), Color32::from_gray(220));
        let pos = rect.right_bottom() - galley.size() - egui::vec2(10.0, 8.0);
        painter.galley(pos, galley, Color32::from_gray(220));
    }
}

#[cfg(test)]
mod tests;
