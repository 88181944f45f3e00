// A simulation's page: the deformed sheet in 3D coloured by each triangle's closeness to the
// material's limits (0 at rest, 1 on a boundary), the run's figures, and a dynamic run's frames.
"use strict";

const simulationId = decodeURIComponent(location.pathname.split("/").pop());

function parseObj(text) {
  const vertices = [], triangles = [];
  for (const line of text.split("\n")) {
    const [kind, ...fields] = line.trim().split(/\s+/);
    if (kind === "v") vertices.push(fields.slice(0, 3).map(Number));
    else if (kind === "f") triangles.push(fields.slice(0, 3).map((f) => parseInt(f, 10) - 1));
  }
  return { vertices, triangles };
}

async function getText(url) {
  const reply = await fetch(url);
  if (!reply.ok) throw new Error(`${url}: HTTP ${reply.status}`);
  return reply.text();
}

// How far past a boundary counts as beyond it: the limit penalty holds triangles on the
// boundary to within a small violation, which should read as "on the boundary".
const BEYOND = 1.01;

// Blue at rest, through yellow, to red on the boundary; magenta beyond it; grey when unknown.
function ramp(c) {
  if (c === null || c === undefined) return [0.7, 0.7, 0.7];
  if (c > BEYOND) return [0.85, 0.1, 0.75];
  const stops = [[0.23, 0.4, 0.8], [0.95, 0.85, 0.25], [0.85, 0.15, 0.1]];
  const t = Math.min(Math.max(0, c), 1) * 2, i = Math.min(1, Math.floor(t)), f = t - i;
  return stops[i].map((x, k) => x + f * (stops[i + 1][k] - x));
}

function closenessOf(closeness, by, t) {
  if (!closeness) return null;
  if (by !== "either") return closeness[by][t];
  const values = [closeness.stretch[t], closeness.bend[t]].filter((v) => v !== null);
  return values.length ? Math.max(...values) : null;
}

function showFigures(report) {
  const rows = [
    ["nodes / triangles", `${report.nodes} / ${report.triangles}`],
    ["Newton iterations", String(report.iterations)],
    ["converged", String(report.converged)],
    ["largest stretch violation (of the boundary's diagonal)", report.max_stretch_violation.toExponential(2)],
    ["largest bending violation (of the boundary's diagonal)", report.max_bend_violation.toExponential(2)],
    ["energy (J)", report.energy.toExponential(4)],
    ["solve time (s)", report.seconds.toFixed(2)],
    ["frames", String(report.frames)],
  ];
  document.getElementById("figures").replaceChildren(element("table", { id: "figures-table" },
    element("tbody", {}, rows.map(([name, value]) => element("tr", {}, element("th", {}, name), element("td", {}, value))))));
}

async function showResults(simulation) {
  document.getElementById("results").hidden = false;
  showFigures(simulation.report);
  const files = simulation.links.files;
  document.getElementById("downloads").replaceChildren(
    ...Object.entries(files).map(([name, url]) => element("a", { href: url, download: name }, name)));
  const closeness = files["limit_closeness.json"] ? await getJson(files["limit_closeness.json"]) : null;
  const final = parseObj(await getText(files["final.obj"]));
  const frames = Object.keys(files).filter((name) => name.startsWith("frame_")).sort();
  const viewer = new Viewer(document.getElementById("sheet-canvas"), document.getElementById("sheet-overlay"));
  const select = document.getElementById("colour-by");
  // The closeness is stored for the final state; earlier frames are drawn in one colour.
  let shown = { mesh: final, coloured: true };
  const draw = () => {
    const colours = shown.coloured
      ? shown.mesh.triangles.map((_, t) => ramp(closenessOf(closeness, select.value, t)))
      : [0.6, 0.65, 0.7];
    viewer.clearLayers();
    viewer.addMesh(shown.mesh.vertices, shown.mesh.triangles, colours);
    viewer.redraw();
  };
  draw();
  viewer.reset();
  document.getElementById("legend").replaceChildren(closeness
    ? element("span", {}, "closeness: ", ...[0, 0.5, 1].map((c) => element("span", {},
        element("span", { class: "swatch", style: `background: rgb(${ramp(c).map((x) => Math.round(255 * x))})` }), `${c}`)),
        element("span", { class: "swatch", style: "background: rgb(217, 26, 191)" }), `beyond a limit by over ${Math.round(100 * (BEYOND - 1))} %`,
        " (0: rest state, 1: on the boundary)")
    : "no closeness stored for this simulation");
  select.addEventListener("change", draw);
  document.getElementById("reset").addEventListener("click", () => viewer.reset());
  if (frames.length > 0) showFrames(frames, files, final, (mesh, coloured) => { shown = { mesh, coloured }; draw(); });
}

// A slider over the frames of a dynamic run and a play button stepping through them.
function showFrames(frames, files, final, show) {
  document.getElementById("frames").hidden = false;
  const slider = document.getElementById("frame"), label = document.getElementById("frame-label");
  slider.max = String(frames.length - 1);
  slider.value = slider.max;
  const cache = new Map();
  const go = async (index) => {
    const name = frames[index];
    if (!cache.has(name)) cache.set(name, parseObj(await getText(files[name])));
    label.textContent = `frame ${index + 1} of ${frames.length}`;
    const last = index === frames.length - 1;
    show(last ? final : cache.get(name), last);
  };
  label.textContent = `frame ${frames.length} of ${frames.length}`;
  slider.addEventListener("input", () => go(Number(slider.value)).catch(showError));
  let timer = null;
  document.getElementById("play").addEventListener("click", () => {
    if (timer) { clearInterval(timer); timer = null; return; }
    let index = 0;
    timer = setInterval(() => {
      slider.value = String(index);
      go(index).catch(showError);
      index += 1;
      if (index >= frames.length) { clearInterval(timer); timer = null; }
    }, 150);
  });
}

async function refresh() {
  const simulation = await getJson(`/v1/simulations/${encodeURIComponent(simulationId)}`);
  document.getElementById("title").textContent = `Simulation ${simulation.id.slice(0, 12)}`;
  document.getElementById("status").replaceChildren(statusBadge(simulation.status));
  const material = document.getElementById("material");
  material.href = `/materials/${simulation.material_id}`;
  material.textContent = simulation.material_id.slice(0, 12);
  const error = document.getElementById("simulation-error");
  error.hidden = !simulation.error;
  error.textContent = simulation.error || "";
  if (simulation.status === "done") await showResults(simulation);
  return simulation.status === "done" || simulation.status === "failed";
}

poll(refresh, 2);
