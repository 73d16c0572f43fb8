// tireopt dashboard — sign-in, job list, live job page, submit form, tires.
//
// Built on the public REST API (/v1/...) and the job event stream only. The API key lives in
// sessionStorage and goes out as "Authorization: Bearer" on every request, the event stream
// included (read with fetch, not EventSource, so the key is never put into a URL).
// Units: the API is SI; angles are shown in degrees where labelled so.
(() => {
"use strict";

const { h, buildJobForm, showServerErrors } = window.tireoptForms;
const { chart } = window.tireoptCharts;
const KEY = "tireopt.apiKey";
const TERMINAL = new Set(["COMPLETED", "FAILED", "CANCELLED"]);
const DEG = 180 / Math.PI;
const view = () => document.getElementById("view");
let pageAbort = null;  // aborts the current page's stream and timers on navigation

// ---------------------------------------------------------------------------- API client
class ApiError extends Error {
  constructor(status, body) {
    const d = body && body.detail;
    super(typeof d === "string" ? d : Array.isArray(d) ? d.map((x) => x.msg).join("; ") : `HTTP ${status}`);
    this.status = status; this.body = body;
  }
}

async function api(path, opts = {}) {
  const headers = { Authorization: `Bearer ${sessionStorage.getItem(KEY) || ""}`, ...(opts.headers || {}) };
  if (opts.json !== undefined) headers["Content-Type"] = "application/json";
  const r = await fetch(path, { method: opts.method || "GET", headers, signal: opts.signal,
    body: opts.json !== undefined ? JSON.stringify(opts.json) : undefined });
  if (r.status === 401) { signOut("Your API key was not accepted: sign in again."); throw new ApiError(401, null); }
  if (!r.ok) { let body = null; try { body = await r.json(); } catch (_) { /* not JSON */ } throw new ApiError(r.status, body); }
  if (opts.raw) return r;
  return r.status === 204 ? null : r.json();
}

// Server-Sent Events over fetch: onEvent(kind, data, id) per event; resumes after the last id.
async function stream(path, onEvent, signal) {
  let last = 0;
  while (!signal.aborted) {
    let r;
    try {
      r = await fetch(`${path}?after=${last}`, { signal,
        headers: { Authorization: `Bearer ${sessionStorage.getItem(KEY) || ""}`, Accept: "text/event-stream" } });
    } catch (_) { if (signal.aborted) return; await sleep(1000); continue; }
    if (!r.ok) return;
    const reader = r.body.pipeThrough(new TextDecoderStream()).getReader();
    let buf = "";
    try {
      for (;;) {
        const { value, done } = await reader.read();
        if (done) return;  // the server ends the stream when the job has ended
        buf += value.replace(/\r\n/g, "\n");
        let cut;
        while ((cut = buf.indexOf("\n\n")) >= 0) {
          const block = buf.slice(0, cut); buf = buf.slice(cut + 2);
          let kind = "message", data = "", id = null;
          for (const line of block.split("\n")) {
            if (line.startsWith("event:")) kind = line.slice(6).trim();
            else if (line.startsWith("data:")) data += line.slice(5).trim();
            else if (line.startsWith("id:")) id = line.slice(3).trim();
          }
          if (id !== null) last = Number(id);
          if (data) onEvent(kind, JSON.parse(data), id);
        }
      }
    } catch (_) { if (signal.aborted) return; await sleep(1000); }
  }
}

const sleep = (ms) => new Promise((res) => setTimeout(res, ms));

async function download(path, filename) {
  const r = await api(path, { raw: true });
  const url = URL.createObjectURL(await r.blob());
  const a = h("a", { href: url, download: filename });
  document.body.append(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

// ---------------------------------------------------------------------------- formatting
const fmt = (v, digits = 4) => (v === null || v === undefined || !Number.isFinite(v) ? "–" : Number(v.toPrecision(digits)).toString());
function age(iso) {
  const s = Math.max(0, (Date.now() - Date.parse(iso)) / 1000);
  if (s < 90) return `${Math.round(s)} s`;
  if (s < 5400) return `${Math.round(s / 60)} min`;
  if (s < 172800) return `${Math.round(s / 3600)} h`;
  return `${Math.round(s / 86400)} d`;
}
const statusBadge = (s) => h("span", { class: `badge ${s.toLowerCase()}`, "data-status": s }, s);

// ---------------------------------------------------------------------------- sign-in
function signOut(message) {
  sessionStorage.removeItem(KEY);
  location.hash = "#/login";
  if (message) setTimeout(() => flash(message), 0);
}

function flash(text) {
  const f = document.getElementById("flash");
  f.textContent = text; f.hidden = !text;
}

function loginPage() {
  const input = h("input", { id: "api-key", type: "password", autocomplete: "off", placeholder: "tk_…", size: 40 });
  const msg = h("div", { class: "field-error", id: "login-error", hidden: true });
  const form = h("form", { id: "login-form" },
    h("h2", {}, "Sign in"),
    h("p", {}, "Your API key (from ", h("code", {}, "tireopt keys create --user NAME"), "). It is kept in this tab's session storage only."),
    input, " ", h("button", { type: "submit" }, "Sign in"), msg);
  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const key = input.value.trim();
    let r;
    try { r = await fetch("/v1/jobs?limit=1", { headers: { Authorization: `Bearer ${key}` } }); }
    catch (e) { msg.hidden = false; msg.textContent = `server not reachable: ${e.message}`; return; }
    if (r.ok) { sessionStorage.setItem(KEY, key); location.hash = "#/jobs"; if (location.hash === "#/jobs") route(); return; }
    msg.hidden = false;
    msg.textContent = r.status === 401 ? "invalid API key" : `HTTP ${r.status}`;
  });
  view().replaceChildren(form);
  input.focus();
}

// ---------------------------------------------------------------------------- job list
async function jobsPage(signal) {
  const status = h("select", { id: "filter-status" }, ["", "QUEUED", "RUNNING", "CANCELLING", "COMPLETED", "FAILED", "CANCELLED"]
    .map((s) => h("option", { value: s }, s || "any status")));
  const text = h("input", { id: "filter-name", placeholder: "name contains…" });
  const body = h("tbody", { id: "job-rows" });
  const draw = async () => {
    const q = status.value ? `&status=${status.value}` : "";
    const jobs = await api(`/v1/jobs?limit=200${q}`, { signal });
    const needle = text.value.trim().toLowerCase();
    body.replaceChildren(...jobs.filter((j) => !needle || (j.name || "").toLowerCase().includes(needle)).map((j) => {
      const total = j.max_generations || 1;
      const frac = TERMINAL.has(j.status) && j.status === "COMPLETED" ? 1 : Math.min(1, j.generations / total);
      return h("tr", { "data-job-id": j.id },
        h("td", {}, h("a", { href: `#/jobs/${j.id}` }, j.name || j.id)),
        h("td", {}, statusBadge(j.status)),
        h("td", {}, h("progress", { max: 1, value: frac }), ` ${j.generations}/${total}`),
        h("td", { class: "num" }, j.best_error === null ? "–" : `${fmt(j.best_error, 3)} %`),
        h("td", { class: "num" }, j.evaluations),
        h("td", {}, age(j.created_at)));
    }));
  };
  status.addEventListener("change", draw);
  text.addEventListener("input", draw);
  view().replaceChildren(h("h2", {}, "Jobs"),
    h("div", { class: "filters" }, status, " ", text, " ", h("a", { href: "#/new", class: "button" }, "New job")),
    h("table", { class: "list" }, h("thead", {}, h("tr", {}, ...["job", "status", "progress", "best Err", "evaluations", "age"].map((x) => h("th", {}, x)))), body));
  await draw();
  const timer = setInterval(() => draw().catch(() => {}), 3000);
  signal.addEventListener("abort", () => clearInterval(timer));
}

// ---------------------------------------------------------------------------- job page
async function jobPage(id, signal) {
  const job = await api(`/v1/jobs/${id}?include=spec`, { signal });  // the spec once: polls leave it out
  const el = (i) => h("div", { id: i, class: "panel" });
  const head = h("div", { id: "job-head" });
  const panels = { conv: el("convergence-chart"), pop: el("population-chart"), scatter: el("scatter-chart"),
    omc: el("omc-table"), fy: el("fy-chart"), fx: el("fx-chart"), mz: el("mz-chart"), beta: el("ramp-chart"),
    dh: el("ramp-dh-chart") };
  const actions = h("div", { id: "job-actions" });
  const assisted = !!(job.spec.optimizer && job.spec.optimizer.surrogate);
  const surrogate = h("div", { id: "surrogate-panel", class: "panel" });
  view().replaceChildren(head, actions,
    h("h3", {}, "Convergence"), h("div", { class: "grid" }, panels.conv, panels.pop, panels.scatter),
    ...(assisted ? [h("h3", {}, "Meta-model (surrogate-assisted)"), surrogate] : []),
    h("h3", {}, "OMC: target vs best so far"), panels.omc,
    h("h3", {}, "Best tire vs base tire (pure slip, γ = 0, ISO-W)"), h("div", { class: "grid" }, panels.fy, panels.fx, panels.mz),
    h("h3", {}, "Ramp steer (ISO 8855)"), h("div", { class: "grid" }, panels.beta, panels.dh));
  const points = { x: [], y: [] };
  const seen = new Set();

  const drawHead = (j) => {
    head.replaceChildren(h("h2", {}, j.name || j.id, " ", statusBadge(j.status)),
      h("p", { class: "muted" }, `id ${j.id} · seed ${j.seed} · ${j.generations} generations · ${j.evaluations} evaluations · best Err `,
        h("strong", { id: "best-error" }, j.best_error === null ? "–" : `${fmt(j.best_error, 4)} %`),
        j.error_message ? h("span", { class: "field-error" }, ` ${j.error_message}`) : null));
    // the buttons are made once (a click must not land on a button being replaced)
    if (!actions.childElementCount) {
      const btn = (text, idn, fn) => h("button", { type: "button", id: idn, onclick: fn }, text);
      actions.append(
        btn("Cancel", "cancel-job", async () => { await api(`/v1/jobs/${id}/cancel`, { method: "POST" }); refresh(); }),
        btn("Result .tir", "download-tir", () => download(`/v1/jobs/${id}/result.tir`, `${id}.tir`)),
        btn("Result JSON", "download-json", () => download(`/v1/jobs/${id}/result`, `${id}.json`)),
        btn("Report", "download-report", () => download(`/v1/jobs/${id}/report`, `${id}-report.html`)));
    }
    const done = j.status === "COMPLETED";
    actions.querySelector("#cancel-job").disabled = TERMINAL.has(j.status) || j.status === "CANCELLING";
    actions.querySelector("#download-tir").disabled = !done;
    actions.querySelector("#download-json").disabled = !TERMINAL.has(j.status);
    actions.querySelector("#download-report").disabled = !done;
  };

  const drawConvergence = (gens) => {
    const ev = gens.filter((g) => g.best_error !== null);
    const n = ev.map((g) => g.number);
    // composite strategies (auto, ga+lsq): the best of each phase's generations as points,
    // so the hand-over and every least-squares start are visible (ADR 0019)
    const phases = [...new Set(ev.map((g) => g.phase).filter((p) => p))];
    const byPhase = phases.map((p) => {
      const sel = ev.filter((g) => g.phase === p);
      return { name: `best (${p})`, kind: "points", x: sel.map((g) => g.number), y: sel.map((g) => g.best_error) };
    });
    chart(panels.conv, { title: "Err per generation", xlabel: "generation", ylabel: "Err [%]", logY: true, series: [
      { name: "best", x: n, y: ev.map((g) => g.best_error) },
      { name: "median", x: n, y: ev.map((g) => g.median_error), dash: "5 3" }, ...byPhase] });
    chart(panels.pop, { title: "Population and mutation rate", xlabel: "generation", ylabel: "size / rate × 100", series: [
      { name: "population", x: gens.map((g) => g.number), y: gens.map((g) => g.size) },
      { name: "mutation × 100", x: ev.map((g) => g.number), y: ev.map((g) => (g.mutation_rate === null ? null : 100 * g.mutation_rate)), dash: "5 3" }] });
  };
  // per generation: what the simulator ran and what the meta-model stood in for (ADR 0013)
  const drawSurrogate = (gens) => {
    if (!assisted) return;
    const label = (g) => g.mode || g.phase;
    surrogate.replaceChildren(h("table", { class: "list", id: "surrogate-table" },
      h("thead", {}, h("tr", {}, ...["generation", "mode", "simulated in full", "partially", "only modelled", "Kendall τ"].map((x) => h("th", {}, x)))),
      h("tbody", {}, gens.filter((g) => g.surrogate).map((g) => h("tr", { "data-generation": g.number, "data-mode": label(g.surrogate) },
        h("td", { class: "num" }, String(g.number)), h("td", {}, label(g.surrogate)),
        h("td", { class: "num" }, String(g.surrogate.full ?? 0)), h("td", { class: "num" }, String(g.surrogate.partial ?? 0)),
        h("td", { class: "num" }, String(g.surrogate.modeled ?? 0)),
        h("td", { class: "num" }, g.surrogate.tau === undefined || g.surrogate.tau === null ? "–" : fmt(g.surrogate.tau, 3)))))));
  };
  const drawScatter = () => chart(panels.scatter, { title: "Every individual", xlabel: "generation", ylabel: "Err [%]", logY: true,
    series: [{ name: "individuals", kind: "points", x: points.x, y: points.y }] });

  const drawOmc = (best, kind) => {
    if (kind && kind !== "optimize") {
      panels.omc.replaceChildren(h("p", { class: "muted", id: "study-note" },
        `a ${kind} study has no targets: its analysis is in the result JSON (GET /v1/jobs/${id}/result, "analysis")`));
      return;
    }
    const rows = best.omc_table || [];
    const top = Math.max(1e-9, ...rows.map((r) => r.error || 0));
    panels.omc.replaceChildren(rows.length ? h("table", { class: "list" },
      h("thead", {}, h("tr", {}, ...["OMC", "target (SI)", "best", "error term", ""].map((x) => h("th", {}, x)))),
      h("tbody", {}, rows.map((r) => h("tr", { "data-omc": r.omc },
        h("td", {}, r.omc), h("td", { class: "num" }, fmt(r.target)), h("td", { class: "num" }, fmt(r.value)),
        h("td", { class: "num" }, r.error === null ? "–" : `${fmt(r.error, 3)} %`),
        h("td", {}, h("div", { class: "bar", style: null, "data-width": r.error === null ? 0 : r.error / top },
          h("div", { class: "bar-fill" })))))))
      : h("p", { class: "muted" }, "no evaluated individual yet"));
    for (const b of panels.omc.querySelectorAll(".bar")) b.firstChild.style.width = `${100 * Number(b.dataset.width)}%`;
  };

  const drawCurves = (c) => {
    const names = Object.keys(c.tires);
    const dash = { base: "4 3", target: "1 3", best: "none" };
    const curve = (key, xs, scale) => names.flatMap((n) => c.tires[n][key].map((row, j) => ({
      name: `${n}, Fz=${Math.round(c.tires[n].loads[j])} N`, x: c.tires[n][xs], y: row.map((v) => (v === null ? null : v * scale)),
      dash: dash[n] || "none" })));
    chart(panels.fy, { title: "F_y(α)", xlabel: "slip angle α [deg]", ylabel: "F_y [N]", series: curve("fy", "alpha_deg", 1) });
    chart(panels.fx, { title: "F_x(κ)", xlabel: "slip ratio κ [-]", ylabel: "F_x [N]", series: curve("fx", "kappa", 1) });
    chart(panels.mz, { title: "M_z(α)", xlabel: "slip angle α [deg]", ylabel: "M_z [N m]", series: curve("mz", "alpha_deg", 1) });
    const ramp = (key) => Object.keys(c.ramp_steer).map((n) => ({ name: n, x: c.ramp_steer[n].ay, y: c.ramp_steer[n][key].map((v) => v * DEG), dash: dash[n] || "none" }));
    chart(panels.beta, { title: "β vs a_y", xlabel: "a_y [m/s²]", ylabel: "side-slip β [deg]", series: ramp("beta") });
    chart(panels.dh, { title: "δ_H vs a_y", xlabel: "a_y [m/s²]", ylabel: "steering-wheel angle δ_H [deg]", series: ramp("delta_h") });
  };

  let busy = false, again = false, curvesFor;
  const refresh = async () => {
    if (busy) { again = true; return; }
    busy = true;
    try {
      do {
        again = false;
        const [j, gens, best] = await Promise.all([api(`/v1/jobs/${id}`, { signal }), api(`/v1/jobs/${id}/generations`, { signal }),
          api(`/v1/jobs/${id}/best`, { signal })]);
        drawHead(j); drawConvergence(gens); drawSurrogate(gens); drawOmc(best, job.spec.kind);
        const bestId = best.individual ? best.individual.id : null;
        if (job.spec.kind === undefined || job.spec.kind === "optimize") {
          if (bestId !== curvesFor || curvesFor === undefined) { curvesFor = bestId; drawCurves(await api(`/v1/jobs/${id}/curves`, { signal })); }
        }
      } while (again && !signal.aborted);
    } finally { busy = false; }
  };

  // every individual evaluated so far, then the live stream
  const gens = await api(`/v1/jobs/${id}/generations`, { signal });
  for (const g of gens) {
    for (let off = 0; ; off += 1000) {
      const inds = await api(`/v1/jobs/${id}/generations/${g.number}/individuals?limit=1000&offset=${off}`, { signal });
      for (const i of inds) if (i.error !== null && !seen.has(i.id)) { seen.add(i.id); points.x.push(i.generation); points.y.push(i.error); }
      if (inds.length < 1000) break;
    }
  }
  drawScatter();
  await refresh();
  let pendingScatter = false;
  stream(`/v1/jobs/${id}/stream`, (kind, data) => {
    if (kind === "individual" && data.error !== null && !seen.has(data.id)) {
      seen.add(data.id); points.x.push(data.generation); points.y.push(data.error);
      if (!pendingScatter) { pendingScatter = true; setTimeout(() => { pendingScatter = false; drawScatter(); }, 250); }
    } else if (kind === "generation" || kind === "status") {
      refresh().catch(() => {});
    }
  }, signal).then(() => { if (!signal.aborted) refresh().catch(() => {}); });
}

// ---------------------------------------------------------------------------- new job
async function newJobPage(signal) {
  const [cvs, omc, maneuvers, optimizers, tires] = await Promise.all(
    ["/v1/catalog/cvs", "/v1/catalog/omc", "/v1/catalog/maneuvers", "/v1/catalog/optimizers", "/v1/tires"].map((p) => api(p, { signal })));
  const root = h("div", {});
  view().replaceChildren(h("h2", {}, "New job"), root);
  buildJobForm(root, { cvs, omc, maneuvers, optimizers }, tires, async (form, spec) => {
    try {
      const file = form.elements.base_tire_file.files[0];
      if (file) {
        const t = await api("/v1/tires", { method: "POST", json: { name: file.name, tir: await file.text() } });
        spec.base_tire = { tire_id: t.id };
      }
      const job = await api("/v1/jobs", { method: "POST", json: spec });
      location.hash = `#/jobs/${job.id}`;
    } catch (e) {
      if (e.status && e.status !== 401) showServerErrors(form, e.status, e.body);
      else throw e;
    }
  });
}

// ---------------------------------------------------------------------------- tires
async function tiresPage(signal, compare) {
  const tires = await api("/v1/tires", { signal });
  const file = h("input", { type: "file", id: "tire-file", accept: ".tir" });
  const upErr = h("div", { class: "field-error", id: "upload-error", hidden: true });
  const upload = h("form", { id: "tire-upload" }, file, " ", h("button", { type: "submit" }, "Upload .tir"), upErr);
  upload.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    upErr.hidden = true;
    const f = file.files[0];
    if (!f) { upErr.hidden = false; upErr.textContent = "choose a .tir file"; return; }
    try {
      const t = await api("/v1/tires", { method: "POST", json: { name: f.name, tir: await f.text() } });
      location.hash = `#/tires/${t.id}`;
    } catch (e) { upErr.hidden = false; upErr.textContent = e.message; }
  });
  const pick = (idn, sel) => h("select", { id: idn }, h("option", { value: "" }, "–"),
    tires.map((t) => h("option", { value: t.id, selected: t.id === sel }, `${t.name} (MF ${t.mf_version})`)));
  const a = pick("compare-a", compare[0]), b = pick("compare-b", compare[1]);
  const go = () => { const ids = [a.value, b.value].filter(Boolean); if (ids.length) location.hash = `#/tires/${ids.join(",")}`; };
  a.addEventListener("change", go); b.addEventListener("change", go);
  const detail = h("div", { id: "tire-detail" });
  view().replaceChildren(h("h2", {}, "Tires"), upload,
    h("table", { class: "list", id: "tire-list" }, h("thead", {}, h("tr", {}, h("th", {}, "name"), h("th", {}, "MF"), h("th", {}, "uploaded"))),
      h("tbody", {}, tires.map((t) => h("tr", { "data-tire-id": t.id }, h("td", {}, h("a", { href: `#/tires/${t.id}` }, t.name)),
        h("td", {}, t.mf_version), h("td", {}, age(t.created_at)))))),
    h("p", {}, "Show / compare: ", a, " vs ", b), detail);
  const ids = compare.filter(Boolean);
  if (!ids.length) return;
  const got = await Promise.all(ids.map(async (i) => ({ tire: await api(`/v1/tires/${i}`, { signal }),
    cvs: await api(`/v1/tires/${i}/cvs`, { signal }), curves: await api(`/v1/tires/${i}/curves`, { signal }) })));
  const names = got.map((g) => g.tire.name);
  const cvRows = got[0].cvs.map((c, k) => h("tr", { "data-cv": c.name }, h("td", {}, c.name),
    ...got.map((g) => h("td", { class: "num" }, fmt(g.cvs.find((x) => x.name === c.name)?.value ?? null))), h("td", {}, c.unit)));
  const panels = ["tire-fy", "tire-fx", "tire-mz"].map((i) => h("div", { id: i, class: "panel" }));
  detail.replaceChildren(h("h3", {}, names.join(" vs ")), h("div", { class: "grid" }, ...panels),
    h("h3", {}, "Characteristic values (SI)"),
    h("table", { class: "list", id: "cv-table" }, h("thead", {}, h("tr", {}, h("th", {}, "CV"), ...names.map((n) => h("th", {}, n)), h("th", {}, "unit"))),
      h("tbody", {}, cvRows)));
  const dash = ["none", "5 3"];
  const curve = (key, xs) => got.flatMap((g, t) => g.curves[key].map((row, j) => ({
    name: `${g.tire.name}, Fz=${Math.round(g.curves.loads[j])} N`, x: g.curves[xs], y: row, dash: dash[t] })));
  chart(panels[0], { title: "F_y(α)", xlabel: "slip angle α [deg]", ylabel: "F_y [N]", series: curve("fy", "alpha_deg") });
  chart(panels[1], { title: "F_x(κ)", xlabel: "slip ratio κ [-]", ylabel: "F_x [N]", series: curve("fx", "kappa") });
  chart(panels[2], { title: "M_z(α)", xlabel: "slip angle α [deg]", ylabel: "M_z [N m]", series: curve("mz", "alpha_deg") });
}

// ---------------------------------------------------------------------------- router
async function route() {
  if (pageAbort) pageAbort.abort();
  pageAbort = new AbortController();
  const signal = pageAbort.signal;
  flash("");
  const hash = location.hash || "#/jobs";
  const signedIn = !!sessionStorage.getItem(KEY);
  document.getElementById("nav").hidden = !signedIn;
  if (!signedIn || hash === "#/login") return loginPage();
  const [, page, arg] = hash.split("/");
  view().replaceChildren(h("p", { class: "muted", id: "loading" }, "loading…"));  // no stale page
  try {
    if (page === "jobs" && arg) await jobPage(arg, signal);
    else if (page === "new") await newJobPage(signal);
    else if (page === "tires") await tiresPage(signal, (arg || "").split(",").slice(0, 2));
    else await jobsPage(signal);
  } catch (e) {
    if (signal.aborted || e.name === "AbortError") return;
    if (e.status === 401) return;
    view().replaceChildren(h("p", { class: "field-error", id: "page-error" }, e.message));
  }
}

document.getElementById("sign-out").addEventListener("click", () => signOut());
window.addEventListener("hashchange", route);
route();
})();
