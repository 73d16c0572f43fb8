// tireopt dashboard — the job submit form: built from the catalogues, validated in the
// browser the way the server validates (types, required fields, lb < ub, setting limits,
// pop_min <= pop0, each target's maneuver in the set), and the server's 4xx messages shown
// next to the field they name (the `loc` of FastAPI's 422 body).
(() => {
"use strict";

function h(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === null || v === undefined || v === false) continue;
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (v === true) e.setAttribute(k, "");
    else e.setAttribute(k, String(v));
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

// "design_variables[2].lb" / ["body", "design_variables", 2, "lb"] -> "design_variables.2.lb"
function locKey(loc) {
  const parts = (Array.isArray(loc) ? loc : String(loc).split("."))
    .flatMap((p) => String(p).split(/[[\].]+/).filter((x) => x !== ""));
  if (parts[0] === "body") parts.shift();
  return parts.join(".");
}

// The element showing errors of `key`: the longest registered prefix of it.
function errorSlot(form, key) {
  let k = key;
  while (true) {
    const slot = form.querySelector(`[data-error-for="${CSS.escape(k)}"]`);
    if (slot) return slot;
    if (!k.includes(".")) return form.querySelector('[data-error-for=""]');
    k = k.slice(0, k.lastIndexOf("."));
  }
}

function clearErrors(form) {
  for (const s of form.querySelectorAll("[data-error-for]")) { s.textContent = ""; s.hidden = true; }
  for (const e of form.querySelectorAll(".invalid")) e.classList.remove("invalid");
}

function showError(form, key, msg, source) {
  const slot = errorSlot(form, key);
  slot.hidden = false;
  slot.dataset.source = source;
  slot.textContent = slot.textContent ? `${slot.textContent}; ${msg}` : msg;
  const field = form.querySelector(`[data-loc="${CSS.escape(key)}"]`);
  if (field) field.classList.add("invalid");
}

function errSlot(key) { return h("div", { class: "field-error", "data-error-for": key, hidden: true }); }

function numberOrNull(input) {
  const raw = input.value.trim();
  return raw === "" ? null : Number(raw);
}

// ---------------------------------------------------------------------------- building
function buildJobForm(root, cat, tires, onSubmit) {
  const maneuverOf = Object.fromEntries(cat.omc.map((o) => [o.name, o.maneuver]));
  const cvByName = Object.fromEntries(cat.cvs.map((c) => [c.name, c]));
  const form = h("form", { id: "job-form", novalidate: true });
  const tireOptions = () => tires.map((t) => h("option", { value: t.id }, `${t.name} (MF ${t.mf_version})`));

  // name, base tire
  form.append(
    h("label", {}, "Job name ", h("input", { name: "name", "data-loc": "name", maxlength: 200 })),
    errSlot("name"),
    h("fieldset", {}, h("legend", {}, "Base tire"),
      h("select", { name: "base_tire", "data-loc": "base_tire" }, tireOptions()),
      " or upload ", h("input", { type: "file", name: "base_tire_file", accept: ".tir" }),
      errSlot("base_tire")),
  );

  // maneuvers
  const man = h("fieldset", { id: "maneuvers" }, h("legend", {}, "Maneuvers"));
  for (const m of cat.maneuvers) {
    man.append(h("label", { class: "check", title: m.standard },
      h("input", { type: "checkbox", name: "maneuver", value: m.name,
        checked: m.name === "ramp_steer" || m.name === "step_steer" }), ` ${m.title}`));
  }
  man.append(errSlot("maneuvers"));
  form.append(man);

  // targets
  const targetRows = h("tbody", { id: "target-rows" });
  const omcSelect = (value) => h("select", { class: "t-omc" },
    cat.omc.map((o) => h("option", { value: o.name, selected: o.name === value }, `${o.name} [${o.unit}]`)));
  const addTarget = (omc, value) => {
    const i = targetRows.children.length;
    targetRows.append(h("tr", { "data-loc": `targets.${i}` },
      h("td", {}, omcSelect(omc)),
      h("td", {}, h("input", { class: "t-value", "data-loc": `targets.${i}.value`, value: value ?? "" })),
      h("td", {}, h("input", { class: "t-weight", "data-loc": `targets.${i}.weight`, value: "1" })),
      h("td", {}, h("button", { type: "button", class: "small", onclick: (ev) => ev.target.closest("tr").remove() }, "×")),
      h("td", {}, errSlot(`targets.${i}`))));
  };
  const mode = (v, text, checked) => h("label", { class: "check" },
    h("input", { type: "radio", name: "target_mode", value: v, checked }), ` ${text}`);
  form.append(h("fieldset", { id: "targets" }, h("legend", {}, "OMC targets"),
    mode("typed", "typed in", true), mode("tire", "from this tire: ", false),
    h("select", { name: "target_tire", "data-loc": "targets_from_tire.tire" }, tireOptions()),
    errSlot("targets_from_tire"),
    h("table", { class: "rows" }, h("thead", {}, h("tr", {}, h("th", {}, "OMC"), h("th", {}, "target (SI)"),
      h("th", {}, "weight"), h("th", {}), h("th", {}))), targetRows),
    h("button", { type: "button", class: "small", id: "add-target", onclick: () => addTarget("ay_max", "") }, "+ target"),
    errSlot("targets")));
  addTarget("ay_max", "");

  // design variables
  const dvRows = h("tbody", { id: "dv-rows" });
  const addDV = (name) => {
    const i = dvRows.children.length;
    const c = cvByName[name];
    const sel = h("select", { class: "dv-cv" }, cat.cvs.map((x) => h("option", { value: x.name, selected: x.name === name }, x.name)));
    const lb = h("input", { class: "dv-lb", "data-loc": `design_variables.${i}.lb`, value: c.default_bounds[0] });
    const ub = h("input", { class: "dv-ub", "data-loc": `design_variables.${i}.ub`, value: c.default_bounds[1] });
    const unit = h("td", { class: "unit" }, c.unit);
    sel.addEventListener("change", () => {
      const d = cvByName[sel.value];
      lb.value = d.default_bounds[0]; ub.value = d.default_bounds[1]; unit.textContent = d.unit;
    });
    dvRows.append(h("tr", { "data-loc": `design_variables.${i}` },
      h("td", {}, sel), h("td", {}, lb), h("td", {}, ub), unit,
      h("td", {}, h("button", { type: "button", class: "small", onclick: (ev) => ev.target.closest("tr").remove() }, "×")),
      h("td", {}, errSlot(`design_variables.${i}`))));
  };
  form.append(h("fieldset", { id: "design-variables" }, h("legend", {}, "Design variables (bounds prefilled from the catalogue)"),
    h("table", { class: "rows" }, h("thead", {}, h("tr", {}, h("th", {}, "CV"), h("th", {}, "lb"), h("th", {}, "ub"),
      h("th", {}, "unit"), h("th", {}), h("th", {}))), dvRows),
    h("button", { type: "button", class: "small", id: "add-dv", onclick: () => addDV(cat.cvs[0].name) }, "+ design variable"),
    errSlot("design_variables")));
  for (const n of ["ky_nom", "mu_y_nom", "alpha_peak_norm"]) if (cvByName[n]) addDV(n);

  // optimizer
  const strategies = Object.fromEntries(cat.optimizers.map((o) => [o.strategy, o]));
  const settingsBox = h("div", { id: "settings" });
  const strategy = h("select", { name: "strategy", "data-loc": "optimizer.strategy" },
    cat.optimizers.map((o) => h("option", { value: o.strategy }, o.title)));
  const drawSettings = () => {
    settingsBox.replaceChildren();
    for (const s of strategies[strategy.value].settings) {
      if (!["integer", "number", "string"].includes(s.type)) continue;
      const loc = `optimizer.settings.${s.name}`;
      const input = s.choices
        ? h("select", { name: s.name, "data-loc": loc }, s.choices.map((c) => h("option", { value: c, selected: c === s.default }, c)))
        : h("input", { name: s.name, "data-loc": loc, value: s.default ?? "", placeholder: s.default === null ? "none" : "" });
      input.dataset.type = s.type;
      settingsBox.append(h("label", { class: "setting", title: s.description }, `${s.name} `, input), errSlot(loc));
    }
  };
  strategy.addEventListener("change", drawSettings);
  drawSettings();
  form.append(h("fieldset", { id: "optimizer" }, h("legend", {}, "Optimizer (the method's defaults)"),
    strategy, errSlot("optimizer"), settingsBox,
    h("label", {}, "seed ", h("input", { name: "seed", "data-loc": "seed", value: "0" })), errSlot("seed")));

  form.append(errSlot(""), h("button", { type: "submit", id: "submit-job" }, "Submit job"));
  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    clearErrors(form);
    const { spec, errors } = readForm(form, cat, strategies, maneuverOf, cvByName);
    for (const [k, m] of errors) showError(form, k, m, "client");
    if (errors.length) return;
    await onSubmit(form, spec);
  });
  root.replaceChildren(form);
  return form;
}

// ---------------------------------------------------------------------------- reading + checks
// Rows may have been removed: number them again so each row's loc is its index in the spec.
function renumber(form, tbodyId, prefix) {
  [...form.querySelectorAll(`#${tbodyId} tr`)].forEach((r, i) => {
    for (const e of [r, ...r.querySelectorAll("[data-loc], [data-error-for]")]) {
      for (const a of ["data-loc", "data-error-for"]) {
        const v = e.getAttribute(a);
        if (v !== null && v.startsWith(prefix + ".")) {
          e.setAttribute(a, v.replace(new RegExp(`^${prefix}\\.\\d+`), `${prefix}.${i}`));
        }
      }
    }
  });
}

function readForm(form, cat, strategies, maneuverOf, cvByName) {
  renumber(form, "target-rows", "targets");
  renumber(form, "dv-rows", "design_variables");
  const errors = [];
  const err = (k, m) => errors.push([k, m]);
  const spec = {};
  const name = form.elements.name.value.trim();
  if (name) spec.name = name;
  const baseId = form.elements.base_tire.value;
  if (!baseId && !(form.elements.base_tire_file.files || []).length) err("base_tire", "pick or upload a base tire");
  spec.base_tire = { tire_id: baseId };
  const maneuvers = [...form.querySelectorAll('input[name="maneuver"]:checked')].map((e) => e.value);
  if (!maneuvers.length) err("maneuvers", "pick at least one maneuver");
  spec.maneuvers = maneuvers.map((n) => ({ name: n }));
  if (form.querySelector('input[name="target_mode"]:checked').value === "tire") {
    const t = form.elements.target_tire.value;
    if (!t) err("targets_from_tire", "pick the tire whose OMC are the targets");
    spec.targets_from_tire = { tire: { tire_id: t } };
  } else {
    const rows = [...form.querySelectorAll("#target-rows tr")];
    if (!rows.length) err("targets", "add at least one target");
    spec.targets = rows.map((r, i) => {
      const omc = r.querySelector(".t-omc").value;
      const value = numberOrNull(r.querySelector(".t-value"));
      const weight = numberOrNull(r.querySelector(".t-weight"));
      if (value === null || !Number.isFinite(value)) err(`targets.${i}.value`, `${omc}: the target value must be a number`);
      if (weight === null || !Number.isFinite(weight) || weight < 0) err(`targets.${i}.weight`, `${omc}: the weight must be a number >= 0`);
      if (!maneuvers.includes(maneuverOf[omc])) err(`targets.${i}`, `omc '${omc}' needs maneuver '${maneuverOf[omc]}', which is not in the set`);
      return { omc, value, weight };
    });
  }
  const seen = new Set();
  spec.design_variables = [...form.querySelectorAll("#dv-rows tr")].map((r, i) => {
    const cv = r.querySelector(".dv-cv").value;
    const lb = numberOrNull(r.querySelector(".dv-lb"));
    const ub = numberOrNull(r.querySelector(".dv-ub"));
    if (seen.has(cv)) err(`design_variables.${i}`, `${cv}: listed twice`);
    seen.add(cv);
    if (lb !== null && !Number.isFinite(lb)) err(`design_variables.${i}.lb`, `${cv}: lb must be a number`);
    if (ub !== null && !Number.isFinite(ub)) err(`design_variables.${i}.ub`, `${cv}: ub must be a number`);
    const l = lb ?? cvByName[cv].default_bounds[0], u = ub ?? cvByName[cv].default_bounds[1];
    if (Number.isFinite(l) && Number.isFinite(u) && !(l < u)) err(`design_variables.${i}`, `${cv}: lb must be < ub (got lb=${l}, ub=${u})`);
    const dv = { cv };
    if (lb !== null) dv.lb = lb;
    if (ub !== null) dv.ub = ub;
    return dv;
  });
  if (!spec.design_variables.length) err("design_variables", "add at least one design variable");
  const strat = strategies[form.elements.strategy.value];
  const settings = {};
  for (const s of strat.settings) {
    const input = form.querySelector(`[data-loc="optimizer.settings.${s.name}"]`);
    if (!input) continue;
    const raw = input.value.trim();
    const key = `optimizer.settings.${s.name}`;
    if (raw === "") continue;  // the default
    if (s.type === "string") { if (raw !== String(s.default)) settings[s.name] = raw; continue; }
    const v = Number(raw);
    if (!Number.isFinite(v) || (s.type === "integer" && !Number.isInteger(v))) { err(key, `${s.name}: expected ${s.type === "integer" ? "an integer" : "a number"}`); continue; }
    if (s.minimum !== null && v < s.minimum) err(key, `${s.name}: must be >= ${s.minimum}`);
    if (s.maximum !== null && v > s.maximum) err(key, `${s.name}: must be <= ${s.maximum}`);
    if (s.exclusive_minimum !== null && !(v > s.exclusive_minimum)) err(key, `${s.name}: must be > ${s.exclusive_minimum}`);
    if (s.exclusive_maximum !== null && !(v < s.exclusive_maximum)) err(key, `${s.name}: must be < ${s.exclusive_maximum}`);
    if (v !== s.default) settings[s.name] = v;
  }
  const pop0 = settings.pop0 ?? strat.settings.find((s) => s.name === "pop0")?.default;
  const popMin = settings.pop_min ?? strat.settings.find((s) => s.name === "pop_min")?.default;
  if (strat.strategy === "ga" && pop0 !== undefined && popMin !== undefined && popMin > pop0) {
    err("optimizer.settings.pop_min", `pop_min: ${popMin} must be <= pop0 (${pop0})`);
  }
  spec.optimizer = { strategy: strat.strategy, settings };
  const seed = Number(form.elements.seed.value.trim() || "0");
  if (!Number.isInteger(seed) || seed < 0 || seed > 2147483647) err("seed", "seed: an integer in [0, 2147483647]");
  spec.seed = seed;
  return { spec, errors };
}

// The server's 422 body -> messages next to the fields (true if any was shown).
function showServerErrors(form, status, body) {
  const details = Array.isArray(body?.detail) ? body.detail : [{ loc: [], msg: body?.detail || `HTTP ${status}` }];
  for (const d of details) showError(form, locKey(d.loc || []), d.msg, "server");
  return details.length > 0;
}

window.tireoptForms = { h, buildJobForm, showServerErrors, clearErrors, locKey };
})();
