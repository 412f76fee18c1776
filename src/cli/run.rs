//! `safecell run`, `render-frame`, `check` and `plot`: argument parsing and
//! printing; the work is in `safecell::runner`, `recording` and `plots`.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use safecell::recording::{self, RenderFrameError, spec};
use safecell::runner;
use safecell::sim::CellModel;

use super::{BackendArg, Failure, Outcome, Overrides, Progress, count, default_out, load};

/// `safecell run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Output directory [default: out/<scenario file stem>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Do not render: trace and summary only (the same trace, bit for bit).
    #[arg(long, conflicts_with_all = ["video", "no_video", "frames"])]
    no_render: bool,
    /// Do not draw DIR/plots/.
    #[arg(long)]
    no_plots: bool,
    /// Encode DIR/CAMERA.mp4 even where the scenario says output.video =
    /// false (videos are on by default; the built-in encoder needs nothing
    /// installed).
    #[arg(long, conflicts_with = "no_video")]
    video: bool,
    /// No videos (same as output.video = false).
    #[arg(long)]
    no_video: bool,
    /// Also write every frame as DIR/frames/CAMERA/NNNNNN.png (same as
    /// output.frames = true; about 0.9 MB a frame at 1280x720, 30 a second).
    #[arg(long)]
    frames: bool,
    /// Write each depth camera's images to DIR/frames/SENSOR/NNNNNN.png: 16-bit
    /// grey in millimetres (0 = no return), NNNNNN the capture index.
    #[arg(long)]
    depth_images: bool,
    /// Graphics backend [default: render.backend, then WGPU_BACKEND, then auto].
    #[arg(long, value_enum)]
    backend: Option<BackendArg>,
    #[command(flatten)]
    overrides: Overrides,
    /// Print nothing but errors and the scenario's notes.
    #[arg(long, short)]
    quiet: bool,
}

/// `safecell render-frame`.
#[derive(Args, Debug)]
pub struct RenderFrameArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Simulated time of the frame (s).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    time: f64,
    /// Camera name.
    #[arg(long, default_value = "iso")]
    camera: String,
    /// Output PNG file.
    #[arg(long, value_name = "FILE.png", value_parser = super::parse_png_path)]
    out: PathBuf,
    /// Graphics backend [default: render.backend, then WGPU_BACKEND, then auto].
    #[arg(long, value_enum)]
    backend: Option<BackendArg>,
    #[command(flatten)]
    overrides: Overrides,
}

/// `safecell check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
}

/// `safecell plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// A trace.csv written by `safecell run`.
    trace: PathBuf,
    /// Output directory [default: plots/ beside the trace].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// `safecell run`.
pub fn cmd_run(args: RunArgs) -> Outcome {
    let scenario = load(&args.scenario, &args.overrides, "error: ")?;
    let out = args.out.clone().unwrap_or_else(|| default_out(None, &args.scenario));
    let interactive = std::io::stdout().is_terminal() && !args.quiet;
    let plan = spec::recording_plan(
        &scenario,
        &spec::RenderRequest {
            render: !args.no_render,
            video: if args.video {
                Some(true)
            } else if args.no_video {
                Some(false)
            } else {
                None
            },
            frames: args.frames,
            backend: args.backend.map(Into::into),
        },
    );
    let quiet = args.quiet;
    if let Some(note) = plan.note.filter(|_| !quiet) {
        eprintln!("note: {note}");
    }
    let mut progress =
        Progress::new(scenario.steps, interactive, "{spinner} [{bar:30}] {percent:>3}%  {msg}  ETA {eta}");
    let title = scenario.name.clone();
    let outcome = runner::run_to_dir(
        &scenario,
        &out,
        runner::RunOptions { plots: !args.no_plots, render: plan.options, depth_images: args.depth_images },
        &mut |note| {
            if !quiet {
                eprintln!("{note}");
            }
        },
        &mut |p| {
            let secs = progress.elapsed().max(1e-9);
            let msg = if p.total_frames > 0 {
                format!("{title}: {}/{} frames, {:.1} frames/s", p.frames, p.total_frames, p.frames as f64 / secs)
            } else {
                format!("{title}: {}/{} steps", p.steps, p.total_steps)
            };
            let bar = progress.bar();
            bar.set_message(msg);
            bar.set_position(p.steps);
        },
    );
    progress.finish();
    let outcome = outcome?;
    if quiet {
        return Ok(ExitCode::SUCCESS);
    }
    println!("{}", outcome.summary);
    println!("wrote {} and {}", outcome.trace_path.display(), outcome.summary_path.display());
    if let Some(r) = &outcome.recording {
        let rate = r.frames as f64 / outcome.summary.wall_time_s.max(1e-9);
        let images = if r.cameras.len() > 1 {
            format!(" ({:.1} images/s)", rate * r.cameras.len() as f64)
        } else {
            String::new()
        };
        println!(
            "rendered {} frames x {} ({}) at {rate:.1} frames/s{images}",
            r.frames,
            count(r.cameras.len() as u64, "camera"),
            r.cameras.join(", "),
        );
        for d in &r.frame_dirs {
            println!("wrote {}/", d.display());
        }
        for v in &r.videos {
            println!("wrote {}", v.display());
        }
    }
    if let Some(first) = outcome.plots.first().and_then(|p| p.parent()) {
        println!("wrote {} plots to {}/", outcome.plots.len() / 2, first.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `safecell render-frame`.
pub fn cmd_render_frame(args: RenderFrameArgs) -> Outcome {
    let scenario = load(&args.scenario, &args.overrides, "error: ")?;
    let backend = spec::backend(args.backend.map(Into::into), scenario.render.backend);
    let adapter =
        recording::render_frame(&scenario, args.time, &args.camera, &args.out, || safecell::render::Gpu::new(backend))
            .map_err(|e| match e {
                RenderFrameError::UnknownCamera { .. } => Failure::of_option("--camera", e),
                RenderFrameError::TimeOutOfRange { .. } => Failure::of_option("--time", e),
                other => other.into(),
            })?;
    eprintln!("renderer: {adapter}");
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// Closer than this to a fixture on its nominal path, `check` warns (m).
const FIXTURE_MARGIN: f64 = 0.05;

/// Run the nominal path (no co-worker near, no sensors) and report the
/// robot's smallest clearance to the fixed cell, with a warning below
/// [`FIXTURE_MARGIN`].
fn nominal_clearance(model: &CellModel) {
    let nominal = std::sync::Arc::new(model.nominal());
    let mut world = safecell::sim::World::new(std::sync::Arc::clone(&nominal));
    let mut best = (f64::INFINITY, model.robot().base(), 0.0);
    for _ in 0..nominal.steps() {
        world.step();
        let f = world.frame();
        if let Some((d, link)) = f.fixture
            && d < best.0
        {
            best = (d, link, f.time);
        }
    }
    let (d, link, t) = best;
    let name = &model.robot().link(link).name;
    let line = if d <= 0.0 {
        format!("the nominal path (no co-worker near) touches a conveyor or table ({name} at t = {t:.2} s)")
    } else {
        format!(
            "the nominal path (no co-worker near) comes {d:.3} m from the conveyors and tables ({name} at t = {t:.2} s)"
        )
    };
    if d < FIXTURE_MARGIN {
        eprintln!(
            "warning: {line}, within {FIXTURE_MARGIN} m: check the layout's heights, the approach height and the via points"
        );
    } else {
        println!("fixtures: {line}");
    }
}

/// `safecell check`.
pub fn cmd_check(args: CheckArgs) -> Outcome {
    let scenario = load(&args.scenario, &args.overrides, "")?;
    let model = match CellModel::from_scenario(&scenario) {
        Ok(model) => model,
        Err(e) => {
            eprintln!("{e}");
            return Err(Failure::Reported(safecell::error::Kind::kind(&e)));
        }
    };
    let robot = model.robot();
    for note in robot.notes() {
        eprintln!("note: {note}");
    }
    println!(
        "ok: {} (\"{}\"): {} of {} s; robot {} with {}, tip \"{}\"",
        args.scenario.display(),
        scenario.name,
        count(scenario.steps, "step"),
        scenario.dt,
        robot.name,
        count(robot.dof() as u64, "joint"),
        robot.link(robot.tip()).name
    );
    if matches!(scenario.task.home(), safecell::scenario::HomePose::Tcp { .. }) {
        let deg: Vec<String> = model.home_q().iter().map(|q| format!("{:.2}", q.to_degrees())).collect();
        println!("home posture solved from task.home_tcp: home_q_deg = [{}]", deg.join(", "));
    }
    if !model.fixtures().is_empty() {
        nominal_clearance(&model);
    }
    if let Some(p) = model.perception() {
        for (sensor, schedule) in p.sensors().iter().zip(p.schedules()) {
            let what = match &sensor.kind {
                safecell::perception::SensorKind::Depth(d) => {
                    format!("depth {}x{}", d.intrinsics.width, d.intrinsics.height)
                }
                safecell::perception::SensorKind::Skeleton(_) => "skeleton".to_string(),
            };
            let mount = match &sensor.mount {
                safecell::perception::Mount::Fixed(_) => "fixed".to_string(),
                safecell::perception::Mount::Link { link, .. } => format!("on {}", robot.link(*link).name),
            };
            println!(
                "sensor {}: {what}, {mount}, {} Hz (a capture every {:.1} steps), {} steps late",
                sensor.name, sensor.rate, schedule.period, schedule.latency
            );
        }
    }
    if let Some(reason) = scenario.render.rate_problem(scenario.dt) {
        println!(
            "note: {}: {reason} (rendering would stop here; headless runs and sweeps are fine)",
            scenario.path.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `safecell plot`.
pub fn cmd_plot(args: PlotArgs) -> Outcome {
    let out = args.out.unwrap_or_else(|| args.trace.with_file_name("plots"));
    let files = safecell::plots::plot_trace(&args.trace, &out)?;
    for f in &files {
        println!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}
