//! `safecell kin`: forward kinematics and the Jacobian of a robot, as JSON;
//! the report is `safecell::robot::report`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use safecell::error::ErrorKind;
use safecell::math::DVec3;
use safecell::robot::report::{JointUnits, KinematicsError, kinematics_report};
use safecell::robot::{self, PackageMap, RobotSource};

use super::{Failure, Outcome};

/// `safecell kin`.
#[derive(Args, Debug)]
pub struct KinArgs {
    /// builtin:NAME or a URDF file.
    #[arg(long, value_name = "builtin:NAME|PATH.urdf")]
    robot: String,
    /// Joint positions, comma-separated, one per actuated joint (rad, m).
    #[arg(
        long,
        value_name = "Q1,Q2,...",
        required = true,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_parser = super::parse_finite
    )]
    q: Vec<f64>,
    /// Take --q in degrees.
    #[arg(long)]
    deg: bool,
    /// Link whose frame to report [default: the tip link].
    #[arg(long, value_name = "NAME")]
    link: Option<String>,
    /// Point in the link's frame for the Jacobian (m) [default: its origin].
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_point)]
    point: Option<DVec3>,
    /// Base link of the chain [default: the root].
    #[arg(long, value_name = "NAME")]
    base: Option<String>,
    /// Tip link of the chain [default: the single leaf].
    #[arg(long, value_name = "NAME")]
    tip: Option<String>,
    /// Resolve package://NAME/ to DIR (repeatable; ROS_PACKAGE_PATH is also searched).
    #[arg(long = "package-path", value_name = "NAME=DIR", value_parser = super::parse_package_path)]
    package_path: Vec<(String, PathBuf)>,
}

fn parse_point(arg: &str) -> Result<DVec3, String> {
    match super::parse_numbers(arg)?.as_slice() {
        [x, y, z] => Ok(DVec3::new(*x, *y, *z)),
        other => Err(format!("needs X,Y,Z (3 values), got {}", other.len())),
    }
}

/// `safecell kin`.
pub fn cmd_kin(args: KinArgs) -> Outcome {
    let mut packages = PackageMap::from_env();
    for (name, dir) in args.package_path {
        packages.insert(name, dir);
    }
    let source = RobotSource { model: args.robot.clone(), base_link: args.base, tip_link: args.tip, packages };
    let model = robot::load(&source, Path::new(""))?;
    for note in model.notes() {
        eprintln!("note: {note}");
    }
    let units = if args.deg { JointUnits::Degrees } else { JointUnits::Si };
    let report = kinematics_report(&model, &args.q, units, args.link.as_deref(), args.point.unwrap_or(DVec3::ZERO))
        .map_err(|e| {
            let option = match e {
                KinematicsError::Count { .. } => "--q",
                KinematicsError::Prismatic { .. } => "--deg",
                KinematicsError::UnknownLink { .. } => "--link",
                _ => "kin",
            };
            Failure::of_option(option, e)
        })?;
    // Kinematics is defined beyond the limits; say so rather than refuse.
    for v in &report.violations {
        let unit = if v.prismatic { "m" } else { "rad" };
        eprintln!(
            "note: {} = {} {unit} is outside its limits [{}, {}] {unit}; the pose is computed anyway",
            v.joint, v.value, v.lower, v.upper
        );
    }
    match serde_json::to_string_pretty(&report) {
        Ok(json) => println!("{json}"),
        Err(e) => return Err(Failure::Error { kind: ErrorKind::Output, remedy: None, error: e.into() }),
    }
    Ok(ExitCode::SUCCESS)
}
