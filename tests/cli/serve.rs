//! `safecell serve` on the wire: every class of bad input gets an error
//! reply or a clean reset, never a crash, and the trace already recorded
//! survives. (The Python client's view is in tests/python/.)

use std::io::BufRead;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use ciborium::Value;
use zeromq::{Socket, SocketRecv, SocketSend, ZmqMessage};

use crate::common::root;

/// A served Test 1; killed if a test fails before stopping it.
struct Server {
    child: Option<Child>,
    port: u16,
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Server {
    fn start(out: &std::path::Path, extra: &[&str]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_safecell"))
            .current_dir(root())
            .args(["serve", "scenarios/test1.toml", "--port", "0", "-q", "--out"])
            .arg(out)
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        std::io::BufReader::new(child.stdout.as_mut().unwrap()).read_line(&mut line).unwrap();
        let port = line.trim().rsplit(':').next().and_then(|p| p.parse().ok()).unwrap_or_else(|| panic!("{line}"));
        Self { child: Some(child), port }
    }

    fn endpoint(&self) -> String {
        format!("tcp://127.0.0.1:{}", self.port)
    }

    /// Ctrl-C, as a user stops it; its exit status and stderr.
    fn interrupt(mut self) -> (Option<i32>, String) {
        let child = self.child.take().unwrap();
        let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
        let out = child.wait_with_output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap()
}

fn request(func: &str, args: Vec<Value>) -> Vec<u8> {
    let map = Value::Map(vec![
        (Value::Text("func".into()), Value::Text(func.into())),
        (Value::Text("args".into()), Value::Array(args)),
        (Value::Text("uuid".into()), Value::Text("test".into())),
        (Value::Text("ver".into()), Value::Integer(2.into())),
    ]);
    let mut out = Vec::new();
    ciborium::into_writer(&map, &mut out).unwrap();
    out
}

/// Send raw bytes, return the reply's `ret` or `err`.
async fn call(socket: &mut zeromq::ReqSocket, bytes: Vec<u8>) -> Result<Vec<Value>, String> {
    socket.send(ZmqMessage::from(bytes)).await.unwrap();
    let reply = tokio::time::timeout(Duration::from_secs(20), socket.recv()).await.expect("a reply").unwrap();
    let bytes: Vec<u8> = reply.into_vec().into_iter().flat_map(|f| f.to_vec()).collect();
    let Value::Map(entries) = ciborium::from_reader::<Value, _>(&bytes[..]).unwrap() else { panic!("not a map") };
    for (k, v) in entries {
        match (k, v) {
            (Value::Text(k), Value::Array(ret)) if k == "ret" => return Ok(ret),
            (Value::Text(k), Value::Text(err)) if k == "err" => return Err(err),
            _ => {}
        }
    }
    panic!("neither ret nor err")
}

async fn connect(endpoint: &str) -> zeromq::ReqSocket {
    let mut s = zeromq::ReqSocket::new();
    s.connect(endpoint).await.unwrap();
    s
}

#[test]
fn bad_input_gets_error_replies_and_the_recorded_trace_survives() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("served");
    let server = Server::start(&out, &[]);
    let endpoint = server.endpoint();
    runtime().block_on(async {
        let mut s = connect(&endpoint).await;
        // A run with a few steps recorded.
        assert!(call(&mut s, request("sim.setStepping", vec![Value::Bool(true)])).await.is_ok());
        assert!(call(&mut s, request("sim.startSimulation", vec![])).await.is_ok());
        for _ in 0..100 {
            call(&mut s, request("sim.step", vec![])).await.unwrap();
        }
        // Not CBOR.
        let err = call(&mut s, vec![0xff, 0x00, 0x13]).await.unwrap_err();
        assert!(err.starts_with("malformed request: not a CBOR value"), "{err}");
        // CBOR, but not a request.
        let mut array = Vec::new();
        ciborium::into_writer(&Value::Array(vec![Value::Integer(1.into())]), &mut array).unwrap();
        assert_eq!(call(&mut s, array).await.unwrap_err(), "malformed request: expected a CBOR map {func, args, ...}");
        let mut no_func = Vec::new();
        ciborium::into_writer(&Value::Map(vec![(Value::Text("args".into()), Value::Array(vec![]))]), &mut no_func)
            .unwrap();
        assert_eq!(call(&mut s, no_func).await.unwrap_err(), "malformed request: no \"func\"");
        let mut bad_args = Vec::new();
        let m = Value::Map(vec![
            (Value::Text("func".into()), Value::Text("sim.step".into())),
            (Value::Text("args".into()), Value::Text("no".into())),
        ]);
        ciborium::into_writer(&m, &mut bad_args).unwrap();
        assert_eq!(
            call(&mut s, bad_args).await.unwrap_err(),
            "malformed request to sim.step: \"args\" must be an array"
        );
        // Oversized.
        let big = request("sim.getObject", vec![Value::Text("x".repeat(2 << 20))]);
        let err = call(&mut s, big).await.unwrap_err();
        assert!(err.contains("over the server's limit of 1048576 bytes"), "{err}");
        // Wrong types, unknown handles, unknown functions.
        let err = call(&mut s, request("sim.getObjectPosition", vec![Value::Text("tcp".into())])).await.unwrap_err();
        assert_eq!(err, "argument #1 (handle) must be an integer, not a string (in function 'sim.getObjectPosition')");
        let err = call(&mut s, request("sim.getObjectPosition", vec![Value::Integer(4242.into())])).await.unwrap_err();
        assert_eq!(err, "Object does not exist. (in function 'sim.getObjectPosition')");
        let err = call(&mut s, request("sim.getJointPosition", vec![])).await.unwrap_err();
        assert_eq!(err, "argument #1 (handle) is missing (in function 'sim.getJointPosition')");
        assert_eq!(call(&mut s, request("sim.nothing", vec![])).await.unwrap_err(), "No such function: sim.nothing");
        assert_eq!(call(&mut s, request("os.execute", vec![])).await.unwrap_err(), "No such function: os.execute");

        // A client that vanishes mid-call: it sends, and leaves before the
        // reply. The next client is served.
        {
            let mut gone = connect(&endpoint).await;
            gone.send(ZmqMessage::from(request("sim.step", vec![]))).await.unwrap();
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
        let mut next = connect(&endpoint).await;
        let t = call(&mut next, request("sim.getSimulationTime", vec![])).await.unwrap();
        // 100 steps, and perhaps the vanished client's.
        let Value::Float(t) = t[0] else { panic!("{t:?}") };
        assert!((0.1 - 1e-9..=0.101 + 1e-9).contains(&t), "{t}");

        // A second client at the same time: served in turn, call by call.
        let (a, b) = tokio::join!(
            call(&mut s, request("sim.getSimulationTimeStep", vec![])),
            call(&mut next, request("sim.getSimulationState", vec![]))
        );
        assert_eq!(a.unwrap(), [Value::Float(0.001)]);
        assert_eq!(b.unwrap(), [Value::Integer(0x11.into())]);
    });
    // Interrupted while running: the run is written, with every step.
    let (code, err) = server.interrupt();
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let rows = trace.lines().count() - 1;
    assert!((100..=101).contains(&rows), "{rows} rows");
    assert!(out.join("summary.json").is_file());
}

#[test]
fn serve_exits_by_the_kind_of_failure() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_safecell")).current_dir(root()).args(args).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (code, err) = run(&["serve", "scenarios/test1.toml", "--port", "http"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("invalid value 'http' for '--port <PORT>'"), "{err}");
    let (code, err) = run(&["serve", "scenarios/none.toml"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("cannot read scenario"), "{err}");
    let (code, err) = run(&["serve", "scenarios/test1.toml", "--port", "0", "--out", file.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("is a file, not a folder"), "{err}");
    // A port another server holds: the machine's, status 2.
    let holder = Server::start(&tmp.path().join("a"), &[]);
    let port = holder.port.to_string();
    let (code, err) =
        run(&["serve", "scenarios/test1.toml", "--port", &port, "--out", tmp.path().join("b").to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains(&format!("cannot listen on tcp://127.0.0.1:{port}")), "{err}");
    let (code, _) = holder.interrupt();
    assert_eq!(code, Some(0));
}

#[test]
fn quitting_replies_first_then_writes_and_exits() {
    // The reply to sim.quitSimulator always comes (it raced the server's
    // shutdown before), after the run's files are written.
    let tmp = tempfile::tempdir().unwrap();
    for i in 0..5 {
        let out = tmp.path().join(format!("q{i}"));
        let mut server = Server::start(&out, &[]);
        let endpoint = server.endpoint();
        runtime().block_on(async {
            let mut s = connect(&endpoint).await;
            call(&mut s, request("sim.startSimulation", vec![])).await.unwrap();
            call(&mut s, request("sim.step", vec![])).await.unwrap();
            assert_eq!(call(&mut s, request("sim.quitSimulator", vec![])).await.unwrap(), Vec::<Value>::new());
            assert!(out.join("trace.csv").is_file() && out.join("summary.json").is_file());
        });
        let status = server.child.take().unwrap().wait().unwrap();
        assert!(status.success());
    }
}
