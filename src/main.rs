//! The `safecell` command line. Thin: parsing, progress display and
//! printing; all work happens in the library.

mod cli;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use safecell::recording::{self, RecordingOptions};
use safecell::render::{BackendChoice, RenderError};
use safecell::runner;
use safecell::scenario::Scenario;
use safecell::sim::World;

#[derive(Parser, Debug)]
#[command(
    name = "safecell",
    version,
    about = "Human-robot collision avoidance simulator for industrial cells",
    long_about = "safecell simulates a robot cell shared with a walking co-worker. The robot keeps \
clear with the potential-field controller of Safeea & Neto (PI attraction at the tool through \
damped least squares, repulsion at the robot point closest to the human).\n\n\
Start with:\n  safecell run scenarios/test1.toml      # Test 1 of the paper -> out/test1/\n  \
safecell check scenarios/test3.toml    # validate a scenario\n  \
safecell view scenarios/test3.toml     # watch it live, tune gains, drag the co-worker\n  \
safecell kin --robot builtin:fanuc_m710ic50 --q 0,0,0,0,0,0 --link flange",
    after_help = "Scenario keys are documented in scenarios/README.md."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Re-run the paper's Tests 1-3 and write out/paper/report.html and report.md.
    #[command(
        long_about = "Run Tests 1-3 of Safeea & Neto (frames, video where ffmpeg exists, plots) and write \
DIR/report.md and DIR/report.html (images embedded, videos linked beside it): the paper's values beside safecell's with tolerances \
and pass/fail, the parameters, the plots (Figs. 2-6), contact sheets of frames at key moments (Fig. 8), \
the state machine (Fig. 7), timings and the graphics adapter. Exit status 1 when a check fails. \
The scenarios are read from scenarios/test1.toml ... (built-in copies when missing), or from --scenarios DIR.",
        after_help = "Examples:\n  safecell paper                 # the full report, a few minutes\n  \
safecell paper --quick         # short runs and small frames, under a minute"
    )]
    Paper(PaperArgs),
    /// Run a scenario: trace, summary, rendered frames and (with --video) MP4s.
    #[command(
        long_about = "Run a scenario at its fixed control step. Writes DIR/trace.csv (one row per step, \
or per output.trace_every steps), DIR/summary.json (minimum distance, collisions, speeds, time per task \
state, ...) and, unless --no-render, the cell rendered offscreen from each camera of [render] as \
DIR/frames/CAMERA/NNNNNN.png, plus DIR/CAMERA.mp4 with --video when ffmpeg is installed. Files appear \
only when complete. Rendering needs a GPU or Mesa's software drivers; the trace is the same with or \
without it.",
        after_help = "Examples:\n  safecell run scenarios/test1.toml\n  \
safecell run scenarios/test3.toml --video --set render.cameras='[\"iso\",\"top\"]'\n  \
safecell run scenarios/test1.toml --no-render --set sim.dt=0.005 --out out/test1-5ms\n  \
safecell run scenarios/test3.toml --set render.width=640 --set render.height=360 --backend gl"
    )]
    Run(RunArgs),
    /// Watch a scenario live in a window: tune gains, drag the co-worker, scrub back in time.
    #[command(
        long_about = "Open a window showing the cell live, drawn by the same renderer as `run`, with panels for the controller (d0, k_rep, Kp, Ki, lambda, kp_rot, distance geometry; changes act from the next step), the co-worker (what it does after you drag it), the overlays and the cameras; a timeline to scrub back through the last 120 s; live plots of d_min with d0, TCP speed and f_rep. The simulation keeps its fixed step, paced against wall time (speed x0.1 to x10).

Mouse (3-D view): drag to orbit, right or middle drag to pan, wheel to zoom; Shift+drag on the floor and release: the co-worker walks there.
Keys: Space pause/run, N or Right one step, Shift+R restart, 1-9 cameras, R reset the camera, P or F12 screenshot (DIR/view_SCENARIO_T.png with the interface and ..._3d.png without), Ctrl+Q quit.

Needs a display (X11 or Wayland); without one it exits with status 2 and says so: use `safecell run` instead, or `xvfb-run -a safecell view ...`. On a machine without a GPU it draws with Mesa's software rasterisers at a few frames per second.",
        after_help = "Examples:
  safecell view scenarios/test3.toml
  safecell view scenarios/test1.toml --set controller.d0=1.3
  xvfb-run -a safecell view scenarios/test1.toml --exit-after-frames 60 --screenshot out/view.png"
    )]
    View(cli::view::ViewArgs),
    /// Monte Carlo sweep: many headless runs over co-worker behaviours and varied keys.
    #[command(
        long_about = "Run a scenario headless N times per combination of the --vary values, in parallel: each \
run's random co-worker motion comes from (--seed, run index), so the results do not depend on --jobs or \
--shard, and every combination meets the same co-workers. Writes DIR/results.csv (one row per run: varied \
values, seed, min distance, collision steps, time below the ISO/TS 15066 protective separation distance S_p, \
worst margin d_min - S_p, cycles, time in avoidance and in protective stop), DIR/summary.json (per combination: \
percentiles of the min distance, collision and SSM violation rates with 95 % intervals, throughput in cycles \
per minute), DIR/sweep.json (what was run, for merging) and DIR/plots/. Prints the summary as a table.\n\n\
Large sweeps: run shards 0/N .. N-1/N on different machines (deploy/ has a Slurm job array and a Kubernetes \
Indexed Job) and combine them with `safecell merge`.",
        after_help = "Examples:\n  safecell sweep scenarios/test3.toml --runs 1000\n  \
safecell sweep scenarios/test3.toml --runs 200 --vary controller.d0=0.6:1.4:0.2\n  \
safecell sweep scenarios/test3.toml --vary controller.k_rep=0.4,0.8 --vary controller.d0=0.8,1.2\n  \
safecell sweep scenarios/test3.toml --runs 1000 --shard 2/8 --out out/sweep/shard2"
    )]
    Sweep(cli::sweep::SweepArgs),
    /// Combine sweep shards into one result (results.csv, summary.json, plots).
    #[command(
        long_about = "Combine the folders written by `safecell sweep --shard I/N` for I = 0..N-1 into DIR: the \
same results.csv and summary.json as the unsharded sweep. Every shard must be given exactly once, all from the \
same scenario text, --set, --runs, --seed and --vary. Shards of `safecell compare` merge the same way, and the \
merged folder gets its DIR/compare.md.",
        after_help = "Example:\n  safecell merge out/sweep/shard0 out/sweep/shard1 out/sweep/shard2 out/sweep/shard3 --out out/sweep/all"
    )]
    Merge(cli::sweep::MergeArgs),
    /// Compare avoidance strategies on the same co-worker behaviours.
    #[command(
        long_about = "Run a scenario N times with each strategy of --strategies (controller.strategy: paper, \
multi_point, ssm_scaling, predictive), every strategy meeting the same N co-worker behaviours. Writes what \
`sweep` writes plus DIR/compare.md, and prints a table of safety (collision and SSM violation rates, min \
distances, margins) against productivity (cycles per minute). With --shard I/N only the shard's rows are \
written: `safecell merge` combines the shards and writes compare.md.",
        after_help = "Examples:\n  safecell compare scenarios/test3.toml --runs 1000\n  \
safecell compare scenarios/test3.toml --strategies paper,ssm_scaling --runs 200\n  \
safecell compare scenarios/test3.toml --set safety.reaction_time=0.2 --out out/slow-stop"
    )]
    Compare(cli::sweep::CompareArgs),
    /// Redraw the plots of an existing trace (no simulation).
    #[command(
        long_about = "Draw the plots of a trace.csv into DIR (PNG and SVG): TCP and co-worker along X and Y, \
minimum distance with d0, TCP velocity, top view, task states, joint speeds. summary.json beside the trace, \
when present, supplies the title, joint limits and conveyor outlines.",
        after_help = "Example:\n  safecell plot out/test1/trace.csv --out out/test1/plots"
    )]
    Plot(PlotArgs),
    /// Render one frame at a given time to a PNG.
    #[command(
        long_about = "Simulate a scenario up to --time and render one frame from --camera to --out (PNG). \
Cameras: iso, front, side, top, or one defined in the scenario's [render.camera.NAME].",
        after_help = "Example:\n  safecell render-frame scenarios/test3.toml --time 30 --camera iso --out out/t3.png"
    )]
    RenderFrame(RenderFrameArgs),
    /// Validate a scenario (and the robot it names) without running it.
    #[command(long_about = "Validate a scenario: schema, every value, and the robot it names (URDF, meshes, \
chain, joint counts). Exit status 0 when valid, 1 otherwise, with every out-of-range value \
listed at once; a TOML syntax error, an unknown key or a wrong type is reported first, on its own.")]
    Check(CheckArgs),
    /// Forward kinematics and Jacobian of a robot, as JSON.
    #[command(
        long_about = "Print, as JSON, the pose of a link frame in the base frame and the 6xn Jacobian of \
a point on that link: rows 0-2 are the point's linear velocity, rows 3-5 the link's angular velocity, \
both in the base frame, one column per actuated joint.",
        after_help = "Examples:\n  safecell kin --robot builtin:fanuc_m710ic50 --q 0,0,0,0,0,0\n  \
safecell kin --robot my_arm.urdf --q 0.1,0.2,0.3 --link forearm --point 0,0,0.25\n  \
safecell kin --robot my_arm.urdf --q 0.1,0.2,0.3 --package-path my_arm=./urdf"
    )]
    Kin(cli::kin::KinArgs),
}

#[derive(Args, Debug)]
struct RunArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Output directory [default: out/<scenario file stem>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Do not render: trace and summary only (the same trace, bit for bit).
    #[arg(long, conflicts_with = "video")]
    no_render: bool,
    /// Do not draw DIR/plots/.
    #[arg(long)]
    no_plots: bool,
    /// Also encode DIR/CAMERA.mp4 with ffmpeg (same as output.video = true).
    #[arg(long)]
    video: bool,
    /// Graphics backend [default: render.backend, then WGPU_BACKEND, then auto].
    #[arg(long, value_enum)]
    backend: Option<BackendChoice>,
    #[command(flatten)]
    overrides: Overrides,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Args, Debug)]
struct Overrides {
    /// Override a scenario key, e.g. --set sim.dt=0.005 (VALUE in TOML syntax; repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = cli::parse_set)]
    set: Vec<String>,
    /// Resolve package://NAME/ in the robot's URDF to DIR (repeatable; wins over
    /// robot.package_paths and ROS_PACKAGE_PATH).
    #[arg(long = "package-path", value_name = "NAME=DIR", value_parser = cli::parse_package_path)]
    package_path: Vec<(String, PathBuf)>,
}

#[derive(Args, Debug)]
struct PaperArgs {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out/paper")]
    out: PathBuf,
    /// Short runs and small frames: a smoke check in under a minute.
    #[arg(long)]
    quick: bool,
    /// Directory with test1.toml, test2.toml, test3.toml (each must be there)
    /// [default: scenarios/, with the built-in copy of any file missing there].
    #[arg(long, value_name = "DIR")]
    scenarios: Option<PathBuf>,
    /// Do not encode videos (all PNG frames are then kept).
    #[arg(long)]
    no_video: bool,
    /// Keep every PNG frame even where a video was written (over 1 GB for the full report).
    #[arg(long)]
    keep_frames: bool,
    /// Graphics backend [default: auto].
    #[arg(long, value_enum)]
    backend: Option<BackendChoice>,
}

#[derive(Args, Debug)]
struct PlotArgs {
    /// A trace.csv written by `safecell run`.
    trace: PathBuf,
    /// Output directory [default: plots/ beside the trace].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct RenderFrameArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Simulated time of the frame (s).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    time: f64,
    /// Camera name.
    #[arg(long, default_value = "iso")]
    camera: String,
    /// Output PNG file.
    #[arg(long, value_name = "FILE.png", value_parser = cli::parse_png_path)]
    out: PathBuf,
    /// Graphics backend [default: render.backend, then WGPU_BACKEND, then auto].
    #[arg(long, value_enum)]
    backend: Option<BackendChoice>,
    #[command(flatten)]
    overrides: Overrides,
}

#[derive(Args, Debug)]
struct CheckArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
}

/// Mesa's Vulkan loader complains on stderr when XDG_RUNTIME_DIR is unset
/// (as on a headless server). Point it at a private directory instead.
fn quiet_vulkan_loader() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    let dir = std::env::temp_dir().join(format!("safecell-runtime-{user}"));
    if std::fs::create_dir_all(&dir).is_ok() {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        // SAFETY: called first thing in main, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}

fn main() -> ExitCode {
    quiet_vulkan_loader();
    let cli = Cli::parse();
    let can_skip_rendering = matches!(cli.command, Command::Run(_));
    let result = match cli.command {
        Command::Run(args) => cmd_run(args),
        Command::RenderFrame(args) => cmd_render_frame(args),
        Command::Plot(args) => cmd_plot(args),
        Command::View(args) => cli::view::cmd_view(args),
        Command::Paper(args) => cmd_paper(args),
        Command::Check(args) => cmd_check(args),
        Command::Kin(args) => cli::kin::cmd_kin(args),
        Command::Sweep(args) => cli::sweep::cmd_sweep(args),
        Command::Merge(args) => cli::sweep::cmd_merge(args),
        Command::Compare(args) => cli::sweep::cmd_compare(args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {}", error_text(&err));
            if can_skip_rendering && is_no_adapter(&err) {
                eprintln!("hint: `safecell run --no-render` writes the trace, summary and plots without drawing");
            }
            // A missing graphics adapter is the machine's problem, not the
            // input's; a wrong call is a usage error, as clap's own are.
            if is_no_adapter(&err) || is_usage(&err) { ExitCode::from(2) } else { ExitCode::from(1) }
        }
    }
}

/// The error and its causes, each cause only once: most messages already
/// name their cause (`FILE: cannot read scenario: No such file ...`).
fn error_text(err: &anyhow::Error) -> String {
    let mut text = err.to_string();
    for cause in err.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// Malformed options fail in clap's parsers; what is left is a
/// contradiction between options (a key varied twice comes from the plan).
fn is_usage(err: &anyhow::Error) -> bool {
    use safecell::sweep::SweepError;
    err.is::<cli::UsageError>() || matches!(err.downcast_ref::<SweepError>(), Some(SweepError::Vary { .. }))
}

fn is_no_adapter(err: &anyhow::Error) -> bool {
    use safecell::recording::{RecordingError, RenderFrameError};
    let render = match (err.downcast_ref::<runner::RunError>(), err.downcast_ref::<RenderFrameError>()) {
        (Some(runner::RunError::Recording(RecordingError::Render(e))), _) => Some(e),
        (_, Some(RenderFrameError::Render(e))) => Some(e),
        _ => err.downcast_ref::<RenderError>(),
    };
    matches!(render, Some(RenderError::NoAdapter { .. }))
}

fn default_out(scenario: &Path) -> PathBuf {
    let stem = scenario.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
    PathBuf::from("out").join(stem)
}

/// Load a scenario with the command line's overrides and package paths.
fn load(path: &Path, overrides: &Overrides) -> Result<Scenario, Vec<String>> {
    let mut scenario = Scenario::load(path, &overrides.set).map_err(|e| e.messages())?;
    for (name, dir) in &overrides.package_path {
        scenario.robot.source.packages.insert(name.clone(), dir.clone());
    }
    Ok(scenario)
}

/// [`load`], or print every problem (each after `prefix`) on stderr and
/// give `None`: the caller exits with status 1.
fn load_or_report(path: &Path, overrides: &Overrides, prefix: &str) -> Option<Scenario> {
    load(path, overrides)
        .map_err(|messages| {
            for m in messages {
                eprintln!("{prefix}{m}");
            }
        })
        .ok()
}

struct Progress {
    bar: ProgressBar,
    start: Instant,
    shown: bool,
    enabled: bool,
    title: String,
}

impl Progress {
    fn new(total: u64, enabled: bool, title: String) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{spinner} [{bar:30}] {percent:>3}%  {msg}  ETA {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        Self { bar, start: Instant::now(), shown: false, enabled, title }
    }

    fn update(&mut self, p: runner::Progress) {
        if self.enabled && !self.shown && self.start.elapsed() > Duration::from_millis(400) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        let secs = self.start.elapsed().as_secs_f64().max(1e-9);
        let msg = if p.total_frames > 0 {
            format!("{}: {}/{} frames, {:.1} frames/s", self.title, p.frames, p.total_frames, p.frames as f64 / secs)
        } else {
            format!("{}: {}/{} steps", self.title, p.steps, p.total_steps)
        };
        self.bar.set_message(msg);
        self.bar.set_position(p.steps);
    }

    fn finish(self) {
        self.bar.finish_and_clear();
    }
}

fn cmd_run(args: RunArgs) -> Result<ExitCode> {
    let Some(scenario) = load_or_report(&args.scenario, &args.overrides, "error: ") else {
        return Ok(ExitCode::from(1));
    };
    let out = args.out.clone().unwrap_or_else(|| default_out(&args.scenario));
    let interactive = std::io::stdout().is_terminal() && std::io::stderr().is_terminal() && !args.quiet;
    let mut progress = Progress::new(scenario.steps, interactive, scenario.name.clone());
    let video = args.video || scenario.render.video;
    let nothing_to_draw = !args.no_render && !scenario.render.frames && !video;
    if nothing_to_draw && !args.quiet {
        eprintln!("note: output.frames = false and no video asked for: nothing to draw, rendering skipped");
    }
    let options = runner::RunOptions {
        plots: !args.no_plots,
        render: (!args.no_render && !nothing_to_draw).then(|| RecordingOptions {
            frames: scenario.render.frames,
            video,
            backend: args.backend.unwrap_or(scenario.render.backend),
        }),
    };
    let quiet = args.quiet;
    let outcome = runner::run_to_dir(
        &scenario,
        &out,
        options,
        &mut |note| {
            if !quiet {
                eprintln!("{note}");
            }
        },
        &mut |p| progress.update(p),
    );
    progress.finish();
    let outcome = outcome?;
    if !args.quiet {
        let s = &outcome.summary;
        println!("{}: {} steps of {} ms in {:.2} s", s.scenario, s.steps, s.dt_s * 1e3, s.wall_time_s);
        println!(
            "  min distance     {:.3} m at t = {:.2} s ({} <-> {})",
            s.min_distance_m, s.min_distance_time_s, s.min_distance_link, s.min_distance_part
        );
        println!(
            "  min TCP-human    x {:.3} m, y {:.3} m, floor {:.3} m",
            s.min_tcp_separation_m.x, s.min_tcp_separation_m.y, s.min_tcp_separation_m.xy
        );
        println!("  collision steps  {}", s.collision_steps);
        println!(
            "  ISO/TS 15066     worst margin d_min - S_p {:.3} m at t = {:.2} s, {:.2} s below S_p{}",
            s.worst_ssm_margin_m,
            s.worst_ssm_margin_time_s,
            s.time_below_sp_s,
            if s.protective_stop_time_s > 0.0 {
                format!(", {:.2} s in protective stop", s.protective_stop_time_s)
            } else {
                String::new()
            }
        );
        println!("  max TCP speed    {:.3} m/s, accel {:.2} m/s^2", s.max_tcp_speed_mps, s.max_tcp_accel_mps2);
        let in_avoid = s.time_in_state_s.get("avoid").copied().unwrap_or(0.0);
        println!("  repulsion on     {:.2} s (f_rep > 0), {in_avoid:.2} s in Avoid", s.avoidance_time_s);
        if s.time_in_state_s.contains_key("hold") {
            println!("  final rest error {:.4} m (TCP to its resting pose at the end)", s.final_rest_error_m);
        } else {
            println!("  cycles completed {}", s.cycles_completed);
        }
        println!("wrote {} and {}", outcome.trace_path.display(), outcome.summary_path.display());
        if let Some(r) = &outcome.recording {
            let secs = outcome.summary.wall_time_s.max(1e-9);
            let rate = r.frames as f64 / secs;
            let images = if r.cameras.len() > 1 {
                format!(" ({:.1} images/s)", rate * r.cameras.len() as f64)
            } else {
                String::new()
            };
            println!(
                "rendered {} frames x {} camera(s) ({}) at {rate:.1} frames/s{images}",
                r.frames,
                r.cameras.len(),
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
    }
    Ok(ExitCode::SUCCESS)
}

fn cmd_paper(args: PaperArgs) -> Result<ExitCode> {
    let opts = safecell::report::PaperOptions {
        out: args.out.clone(),
        quick: args.quick,
        scenarios: args.scenarios,
        backend: args.backend.unwrap_or_default(),
        video: !args.no_video,
        keep_frames: args.keep_frames,
    };
    let interactive = std::io::stderr().is_terminal();
    let bar = ProgressBar::with_draw_target(Some(1), ProgressDrawTarget::hidden());
    if interactive {
        bar.set_draw_target(ProgressDrawTarget::stderr());
    }
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{bar:30}] {percent:>3}%  {msg}  {elapsed_precise} ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let start = Instant::now();
    let result = safecell::report::run_paper(&opts, &mut |note| bar.suspend(|| eprintln!("{note}")), &mut |p| {
        bar.set_length(p.total_steps);
        bar.set_position(p.steps);
        let fps = p.frames as f64 / start.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!("{}: {} frames, {fps:.1} frames/s", p.phase, p.frames));
    });
    bar.finish_and_clear();
    let report = result?;
    print!("{}", safecell::report::doc::markdown(&[safecell::report::table_block(&report.rows)]));
    println!(
        "wrote {} and {} in {:.0} s",
        report.markdown.display(),
        report.html.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(if report.failed() { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn cmd_plot(args: PlotArgs) -> Result<ExitCode> {
    let out = args.out.unwrap_or_else(|| args.trace.with_file_name("plots"));
    let files = safecell::plots::plot_trace(&args.trace, &out)?;
    for f in &files {
        println!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn cmd_render_frame(args: RenderFrameArgs) -> Result<ExitCode> {
    let Some(scenario) = load_or_report(&args.scenario, &args.overrides, "error: ") else {
        return Ok(ExitCode::from(1));
    };
    let backend = args.backend.unwrap_or(scenario.render.backend);
    let adapter =
        recording::render_frame(&scenario, args.time, &args.camera, &args.out, || safecell::render::Gpu::new(backend))?;
    eprintln!("renderer: {adapter}");
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

fn cmd_check(args: CheckArgs) -> Result<ExitCode> {
    let Some(scenario) = load_or_report(&args.scenario, &args.overrides, "") else {
        return Ok(ExitCode::from(1));
    };
    match World::from_scenario(&scenario) {
        Ok(world) => {
            let m = world.model();
            println!(
                "ok: {} (\"{}\"): {} of {} s; robot {} with {}, tip \"{}\"",
                args.scenario.display(),
                scenario.name,
                cli::count(scenario.steps, "step"),
                scenario.dt,
                m.name,
                cli::count(m.dof() as u64, "joint"),
                m.link(m.tip()).name
            );
            if let Some(reason) = scenario.render.rate_problem(scenario.dt) {
                println!(
                    "note: {}: {reason} (rendering would stop here; headless runs and sweeps are fine)",
                    scenario.path.display()
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprintln!("{e}");
            Ok(ExitCode::from(1))
        }
    }
}
