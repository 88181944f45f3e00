// The submission form: a spec (pasted, uploaded or a built-in example) and its sampling are
// posted to the API; each problem it names is shown at its field; success opens the material.
"use strict";

const form = document.getElementById("submit-form");
const specBox = document.getElementById("spec");

// The built-in examples come with the page, by name.
function loadExamples() {
  const examples = JSON.parse(document.getElementById("examples").textContent);
  const select = document.getElementById("example");
  for (const name of Object.keys(examples)) select.append(element("option", { value: name }, name));
  select.addEventListener("change", () => {
    if (select.value) specBox.value = JSON.stringify(examples[select.value], null, 2);
  });
}

document.getElementById("upload").addEventListener("change", async (event) => {
  const file = event.target.files[0];
  if (file) specBox.value = await file.text();
});

function clearErrors() {
  form.querySelectorAll("[data-error-for]").forEach((box) => { box.textContent = ""; });
  form.querySelectorAll(".invalid").forEach((input) => input.classList.remove("invalid"));
}

// Shows `message` at the field the API named: the exact field when the form has it, else the
// nearest enclosing one (`spec.elements.ring.cross_section.radius` goes to the spec box).
function showFieldError(field, message) {
  const boxes = [...form.querySelectorAll("[data-error-for]")];
  let name = field;
  for (;;) {
    const box = boxes.find((b) => b.dataset.errorFor === name);
    if (box) {
      box.textContent += `${box.textContent ? "\n" : ""}${field ? `${field}: ` : ""}${message}`;
      const input = form.querySelector(`[data-field="${name}"]`);
      if (input) input.classList.add("invalid");
      return;
    }
    name = name.includes(".") ? name.slice(0, name.lastIndexOf(".")) : "";
  }
}

function sampling() {
  const spaces = [];
  if (document.getElementById("space-stretch").checked) spaces.push("stretch");
  if (document.getElementById("space-bend").checked) spaces.push("bend");
  return {
    directions: Number(document.getElementById("directions").value),
    levels: Number(document.getElementById("levels").value),
    spaces,
  };
}

form.addEventListener("submit", async (event) => {
  event.preventDefault();
  clearErrors();
  let spec;
  try {
    spec = JSON.parse(specBox.value);
  } catch (error) {
    showFieldError("spec", `not JSON: ${error.message}`);
    return;
  }
  const headers = { "Content-Type": "application/json", Accept: "application/json" };
  const token = document.getElementById("token").value.trim();
  if (token) headers.Authorization = `Bearer ${token}`;
  const reply = await fetch("/v1/materials", {
    method: "POST",
    headers,
    body: JSON.stringify({ spec, sampling: sampling() }),
  });
  const body = await reply.json().catch(() => null);
  if (reply.ok) {
    location.assign(`/materials/${body.id}`);
    return;
  }
  const error = body?.error;
  if (!error) { showFieldError("", `HTTP ${reply.status}`); return; }
  const problems = error.details?.length ? error.details : [{ field: error.field || "", message: error.message }];
  for (const problem of problems) showFieldError(problem.field || "", problem.message);
});

loadExamples();
