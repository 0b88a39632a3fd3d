//! `--serve`: Rerun's web viewer over HTTP and the recording over gRPC, from this process, for a
//! browser on this machine or, through an SSH tunnel, on a laptop.

use std::net::Ipv4Addr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::Context as _;
use rerun::{RecordingStream, RecordingStreamBuilder};

use super::plan::Serve;

/// The web viewer being served, and after the run the recording's stream, whose gRPC server
/// serves the run to browsers that join late; serving stops when they are dropped.
pub struct ServedViewer {
    _web: re_web_viewer_server::WebViewerServer,
    recording: Option<RecordingStream>,
    /// The page to open on this machine (or at the near end of an SSH tunnel).
    pub url: String,
}

/// Start both servers and say where to point a browser.
pub fn open(builder: RecordingStreamBuilder, serve: &Serve) -> anyhow::Result<(RecordingStream, ServedViewer)> {
    let memory_limit = rerun::MemoryLimit::parse(&serve.memory_limit)
        .map_err(|e| anyhow::anyhow!("--server-memory-limit {}: {e}", serve.memory_limit))?;
    let host = hostname();
    // The page comes from the web port; the gRPC server must accept it as an origin. Loopback
    // (localhost, 127.0.0.1) always is; bound beyond it, the page may be reached by any of the
    // machine's names and addresses.
    let cors_allowed_origins = if serve.bind.is_loopback() {
        Vec::new()
    } else {
        vec![format!("http://*:{}", serve.web_port)]
    };
    let bind = serve.bind.to_string();
    // Rerun's gRPC server fails to bind silently, in its own thread: find out here.
    std::net::TcpListener::bind((serve.bind, serve.grpc_port)).with_context(|| {
        format!(
            "cannot serve the recording on {bind}:{}: choose another port with --grpc-port",
            serve.grpc_port
        )
    })?;
    let rec = builder
        .serve_grpc_opts(
            &bind,
            serve.grpc_port,
            rerun::ServerOptions {
                memory_limit,
                cors_allowed_origins,
                ..Default::default()
            },
        )
        .with_context(|| format!("serving the recording on {bind}:{}", serve.grpc_port))?;
    let web = rerun::serve_web_viewer(rerun::web_viewer::WebViewerConfig {
        bind_ip: bind.clone(),
        web_port: serve.web_port.into(),
        open_browser: false,
        ..Default::default()
    })
    .with_context(|| {
        format!(
            "cannot serve the web viewer on {bind}:{}: choose another port with --web-port",
            serve.web_port
        )
    })?;
    let near = near_host(serve.bind);
    let url = page(&near, serve);
    let mut text = format!("quadviz: serving the web viewer: open {url}");
    if serve.bind.is_unspecified() {
        text += &format!("\n  from another machine on this network: {}", page(&host, serve));
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "USER".into());
    text += &format!(
        "\n  from a laptop, through SSH: ssh -N -L {w}:{near}:{w} -L {g}:{near}:{g} {user}@{host}, then open {local}",
        w = serve.web_port,
        g = serve.grpc_port,
        local = page("localhost", serve),
    );
    eprintln!("{text}");
    Ok((
        rec,
        ServedViewer {
            _web: web,
            recording: None,
            url,
        },
    ))
}

impl ServedViewer {
    /// Keep serving the recording's stream after the run.
    pub fn keep(&mut self, recording: RecordingStream) {
        self.recording = Some(recording);
    }

    /// After the run: keep serving until a signal sets `stop` (Ctrl-C), as Rerun does.
    pub fn serve_until(self, stop: &Arc<AtomicBool>) {
        if stop.load(Ordering::SeqCst) {
            eprintln!("quadviz: stopped; no longer serving");
            return;
        }
        eprintln!(
            "quadviz: the run has ended; still serving it at {} for browsers that join late. Press Ctrl-C to stop.",
            self.url
        );
        while !stop.load(Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

/// The viewer's page with the recording's address in it.
fn page(host: &str, serve: &Serve) -> String {
    format!(
        "http://{host}:{}/?url=rerun%2Bhttp://{host}:{}/proxy",
        serve.web_port, serve.grpc_port
    )
}

/// How this machine reaches the servers.
fn near_host(bind: Ipv4Addr) -> String {
    if bind.is_unspecified() || bind.is_loopback() {
        "localhost".into()
    } else {
        bind.to_string()
    }
}

/// This machine's name, for the SSH line.
fn hostname() -> String {
    let mut buffer = [0u8; 256];
    // SAFETY: gethostname writes at most `len` bytes into the buffer we own.
    let status = unsafe { libc::gethostname(buffer.as_mut_ptr().cast(), buffer.len()) };
    let name = buffer.split(|&b| b == 0).next().unwrap_or_default();
    match std::str::from_utf8(name) {
        Ok(name) if status == 0 && !name.is_empty() => name.to_owned(),
        _ => "this-machine".into(),
    }
}
