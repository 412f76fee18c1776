//! The `safecell` command line. Thin: parsing, progress display and
//! printing; all work happens in the library.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
        long_about = "Run Tests 1-3 of Safeea & Neto (videos by the built-in encoder, plots) and write \
DIR/report.md and DIR/report.html (images embedded, the videos too while under 20 MB together): the paper's values beside safecell's with tolerances \
and pass/fail, the parameters, the plots (Figs. 2-6), contact sheets of frames at key moments (Fig. 8), \
the state machine (Fig. 7), timings and the graphics adapter. Exit status 1 when a check fails. \
Only the contact sheets' frames are drawn as PNG (TEST/key_frames/; --keep-frames writes every frame, \
about 1.6 GB). The scenarios are read from scenarios/test1.toml ... (built-in copies when missing), or from --scenarios DIR.",
        after_help = "Examples:\n  safecell paper                 # the full report, a few minutes\n  \
safecell paper --quick         # short runs and small frames, under a minute"
    )]
    Paper(cli::paper::PaperArgs),
    /// Run a scenario: trace, summary, plots and a video per camera (PNG frames with --frames).
    #[command(
        long_about = "Run a scenario at its fixed control step. Writes DIR/trace.csv (one row per step, \
or per output.trace_every steps; DIR/trace.parquet, the same columns as Apache Parquet, with \
--set output.trace_format=parquet), DIR/summary.json (minimum distance, collisions, speeds, time per task \
state, ...), DIR/plots/ and, unless --no-render, the cell rendered offscreen from each camera of \
[render] as DIR/CAMERA.mp4 (H.264 by the built-in encoder, nothing to install; about 4 MB a minute at \
1280x720), plus DIR/frames/CAMERA/NNNNNN.png with --frames (about 0.4 MB a frame). Files appear \
only when complete. Rendering needs a GPU or Mesa's software drivers; the trace is the same with or \
without it.",
        after_help = "Examples:\n  safecell run scenarios/test1.toml\n  \
safecell run scenarios/test3.toml --frames --set render.cameras='[\"iso\",\"top\"]'\n  \
safecell run scenarios/test1.toml --no-render --set sim.dt=0.005 --out out/test1-5ms\n  \
safecell run scenarios/test3.toml --set render.width=640 --set render.height=360 --backend gl"
    )]
    Run(cli::run::RunArgs),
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
    /// Search for the co-worker behaviour that is worst for the cell (CMA-ES, CEM or random).
    #[command(
        long_about = "Search the co-worker behaviours a scenario allows for the one that is worst for the cell, \
with an optimiser instead of random sampling. A behaviour is --waypoints K points walked in a loop from \
human.from for the whole run, each with the cruise speed of its leg and a pause, plus a start delay; the \
bounds are the scenario's own (human.area, human.speed_range, human.pause_range), narrowed or widened with \
--bound. The robot, its controller and everything else stay as the scenario (and --set) give them. Each \
evaluation is a whole headless run; its robustness is the worst value over the run of the --objective, and \
the search minimises it. The same --seed gives the same search with any --jobs.\n\n\
Writes DIR/falsify.json (the worst case: its behaviour, figures and parameters; and every evaluation in \
order), DIR/worst.toml (a self-contained scenario that replays the worst case with `safecell run`; replayed \
and checked to the bit before falsify ends), DIR/worst/ (that replay's trace, summary and plots: the top \
view, d_min against S_p) and DIR/convergence.png (best so far against evaluations). With --compare, each \
method writes into DIR/METHOD and DIR/compare.md holds the table. Parameterisation and equations: \
scenarios/README.md, `safecell falsify`.",
        after_help = "Examples:\n  safecell falsify scenarios/test3_crowded.toml --budget 300\n  \
safecell falsify scenarios/test3_crowded.toml --budget 300 --compare --seed 2\n  \
safecell falsify scenarios/test3.toml --bound speed=0.2:1.6 --objective d_min\n  \
safecell falsify scenarios/test3_crowded.toml --set controller.strategy=ssm_scaling --out out/falsify/ssm\n  \
safecell run out/falsify/test3_crowded/worst.toml           # watch the worst case (iso.mp4)"
    )]
    Falsify(cli::falsify::FalsifyArgs),
    /// Redraw the plots of an existing trace (no simulation).
    #[command(
        long_about = "Draw the plots of a trace.csv or trace.parquet into DIR (PNG and SVG): TCP and co-worker along X and Y, \
minimum distance with d0, TCP velocity, top view, task states, joint speeds. summary.json beside the trace, \
when present, supplies the title, joint limits and conveyor outlines.",
        after_help = "Example:\n  safecell plot out/test1/trace.csv --out out/test1/plots"
    )]
    Plot(cli::run::PlotArgs),
    /// Render one frame at a given time to a PNG.
    #[command(
        long_about = "Simulate a scenario up to --time and render one frame from --camera to --out (PNG). \
Cameras: iso, front, side, top, or one defined in the scenario's [render.camera.NAME].",
        after_help = "Example:\n  safecell render-frame scenarios/test3.toml --time 30 --camera iso --out out/t3.png"
    )]
    RenderFrame(cli::run::RenderFrameArgs),
    /// Validate a scenario (and the robot it names) without running it.
    #[command(long_about = "Validate a scenario: schema, every value, and the robot it names (URDF, meshes, \
chain, joint counts). Exit status 0 when valid, 1 otherwise, with every out-of-range value \
listed at once; a TOML syntax error, an unknown key or a wrong type is reported first, on its own.")]
    Check(cli::run::CheckArgs),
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
    /// Serve a scenario over CoppeliaSim's ZeroMQ remote API: drive the cell from your own program.
    #[command(
        long_about = "Load a scenario and serve it over CoppeliaSim's ZeroMQ remote API (protocol 2, a REP \
socket; CBOR requests {func, args, ...}, replies {ret} or {err}), so that CoppeliaSim clients and scripts work \
unchanged: Python's coppeliasim-zmqremoteapi-client, MATLAB, Octave, C++, Java, Rust, Lua. Serves until Ctrl-C \
or sim.quitSimulator(). Each run (sim.startSimulation() to sim.stopSimulation()) writes DIR/trace.csv and \
DIR/summary.json as `safecell run` does; a run still going when serving ends is written too. In stepping mode \
(sim.setStepping(true)) every sim.step() advances one control step of the scenario and the same calls give the \
same trace; otherwise the simulation runs in real time.

Scene tree (sim.getObject paths):
  /ROBOT                 the robot's base, by its URDF name (e.g. /fanuc_m710ic50)
  /ROBOT/JOINT           each actuated joint (e.g. /fanuc_m710ic50/joint_1)
  /ROBOT/LINK            each link
  /ROBOT/tcp             the tool centre point
  /Bill                  the co-worker; /Bill/PART its body parts (head, torso, hand_left, ...)
  robot, coworker        collections, for sim.checkDistance

sim functions: getObject, getObjectAlias, getObjectType, startSimulation, stopSimulation, pauseSimulation, \
getSimulationState, getSimulationTime, getSimulationTimeStep, setStepping, step, getJointPosition, \
getJointVelocity, setJointTargetVelocity, setJointTargetPosition, setJointPosition, getJointInterval, \
getJointType, getObjectPosition, getObjectQuaternion, getObjectOrientation, getObjectMatrix, checkDistance, \
addLog, quitSimulator; constants handle_world, simulation_*, joint_*.

safecell functions (require('safecell')): getInfo, getClosestPoints (d_min, P_r, P_o, S as `run` computes \
them), getToolJacobian (6xn), getPointJacobian(link, point), getSsm (S_p, margin), getJointPositions, \
getJointVelocities, setJointTargetVelocities, getState (all a control cycle reads, in one call), \
stepWith(velocities) (command, step and read in one round trip).

Joints the client commands (target velocity or position) follow the client; the others follow safecell's \
controller; the drive lag and the velocity and acceleration limits apply to both. --controller builtin keeps \
safecell's controller on every joint (the client observes).",
        after_help = "Examples:\n  safecell serve scenarios/test1.toml\n  \
safecell serve scenarios/test1.toml --port 23001 --set sim.dt=0.01 --out out/remote\n  \
python examples/paper_controller.py    # the paper's controller in NumPy, against a served Test 1\n\n\
From Python (pip install coppeliasim-zmqremoteapi-client):\n  \
from coppeliasim_zmqremoteapi_client import RemoteAPIClient\n  \
sim = RemoteAPIClient().require('sim')\n  \
j1 = sim.getObject('/fanuc_m710ic50/joint_1'); sim.setStepping(True); sim.startSimulation()\n  \
sim.setJointTargetVelocity(j1, 0.1); sim.step(); print(sim.getJointPosition(j1)); sim.stopSimulation()"
    )]
    Serve(cli::serve::ServeArgs),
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
    let name = cli.command.name();
    let result = match cli.command {
        Command::Run(args) => cli::run::cmd_run(args),
        Command::RenderFrame(args) => cli::run::cmd_render_frame(args),
        Command::Plot(args) => cli::run::cmd_plot(args),
        Command::Check(args) => cli::run::cmd_check(args),
        Command::View(args) => cli::view::cmd_view(args),
        Command::Paper(args) => cli::paper::cmd_paper(args),
        Command::Kin(args) => cli::kin::cmd_kin(args),
        Command::Sweep(args) => cli::sweep::cmd_sweep(args),
        Command::Merge(args) => cli::sweep::cmd_merge(args),
        Command::Compare(args) => cli::sweep::cmd_compare(args),
        Command::Falsify(args) => cli::falsify::cmd_falsify(args),
        Command::Serve(args) => cli::serve::cmd_serve(args),
    };
    match result {
        Ok(code) => code,
        Err(failure) => {
            let kind = failure.kind();
            if let cli::Failure::Error { error, remedy, .. } = failure {
                eprintln!("error: {}", cli::error_text(&error));
                if let Some(hint) = remedy.and_then(|r| cli::remedy_text(r, name)) {
                    eprintln!("hint: {hint}");
                }
            }
            cli::exit_status(kind)
        }
    }
}

impl Command {
    /// The subcommand's name, as typed.
    fn name(&self) -> &'static str {
        match self {
            Command::Paper(_) => "paper",
            Command::Run(_) => "run",
            Command::View(_) => "view",
            Command::Sweep(_) => "sweep",
            Command::Merge(_) => "merge",
            Command::Compare(_) => "compare",
            Command::Falsify(_) => "falsify",
            Command::Plot(_) => "plot",
            Command::RenderFrame(_) => "render-frame",
            Command::Check(_) => "check",
            Command::Kin(_) => "kin",
            Command::Serve(_) => "serve",
        }
    }
}
