//! Headless tests of the panels: what they draw and the commands they return.

use super::*;
use crate::scenario::Scenario;

fn session(overrides: &[&str]) -> Session {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/test1.toml");
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Session::new(Scenario::load(&path, &overrides).unwrap()).unwrap()
}

fn state() -> UiState {
    UiState {
        after_drag: AfterDrag::Stay,
        overlays: Overlays::default(),
        cameras: vec!["iso".into(), "top".into()],
        camera: Some(0),
        status: None,
        adapter: String::new(),
        fps: 0.0,
        drag_mode: None,
    }
}

fn input(mut events: Vec<egui::Event>, modifiers: egui::Modifiers, time: f64) -> egui::RawInput {
    events.insert(0, egui::Event::ModifiersChanged(modifiers));
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 800.0))),
        events,
        time: Some(time),
        focused: true,
        ..Default::default()
    }
}

fn frame(ctx: &egui::Context, session: &Session, state: &mut UiState, raw: egui::RawInput) -> Actions {
    let mut actions = Actions::default();
    let _ = ctx.run_ui(raw, |ui| actions = draw(ui, session, state, None));
    actions
}

#[test]
fn drawing_the_panels_sends_no_commands() {
    // Gains the sliders cannot show exactly (more decimals, out of range)
    // must not be rewritten by drawing them.
    let session = session(&["controller.lambda=0.0125", "controller.d0=2.5", "controller.k_rep=0.8125"]);
    let ctx = egui::Context::default();
    let mut st = state();
    for k in 0..3 {
        let a = frame(&ctx, &session, &mut st, input(vec![], egui::Modifiers::NONE, k as f64 * 0.1));
        assert!(a.commands.is_empty(), "frame {k}: {:?}", a.commands);
        assert!(a.drag_to.is_none() && !a.screenshot && a.camera.is_none());
        assert!(a.view_size[0] > 600 && a.view_size[1] > 400, "{:?}", a.view_size);
    }
}

#[test]
fn keys_and_shift_drag_become_actions() {
    let session = session(&[]);
    let ctx = egui::Context::default();
    let mut st = state();
    let _ = frame(&ctx, &session, &mut st, input(vec![], egui::Modifiers::NONE, 0.0));
    let key = |k: egui::Key, modifiers: egui::Modifiers| egui::Event::Key {
        key: k,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers,
    };
    let a = frame(
        &ctx,
        &session,
        &mut st,
        input(
            vec![key(egui::Key::Space, egui::Modifiers::NONE), key(egui::Key::Num2, egui::Modifiers::NONE)],
            egui::Modifiers::NONE,
            0.1,
        ),
    );
    assert_eq!(a.commands, vec![Command::TogglePause]);
    assert_eq!(a.camera, Some(1));
    let a = frame(
        &ctx,
        &session,
        &mut st,
        input(vec![key(egui::Key::R, egui::Modifiers::SHIFT)], egui::Modifiers::SHIFT, 0.2),
    );
    assert_eq!(a.commands, vec![Command::Restart]);

    // Shift + drag in the 3-D view: a marker while dragging, the drop
    // point on release.
    let shift = egui::Modifiers::SHIFT;
    let (p0, p1) = (egui::pos2(800.0, 300.0), egui::pos2(700.0, 420.0));
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: shift,
    };
    let mut t = 0.3;
    let mut step = |events: Vec<egui::Event>| {
        t += 0.05;
        frame(&ctx, &session, &mut st, input(events, shift, t))
    };
    step(vec![egui::Event::PointerMoved(p0)]);
    step(vec![button(p0, true)]);
    let mut seen_marker = false;
    for k in 1..=5 {
        let a = step(vec![egui::Event::PointerMoved(p0 + (p1 - p0) * (k as f32 / 5.0))]);
        seen_marker |= a.dragging.is_some();
        assert!(a.orbit == Vec2::ZERO, "a co-worker drag must not orbit");
        assert!(a.drag_to.is_none(), "no command before release");
    }
    assert!(seen_marker);
    let a = step(vec![button(p1, false)]);
    let drop = a.drag_to.expect("the drop point on release");
    // The view starts right of the 300-point panel, at the top.
    assert!((drop.x - (p1.x - 300.0)).abs() < 1.0 && (drop.y - p1.y).abs() < 1.0, "{drop:?}");

    // Without Shift, the same gesture orbits.
    let none = egui::Modifiers::NONE;
    let mut t = 2.0;
    let mut plain = |events: Vec<egui::Event>| {
        t += 0.05;
        frame(&ctx, &session, &mut st, input(events, none, t))
    };
    plain(vec![egui::Event::PointerMoved(p0)]);
    plain(vec![egui::Event::PointerButton {
        pos: p0,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: none,
    }]);
    let mut orbit = Vec2::ZERO;
    for k in 1..=5 {
        let a = plain(vec![egui::Event::PointerMoved(p0 + (p1 - p0) * (k as f32 / 5.0))]);
        orbit += a.orbit;
        assert!(a.dragging.is_none());
    }
    assert!(orbit.x < -50.0 && orbit.y > 50.0, "{orbit:?}");
}
