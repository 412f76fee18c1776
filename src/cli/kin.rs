//! `safecell kin`: forward kinematics and the Jacobian of a robot, as JSON.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use safecell::math::quat_of;
use safecell::robot::{self, PackageMap, RobotSource, forward_kinematics, frame_jacobian};

#[derive(Args, Debug)]
pub struct KinArgs {
    /// builtin:NAME or a URDF file.
    #[arg(long, value_name = "builtin:NAME|PATH.urdf")]
    robot: String,
    /// Joint positions, comma-separated, one per actuated joint (rad, m).
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    q: String,
    /// Take --q in degrees.
    #[arg(long)]
    deg: bool,
    /// Link whose frame to report [default: the tip link].
    #[arg(long, value_name = "NAME")]
    link: Option<String>,
    /// Point in the link's frame for the Jacobian (m) [default: its origin].
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    point: Option<String>,
    /// Base link of the chain [default: the root].
    #[arg(long, value_name = "NAME")]
    base: Option<String>,
    /// Tip link of the chain [default: the single leaf].
    #[arg(long, value_name = "NAME")]
    tip: Option<String>,
    /// Resolve package://NAME/ to DIR (repeatable; ROS_PACKAGE_PATH is also searched).
    #[arg(long = "package-path", value_name = "NAME=DIR", value_parser = crate::cli::parse_package_path)]
    package_path: Vec<(String, std::path::PathBuf)>,
}

fn parse_list(what: &str, text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|s| {
            let s = s.trim();
            s.parse::<f64>().ok().filter(|v| v.is_finite()).with_context(|| format!("{what}: \"{s}\" is not a number"))
        })
        .collect()
}

pub fn cmd_kin(args: KinArgs) -> Result<ExitCode> {
    let mut packages = PackageMap::from_env();
    for (name, dir) in args.package_path {
        packages.insert(name, dir);
    }
    let source = RobotSource { model: args.robot.clone(), base_link: args.base, tip_link: args.tip, packages };
    let model = robot::load(&source, Path::new(""))?;
    let mut q = parse_list("--q", &args.q)?;
    if args.deg {
        if let Some(i) = (0..model.dof()).find(|&i| model.joint(model.dofs()[i]).kind == robot::JointKind::Prismatic) {
            bail!("--deg: joint \"{}\" is prismatic (metres); give --q in rad and m instead", model.dof_name(i));
        }
        q.iter_mut().for_each(|v| *v = v.to_radians());
    }
    if q.len() != model.dof() {
        let names: Vec<_> = (0..model.dof()).map(|i| model.dof_name(i)).collect();
        bail!("--q has {} values; {} has {} actuated joints ({})", q.len(), model.name, model.dof(), names.join(", "));
    }
    // Kinematics is defined beyond the limits; say so rather than refuse.
    let mut outside = Vec::new();
    for (i, &v) in q.iter().enumerate() {
        let joint = model.joint(model.dofs()[i]);
        let (lo, hi) = (joint.limits.lower, joint.limits.upper);
        if v < lo - 1e-12 || v > hi + 1e-12 {
            let unit = if joint.kind == robot::JointKind::Prismatic { "m" } else { "rad" };
            eprintln!(
                "note: {} = {v} {unit} is outside its limits [{lo}, {hi}] {unit}; the pose is computed anyway",
                model.dof_name(i)
            );
            outside.push(model.dof_name(i).to_string());
        }
    }
    let link = match &args.link {
        Some(name) => model
            .link_id(name)
            .with_context(|| format!("--link: unknown link \"{name}\" (links: {})", model.link_names().join(", ")))?,
        None => model.tip(),
    };
    let point_local = match &args.point {
        Some(text) => {
            let p = parse_list("--point", text)?;
            if p.len() != 3 {
                bail!("--point needs X,Y,Z (3 values), got {}", p.len());
            }
            safecell::math::DVec3::new(p[0], p[1], p[2])
        }
        None => safecell::math::DVec3::ZERO,
    };
    let mut kin = robot::KinematicState::new(&model);
    forward_kinematics(&model, &q, &mut kin);
    let pose = kin.link_pose(link);
    let point = pose.transform_point3(point_local);
    let n = model.dof();
    let mut lin = vec![safecell::math::DVec3::ZERO; n];
    let mut ang = vec![safecell::math::DVec3::ZERO; n];
    frame_jacobian(&model, &kin, link, point, &mut lin, &mut ang);
    let rows: Vec<Vec<f64>> =
        (0..6).map(|r| (0..n).map(|c| if r < 3 { lin[c][r] } else { ang[c][r - 3] }).collect()).collect();
    let quat = quat_of(pose);
    let out = serde_json::json!({
        "robot": model.name,
        "link": model.link(link).name,
        "joints": (0..n).map(|i| model.dof_name(i)).collect::<Vec<_>>(),
        "q": q,
        "position": pose.translation.to_array(),
        "quaternion_xyzw": [quat.x, quat.y, quat.z, quat.w],
        "point_local": point_local.to_array(),
        "point_world": point.to_array(),
        "jacobian": rows,
        "outside_limits": outside,
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(ExitCode::SUCCESS)
}
