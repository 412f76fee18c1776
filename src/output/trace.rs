//! `trace.csv`: one row per control step (or per `output.trace_every`
//! steps). Floats are written in their shortest exact form, so the file
//! round-trips bit for bit; time is rounded to the nanosecond for display.
//!
//! Columns (n = number of actuated joints):
//! `t, q1..qn, qd1..qdn, tcp_x, tcp_y, tcp_z, tcp_vx, tcp_vy, tcp_vz,
//! goal_x, goal_y, goal_z, human_x, human_y, human_z, human_heading,
//! human_speed, d_min, pr_x, pr_y, pr_z, po_x, po_y, po_z, link, part,
//! f_rep, state, cycles, object_x, object_y, object_z`.
//! `human_*` is the co-worker's reference point; `pr_*`/`po_*` are P_r and
//! P_o; `object_*` is the object the task is working on (empty when none).
//! Units: s, rad (or m), m, m/s, rad.

use super::OutputError;
use super::atomic::AtomicFile;
use crate::control::ObjectState;
use crate::sim::{Frame, FrameSink};

/// The column names for `dof` joints.
pub fn columns(dof: usize) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    c.extend((1..=dof).map(|i| format!("q{i}")));
    c.extend((1..=dof).map(|i| format!("qd{i}")));
    for name in [
        "tcp_x",
        "tcp_y",
        "tcp_z",
        "tcp_vx",
        "tcp_vy",
        "tcp_vz",
        "goal_x",
        "goal_y",
        "goal_z",
        "human_x",
        "human_y",
        "human_z",
        "human_heading",
        "human_speed",
        "d_min",
        "pr_x",
        "pr_y",
        "pr_z",
        "po_x",
        "po_y",
        "po_z",
        "link",
        "part",
        "f_rep",
        "state",
        "cycles",
        "object_x",
        "object_y",
        "object_z",
    ] {
        c.push(name.to_string());
    }
    c
}

/// Streams frames into `trace.csv` (atomically published on
/// [`TraceWriter::commit`]).
pub struct TraceWriter {
    file: AtomicFile,
    every: u64,
    link_names: Vec<String>,
    row: Vec<u8>,
    float: ryu::Buffer,
    int: itoa::Buffer,
}

impl std::fmt::Debug for TraceWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceWriter").field("file", &self.file).field("every", &self.every).finish_non_exhaustive()
    }
}

impl TraceWriter {
    /// Create the file and write the header.
    pub fn create(
        path: &std::path::Path,
        dof: usize,
        link_names: Vec<String>,
        every: u32,
    ) -> Result<Self, OutputError> {
        let mut file = AtomicFile::create(path)?;
        let mut header = columns(dof).join(",");
        header.push('\n');
        file.write_all(header.as_bytes())?;
        Ok(Self {
            file,
            every: u64::from(every.max(1)),
            link_names,
            row: Vec::with_capacity(1024),
            float: ryu::Buffer::new(),
            int: itoa::Buffer::new(),
        })
    }

    fn f(&mut self, v: f64) {
        if v.is_finite() {
            self.row.extend_from_slice(self.float.format_finite(v).as_bytes());
        } else if v.is_nan() {
            self.row.extend_from_slice(b"NaN");
        } else if v > 0.0 {
            self.row.extend_from_slice(b"inf");
        } else {
            self.row.extend_from_slice(b"-inf");
        }
        self.row.push(b',');
    }

    fn v3(&mut self, v: crate::math::DVec3) {
        self.f(v.x);
        self.f(v.y);
        self.f(v.z);
    }

    /// Publish the file under its final name.
    pub fn commit(self) -> Result<std::path::PathBuf, OutputError> {
        self.file.commit()
    }
}

impl FrameSink for TraceWriter {
    type Error = OutputError;

    fn record(&mut self, fr: &Frame<'_>) -> Result<(), OutputError> {
        if !fr.step.is_multiple_of(self.every) {
            return Ok(());
        }
        self.row.clear();
        self.f((fr.time * 1e9).round() / 1e9);
        for &q in fr.q {
            self.f(q);
        }
        for &qd in fr.qd {
            self.f(qd);
        }
        self.v3(fr.tcp);
        self.v3(fr.tcp_velocity);
        self.v3(fr.goal);
        self.v3(fr.body.reference);
        self.f(fr.motion.heading);
        self.f(fr.motion.speed);
        self.f(fr.proximity.distance);
        self.v3(fr.proximity.robot_point);
        self.v3(fr.proximity.human_point);
        let link = self.link_names.get(fr.proximity.link.0).map_or("", String::as_str);
        self.row.extend_from_slice(link.as_bytes());
        self.row.push(b',');
        self.row.extend_from_slice(fr.proximity.part.name().as_bytes());
        self.row.push(b',');
        self.f(fr.terms.f_rep);
        self.row.extend_from_slice(fr.state.name().as_bytes());
        self.row.push(b',');
        self.row.extend_from_slice(self.int.format(fr.cycles).as_bytes());
        self.row.push(b',');
        let focus = [ObjectState::Carried, ObjectState::Waiting, ObjectState::OnConveyorA]
            .iter()
            .find_map(|s| fr.objects.iter().flatten().find(|o| o.state == *s));
        match focus {
            Some(o) => self.v3(o.position),
            None => self.row.extend_from_slice(b",,,"),
        }
        // Replace the trailing comma with the line end.
        self.row.pop();
        self.row.push(b'\n');
        let row = std::mem::take(&mut self.row);
        let result = self.file.write_all(&row);
        self.row = row;
        result
    }
}
