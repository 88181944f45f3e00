//! The web pages in a real browser: one `dim serve` server (real solver, two pool threads) with
//! the threefold chainmail characterized at 4 × 1 and a shell simulation over it, driven by
//! headless Chromium through chromedriver (WebGL on SwiftShader). Screenshots are written to
//! `target/tmp/pages/` for a person to look at.
//!
//! Needs Debian's `chromium` and `chromium-driver` (`.ci/run` installs them); without
//! chromedriver on the PATH the test says so and passes, except under CI, where it fails.

mod support;

use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use support::fake::TestDb;
use support::webdriver::{chromedriver_path, Browser, Driver, Element};
use support::{get, post_json, send, serve};

fn example(name: &str) -> Value {
    let path = format!("{}/../examples/{name}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn screenshot_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pages")
}

/// Polls `check` every 100 ms until it gives a value, for up to `timeout`.
async fn wait_for<T, F: std::future::Future<Output = Option<T>>>(
    what: &str,
    timeout: Duration,
    mut check: impl FnMut() -> F,
) -> T {
    let start = Instant::now();
    loop {
        if let Some(value) = check().await {
            return value;
        }
        assert!(start.elapsed() < timeout, "{what}: not after {timeout:?}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// What a canvas shows, read back through a 2D copy: how many pixels are neither the white
/// background nor transparent (never drawn), how many distinct colours it has (to 4 bits a channel), and a checksum.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Picture {
    drawn: u64,
    pixels: u64,
    colours: u64,
    checksum: u64,
}

const READ_PIXELS: &str = "const canvas = arguments[0];
    const copy = document.createElement('canvas');
    copy.width = canvas.width; copy.height = canvas.height;
    const context = copy.getContext('2d');
    context.drawImage(canvas, 0, 0);
    const data = context.getImageData(0, 0, copy.width, copy.height).data;
    let drawn = 0, checksum = 0; const colours = new Set();
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 3] > 0 && (data[i] < 250 || data[i + 1] < 250 || data[i + 2] < 250)) drawn += 1;
      colours.add((data[i] >> 4) * 256 + (data[i + 1] >> 4) * 16 + (data[i + 2] >> 4));
      checksum = (checksum * 31 + data[i] + 7 * data[i + 1] + 13 * data[i + 2]) % 1000000007;
    }
    return [drawn, data.length / 4, colours.size, checksum];";

async fn picture(browser: &Browser, canvas: &Element) -> Picture {
    let values = browser.script(READ_PIXELS, vec![Browser::argument(canvas)]).await;
    let n = |i: usize| values[i].as_u64().unwrap();
    Picture { drawn: n(0), pixels: n(1), colours: n(2), checksum: n(3) }
}

/// Waits until `selector`'s canvas has drawn over at least 1 % of its pixels.
async fn drawn_canvas(browser: &Browser, selector: &str) -> (Element, Picture) {
    let canvas = browser.find(selector, Duration::from_secs(20)).await;
    let shown = wait_for(&format!("{selector} drawn"), Duration::from_secs(20), || async {
        let shown = picture(browser, &canvas).await;
        (shown.drawn * 100 > shown.pixels).then_some(shown)
    })
    .await;
    (canvas, shown)
}

/// The text of the first element matching `selector`, or "" when there is none.
async fn text_of(browser: &Browser, selector: &str) -> String {
    let script = "const e = document.querySelector(arguments[0]); return e ? e.textContent : '';";
    browser.script(script, vec![json!(selector)]).await.as_str().unwrap_or("").to_owned()
}

/// Keeps the console entries that are errors, except the failed request the negative-radius
/// submission makes on purpose (the API's 422).
fn errors(entries: &[Value]) -> Vec<Value> {
    entries
        .iter()
        .filter(|e| e["level"] == "SEVERE" || e["source"] == "javascript")
        .filter(|e| !(e["source"] == "network" && e["message"].as_str().unwrap_or("").contains("422")))
        .cloned()
        .collect()
}

/// A folder as `dim characterize` leaves it: the material's files and a copy of the queue.
async fn write_output_folder(server: &server::http::server::RunningServer, material: &str) -> PathBuf {
    let folder = std::env::temp_dir().join(format!("dim-view-{}-{}", std::process::id(), worker::time::now_millis()));
    std::fs::create_dir_all(&folder).unwrap();
    let base = format!("/v1/materials/{material}");
    for space in ["stretch", "bend"] {
        for format in ["obj", "ply", "json"] {
            let file = get(server.addr, &format!("{base}/boundaries/{space}?format={format}")).await;
            std::fs::write(folder.join(format!("{space}.{format}")), file.body).unwrap();
        }
    }
    for name in ["limits.json", "limits.svg"] {
        let path = format!("{base}/{}", name.replace(".json", ""));
        std::fs::write(folder.join(name), get(server.addr, &path).await.body).unwrap();
    }
    let copy = folder.join("queue.db");
    sqlx::query("VACUUM INTO $1").bind(copy.to_str().unwrap()).execute(server.queue.database().reader()).await.unwrap();
    folder
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn the_pages_show_materials_and_simulations_in_chromium() {
    let Some(chromedriver) = chromedriver_path() else {
        assert!(std::env::var_os("CI").is_none(), "CI must have chromedriver (.ci/run installs chromium-driver)");
        eprintln!("skipped: no chromedriver on the PATH (apt-get install chromium chromium-driver)");
        return;
    };
    let db = TestDb::sqlite("pages-browser");
    let server = serve(&db.url(), 2, server::pipeline_choice::default_pipeline(), None).await;
    let addr = server.addr;
    let base = format!("http://{addr}");
    let submission = json!({ "spec": example("threefold-chainmail"), "sampling": { "directions": 4, "levels": 1 } });
    let reply = post_json(addr, "/v1/materials", &submission, None).await;
    assert_eq!(reply.status, 202, "{}", reply.text());
    let material = reply.json()["id"].as_str().unwrap().to_owned();

    let driver = Driver::start(&chromedriver).await;
    let browser = driver.session(1400, 1700).await;
    let mut console = Vec::new();

    // The index lists the material while it runs and shows it done without a reload.
    browser.goto(&base).await;
    let row = format!("#materials tr[data-id='{material}']");
    browser.find(&row, Duration::from_secs(10)).await;
    assert!(text_of(&browser, &row).await.contains("threefold-chainmail"));
    let first_status = text_of(&browser, &format!("{row} .status")).await;
    assert!(["queued", "running"].contains(&first_status.as_str()), "{first_status}");
    wait_for("the index shows the material done", Duration::from_secs(600), || async {
        (text_of(&browser, &format!("{row} .status")).await == "done").then_some(())
    })
    .await;
    assert!(
        text_of(&browser, &row).await.contains("40 of 40 probes done, 0 failed"),
        "{}",
        text_of(&browser, &row).await
    );
    console.extend(browser.console_log().await);

    // The material page: both boundaries drawn, labelled, turned by a drag.
    browser.goto(&format!("{base}/materials/{material}")).await;
    let (stretch, before) = drawn_canvas(&browser, "#stretch-canvas").await;
    drawn_canvas(&browser, "#bend-canvas").await;
    let labels = text_of(&browser, "#views").await;
    for label in ["Exx (–)", "Eyy (–)", "Exy (–)", "κxx (1/mm)", "κyy (1/mm)", "κxy (1/mm)", "rest"] {
        assert!(labels.contains(label), "no axis label {label:?} in {labels:?}");
    }
    assert_eq!(text_of(&browser, "#title").await, "threefold-chainmail");
    assert!(text_of(&browser, "#spec").await.contains("wavy_ring"));
    let limits = browser.script("return document.querySelectorAll('#limits tbody tr').length;", vec![]).await;
    assert_eq!(limits, json!(8), "4 in-plane and 4 bending directions");
    assert!(text_of(&browser, "#failed").await.starts_with("None"));
    let downloads =
        browser.script("return [...document.querySelectorAll('#downloads a')].map(a => a.href);", vec![]).await;
    for link in downloads.as_array().unwrap() {
        let path = link.as_str().unwrap().strip_prefix(&base).unwrap().to_owned();
        assert_eq!(get(addr, &path).await.status, 200, "{path}");
    }
    browser.screenshot(&screenshot_dir().join("material.png")).await;
    browser.drag(&stretch, 120, 40).await;
    let after = wait_for("the drag redraws", Duration::from_secs(10), || async {
        let now = picture(&browser, &stretch).await;
        (now.checksum != before.checksum).then_some(now)
    })
    .await;
    assert!(after.drawn * 100 > after.pixels, "still drawn after the drag: {after:?}");
    console.extend(browser.console_log().await);

    // `dim view` over an output folder of the same material shows the same page.
    let folder = write_output_folder(&server, &material).await;
    let mut view = std::process::Command::new(env!("CARGO_BIN_EXE_dim"))
        .args(["view", folder.to_str().unwrap(), "--addr", "127.0.0.1:0"])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut printed = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(view.stdout.take().unwrap()), &mut printed).unwrap();
    let url = printed.split_whitespace().last().unwrap().to_owned();
    assert!(printed.starts_with("threefold-chainmail") && url.starts_with("http://127.0.0.1:"), "{printed}");
    browser.goto(&url).await;
    drawn_canvas(&browser, "#stretch-canvas").await;
    drawn_canvas(&browser, "#bend-canvas").await;
    assert_eq!(text_of(&browser, "#title").await, "threefold-chainmail");
    assert!(text_of(&browser, "#spec").await.contains("wavy_ring"));
    assert!(text_of(&browser, "#status").await.contains("done"));
    view.kill().unwrap();
    view.wait().unwrap();
    std::fs::remove_dir_all(&folder).unwrap();
    console.extend(browser.console_log().await);

    // A simulation over it: the sheet drawn in more than the one colour of an untouched sheet.
    let scenario = json!({
        "sheet": {"disk": {"radius": 0.01, "rings": 6}}, "material": {"stored": {"id": material}},
        "gravity": [0, 0, -9.81], "point_loads": [{"position": [0, 0], "force": [0, 0, -0.05]}],
        "clamps": ["boundary"], "solve": {"static": {"max_iterations": 400}}
    });
    let reply = post_json(addr, "/v1/simulations", &scenario, None).await;
    assert_eq!(reply.status, 202, "{}", reply.text());
    let simulation = reply.json()["id"].as_str().unwrap().to_owned();
    let done = wait_for("the simulation", Duration::from_secs(300), || async {
        let body = get(addr, &format!("/v1/simulations/{simulation}")).await.json();
        (body["status"] != "queued" && body["status"] != "running").then_some(body)
    })
    .await;
    assert_eq!(done["status"], "done", "{done}");
    browser.goto(&format!("{base}/simulations/{simulation}")).await;
    let (_, sheet) = drawn_canvas(&browser, "#sheet-canvas").await;
    assert!(sheet.colours > 20, "the sheet is coloured by closeness: {sheet:?}");
    assert!(text_of(&browser, "#figures").await.contains("Newton iterations"));
    browser.screenshot(&screenshot_dir().join("simulation.png")).await;
    let index = get(addr, "/v1/simulations").await.json();
    assert_eq!(index["simulations"][0]["id"], simulation.as_str());
    console.extend(browser.console_log().await);

    // The form submits a built-in example; it opens the material's page and the index lists it.
    browser.goto(&format!("{base}/submit")).await;
    browser.click(&browser.find("#example option[value='square-4in1']", Duration::from_secs(5)).await).await;
    for (field, value) in [("#directions", "4"), ("#levels", "1")] {
        let input = browser.find(field, Duration::from_secs(5)).await;
        browser.clear(&input).await;
        browser.type_text(&input, value).await;
    }
    browser.click(&browser.find("#space-bend", Duration::from_secs(5)).await).await;
    browser.click(&browser.find("#submit", Duration::from_secs(5)).await).await;
    let submitted = wait_for("the form opens the material page", Duration::from_secs(30), || async {
        let url = browser.current_url().await;
        url.split("/materials/").nth(1).map(str::to_owned)
    })
    .await;
    let stored = get(addr, &format!("/v1/materials/{submitted}")).await.json();
    assert_eq!(
        (stored["name"].as_str(), &stored["sampling"]),
        (Some("square-4in1"), &json!({"directions": 4, "levels": 1, "spaces": ["stretch"]}))
    );
    browser.goto(&base).await;
    let submitted_row = format!("#materials tr[data-id='{submitted}']");
    browser.find(&submitted_row, Duration::from_secs(10)).await;
    assert!(text_of(&browser, &submitted_row).await.contains("square-4in1"));
    assert_eq!(send(addr, "DELETE", &format!("/v1/materials/{submitted}"), &[], None).await.status, 200);
    console.extend(browser.console_log().await);

    // A negative radius: the error is shown at the spec field, naming the radius; nothing stored.
    browser.goto(&format!("{base}/submit")).await;
    browser.click(&browser.find("#example option[value='threefold-chainmail']", Duration::from_secs(5)).await).await;
    browser
        .script(
            "const box = document.getElementById('spec'); const spec = JSON.parse(box.value);
             spec.elements.ring.cross_section.radius = -0.4; box.value = JSON.stringify(spec, null, 2);",
            vec![],
        )
        .await;
    browser.click(&browser.find("#submit", Duration::from_secs(5)).await).await;
    let shown = wait_for("the error at the spec field", Duration::from_secs(20), || async {
        let text = text_of(&browser, "[data-error-for='spec']").await;
        (!text.is_empty()).then_some(text)
    })
    .await;
    assert!(shown.contains("spec.elements.ring.cross_section.radius"), "{shown}");
    let marked = browser.script("return document.getElementById('spec').classList.contains('invalid');", vec![]).await;
    assert_eq!(marked, json!(true));
    assert!(browser.current_url().await.ends_with("/submit"));
    assert_eq!(get(addr, "/v1/materials").await.json()["materials"].as_array().unwrap().len(), 2);
    console.extend(browser.console_log().await);

    assert_eq!(errors(&console), Vec::<Value>::new(), "the pages logged errors");
    browser.quit().await;
    drop(driver);
    server.stop().await.unwrap();
}
