/* deltarobot viewer: linked Plotly scopes and a 3-D view of the robot, synced by a time
 * slider. Used by report.html (offline, everything inline) and by `deltarobot serve`.
 * Input: the page payload of deltarobot.web.payload (arrays as base64 float32). */
(function (global) {
  "use strict";

  function decode(a) {
    if (!a || typeof a.f32 !== "string") return a;
    const bin = atob(a.f32);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }

  function el(tag, attrs, children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "text") node.textContent = v;
      else if (k === "class") node.className = v;
      else node.setAttribute(k, v);
    }
    for (const c of children || []) node.appendChild(c);
    return node;
  }

  function table(header, rows, cls) {
    const head = el("tr", {}, header.map((h) => el("th", { text: h })));
    const body = rows.map((r) => el("tr", {}, r.map((c) => el("td", { text: c }))));
    return el("table", { class: cls || "dr-table" }, [el("thead", {}, [head]), el("tbody", {}, body)]);
  }

  /* xyz columns of n points starting at point `start` of a flat (.., 3) array; NaN -> null */
  function columns(flat, start, n) {
    const x = new Array(n), y = new Array(n), z = new Array(n);
    for (let i = 0; i < n; i++) {
      const o = 3 * (start + i);
      const v = flat[o];
      x[i] = Number.isNaN(v) ? null : v;
      y[i] = Number.isNaN(flat[o + 1]) ? null : flat[o + 1];
      z[i] = Number.isNaN(flat[o + 2]) ? null : flat[o + 2];
    }
    return { x, y, z };
  }

  /* Axis ranges [m] that hold every frame, padded, and the equal-scale aspect ratio. */
  function bounds(flats) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const flat of flats) {
      for (let i = 0; i < flat.length; i++) {
        const v = flat[i];
        if (Number.isNaN(v)) continue;
        const c = i % 3;
        if (v < lo[c]) lo[c] = v;
        if (v > hi[c]) hi[c] = v;
      }
    }
    const pad = 0.05 * Math.max(...hi.map((h, c) => h - lo[c]));
    const ranges = lo.map((l, c) => [l - pad, hi[c] + pad]);
    const spans = ranges.map((r) => r[1] - r[0]);
    const big = Math.max(...spans);
    return { ranges, aspect: { x: spans[0] / big, y: spans[1] / big, z: spans[2] / big } };
  }

  const PLOT_CONFIG = { displaylogo: false, responsive: true, modeBarButtonsToRemove: ["lasso2d", "select2d"] };
  const FONT = { family: "Inter, system-ui, -apple-system, Segoe UI, Roboto, sans-serif", size: 12, color: "#1f2933" };
  // dynamic 3-D traces: arms, forearms, platform, elbows, tool point
  const DYNAMIC = [3, 4, 5, 6, 7];

  function claimsTable(claims) {
    const body = claims.map((c) =>
      el("tr", {}, [
        el("td", { text: c.claim }),
        el("td", { text: c.measured }),
        el("td", {}, [el("span", { class: c.holds ? "dr-badge dr-ok" : "dr-badge dr-bad", text: c.holds ? "holds" : "does not hold" })]),
      ])
    );
    const head = el("tr", {}, ["thesis claim", "measured here", "verdict"].map((h) => el("th", { text: h })));
    return el("table", { class: "dr-table" }, [el("thead", {}, [head]), el("tbody", {}, body)]);
  }

  class Viewer {
    constructor(root) {
      this.root = root;
      this.frame = 0;
      this.renders = 0;
      this.run = null;
      this._syncing = false;
      this._pending = null;
      this._playing = false;
      this.runBar = el("div", { class: "dr-runbar" });
      this.tables = el("section", { class: "dr-tables" });
      this.div3d = el("div", { class: "dr-3d", id: "dr-3d" });
      this.slider = el("input", { type: "range", min: "0", max: "0", value: "0", id: "dr-time", "aria-label": "time" });
      this.play = el("button", { class: "dr-button dr-play", id: "dr-play", type: "button", text: "▶ Play" });
      this.timeLabel = el("span", { class: "dr-time-label", id: "dr-time-label", text: "t = 0.000 s" });
      this.scopeBox = el("div", { class: "dr-scopes", id: "dr-scopes" });
      const view = el("div", { class: "dr-card dr-view" }, [
        el("h3", { text: "Robot (3-D)" }),
        this.div3d,
        el("div", { class: "dr-timebar" }, [this.play, this.slider, this.timeLabel]),
      ]);
      const scopes = el("div", { class: "dr-card dr-scope-card" }, [el("h3", { text: "Scopes" }), this.scopeBox]);
      root.appendChild(this.runBar);
      root.appendChild(el("div", { class: "dr-main" }, [view, scopes]));
      root.appendChild(this.tables);
      this.slider.addEventListener("input", () => this.setFrame(Number(this.slider.value)));
      this.play.addEventListener("click", () => this.togglePlay());
    }

    /* Draw a page payload; keeps the selected run (by label) when it is still there. */
    async show(page) {
      this.page = page;
      const labels = page.runs.map((r) => r.label);
      const keep = this.run ? labels.indexOf(this.run.label) : -1;
      this.runBar.replaceChildren(
        ...(page.runs.length > 1
          ? page.runs.map((r, i) => {
              const b = el("button", { class: "dr-tab", type: "button", text: r.label, "data-run": String(i) });
              b.addEventListener("click", () => this.showRun(i));
              return b;
            })
          : [])
      );
      this._tables(page);
      await this.showRun(keep >= 0 ? keep : 0);
    }

    _tables(page) {
      const parts = [];
      const runs = page.runs;
      const header = runs[0].metrics.header;
      const rows = runs.map((r) => r.metrics.rows[0]);
      parts.push(el("div", { class: "dr-card dr-wide" }, [el("h3", { text: "Metrics" }), table(header, rows)]));
      this.claims = el("div", { class: "dr-card dr-claims", id: "dr-claims" });
      parts.push(this.claims);
      for (const t of page.tables || []) {
        parts.push(el("div", { class: "dr-card" }, [el("h3", { text: t.caption }), table(t.header, t.rows)]));
      }
      if (page.notes && page.notes.length) {
        parts.push(el("div", { class: "dr-card dr-notes" }, page.notes.map((n) => el("p", { text: n }))));
      }
      this.tables.replaceChildren(...parts);
    }

    async showRun(i) {
      const run = this.page.runs[i];
      for (const b of this.runBar.children) b.classList.toggle("dr-active", b.dataset.run === String(i));
      const many = this.page.runs.length > 1;
      const heading = el("h3", { text: many ? `Thesis claims: ${run.label}` : "Thesis claims" });
      const claims = run.claims || [];
      this.claims.hidden = !(claims.length || run.claims_note);
      this.claims.replaceChildren(heading, claims.length ? claimsTable(claims) : el("p", { class: "dr-muted", text: run.claims_note || "" }));
      const t = decode(run.t);
      const fr = run.frames;
      this.run = run;
      this.fr = {
        n: fr.n,
        t: decode(fr.t),
        arms: decode(fr.arms),
        forearms: decode(fr.forearms),
        platform: decode(fr.platform),
        elbows: decode(fr.elbows),
        base: fr.base,
        joints: fr.joints,
      };
      this.slider.max = String(fr.n - 1);
      const frame = Math.min(this.frame, fr.n - 1);
      await this._drawScopes(run, t, this.fr.t[frame]);
      await this._draw3d(run, frame);
      this.renders += 1;
      this.setFrame(frame, "drawn"); // react drew the robot and cursors at this frame
    }

    async _drawScopes(run, t, cursor) {
      const ids = run.scopes.map((s) => "dr-scope-" + s.id);
      for (const d of Array.from(this.scopeBox.children)) if (!ids.includes(d.id)) d.remove();
      this.scopes = [];
      const last = run.scopes.length - 1;
      for (const [k, s] of run.scopes.entries()) {
        let div = document.getElementById("dr-scope-" + s.id);
        if (!div) {
          div = el("div", { class: "dr-scope", id: "dr-scope-" + s.id });
          this.scopeBox.appendChild(div);
        }
        this.scopeBox.appendChild(div); // keep the payload's order
        const traces = s.series.map((c) => ({
          type: "scatter", mode: "lines", x: t, y: decode(c.y), name: c.name,
          line: { color: c.color, width: 1.3 },
          hovertemplate: `%{y:.4g} ${s.unit}<extra>${c.name}</extra>`,
        }));
        const layout = {
          height: 170, margin: { l: 62, r: 12, t: 26, b: k === last ? 36 : 18 }, font: FONT,
          title: { text: `<b>${s.title}</b>` + (s.unit ? ` [${s.unit}]` : ""), x: 0.01, y: 0.97, font: { size: 12 } },
          xaxis: { title: k === last ? { text: "time [s]" } : undefined, showgrid: true, gridcolor: "#eef1f4", zeroline: false },
          yaxis: { gridcolor: "#eef1f4", zerolinecolor: "#c9d1d9", exponentformat: "power" },
          legend: { orientation: "h", x: 1, xanchor: "right", y: 1.18, font: { size: 11 } },
          hovermode: "x unified", plot_bgcolor: "#ffffff", paper_bgcolor: "#ffffff",
          shapes: [{ type: "line", xref: "x", yref: "paper", x0: cursor, x1: cursor, y0: 0, y1: 1, line: { color: "#e0245e", width: 1.5 } }],
          uirevision: "scopes",
        };
        await Plotly.react(div, traces, layout, PLOT_CONFIG);
        if (!div._drBound) {
          div._drBound = true;
          div.on("plotly_relayout", (ev) => this._linkZoom(div, ev));
          div.on("plotly_click", (ev) => ev.points.length && this.setTime(ev.points[0].x));
        }
        this.scopes.push(div);
      }
    }

    _linkZoom(source, ev) {
      if (this._syncing) return;
      let upd = null;
      if ("xaxis.range[0]" in ev) upd = { "xaxis.range": [ev["xaxis.range[0]"], ev["xaxis.range[1]"]] };
      else if ("xaxis.range" in ev) upd = { "xaxis.range": ev["xaxis.range"] };
      else if (ev["xaxis.autorange"]) upd = { "xaxis.autorange": true };
      if (!upd) return;
      this._syncing = true;
      Promise.all(this.scopes.filter((d) => d !== source).map((d) => Plotly.relayout(d, upd))).finally(() => {
        this._syncing = false;
      });
    }

    _draw3d(run, frame) {
      const fr = this.fr;
      const path = decode(run.path), ref = decode(run.path_ref);
      const np = path.length / 3;
      const line3 = (xyz, name, color, width, extra) =>
        Object.assign({ type: "scatter3d", mode: "lines", name, x: xyz.x, y: xyz.y, z: xyz.z, line: { color, width }, hoverinfo: "skip" }, extra || {});
      const base = { x: fr.base.map((p) => p[0]), y: fr.base.map((p) => p[1]), z: fr.base.map((p) => p[2]) };
      const traces = [
        line3(base, "base", "#52606d", 6, { surfaceaxis: 2, surfacecolor: "rgba(82,96,109,0.25)" }),
        line3(columns(ref, 0, np), "desired path", "#9aa5b1", 5, { line: { color: "#9aa5b1", width: 5, dash: "dash" } }),
        line3(columns(path, 0, np), "actual path", "#e0245e", 2),
        ...this._dynamic(frame).map((xyz, k) => this._dynamicTrace(k, xyz)),
      ];
      // a narrow panel needs the camera further out for the tick labels to fit
      const d = 1.3 * Math.max(1, (1.05 * 470) / Math.max(1, this.div3d.clientWidth));
      const box = bounds([Float32Array.from(fr.base.flat()), fr.arms, fr.forearms, fr.platform, path, ref]);
      const ax = (title, c) => ({ title: { text: title }, range: box.ranges[c], autorange: false, backgroundcolor: "#f7f9fb", gridcolor: "#d9e2ec", showbackground: true, zerolinecolor: "#bcccdc" });
      const layout = {
        height: 470, margin: { l: 0, r: 0, t: 0, b: 48 }, font: FONT, paper_bgcolor: "#ffffff",
        showlegend: true, legend: { orientation: "h", x: 0.5, xanchor: "center", y: 0, yanchor: "top", font: { size: 11 } },
        scene: {
          aspectmode: "manual", aspectratio: box.aspect, xaxis: ax("x [m]", 0), yaxis: ax("y [m]", 1), zaxis: ax("z [m]", 2),
          camera: { eye: { x: d, y: -d, z: 0.45 * d }, center: { x: 0, y: 0, z: -0.1 } },
        },
        uirevision: "robot",
      };
      return Plotly.react(this.div3d, traces, layout, PLOT_CONFIG);
    }

    _dynamicTrace(k, xyz) {
      const spec = [
        ["upper arms", "lines", { color: "#1f3b73", width: 9 }],
        ["forearms", "lines", { color: "#3e7cb1", width: 3.5 }],
        ["platform", "lines", { color: "#D55E00", width: 6 }],
        ["joints", "markers", null],
        ["tool point", "markers", null],
      ][k];
      const trace = { type: "scatter3d", mode: spec[1], name: spec[0], x: xyz.x, y: xyz.y, z: xyz.z, hoverinfo: "skip" };
      if (spec[2]) trace.line = spec[2];
      if (k === 2) Object.assign(trace, { surfaceaxis: 2, surfacecolor: "rgba(213,94,0,0.35)" });
      if (k === 3) trace.marker = { size: 4, color: "#102a43" };
      if (k === 4) trace.marker = { size: 5, color: "#e0245e", symbol: "diamond" };
      return trace;
    }

    /* xyz of the dynamic traces at frame i */
    _dynamic(i) {
      const f = this.fr;
      const joints = f.joints.flat();
      const elbows = Array.from(f.elbows.subarray(9 * i, 9 * i + 9));
      const plat = columns(f.platform, 4 * i, 4);
      const tool = { x: [0], y: [0], z: [0] };
      for (const c of ["x", "y", "z"]) tool[c] = [plat[c].slice(0, 3).reduce((a, b) => a + b, 0) / 3];
      return [
        columns(f.arms, 8 * i, 8),
        columns(f.forearms, 17 * i, 17),
        plat,
        columns(Float32Array.from([...joints, ...elbows]), 0, 6),
        tool,
      ];
    }

    setTime(t) {
      const ft = this.fr.t;
      let best = 0;
      for (let i = 1; i < ft.length; i++) if (Math.abs(ft[i] - t) < Math.abs(ft[best] - t)) best = i;
      this.setFrame(best);
    }

    /* Move the robot and the scope cursors to frame i: at the next animation frame, now
     * (now === true) or not at all (now === "drawn": they are there already). */
    setFrame(i, now) {
      this.frame = Math.max(0, Math.min(i, this.fr.n - 1));
      this.slider.value = String(this.frame);
      const t = this.fr.t[this.frame];
      this.timeLabel.textContent = `t = ${t.toFixed(3)} s`;
      if (now === "drawn") {
        this.root.dataset.frame = String(this.frame);
        return Promise.resolve();
      }
      if (now) return this._apply();
      if (!this._pending) this._pending = requestAnimationFrame(() => this._apply());
    }

    _apply() {
      this._pending = null;
      const i = this.frame;
      const xyz = this._dynamic(i);
      const t = this.fr.t[i];
      const done = [
        Plotly.restyle(this.div3d, { x: xyz.map((c) => c.x), y: xyz.map((c) => c.y), z: xyz.map((c) => c.z) }, DYNAMIC),
        ...this.scopes.map((d) => Plotly.relayout(d, { "shapes[0].x0": t, "shapes[0].x1": t })),
      ];
      this.root.dataset.frame = String(i);
      return Promise.all(done);
    }

    togglePlay() {
      this._playing = !this._playing;
      this.play.textContent = this._playing ? "❚❚ Pause" : "▶ Play";
      if (!this._playing) return;
      const ft = this.fr.t;
      if (this.frame >= this.fr.n - 1) this.setFrame(0);
      let wall0 = performance.now(), t0 = ft[this.frame];
      const step = () => {
        if (!this._playing) return;
        const t = t0 + (performance.now() - wall0) / 1000;
        let i = this.frame;
        while (i < this.fr.n - 1 && ft[i + 1] <= t) i++;
        if (i !== this.frame) this.setFrame(i);
        if (i >= this.fr.n - 1) return this.togglePlay();
        requestAnimationFrame(step);
      };
      requestAnimationFrame(step);
    }
  }

  global.DeltaViewer = { Viewer, decode, el };
})(window);
