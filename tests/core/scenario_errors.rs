//! Every bad-input path: the error names the file, the key or element, and
//! the reason; nothing panics.

use crate::common::{fixture, load_err, root, scenario_file, world_err};
use safecell::scenario::Scenario;
use safecell::sim::World;

#[test]
fn negative_d0_names_file_key_value_reason_and_line() {
    assert_eq!(load_err("[controller]\nd0 = -1\n"), "x.toml: controller.d0 = -1: must be > 0 (line 2)");
}

#[test]
fn an_empty_name_is_rejected() {
    assert_eq!(
        load_err("name = \" \"\n"),
        "x.toml: name = \" \": must not be empty (it titles the HUD, plots and report) (line 1)"
    );
}

#[test]
fn unknown_key_is_rejected_with_the_expected_keys() {
    let msg = load_err("[sim]\ndt = 0.001\n\n[controller]\nd00 = 1.0\n");
    assert!(msg.starts_with("x.toml: controller.d00 = 1.0: unknown field `d00`, expected one of `kp`"), "{msg}");
    assert!(msg.ends_with("(line 5)"), "{msg}");
}

#[test]
fn unknown_section_is_rejected() {
    let msg = load_err("[renderer]\nwidth = 3\n");
    assert!(msg.starts_with("x.toml: renderer: unknown field `renderer`"), "{msg}");
}

#[test]
fn wrong_type_names_the_key() {
    assert_eq!(
        load_err("[controller]\nk_rep = \"strong\"\n"),
        "x.toml: controller.k_rep = \"strong\": expected a number, got a string (line 2)"
    );
    assert_eq!(
        load_err("[controller]\nkp = [1, 2]\n"),
        "x.toml: controller.kp = [1, 2]: expected a number or an array of 3 numbers (line 2)"
    );
    let msg = load_err("[human]\nmotion = \"teleport\"\n");
    assert!(msg.starts_with("x.toml: human.motion = \"teleport\": unknown variant `teleport`"), "{msg}");
}

#[test]
fn toml_syntax_error_gives_line_and_column() {
    assert_eq!(
        load_err("[sim]\ndt = 0.001\n[controller\n"),
        "x.toml:3:12: TOML syntax error: unclosed table, expected `]`"
    );
}

#[test]
fn all_problems_are_reported_in_file_order() {
    let msg = load_err("[sim]\ndt = 0\n[controller]\nlambda = -2\n[human]\nmotion = \"oscillate\"\nseed = 4\n");
    let lines: Vec<&str> = msg.lines().collect();
    assert_eq!(
        lines,
        [
            "x.toml: sim.dt = 0: must be > 0 (line 2)",
            "x.toml: controller.lambda = -2: must be > 0 (line 4)",
            "x.toml: human.from: is required when human.motion = \"oscillate\" (line 5)",
            "x.toml: human.to: is required when human.motion = \"oscillate\" (line 5)",
            "x.toml: human.speed: is required when human.motion = \"oscillate\" (line 5)",
            "x.toml: human.seed: is only used by human.motion = \"random\" (line 7)",
        ]
    );
}

#[test]
fn overrides_are_validated_like_the_file() {
    let path = root().join("scenarios/test1.toml");
    let err = Scenario::load(&path, &["sim.dt=-0.5".into()]).unwrap_err().to_string();
    assert!(err.ends_with("test1.toml: sim.dt = -0.5: must be > 0 (set by --set)"), "{err}");
    let err = Scenario::load(&path, &["sim.dt".into()]).unwrap_err().to_string();
    assert_eq!(err, "--set sim.dt: expected KEY=VALUE, e.g. --set sim.dt=0.005");
    let err = Scenario::load(&path, &["controller.nope=1".into()]).unwrap_err().to_string();
    assert!(err.contains("controller.nope = 1: unknown field `nope`"), "{err}");
    let err = Scenario::load(&path, &["sim.dt.x=1".into()]).unwrap_err().to_string();
    assert_eq!(err, "--set sim.dt.x=1: sim.dt is not a table");
    // And a good override takes effect.
    let s = Scenario::load(&path, &["sim.dt=0.005".into()]).unwrap();
    assert_eq!(s.dt, 0.005);
}

#[test]
fn missing_scenario_file() {
    let err = Scenario::load(std::path::Path::new("no/such/scenario.toml"), &[]).unwrap_err().to_string();
    assert!(err.starts_with("no/such/scenario.toml: cannot read scenario:"), "{err}");
}

#[test]
fn missing_urdf_names_the_scenario_key_and_file() {
    let msg = world_err("[robot]\nmodel = \"robots/nope.urdf\"\n");
    assert!(msg.starts_with("x.toml: robot.model: "), "{msg}");
    assert!(msg.contains("robots/nope.urdf: cannot read robot description:"), "{msg}");
}

#[test]
fn unknown_builtin_lists_the_available_ones() {
    assert_eq!(
        world_err("[robot]\nmodel = \"builtin:ur5\"\n"),
        "x.toml: robot.model: unknown built-in robot \"ur5\" (available: fanuc_m710ic50, cobot7)"
    );
}

fn urdf_world_err(fixture_rel: &str, extra: &str) -> String {
    let urdf = fixture(fixture_rel);
    world_err(&format!("[robot]\nmodel = \"{}\"\n{extra}", urdf.display()))
        .replace(&fixture("").display().to_string(), "fixtures/")
}

#[test]
fn missing_mesh_names_the_link_and_where_it_looked() {
    let msg = urdf_world_err("urdf/bad/missing_mesh.urdf", "");
    assert!(
        msg.ends_with(
            "fixtures/urdf/bad/missing_mesh.urdf: link \"arm\" collision 0: mesh \"meshes/does_not_exist.stl\" \
             not found (looked for fixtures/urdf/bad/meshes/does_not_exist.stl)"
        ),
        "{msg}"
    );
}

#[test]
fn unknown_package_says_how_to_resolve_it() {
    // The URDF alone, away from its package: nothing to find.
    let dir = tempfile::tempdir().unwrap();
    let lone = dir.path().join("mesh_arm.urdf");
    std::fs::copy(fixture("urdf/mesh_arm/mesh_arm.urdf"), &lone).unwrap();
    let (_d, path) = scenario_file(&format!("[robot]\nmodel = \"{}\"\n[task]\nhome_q = [0, 0, 0]\n", lone.display()));
    let msg = World::from_scenario(&Scenario::load(&path, &[]).unwrap()).unwrap_err().to_string();
    assert!(msg.contains("link \"upper\" visual 0: mesh \"package://mesh_arm/meshes/upper.stl\": package \"mesh_arm\" is unknown (nor found in the URDF's folder or above it): pass --package-path mesh_arm=DIR"), "{msg}");
    // In its package folder (named like the package), the URDF finds its
    // meshes, and says where.
    let (_d, path) = scenario_file(&format!(
        "[robot]\nmodel = \"{}\"\n[task]\nhome_q = [0, 0, 0]\n",
        fixture("urdf/mesh_arm/mesh_arm.urdf").display()
    ));
    let w = World::from_scenario(&Scenario::load(&path, &[]).unwrap()).expect("found beside the URDF");
    let notes = w.model().robot().notes();
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(notes[0].starts_with("package \"mesh_arm\" is not given: package://mesh_arm/ resolved to "), "{notes:?}");
    assert!(notes[0].contains("fixtures/urdf/mesh_arm (found from the URDF's folder"), "{notes:?}");
    // PyBullet's style: package://meshes/... means the folder beside the URDF.
    let pyb = tempfile::tempdir().unwrap();
    std::fs::create_dir(pyb.path().join("meshes")).unwrap();
    for f in std::fs::read_dir(fixture("urdf/mesh_arm/meshes")).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, pyb.path().join("meshes").join(f.file_name().unwrap())).unwrap();
    }
    let text = std::fs::read_to_string(fixture("urdf/mesh_arm/mesh_arm.urdf"))
        .unwrap()
        .replace("package://mesh_arm/", "package://");
    std::fs::write(pyb.path().join("arm.urdf"), text).unwrap();
    let (_d, path) = scenario_file(&format!(
        "[robot]\nmodel = \"{}\"\n[task]\nhome_q = [0, 0, 0]\n",
        pyb.path().join("arm.urdf").display()
    ));
    let w = World::from_scenario(&Scenario::load(&path, &[]).unwrap()).expect("PyBullet-style URDF");
    assert!(
        w.model().robot().notes()[0].starts_with("package \"meshes\" is not given: package://meshes/ resolved to ")
    );
    // With the package mapped in the scenario, it loads.
    let (_d, path) = scenario_file(&format!(
        "[robot]\nmodel = \"{}\"\npackage_paths = {{ mesh_arm = \"{}\" }}\n[task]\nhome_q = [0, 0, 0]\n",
        fixture("urdf/mesh_arm/mesh_arm.urdf").display(),
        fixture("urdf/mesh_arm").display()
    ));
    let s = Scenario::load(&path, &[]).unwrap();
    let w = World::from_scenario(&s).expect("mesh arm world");
    assert_eq!(w.model().robot().dof(), 3);
}

#[test]
fn unknown_link_in_urdf_and_in_scenario() {
    let msg = urdf_world_err("urdf/bad/unknown_link.urdf", "");
    assert!(msg.ends_with("joint \"elbow\": child link \"forearm\" is not defined by any <link>"), "{msg}");
    let msg = world_err("[robot]\ntip_link = \"hand\"\n");
    assert_eq!(
        msg,
        "x.toml: robot.model: builtin:fanuc_m710ic50: tip link \"hand\": unknown link (links: base_link, link_1, \
         link_2, link_3, link_4, link_5, link_6, flange, tool0, gripper, tcp)"
    );
}

#[test]
fn kinematic_loop_and_malformed_urdf() {
    let msg = urdf_world_err("urdf/bad/loop.urdf", "");
    assert!(
        msg.ends_with(
            "joint \"ca\": link \"b\" already has parent joint \"ab\" (kinematic loop: URDF describes trees only)"
        ),
        "{msg}"
    );
    let msg = urdf_world_err("urdf/bad/malformed.urdf", "");
    assert!(msg.contains("fixtures/urdf/bad/malformed.urdf: malformed URDF:"), "{msg}");
}

#[test]
fn home_pose_must_fit_the_robot() {
    assert_eq!(
        world_err("[task]\nhome_q_deg = [0, 0, 0]\n"),
        "x.toml: task.home_q_deg: has 3 values, the robot has 6 actuated joints (line 2)"
    );
    assert_eq!(
        world_err("[task]\nhome_q_deg = [0, 150, 0, 0, 0, 0]\n"),
        "x.toml: task.home_q_deg[1] = 150.0: outside joint \"joint_2\" limits [-90.0, 135.0] (line 2)"
    );
}

#[test]
fn pick_and_place_needs_its_conveyors() {
    let msg = load_err("[task]\nmode = \"pick_and_place\"\n");
    assert!(msg.contains("x.toml: task.conveyor_a: is required when task.mode = \"pick_and_place\" (line 1)"), "{msg}");
    assert!(msg.contains("x.toml: task.conveyor_b: is required when task.mode = \"pick_and_place\" (line 1)"), "{msg}");
}

#[test]
fn bad_strategy_and_safety_values_are_named() {
    let msg = load_err("[controller]\nstrategy = \"hope\"\n");
    assert!(
        msg.starts_with("x.toml: controller.strategy = \"hope\": unknown variant `hope`, expected one of `paper`"),
        "{msg}"
    );
    assert_eq!(
        load_err("[controller]\nstrategy = \"ssm_scaling\"\nssm_slow_band = 0\n"),
        "x.toml: controller.ssm_slow_band = 0: must be > 0 (line 3)"
    );
    assert_eq!(
        load_err("[safety]\nhuman_speed = -1.6\nreaction_time = -0.1\n"),
        "x.toml: safety.human_speed = -1.6: must be >= 0 (line 2)\nx.toml: safety.reaction_time = -0.1: must be >= 0 (line 3)"
    );
    assert_eq!(load_err("[safety]\nstop_decel = [1, 0]\n"), "x.toml: safety.stop_decel[1] = 0: must be > 0 (line 2)");
    let msg = load_err("[safety]\nmonitor = \"all\"\n");
    assert!(
        msg.starts_with("x.toml: safety.monitor = \"all\": unknown variant `all`, expected `closest` or `every_link`"),
        "{msg}"
    );
    let msg = load_err("[safety]\nhuman_sped = 1.6\n");
    assert!(msg.starts_with("x.toml: safety.human_sped = 1.6: unknown field `human_sped`"), "{msg}");
}

#[test]
fn stop_decelerations_must_fit_the_robot() {
    assert_eq!(
        world_err("[safety]\nstop_decel = [5, 5, 5]\n"),
        "x.toml: safety.stop_decel: has 3 values, the robot has 6 actuated joints (line 2)"
    );
}
