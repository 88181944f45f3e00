// The index: every material and simulation, newest first, refreshed every two seconds.
"use strict";

function samplingText(sampling) {
  return `${sampling.directions} × ${sampling.levels}, ${sampling.spaces.join(" + ")}`;
}

function sheetText(scenario) {
  const [kind, sheet] = Object.entries(scenario.sheet)[0];
  const solve = Object.keys(scenario.solve)[0];
  return kind === "disk" ? `disk r = ${sheet.radius} m, ${solve}` : `${kind} ${sheet.width} × ${sheet.height} m, ${solve}`;
}

function fill(tableId, emptyId, rows) {
  const body = document.querySelector(`#${tableId} tbody`);
  body.replaceChildren(...rows);
  document.getElementById(emptyId).hidden = rows.length > 0;
}

async function refresh() {
  const [{ materials }, { simulations }] = await Promise.all([getJson("/v1/materials"), getJson("/v1/simulations")]);
  fill("materials", "no-materials", materials.map((m) => element("tr", { "data-id": m.id },
    element("td", {}, element("a", { href: `/materials/${m.id}` }, m.name || m.id), element("br"),
      element("small", { class: "id muted" }, m.id)),
    element("td", {}, statusBadge(m.status)),
    element("td", {}, progressBar(m.progress)),
    element("td", {}, samplingText(m.sampling)),
    element("td", {}, when(m.created_at)))));
  fill("simulations", "no-simulations", simulations.map((s) => element("tr", { "data-id": s.id },
    element("td", {}, element("a", { href: `/simulations/${s.id}`, class: "id" }, s.id.slice(0, 12))),
    element("td", {}, statusBadge(s.status)),
    element("td", {}, element("a", { href: `/materials/${s.material_id}`, class: "id" }, s.material_id.slice(0, 12))),
    element("td", {}, sheetText(s.scenario)),
    element("td", {}, when(s.created_at)))));
  return false; // new submissions may appear at any time
}

poll(refresh, 2);
