//! URDF loading: path forms, chain selection and the element-level errors.

use std::path::Path;

use crate::common::fixture;
use safecell::robot::{self, PackageMap, RobotSource};

fn load(urdf: &Path, base: Option<&str>, tip: Option<&str>) -> Result<safecell::robot::RobotModel, String> {
    robot::load(
        &RobotSource {
            model: urdf.display().to_string(),
            base_link: base.map(str::to_string),
            tip_link: tip.map(str::to_string),
            packages: PackageMap::new(),
        },
        Path::new(""),
    )
    .map_err(|e| e.to_string())
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const JOINT: &str = r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

#[test]
fn file_uri_and_absolute_mesh_paths() {
    let dir = tempfile::tempdir().unwrap();
    let stl = fixture("urdf/mesh_arm/meshes/upper.stl");
    for uri in [format!("file://{}", stl.display()), stl.display().to_string()] {
        let urdf = write(
            dir.path(),
            "m.urdf",
            &format!(
                r#"<robot name="m"><link name="a"/><link name="b"><collision><geometry><mesh filename="{uri}"/></geometry></collision></link>
                <joint name="j" type="revolute"><parent link="a"/><child link="b"/>{JOINT}</joint></robot>"#
            ),
        );
        let m = load(&urdf, None, None).unwrap_or_else(|e| panic!("{uri}: {e}"));
        assert_eq!(m.link(m.tip()).collisions.len(), 1);
    }
}

#[test]
fn chain_selection_base_and_tip() {
    let dir = tempfile::tempdir().unwrap();
    // A tree with two leaves: an arm and a sensor mast.
    let urdf = write(
        dir.path(),
        "tree.urdf",
        &format!(
            r#"<robot name="tree"><link name="world"/><link name="base"/><link name="arm"/><link name="hand"/><link name="mast"/>
            <joint name="fix" type="fixed"><parent link="world"/><child link="base"/><origin xyz="1 0 0"/></joint>
            <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>{JOINT}</joint>
            <joint name="j2" type="revolute"><parent link="arm"/><child link="hand"/><origin xyz="0.5 0 0"/>{JOINT}</joint>
            <joint name="j3" type="revolute"><parent link="base"/><child link="mast"/>{JOINT}</joint></robot>"#
        ),
    );
    let err = load(&urdf, None, None).unwrap_err();
    assert!(err.ends_with("robot \"tree\": has several leaf links (\"mast\", \"hand\"): choose the tool with robot.tip_link (kin: --tip)"), "{err}");
    let m = load(&urdf, None, Some("hand")).unwrap();
    assert_eq!(m.dof(), 2);
    assert_eq!(m.dof_name(0), "j1");
    // With base = "base", poses are in base's frame: the hand sits 0.5 m out, not 1.5 m.
    let mb = load(&urdf, Some("base"), Some("hand")).unwrap();
    let mut k = safecell::robot::KinematicState::new(&mb);
    safecell::robot::forward_kinematics(&mb, &[0.0, 0.0], &mut k);
    assert!((k.link_pose(mb.tip()).translation.x - 0.5).abs() < 1e-12);
    let err = load(&urdf, Some("mast"), Some("hand")).unwrap_err();
    assert!(err.ends_with("tip link \"hand\": is not below base link \"mast\""), "{err}");
}

#[test]
fn unsupported_and_underspecified_joints() {
    let dir = tempfile::tempdir().unwrap();
    let floating = write(
        dir.path(),
        "f.urdf",
        r#"<robot name="f"><link name="a"/><link name="b"/><joint name="free" type="floating"><parent link="a"/><child link="b"/></joint></robot>"#,
    );
    let err = load(&floating, None, None).unwrap_err();
    assert!(
        err.ends_with("joint \"free\": joint type floating is not supported (revolute, continuous, prismatic, fixed)"),
        "{err}"
    );
    let no_speed = write(
        dir.path(),
        "v.urdf",
        r#"<robot name="v"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="0"/></joint></robot>"#,
    );
    let err = load(&no_speed, None, None).unwrap_err();
    assert!(err.contains("joint \"j\": needs <limit velocity=\"...\"> > 0"), "{err}");
    let zero_axis = write(
        dir.path(),
        "z.urdf",
        r#"<robot name="z"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    );
    assert!(load(&zero_axis, None, None).unwrap_err().ends_with("joint \"j\": axis must be a non-zero vector"));
    let bad_box = write(
        dir.path(),
        "b.urdf",
        &format!(
            r#"<robot name="b"><link name="a"/><link name="b"><collision><geometry><box size="0.1 -0.2 0.3"/></geometry></collision></link><joint name="j" type="revolute"><parent link="a"/><child link="b"/>{JOINT}</joint></robot>"#
        ),
    );
    assert!(
        load(&bad_box, None, None).unwrap_err().ends_with("link \"b\" collision 0: box size y = -0.2: must be > 0")
    );
}

#[test]
fn two_roots_and_duplicates() {
    let dir = tempfile::tempdir().unwrap();
    let two = write(dir.path(), "t.urdf", r#"<robot name="t"><link name="a"/><link name="b"/></robot>"#);
    assert!(
        load(&two, None, None)
            .unwrap_err()
            .ends_with("robot \"t\": has several root links (\"a\", \"b\"): joints must connect them into one tree")
    );
    let dup = write(dir.path(), "d.urdf", r#"<robot name="d"><link name="a"/><link name="a"/></robot>"#);
    assert!(load(&dup, None, None).unwrap_err().ends_with("link \"a\": is defined twice"));
}

#[test]
fn visuals_stand_in_for_missing_collisions_and_colours_resolve() {
    let m = robot::load(&RobotSource { model: "builtin:fanuc_m710ic50".into(), ..Default::default() }, Path::new(""))
        .unwrap();
    let l1 = m.link(m.link_id("link_1").unwrap());
    let yellow = [0.96, 0.76, 0.13, 1.0];
    assert_eq!(l1.visuals[0].rgba, Some(yellow), "named material resolved");
    let base = m.link(m.link_id("base_link").unwrap());
    assert_eq!(base.visuals[0].rgba, Some([0.15, 0.15, 0.15, 1.0]));
    // The mesh arm's base has only a <visual>: it doubles as collision geometry.
    let mut packages = PackageMap::new();
    packages.insert("mesh_arm", fixture("urdf/mesh_arm"));
    let arm = robot::load(
        &RobotSource {
            model: fixture("urdf/mesh_arm/mesh_arm.urdf").display().to_string(),
            packages,
            ..Default::default()
        },
        Path::new(""),
    )
    .unwrap();
    let base = arm.link(arm.link_id("base").unwrap());
    assert_eq!(base.collisions.len(), 1);
    assert_eq!(base.collisions[0], base.visuals[0].shape);
    // …and the forearm has only a <collision>: it is drawn as its visual.
    let fore = arm.link(arm.link_id("fore").unwrap());
    assert_eq!(fore.visuals.len(), 1);
    assert_eq!(fore.visuals[0].shape, fore.collisions[0]);
    assert_eq!(fore.visuals[0].rgba, None);
}
