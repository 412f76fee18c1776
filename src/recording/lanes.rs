//! Render lanes: frames drawn by one or more renderers, each on a thread of
//! its own, handed out in turn and collected in order.
//!
//! On a software rasteriser a frame alternates between stretches where all
//! cores rasterise and stretches where one thread works alone (vertex
//! shading and binning, copies, the wait at each pass boundary), so one
//! renderer leaves a core idle ~15 % of the time. A second renderer on its
//! own device (its own rasteriser threads) fills those gaps: 15–23 % more
//! frames per second on two cores (BENCHMARKS.md). Every renderer draws a
//! frame from that frame's state alone, so which lane drew it never shows.

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use crate::render::{Camera, HudText, OverlayState, RenderError, Renderer, View};
use crate::sim::OwnedFrame;

/// One frame to draw: its state, the overlays' state, per camera the camera,
/// the HUD text and a buffer to fill.
pub(super) struct Job {
    pub frame: OwnedFrame,
    pub overlays: OverlayState,
    pub views: Vec<(Camera, HudText, Vec<u8>)>,
}

/// The pixels of a job's views, in camera order.
pub(super) type Done = Result<Vec<Vec<u8>>, RenderError>;

struct Lane {
    jobs: Option<SyncSender<Job>>,
    done: Receiver<Done>,
    worker: Option<JoinHandle<()>>,
    busy: bool,
}

/// Renderers on worker threads, used in turn.
pub(super) struct Lanes {
    lanes: Vec<Lane>,
    /// The lane the next job goes to.
    next: usize,
}

impl std::fmt::Debug for Lanes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lanes").field("lanes", &self.lanes.len()).finish_non_exhaustive()
    }
}

impl Lanes {
    /// One lane per renderer.
    pub fn new(renderers: Vec<Renderer>) -> Result<Self, RenderError> {
        let lanes = renderers
            .into_iter()
            .enumerate()
            .map(|(i, mut renderer)| {
                let (jobs, inbox) = sync_channel::<Job>(1);
                let (outbox, done) = sync_channel::<Done>(1);
                let worker = std::thread::Builder::new()
                    .name(format!("render-{i}"))
                    .spawn(move || {
                        for mut job in inbox {
                            let frame = job.frame.view();
                            let mut views: Vec<View<'_>> = job
                                .views
                                .iter_mut()
                                .map(|(camera, hud, out)| View { camera, hud: Some(hud), out })
                                .collect();
                            let result = renderer.render_views(&frame, &job.overlays, &mut views);
                            drop(views);
                            let pixels = job.views.into_iter().map(|(_, _, px)| px).collect();
                            if outbox.send(result.map(|()| pixels)).is_err() {
                                return;
                            }
                        }
                    })
                    .map_err(|e| RenderError::Gpu(format!("cannot start a render thread: {e}")))?;
                Ok(Lane { jobs: Some(jobs), done, worker: Some(worker), busy: false })
            })
            .collect::<Result<Vec<_>, RenderError>>()?;
        Ok(Self { lanes, next: 0 })
    }

    /// Hand a job to the next lane. Returns the frame that lane drew before
    /// (the job handed out `lanes` jobs ago), if any: frames come back in
    /// the order they were handed out.
    pub fn submit(&mut self, job: Job) -> Option<Done> {
        let index = self.next;
        self.next = (index + 1) % self.lanes.len();
        let lane = &mut self.lanes[index];
        let earlier = if lane.busy { Some(Self::collect(lane)) } else { None };
        let sent = lane.jobs.as_ref().is_some_and(|jobs| jobs.send(job).is_ok());
        lane.busy = sent;
        match (earlier, sent) {
            (Some(e), _) => Some(e),
            (None, true) => None,
            (None, false) => Some(Err(stopped())),
        }
    }

    /// Every frame still being drawn, in order.
    pub fn drain(&mut self) -> Vec<Done> {
        let n = self.lanes.len();
        let mut out = Vec::new();
        for k in 0..n {
            let lane = &mut self.lanes[(self.next + k) % n];
            if lane.busy {
                out.push(Self::collect(lane));
                lane.busy = false;
            }
        }
        out
    }

    fn collect(lane: &mut Lane) -> Done {
        lane.done.recv().unwrap_or_else(|_| Err(stopped()))
    }
}

/// A lane's thread is gone (it panicked).
fn stopped() -> RenderError {
    RenderError::Gpu("a render thread stopped".into())
}

impl Drop for Lanes {
    fn drop(&mut self) {
        // A worker ends when its job queue closes; its last result, if any,
        // fits its outbox (one job out per lane at a time), so it never
        // blocks on the way out.
        for lane in &mut self.lanes {
            lane.jobs.take();
        }
        for lane in &mut self.lanes {
            if let Some(w) = lane.worker.take() {
                let _ = w.join();
            }
        }
    }
}
