/* deltarobot serve: the control panel of the live page. Every change re-simulates on the
 * server (POST /api/simulate) and re-draws the viewer; only the newest change is sent
 * while a request is in flight. window.drLive holds the measured round trips. */
(function () {
  "use strict";
  const panel = document.getElementById("dr-panel");
  const viewer = new DeltaViewer.Viewer(document.getElementById("dr-root"));
  const live = { roundTrips: [], last: null, simulations: 0, errors: 0, busy: false };
  window.drViewer = viewer;
  window.drLive = live;

  const el = DeltaViewer.el;

  async function api(path, body) {
    const init = body === undefined ? {} : { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) };
    const response = await fetch(path, init);
    let data;
    try { data = await response.json(); } catch (e) { data = { error: `${response.status} ${response.statusText}` }; }
    if (!response.ok) throw new Error(data.error || `${response.status} ${response.statusText}`);
    return data;
  }

  const fields = {
    scenario: el("select", { id: "dr-scenario" }),
    controller: el("select", { id: "dr-controller" }),
    trajectory: el("select", { id: "dr-trajectory" }),
    duration: el("input", { id: "dr-duration", type: "text", inputmode: "decimal" }),
  };
  const gainBox = el("div", { id: "dr-gains" });
  const folder = el("input", { id: "dr-folder", type: "text", placeholder: "empty: a new serve-<time>-… folder" });
  const status = el("div", { class: "dr-status", id: "dr-status", text: "starting…" });
  const error = el("div", { class: "dr-error", id: "dr-error", role: "alert" });
  const saved = el("div", { class: "dr-saved", id: "dr-saved" });
  const button = (id, text, cls) => el("button", { id, type: "button", class: "dr-button " + (cls || ""), text });
  const buttons = {
    simulate: button("dr-simulate", "Simulate", "dr-primary"),
    reset: button("dr-reset", "Reset gains"),
    save: button("dr-save", "Save run folder"),
    toml: button("dr-toml", "Download scenario TOML"),
  };
  const label = (text, node) => [el("label", { text, for: node.id }), node];
  panel.append(
    status,
    error,
    el("h3", { text: "Experiment" }),
    ...label("Scenario", fields.scenario),
    ...label("Controller", fields.controller),
    ...label("Trajectory", fields.trajectory),
    ...label("Duration [s]", fields.duration),
    el("h3", { text: "Gains", style: "margin-top:14px" }),
    gainBox,
    el("div", { class: "dr-actions" }, [buttons.simulate, buttons.reset]),
    el("h3", { text: "Save", style: "margin-top:14px" }),
    ...label("Run folder", folder),
    el("div", { class: "dr-actions" }, [buttons.save, buttons.toml]),
    saved
  );

  let gains = []; // [{spec, input, slider}]
  let edited = null;

  function fill(select, names, value) {
    select.replaceChildren(...names.map((n) => el("option", { value: n, text: n })));
    select.value = value;
  }

  const fmt = (v) => Number(v.toPrecision(4)).toString();

  function gainRow(spec) {
    const input = el("input", { type: "text", value: spec.text, id: "dr-gain-" + spec.key, "data-key": spec.key, spellcheck: "false" });
    const row = el("div", { class: "dr-gain-row" }, []);
    let slider = null;
    if (spec.min !== undefined) {
      const lo = Math.log(spec.min), hi = Math.log(spec.max);
      slider = el("input", { type: "range", min: "0", max: "1000", step: "1", "data-key": spec.key, "aria-label": spec.label });
      slider.value = String(Math.round((1000 * (Math.log(spec.value) - lo)) / (hi - lo)));
      slider.addEventListener("input", () => {
        input.value = fmt(Math.exp(lo + ((hi - lo) * Number(slider.value)) / 1000));
        edited = input;
        simulate();
      });
      input.addEventListener("change", () => {
        const v = Number(input.value);
        if (v > 0) slider.value = String(Math.round((1000 * (Math.log(v) - lo)) / (hi - lo)));
      });
      row.appendChild(slider);
    }
    input.addEventListener("change", () => { edited = input; simulate(); });
    row.appendChild(input);
    gainBox.appendChild(el("div", { class: "dr-gain" }, [el("label", { text: spec.label, for: input.id }), row]));
    return { spec, input, slider };
  }

  function selection() {
    const values = {};
    for (const g of gains) values[g.spec.key] = g.input.value;
    return {
      scenario: fields.scenario.value,
      controller: fields.controller.value,
      trajectory: fields.trajectory.value,
      duration: fields.duration.value,
      gains: values,
    };
  }

  function showError(e) {
    error.textContent = e ? String(e.message || e) : "";
    for (const g of gains) g.input.classList.toggle("dr-invalid", Boolean(e) && g.input === edited);
    fields.duration.classList.toggle("dr-invalid", Boolean(e) && edited === fields.duration);
  }

  async function loadForm(changed) {
    const body = { scenario: fields.scenario.value };
    if (changed !== "scenario") {
      body.controller = fields.controller.value;
      body.trajectory = fields.trajectory.value;
      body.duration = fields.duration.value;
    }
    try {
      const f = await api("/api/form", body);
      fields.controller.value = f.controller;
      fields.trajectory.value = f.trajectory || "";
      fields.duration.value = f.duration;
      document.getElementById("dr-subtitle").textContent = f.description;
      gainBox.replaceChildren();
      gains = f.gains.map(gainRow);
      showError(null);
      await simulate();
    } catch (e) {
      showError(e);
    }
  }

  let queued = false;
  async function simulate() {
    if (live.busy) { queued = true; return; }
    live.busy = true;
    const t0 = performance.now();
    try {
      const res = await api("/api/simulate", selection());
      const t1 = performance.now();
      await viewer.show(res.page);
      await new Promise((r) => requestAnimationFrame(() => r()));
      const ms = performance.now() - t0;
      live.simulations += 1;
      live.last = { ms, fetch_ms: t1 - t0, draw_ms: ms - (t1 - t0), sim_ms: res.sim_ms, server_ms: res.server_ms };
      live.roundTrips.push(ms);
      const dur = Number(fields.duration.value);
      status.textContent = `simulated ${dur} s in ${res.sim_ms.toFixed(0)} ms · round trip ${ms.toFixed(0)} ms`;
      showError(null);
    } catch (e) {
      live.errors += 1;
      showError(e);
      status.textContent = "not simulated: see the error below";
    } finally {
      live.busy = false;
      if (queued) { queued = false; simulate(); }
    }
  }

  async function save() {
    saved.textContent = "saving…";
    try {
      const res = await api("/api/save", Object.assign(selection(), { folder: folder.value || null }));
      saved.textContent = `saved: ${res.folder}/ (report.html, timeseries.csv, scenario.toml, figures)`;
      showError(null);
    } catch (e) {
      saved.textContent = "";
      showError(e);
    }
  }

  async function downloadToml() {
    try {
      const res = await api("/api/toml", selection());
      const link = el("a", { href: URL.createObjectURL(new Blob([res.toml], { type: "application/toml" })), download: res.filename });
      document.body.appendChild(link);
      link.click();
      link.remove();
      showError(null);
    } catch (e) {
      showError(e);
    }
  }

  fields.scenario.addEventListener("change", () => loadForm("scenario"));
  fields.controller.addEventListener("change", () => loadForm("controller"));
  fields.trajectory.addEventListener("change", () => { edited = null; simulate(); });
  fields.duration.addEventListener("change", () => { edited = fields.duration; simulate(); });
  buttons.simulate.addEventListener("click", () => simulate());
  buttons.reset.addEventListener("click", () => loadForm("controller"));
  buttons.save.addEventListener("click", save);
  buttons.toml.addEventListener("click", downloadToml);

  api("/api/choices").then((c) => {
    fill(fields.scenario, c.scenarios, c.default);
    fill(fields.controller, c.controllers, "");
    fill(fields.trajectory, c.trajectories, "");
    return loadForm("scenario");
  }).then(() => { document.body.dataset.ready = "1"; }, (e) => showError(e));
})();
