//! The ZeroMQ side: a REP socket (the pure-Rust `zeromq` crate on a
//! single-threaded tokio runtime, on a thread of its own) that hands each
//! request to the simulation thread and sends back its reply. The socket
//! never waits on the simulation except for the reply it owes, and the
//! simulation never waits on the network: it polls its request queue.

use std::sync::mpsc;

use zeromq::{Socket, SocketRecv, SocketSend, ZmqMessage};

/// One request, with where its reply goes.
#[derive(Debug)]
pub struct Request {
    /// The request's bytes (all frames joined).
    pub bytes: Vec<u8>,
    /// Where the encoded reply goes.
    pub reply: tokio::sync::oneshot::Sender<Vec<u8>>,
}

/// The network thread's handle.
#[derive(Debug)]
pub struct Network {
    /// The requests, in arrival order.
    pub requests: mpsc::Receiver<Request>,
    /// The endpoint bound (with the port resolved).
    pub endpoint: String,
    shutdown: tokio::sync::watch::Sender<bool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Network {
    /// Bind a REP socket to `endpoint` (`tcp://HOST:PORT`) and start
    /// serving it; `Err` says why it cannot be bound.
    pub fn start(endpoint: &str) -> Result<Self, String> {
        let (req_tx, requests) = mpsc::channel::<Request>();
        let (ready_tx, ready_rx) = mpsc::channel::<Result<String, String>>();
        let (shutdown, mut stop) = tokio::sync::watch::channel(false);
        let endpoint = endpoint.to_string();
        let thread = std::thread::Builder::new()
            .name("remote-api".into())
            .spawn(move || {
                let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
                    Ok(rt) => rt,
                    Err(e) => {
                        let _ = ready_tx.send(Err(format!("cannot start the network runtime: {e}")));
                        return;
                    }
                };
                runtime.block_on(async move {
                    let mut socket = zeromq::RepSocket::new();
                    match socket.bind(&endpoint).await {
                        Ok(bound) => {
                            let _ = ready_tx.send(Ok(bound.to_string()));
                        }
                        Err(e) => {
                            let _ = ready_tx.send(Err(e.to_string()));
                            return;
                        }
                    }
                    loop {
                        // Shutdown is looked for only between requests: a
                        // reply owed is always sent (quitSimulator's too).
                        let message = tokio::select! {
                            biased;
                            _ = stop.changed() => break,
                            m = socket.recv() => m,
                        };
                        // A peer that sent garbage at the ZMTP level, or left:
                        // wait for the next request.
                        let Ok(message) = message else { continue };
                        let bytes: Vec<u8> = message.into_vec().into_iter().flat_map(|frame| frame.to_vec()).collect();
                        let (reply_tx, reply_rx) = tokio::sync::oneshot::channel();
                        if req_tx.send(Request { bytes, reply: reply_tx }).is_err() {
                            break;
                        }
                        // The simulation answers every request, or drops it
                        // as it stops.
                        let Ok(reply) = reply_rx.await else { break };
                        // A client that vanished before its reply: the reply
                        // is dropped and the socket serves the next one.
                        let _ = socket.send(ZmqMessage::from(reply)).await;
                    }
                    let _ = socket.close().await;
                });
            })
            .map_err(|e| format!("cannot start the network thread: {e}"))?;
        match ready_rx.recv() {
            Ok(Ok(bound)) => Ok(Self { requests, endpoint: bound, shutdown, thread: Some(thread) }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => Err("the network thread stopped before binding".into()),
        }
    }
}

impl Drop for Network {
    fn drop(&mut self) {
        let _ = self.shutdown.send(true);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
