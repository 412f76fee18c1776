//! `safecell paper`: the report against the paper, with a progress bar;
//! the work is in `safecell::report`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;

use super::{BackendArg, Outcome, Progress, TraceFormatArg};

/// `safecell paper`.
#[derive(Args, Debug)]
pub struct PaperArgs {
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
    /// Do not encode videos (the contact sheets' frames are still drawn).
    #[arg(long)]
    no_video: bool,
    /// Also write every frame as TEST/frames/iso/NNNNNN.png (about 1.6 GB for the full report).
    #[arg(long)]
    keep_frames: bool,
    /// Graphics backend [default: render.backend, then WGPU_BACKEND, then auto].
    #[arg(long, value_enum)]
    backend: Option<BackendArg>,
    /// Each run's trace: TEST/trace.parquet (the default here: a third of
    /// the CSV's size) or TEST/trace.csv.
    #[arg(long, value_enum, value_name = "FORMAT", default_value = "parquet")]
    trace_format: TraceFormatArg,
}

/// `safecell paper`.
pub fn cmd_paper(args: PaperArgs) -> Outcome {
    let opts = safecell::report::PaperOptions {
        out: args.out.clone(),
        quick: args.quick,
        scenarios: args.scenarios,
        backend: args.backend.map(Into::into),
        video: !args.no_video,
        keep_frames: args.keep_frames,
        trace_format: args.trace_format.into(),
    };
    let mut progress = Progress::new(1, true, "{spinner} [{bar:30}] {percent:>3}%  {msg}  {elapsed_precise} ETA {eta}");
    let start = Instant::now();
    let result = safecell::report::run_paper(&opts, &mut |note| eprintln!("{note}"), &mut |p| {
        let fps = p.frames as f64 / start.elapsed().as_secs_f64().max(1e-9);
        let bar = progress.bar();
        bar.set_length(p.total_steps);
        bar.set_position(p.steps);
        bar.set_message(format!("{}: {} frames, {fps:.1} frames/s", p.phase, p.frames));
    });
    progress.finish();
    let report = result?;
    print!("{}", safecell::report::doc::markdown(&[safecell::report::table_block(&report.rows)]));
    let sensed = &report.sensed_rows;
    println!(
        "seen through test3_sensed's cameras (30 Hz, 50 ms; findings, not counted): {} of {} pass, {} fail (report.md)",
        sensed.iter().filter(|r| r.pass == Some(true)).count(),
        sensed.len(),
        sensed.iter().filter(|r| r.pass == Some(false)).count()
    );
    println!(
        "wrote {} and {} in {:.0} s",
        report.markdown.display(),
        report.html.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(if report.failed() { ExitCode::from(1) } else { ExitCode::SUCCESS })
}
