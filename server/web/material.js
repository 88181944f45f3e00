// A material's page: status and progress while it runs; once done, both boundary meshes in 3D
// with their sampled points, the polar plots, the limits, the failed probes and the downloads.
// The server names where the material's status and spec are read from (`#source`).
"use strict";

const source = JSON.parse(document.getElementById("source").textContent);
const SPACES = {
  stretch: { title: "In-plane (stretch) boundary", axes: ["Exx", "Eyy", "Exy"], unit: "–" },
  bend: { title: "Bending boundary", axes: ["κxx", "κyy", "κxy"], unit: "1/mm" },
};

function number(x, digits = 4) {
  return x === null || x === undefined ? "–" : Number(x).toFixed(digits);
}

function table(headings, rows) {
  return element("table", {},
    element("thead", {}, element("tr", {}, headings.map((h) => element("th", {}, h)))),
    element("tbody", {}, rows.map((row) => element("tr", {},
      row.map((cell) => typeof cell === "number" ? element("td", { class: "number" }, number(cell)) : element("td", {}, cell))))));
}

function elementSummary(name, element_) {
  const parts = [element_.type];
  if (element_.curve) parts.push(`${element_.curve.type}, radius ${element_.curve.radius}`);
  if (element_.cross_section) parts.push(`cross-section radius ${element_.cross_section.radius ?? JSON.stringify(element_.cross_section)}`);
  return `${name}: ${parts.join(", ")}`;
}

function showSpec(spec) {
  const cell = spec.cell || {};
  const lattice = (cell.lattice || []).map((v) => `(${v.join(", ")})`).join(", ");
  const units = spec.units || "mm";
  document.getElementById("spec").replaceChildren(
    element("p", {}, spec.description || ""),
    table(["", ""], [
      ["elements", element("ul", {}, Object.entries(spec.elements || {}).map(([n, e]) => element("li", {}, elementSummary(n, e))))],
      ["lattice", `${lattice} ${units}`],
      ["instances per cell", String((cell.instances || []).length)],
    ]));
  document.getElementById("spec").classList.remove("muted");
}

function showStatus(material) {
  document.getElementById("status").replaceChildren(statusBadge(material.status));
  document.getElementById("progress").replaceChildren(progressBar(material.progress));
  const s = material.sampling;
  document.getElementById("sampling").textContent =
    `${s.directions} directions × ${s.levels} levels, spaces: ${s.spaces.join(", ")}`;
  const error = document.getElementById("material-error");
  error.hidden = !material.error;
  error.textContent = material.error || "";
}

function boundaryUrl(material, space, format) {
  return `${material.links[space]}?format=${format}`;
}

// One boundary: the translucent mesh, its sampled points, the axes and the rest state.
function showBoundary(space, mesh) {
  const info = SPACES[space];
  const canvas = element("canvas", { id: `${space}-canvas`, "data-space": space });
  const overlay = element("div", { class: "overlay" });
  const reset = element("button", { type: "button" }, "reset");
  document.getElementById("views").append(element("div", { class: "view" },
    element("h3", {}, info.title, element("span", {},
      element("small", { class: "muted" }, `${mesh.triangles.length} triangles, ${mesh.points.length} points `), reset)),
    element("div", { class: "stage" }, canvas, overlay)));
  const viewer = new Viewer(canvas, overlay);
  viewer.addMesh(mesh.vertices, mesh.triangles, [0.56, 0.71, 0.85], 0.75);
  viewer.addPoints(mesh.points, [0.82, 0.25, 0.16], 6);
  viewer.addPoints([[0, 0, 0]], [0, 0, 0], 10);
  viewer.addAxes(info.axes, info.unit);
  viewer.label([0, 0, 0], "rest", "rest");
  viewer.reset();
  reset.addEventListener("click", () => viewer.reset());
}

function showLimits(report) {
  const limits = report.limits;
  const parts = [];
  if (limits.in_plane) {
    parts.push(element("h3", {}, "In-plane (Green strain along the direction θ)"), table(
      ["θ (°)", "stretch", "compress", "Cauchy range"],
      limits.in_plane.map((l) => [number(l.theta_degrees, 1), l.stretch, l.compress, l.cauchy_range])));
  }
  if (limits.bending) {
    const periodic = new Map((report.periodic_cylinder?.limits || []).map((l) => [number(l.theta_degrees, 1), l]));
    parts.push(element("h3", {}, `Bending (curvature in ${limits.bending_units}; the periodic cylinder is the size-independent uniaxial limit)`), table(
      ["θ (°)", "κ+ principal", "κ+ orthogonal", "κ− principal", "κ− orthogonal", "periodic cylinder κ+", "periodic cylinder κ−"],
      limits.bending.map((l) => {
        const p = periodic.get(number(l.theta_degrees, 1)) || {};
        return [number(l.theta_degrees, 1), l.positive_principal, l.positive_orthogonal, l.negative_principal,
          l.negative_orthogonal, p.positive ?? "–", p.negative ?? "–"];
      })));
  }
  document.getElementById("limits").replaceChildren(...parts);
  showFailed((report.failed_probes || []).map(([probe, reason]) => ({ probe, reason })));
}

// Failed probes with their reasons: all of them once done, the first few while running.
function showFailed(failed) {
  const box = document.getElementById("failed");
  box.classList.toggle("muted", failed.length === 0);
  box.replaceChildren(failed.length === 0
    ? element("p", { id: "no-failed-probes" }, "None: every probe so far gave a trustworthy limit.")
    : table(["probe", "reason"], failed.map((f) => [element("code", {}, f.probe), f.reason])));
}

function showDownloads(material) {
  const links = [];
  for (const space of material.sampling.spaces) {
    for (const format of ["obj", "ply", "json"]) {
      links.push(element("a", { href: boundaryUrl(material, space, format), download: `${space}.${format}` }, `${space}.${format}`));
    }
  }
  links.push(element("a", { href: material.links.limits, download: "limits.json" }, "limits.json"));
  links.push(element("a", { href: material.links.limits_svg, download: "limits.svg" }, "limits.svg"));
  document.getElementById("downloads").replaceChildren(...links);
}

async function showResults(material) {
  document.getElementById("results").hidden = false;
  document.getElementById("polar").src = material.links.limits_svg;
  showDownloads(material);
  const [report, ...meshes] = await Promise.all([getJson(material.links.limits),
    ...material.sampling.spaces.map((space) => getJson(boundaryUrl(material, space, "json")))]);
  showLimits(report);
  material.sampling.spaces.forEach((space, i) => showBoundary(space, meshes[i]));
}

async function refresh() {
  const material = await getJson(source.status);
  document.getElementById("title").textContent = material.name || material.id;
  document.title = `dim: ${material.name || material.id}`;
  showStatus(material);
  if (material.status === "done") await showResults(material);
  else showFailed(material.probe_errors.map((e) => ({ probe: JSON.stringify(e.job), reason: e.error })));
  return material.status === "done" || material.status === "failed" || material.status === "cancelled";
}

if (source.spec) getJson(source.spec).then(showSpec).catch(showError);
else document.getElementById("spec").textContent = "not known";
if (!source.served) document.querySelectorAll("[data-served]").forEach((link) => link.remove());
poll(refresh, 2);
