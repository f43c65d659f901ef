"use strict";
// hopsim's study page: the samples of samples.csv (cells as written) as a scatter of two keys,
// rest_x_m across by default, over the study's targets; a click on a point shows that
// sample's values and the command that reruns it. The URL fragment #select=N selects sample N
// (for tests and links).
(function () {
  function make(tag, attrs, parent, text) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  function fail(text) {
    const m = document.getElementById("message");
    m.textContent = text;
    m.hidden = false;
  }

  function start() {
    const node = document.getElementById("replay-data");
    let d;
    try {
      if (!node) throw new Error("no data");
      d = JSON.parse(node.textContent);
    } catch (e) {
      return fail("This study page's data is truncated or damaged (" + e.message + "). Run the study again with --out DIR.");
    }
    if (d.format !== 1 || d.kind !== "study" || !Array.isArray(d.rows) || d.rows.length !== d.kept_rows)
      return fail("This study page cannot show its samples: its data is incomplete (truncated).");
    for (let i = 0; i < d.rows.length; i++)
      if (!Array.isArray(d.rows[i]) || d.rows[i].length !== d.columns.length)
        return fail("This study page cannot show its samples: row " + (i + 1) + " is incomplete (truncated).");
    if (d.rows.length === 0) return fail("This study has no samples: there is nothing to show.");
    document.getElementById("message").hidden = true;
    new Scatter(d).run();
  }

  function Scatter(d) {
    this.d = d;
    this.col = {};
    d.columns.forEach((c, i) => { this.col[c] = i; });
    const err = this.col.error;
    this.ok = d.rows.filter(r => r[err] === "");
    // The keys with a number in some successful sample, besides the index and the seed.
    this.keys = d.columns.filter((c, i) => i >= 2 && c !== "error" && this.ok.some(r => r[i] !== "" && isFinite(Number(r[i]))));
    const first = d.targets.length ? d.targets[0].key : "rest_x_m";
    this.x = this.keys.indexOf(first) >= 0 ? first : this.keys[0];
    this.y = this.keys.find(k => k !== this.x && d.columns.indexOf(k) < d.columns.indexOf("tau_min_Nm")) ||
      this.keys.find(k => k !== this.x) || this.x;
    this.selected = null;
    this.build();
  }

  Scatter.prototype.build = function () {
    const d = this.d, b = document.body;
    document.title = "hopsim study: " + d.study + " (" + d.model + ")";
    this.canvas = make("canvas", { id: "view" }, b);
    this.canvas.addEventListener("click", e => this.click(e.clientX, e.clientY));
    const head = make("div", { id: "readout", class: "panel" }, b);
    const failed = d.rows.length - this.ok.length;
    make("div", {}, head, d.study + " · " + d.model + " · seed " + d.seed + " · " + d.rows.length + " of " + d.source_rows +
      " samples shown, " + failed + " failed");
    const pick = (label, key, set) => {
      const l = make("label", {}, head, label + " ");
      const s = make("select", {}, l);
      for (const k of this.keys) make("option", { value: k }, s, k);
      s.value = key;
      s.addEventListener("change", () => { set(s.value); this.draw(); });
      make("br", {}, head);
    };
    pick("across", this.x, v => { this.x = v; });
    pick("up", this.y, v => { this.y = v; });
    for (const t of d.targets)
      make("div", {}, head, "target " + t.name + " (green): " + t.key + " in [" + t.from + ", " + t.to + "]");
    this.info = make("div", { id: "study-info", class: "panel" }, b, "Click a point for its sample.");
    window.addEventListener("resize", () => this.draw());
  };

  Scatter.prototype.value = function (r, k) { return Number(r[this.col[k]]); };

  Scatter.prototype.frame = function () {
    const w = window.innerWidth || 800, h = window.innerHeight || 600;
    const pts = this.ok.filter(r => r[this.col[this.x]] !== "" && r[this.col[this.y]] !== "");
    let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
    for (const r of pts) {
      const x = this.value(r, this.x), y = this.value(r, this.y);
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    }
    for (const t of this.d.targets) {
      if (t.key === this.x) { x0 = Math.min(x0, t.from); x1 = Math.max(x1, t.to); }
      if (t.key === this.y) { y0 = Math.min(y0, t.from); y1 = Math.max(y1, t.to); }
    }
    if (!(x1 > x0)) { x0 -= 1; x1 += 1; }
    if (!(y1 > y0)) { y0 -= 1; y1 += 1; }
    const [l, r, top, bottom] = [300, w - 40, 40, h - 60];
    const sx = x => l + (x - x0) / (x1 - x0) * (r - l);
    const sy = y => bottom - (y - y0) / (y1 - y0) * (bottom - top);
    return { w, h, pts, sx, sy, x0, x1, y0, y1, l, r, top, bottom };
  };

  Scatter.prototype.draw = function () {
    const f = this.frame(), cv = this.canvas, dpr = window.devicePixelRatio || 1;
    cv.width = Math.round(f.w * dpr); cv.height = Math.round(f.h * dpr);
    const g = cv.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = "#fff"; g.fillRect(0, 0, f.w, f.h);
    for (const t of this.d.targets) {
      g.fillStyle = "rgba(39,174,96,0.15)";
      if (t.key === this.x) g.fillRect(f.sx(t.from), f.top, f.sx(t.to) - f.sx(t.from), f.bottom - f.top);
      if (t.key === this.y) g.fillRect(f.l, f.sy(t.to), f.r - f.l, f.sy(t.from) - f.sy(t.to));
    }
    g.strokeStyle = "#999"; g.strokeRect(f.l, f.top, f.r - f.l, f.bottom - f.top);
    g.fillStyle = "#222"; g.font = "12px sans-serif";
    g.fillText(this.x + ": " + f.x0.toPrecision(5) + " … " + f.x1.toPrecision(5), f.l, f.bottom + 20);
    g.fillText(this.y + ": " + f.y0.toPrecision(5) + " … " + f.y1.toPrecision(5), f.l, f.top - 10);
    for (const r of f.pts) {
      g.beginPath();
      g.arc(f.sx(this.value(r, this.x)), f.sy(this.value(r, this.y)), r === this.selected ? 6 : 3, 0, 2 * Math.PI);
      g.fillStyle = r === this.selected ? "#c0392b" : "rgba(47,95,170,0.7)";
      g.fill();
    }
  };

  Scatter.prototype.click = function (cx, cy) {
    const f = this.frame();
    let best = null, dist = 10;
    for (const r of f.pts) {
      const dd = Math.hypot(f.sx(this.value(r, this.x)) - cx, f.sy(this.value(r, this.y)) - cy);
      if (dd < dist) { dist = dd; best = r; }
    }
    if (best) this.select(best);
  };

  Scatter.prototype.select = function (r) {
    this.selected = r;
    const info = this.info, d = this.d;
    info.textContent = "";
    info.dataset.sample = r[0];
    make("div", {}, info, "sample " + r[0] + (r[this.col.error] ? " (failed)" : ""));
    const table = make("table", { id: "sample-values" }, info);
    d.columns.forEach((c, i) => {
      if (r[i] === "") return;
      const tr = make("tr", { "data-column": c }, table);
      make("td", {}, tr, c);
      make("td", {}, tr, r[i]);
    });
    make("div", {}, info, "rerun it alone, with all of a run's files and its replay:");
    make("code", { id: "rerun" }, info, d.rerun.split("{N}").join(r[0]));
    this.draw();
  };

  Scatter.prototype.run = function () {
    this.draw();
    const p = new URLSearchParams(location.hash.slice(1));
    if (p.has("select")) {
      const r = this.d.rows.find(r => r[0] === p.get("select"));
      if (r) this.select(r);
    }
  };

  document.addEventListener("DOMContentLoaded", start);
})();
