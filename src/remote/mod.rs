//! `safecell serve`: a cell driven from outside through CoppeliaSim's
//! ZeroMQ remote API (protocol version 2), so that existing clients —
//! Python's `coppeliasim-zmqremoteapi-client`, MATLAB, Octave, C++, Java,
//! Rust, Lua — and their scripts work unchanged.
//!
//! * [`net`]: the REP socket, on a thread of its own.
//! * [`cell`]: the session's cell: model, state, joint targets,
//!   simulation state, stepping, trace and summary.
//! * [`api`]: `zmqRemoteApi.*`, `sim.*` and `safecell.*`.
//! * [`tree`]: the object tree and its handles.
//! * [`args`]: arguments, return values and CoppeliaSim-style errors.
//!
//! Wire: each request is a CBOR map `{func, args, uuid, ver, lang,
//! timeout, argsL}`; each reply `{ret: [...]}` or `{err: "..."}`. Requests
//! are served in arrival order, one at a time: several clients share the
//! one cell, call by call. A session in stepping mode is deterministic: the
//! same calls in the same order give the same trace.

pub mod api;
pub mod args;
pub mod cell;
pub mod net;
pub mod tree;

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use ciborium::Value;

pub use api::Effect;
pub use cell::{ControllerMode, RemoteCell, SimulationState};

use crate::output::OutputError;
use crate::scenario::Scenario;
use crate::sim::{SimError, Summary};

/// The largest request the server reads (bytes); larger ones get an error
/// reply.
pub const MAX_REQUEST: usize = 1 << 20;

/// Why the server could not serve.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RemoteError {
    /// The cell could not be built.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The address cannot be bound (in use, not this machine's, …).
    #[error("cannot listen on {endpoint}: {reason}")]
    Bind {
        /// The endpoint asked for.
        endpoint: String,
        /// Why.
        reason: String,
    },
    /// The network thread stopped.
    #[error("the remote API's network thread stopped: {0}")]
    Network(String),
    /// The trace or summary could not be written when serving ended.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl crate::error::Kind for RemoteError {
    fn kind(&self) -> crate::error::ErrorKind {
        use crate::error::ErrorKind;
        match self {
            RemoteError::Sim(e) => e.kind(),
            RemoteError::Bind { .. } | RemoteError::Network(_) => ErrorKind::Environment,
            RemoteError::Output(e) => e.kind(),
        }
    }
}

/// How to serve.
#[derive(Debug, Clone, PartialEq)]
pub struct ServeOptions {
    /// Address to listen on (`127.0.0.1` by default: this machine only).
    pub host: String,
    /// TCP port (CoppeliaSim's default is 23000; 0 picks a free one).
    pub port: u16,
    /// Where each run's trace.csv and summary.json go.
    pub out: PathBuf,
    /// Who commands the joints.
    pub controller: ControllerMode,
}

/// What a serving session did.
#[derive(Debug, Clone)]
pub struct Served {
    /// The endpoint served.
    pub endpoint: String,
    /// Requests answered.
    pub requests: u64,
    /// The runs recorded (one per start–stop), with their summaries.
    pub runs: Vec<Summary>,
}

/// Serve `scenario` until `stop` is set (e.g. by Ctrl-C) or a client calls
/// `sim.quitSimulator`. `listening` is told the endpoint once it is bound.
/// A run in progress when serving ends is stopped, so its trace and summary
/// are written.
pub fn serve(
    scenario: &Scenario,
    options: &ServeOptions,
    stop: &AtomicBool,
    listening: &mut dyn FnMut(&str),
) -> Result<Served, RemoteError> {
    let mut cell = RemoteCell::new(scenario, &options.out, options.controller)?;
    let endpoint = format!("tcp://{}:{}", options.host, options.port);
    let network = net::Network::start(&endpoint).map_err(|reason| RemoteError::Bind { endpoint, reason })?;
    // The output folder now, so that one that cannot be made stops the
    // server before any client counts on it.
    crate::output::create_dir(&options.out)?;
    listening(&network.endpoint);
    let mut requests = 0;
    while !stop.load(Ordering::Relaxed) {
        // Real time: wake at least every control step; otherwise often
        // enough to notice `stop`.
        let wait = if cell.realtime() {
            Duration::from_secs_f64(cell.model().dt().min(0.005))
        } else {
            Duration::from_millis(50)
        };
        match network.requests.recv_timeout(wait) {
            Ok(request) => {
                requests += 1;
                let (reply, effect) = handle(&mut cell, &request.bytes);
                let _ = request.reply.send(reply);
                if effect == Effect::Quit {
                    break;
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                cell.stop()?;
                return Err(RemoteError::Network("it closed its queue".into()));
            }
        }
        cell.tick(Instant::now())?;
    }
    cell.stop()?;
    Ok(Served { endpoint: network.endpoint.clone(), requests, runs: cell.published().to_vec() })
}

/// Answer one request's bytes: the encoded reply, and what the call asks of
/// the server.
pub fn handle(cell: &mut RemoteCell, bytes: &[u8]) -> (Vec<u8>, Effect) {
    let (reply, effect) = match decode(bytes) {
        Ok((func, args)) => {
            let (result, effect) = cell.call(&func, &args);
            let reply = match result {
                Ok(ret) => args::map(vec![("ret", Value::Array(ret))]),
                Err(e) => args::map(vec![("err", Value::Text(e.0))]),
            };
            (reply, effect)
        }
        Err(reason) => (args::map(vec![("err", Value::Text(reason))]), Effect::None),
    };
    let mut out = Vec::new();
    // A map of texts, numbers and arrays always encodes.
    let _ = ciborium::into_writer(&reply, &mut out);
    (out, effect)
}

/// A request's function and arguments, or why it is malformed.
fn decode(bytes: &[u8]) -> Result<(String, Vec<Value>), String> {
    if bytes.len() > MAX_REQUEST {
        return Err(format!(
            "malformed request: {} bytes, over the server's limit of {MAX_REQUEST} bytes",
            bytes.len()
        ));
    }
    let value: Value =
        ciborium::from_reader(bytes).map_err(|e| format!("malformed request: not a CBOR value ({e})"))?;
    let Value::Map(entries) = value else {
        return Err("malformed request: expected a CBOR map {func, args, ...}".into());
    };
    let field = |name: &str| entries.iter().find(|(k, _)| matches!(k, Value::Text(t) if t == name)).map(|(_, v)| v);
    let func = match field("func") {
        Some(Value::Text(f)) if !f.is_empty() => f.clone(),
        Some(_) => return Err("malformed request: \"func\" must be a non-empty string".into()),
        None => return Err("malformed request: no \"func\"".into()),
    };
    let args = match field("args") {
        Some(Value::Array(a)) => a.clone(),
        None | Some(Value::Null) => Vec::new(),
        Some(_) => return Err(format!("malformed request to {func}: \"args\" must be an array")),
    };
    Ok((func, args))
}
