//! A minimal W3C WebDriver client for headless Chromium through `chromedriver`: sessions,
//! navigation, elements, clicks, typing, scripts, pointer drags, screenshots and the
//! browser's console log. It speaks the protocol's JSON over HTTP/1.1.

use serde_json::{json, Value};
use std::net::SocketAddr;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tokio::io::{AsyncReadExt, AsyncWriteExt};

/// The W3C name of the key under which an element reference is returned.
const ELEMENT_KEY: &str = "element-6066-11e4-a52e-4f735466cecf";

/// A running `chromedriver` on a loopback port; killed on drop.
pub struct Driver {
    process: Child,
    addr: SocketAddr,
}

/// Finds `chromedriver` on the PATH (Debian's `chromium-driver` package puts it there).
pub fn chromedriver_path() -> Option<std::path::PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|dir| dir.join("chromedriver")).find(|candidate| candidate.is_file())
}

impl Driver {
    /// Starts `chromedriver` on a free loopback port and waits until it answers.
    pub async fn start(binary: &Path) -> Driver {
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let process = Command::new(binary)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let addr: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
        let start = Instant::now();
        while tokio::net::TcpStream::connect(addr).await.is_err() {
            assert!(start.elapsed() < Duration::from_secs(20), "chromedriver did not open port {port}");
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        Driver { process, addr }
    }

    /// A new headless Chromium session with WebGL on SwiftShader (no GPU needed) and its
    /// console log recorded.
    pub async fn session(&self, width: u32, height: u32) -> Browser {
        let capabilities = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:loggingPrefs": {"browser": "ALL"},
            "goog:chromeOptions": {"args": [
                "--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--hide-scrollbars",
                format!("--window-size={width},{height}"),
            ]},
        }}});
        let reply = call(self.addr, "POST", "/session", Some(&capabilities)).await;
        let id = reply["sessionId"].as_str().unwrap_or_else(|| panic!("no session: {reply}")).to_owned();
        Browser { addr: self.addr, base: format!("/session/{id}") }
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.process.kill();
        let _ = self.process.wait();
    }
}

/// Sends one request to chromedriver and returns (status, JSON body). chromedriver keeps
/// connections open whatever the request says, so the body is read by its Content-Length.
async fn request(addr: SocketAddr, method: &str, path: &str, body: Option<&Value>) -> (u16, Value) {
    let body = body.map(Value::to_string).unwrap_or_default();
    let mut stream = tokio::net::TcpStream::connect(addr).await.expect("connect to chromedriver");
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).await.unwrap();
    stream.write_all(body.as_bytes()).await.unwrap();
    let mut raw = Vec::new();
    let mut buffer = [0u8; 65536];
    let (status, length, start) = loop {
        let read = stream.read(&mut buffer).await.unwrap();
        assert!(read > 0, "chromedriver closed the connection before answering {method} {path}");
        raw.extend_from_slice(&buffer[..read]);
        if let Some(end) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            let head = String::from_utf8_lossy(&raw[..end]).to_ascii_lowercase();
            let status = head.split(' ').nth(1).unwrap().parse().unwrap();
            let length = head
                .lines()
                .find_map(|line| line.strip_prefix("content-length:"))
                .map_or(0, |n| n.trim().parse().unwrap());
            break (status, length, end + 4);
        }
    };
    while raw.len() < start + length {
        let read = stream.read(&mut buffer).await.unwrap();
        assert!(read > 0, "chromedriver closed the connection mid-answer to {method} {path}");
        raw.extend_from_slice(&buffer[..read]);
    }
    let text = &raw[start..start + length];
    (status, serde_json::from_slice(text).unwrap_or(Value::Null))
}

/// One WebDriver command; returns its `value`, panicking on a protocol error.
async fn call(addr: SocketAddr, method: &str, path: &str, body: Option<&Value>) -> Value {
    let (status, mut reply) = request(addr, method, path, body).await;
    let value = reply["value"].take();
    assert!(status == 200, "WebDriver {method} {path}: {status} {value}");
    value
}

/// A browser session.
pub struct Browser {
    addr: SocketAddr,
    base: String,
}

/// An element of the current page.
#[derive(Debug, Clone)]
pub struct Element(String);

impl Browser {
    async fn command(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        call(self.addr, method, &format!("{}{path}", self.base), body.as_ref()).await
    }

    pub async fn goto(&self, url: &str) {
        self.command("POST", "/url", Some(json!({ "url": url }))).await;
    }

    pub async fn current_url(&self) -> String {
        self.command("GET", "/url", None).await.as_str().unwrap().to_owned()
    }

    /// The first element matching the CSS `selector`, waiting up to `timeout` for it.
    pub async fn find(&self, selector: &str, timeout: Duration) -> Element {
        let start = Instant::now();
        loop {
            let query = json!({ "using": "css selector", "value": selector });
            let (status, found) = request(self.addr, "POST", &format!("{}/element", self.base), Some(&query)).await;
            if status == 200 {
                let id = found["value"][ELEMENT_KEY].as_str();
                return Element(
                    id.unwrap_or_else(|| panic!("{selector:?}: no element reference in {found}")).to_owned(),
                );
            }
            assert!(start.elapsed() < timeout, "no element {selector:?} after {timeout:?}");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    pub async fn click(&self, element: &Element) {
        self.command("POST", &format!("/element/{}/click", element.0), Some(json!({}))).await;
    }

    pub async fn clear(&self, element: &Element) {
        self.command("POST", &format!("/element/{}/clear", element.0), Some(json!({}))).await;
    }

    pub async fn type_text(&self, element: &Element, text: &str) {
        self.command("POST", &format!("/element/{}/value", element.0), Some(json!({ "text": text }))).await;
    }

    pub async fn text(&self, element: &Element) -> String {
        self.command("GET", &format!("/element/{}/text", element.0), None).await.as_str().unwrap().to_owned()
    }

    /// Runs `script` (a function body; `arguments` holds `args`) and returns its value.
    /// Elements among `args` are passed as references.
    pub async fn script(&self, script: &str, args: Vec<Value>) -> Value {
        self.command("POST", "/execute/sync", Some(json!({ "script": script, "args": args }))).await
    }

    /// `element` as a script argument.
    pub fn argument(element: &Element) -> Value {
        json!({ ELEMENT_KEY: element.0 })
    }

    /// Scrolls `element` into the middle of the viewport, presses the mouse at its centre,
    /// moves it by (dx, dy) in steps, releases.
    pub async fn drag(&self, element: &Element, dx: i64, dy: i64) {
        let origin = json!({ ELEMENT_KEY: element.0 });
        self.script("arguments[0].scrollIntoView({ block: 'center' });", vec![origin.clone()]).await;
        let mut steps = vec![
            json!({"type": "pointerMove", "duration": 0, "origin": origin, "x": 0, "y": 0}),
            json!({"type": "pointerDown", "button": 0}),
        ];
        for _ in 0..10 {
            steps.push(json!({"type": "pointerMove", "duration": 20, "origin": "pointer", "x": dx / 10, "y": dy / 10}));
        }
        steps.push(json!({"type": "pointerUp", "button": 0}));
        let actions = json!({"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
                                          "actions": steps}]});
        self.command("POST", "/actions", Some(actions)).await;
    }

    /// Saves a PNG of the viewport to `path`.
    pub async fn screenshot(&self, path: &Path) {
        let encoded = self.command("GET", "/screenshot", None).await;
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, decode_base64(encoded.as_str().unwrap())).unwrap();
    }

    /// The console entries logged since the last call (`level`, `message`, `source`).
    pub async fn console_log(&self) -> Vec<Value> {
        let entries = self.command("POST", "/se/log", Some(json!({ "type": "browser" }))).await;
        entries.as_array().cloned().unwrap_or_default()
    }

    pub async fn quit(self) {
        call(self.addr, "DELETE", &self.base, None).await;
    }
}

/// Standard base64 (RFC 4648) without line breaks, as WebDriver sends screenshots.
fn decode_base64(text: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c:?}"),
        }
    };
    let bytes: Vec<u8> = text.bytes().filter(|&c| c != b'=').collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let bits = chunk.iter().enumerate().fold(0u32, |acc, (i, &c)| acc | (value(c) << (18 - 6 * i)));
        out.extend_from_slice(&bits.to_be_bytes()[1..chunk.len()]);
    }
    out
}
