// Helpers shared by the pages: JSON fetches, status badges, progress bars, small DOM builders.
"use strict";

// GETs `url` as JSON; throws an Error carrying the API's message on a non-2xx reply.
async function getJson(url) {
  const reply = await fetch(url, { headers: { Accept: "application/json" } });
  const body = await reply.json().catch(() => null);
  if (!reply.ok) throw new Error(body?.error?.message || `${url}: HTTP ${reply.status}`);
  return body;
}

// An element with attributes and children (strings become text).
function element(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attributes)) {
    if (value !== undefined && value !== null) node.setAttribute(name, value);
  }
  for (const child of children.flat()) node.append(typeof child === "string" ? document.createTextNode(child) : child);
  return node;
}

function statusBadge(status) {
  return element("span", { class: `status ${status}`, "data-status": status }, status);
}

// A bar of the probes done (green), failed (red) and running (amber) out of those planned.
function progressBar(progress) {
  const total = Math.max(progress.total, 1);
  const bar = element("div", { class: "progress", title: progressText(progress) });
  for (const part of ["done", "failed", "running"]) {
    bar.append(element("span", { class: part, style: `width: ${(100 * progress[part]) / total}%` }));
  }
  return element("div", { class: "progress-cell" }, bar, element("small", {}, progressText(progress)));
}

function progressText(p) {
  return `${p.done} of ${p.total} probes done, ${p.failed} failed, ${p.running} running`;
}

function when(milliseconds) {
  return new Date(milliseconds).toLocaleString();
}

// Calls `refresh` now and every `seconds` until it returns true (nothing more will change).
async function poll(refresh, seconds) {
  const finished = await refresh().catch((error) => { showError(error); return false; });
  if (!finished) setTimeout(() => poll(refresh, seconds), seconds * 1000);
}

function showError(error) {
  const box = document.getElementById("page-error");
  if (box) { box.textContent = error.message; box.hidden = false; }
}

