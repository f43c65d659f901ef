"use strict";
// hopsim's run replay. It plays the rows the page holds (a subset of trajectory.csv, thinned
// by the motion) and lists its events (events.csv), interpolating linearly between rows and
// computing nothing else. The URL fragment drives it for tests and links:
//   #t=SECONDS            seek there, paused
//   #view=CX,CY,MPP       the view's centre (m, trajectory frame) and metres per pixel
//   #speed=X              the playback speed (simulated seconds per wall second)
//   #probe=T1,T2,...      play frame by frame to each time and write what the page shows
//                         into the pre#probe element as JSON
(function () {
  const SPEEDS = [0.01, 0.1, 1, 10, 100, 1000];
  const FRAME_S = 1 / 60;
  const STEP_COLUMNS = ["slipping", "contacts"];
  // The centre of mass's dot, in a colour nothing else on the page uses (the screenshot test
  // finds it by colour).
  const COM_COLOUR = "#ff00ff";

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

  function fmt(v, digits) {
    if (!isFinite(v)) return "–";
    if (Math.abs(v) < 1e-200) v = 0;
    const a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(digits - 1);
    return v.toFixed(Math.max(0, digits - 1 - Math.floor(Math.log10(Math.max(a, 1)))));
  }

  // What is wrong with the data, or null.
  function problem(d) {
    if (d.format !== 1) return "its data format " + d.format + " is not this player's (1)";
    if (!Array.isArray(d.columns) || !Array.isArray(d.rows) || !Array.isArray(d.events))
      return "its data lacks columns, rows or events";
    if (d.rows.length !== d.kept_rows)
      return "it holds " + d.rows.length + " of its " + d.kept_rows + " rows";
    for (let i = 0; i < d.rows.length; i++) {
      const r = d.rows[i];
      if (!Array.isArray(r) || r.length !== d.columns.length)
        return "row " + (i + 1) + " has " + (r && r.length) + " of " + d.columns.length + " values";
      for (const v of r) if (typeof v !== "number" || !isFinite(v)) return "row " + (i + 1) + " holds a value that is not a finite number";
      if (i > 0 && r[0] < d.rows[i - 1][0]) return "row " + (i + 1) + " goes back in time";
    }
    for (const c of ["t_s", "x_m", "y_m", "angle_deg"])
      if (d.rows.length && d.columns.indexOf(c) < 0) return "its trajectory has no column " + c;
    return null;
  }

  function start() {
    const node = document.getElementById("replay-data");
    let d;
    try {
      if (!node) throw new Error("no data");
      d = JSON.parse(node.textContent);
    } catch (e) {
      return fail("This replay's data is truncated or damaged (" + e.message + "). Write it again with hopsim run SCENE --out DIR.");
    }
    const wrong = problem(d);
    if (wrong) return fail("This replay cannot play: " + wrong + ". Write it again with hopsim run SCENE --out DIR.");
    if (d.rows.length === 0)
      return fail("This run (" + d.scene + ", " + d.model + " model) has no trajectory: there is nothing to play. Its " +
        d.events.length + " events are in events.csv; the engine and reduced models record a trajectory.");
    document.getElementById("message").hidden = true;
    new Player(d).run();
  }

  function Player(d) {
    this.d = d;
    const col = {};
    d.columns.forEach((c, i) => { col[c] = i; });
    this.col = col;
    this.steps = new Set(STEP_COLUMNS.filter(c => c in col).map(c => col[c]));
    this.T = d.rows.map(r => r[0]);
    this.t0 = this.T[0];
    this.t1 = this.T[this.T.length - 1];
    this.now = this.t0;
    this.playing = false;
    this.follow = true;
    const dur = this.t1 - this.t0;
    this.speed = SPEEDS.find(s => s >= dur / 60) || SPEEDS[SPEEDS.length - 1];
    if (this.speed < 1) this.speed = 1;
    this.spikes = d.body.spike_directions_rad.map((_, i) => ({
      length: col["spike" + i + "_length_m"], travel: col["spike" + i + "_travel_m"],
      fx: col["spike" + i + "_fx_N"], fy: col["spike" + i + "_fy_N"],
    }));
    let fmax = 0;
    for (const s of this.spikes) if (s.fx !== undefined)
      for (const r of d.rows) fmax = Math.max(fmax, Math.hypot(r[s.fx], r[s.fy]));
    this.fmax = fmax;
    let rpm = 0;
    if ("flywheel_rpm" in col) for (const r of d.rows) rpm = Math.max(rpm, Math.abs(r[col.flywheel_rpm]));
    this.rpmMax = rpm;
    this.build();
    this.fitBody();
  }

  Player.prototype.build = function () {
    const b = document.body, d = this.d;
    document.title = "hopsim replay: " + d.scene + " (" + d.model + ")";
    this.canvas = make("canvas", { id: "view" }, b);
    this.readout = make("div", { id: "readout", class: "panel" }, b);
    make("div", {}, this.readout, d.scene + " · " + d.model + " model · " + d.rows.length + " of " + d.source_rows + " rows");
    this.table = make("table", {}, this.readout);
    const ev = make("div", { id: "events", class: "panel" }, b);
    make("div", {}, ev, d.events.length + " events (click to seek)");
    const ol = make("ol", { id: "event-list" }, ev);
    this.items = d.events.map(e => {
      const li = make("li", { "data-t": String(e.time_s), "data-kind": e.kind, "data-detail": e.detail }, ol);
      make("b", {}, li, e.kind);
      li.appendChild(document.createTextNode(" " + fmt(e.time_s, 5) + " s " + e.detail));
      li.addEventListener("click", () => this.seek(e.time_s));
      return li;
    });
    const bar = make("div", { id: "bar", class: "panel" }, b);
    this.playButton = make("button", { id: "play", title: "play / pause (space)" }, bar, "▶ play");
    this.playButton.addEventListener("click", () => this.toggle());
    const sel = make("select", { id: "speed", title: "simulated seconds per second" }, bar);
    for (const s of SPEEDS) make("option", { value: String(s) }, sel, s === 1 ? "1× (real time)" : s + "×");
    sel.value = String(this.speed);
    sel.addEventListener("change", () => { this.speed = Number(sel.value); });
    this.speedSelect = sel;
    this.scrub = make("input", { id: "scrub", type: "range", min: "0", max: "100000", step: "1", value: "0" }, bar);
    this.scrub.addEventListener("input", () => {
      this.seek(this.t0 + (this.t1 - this.t0) * Number(this.scrub.value) / 100000);
    });
    this.clock = make("span", { id: "clock" }, bar);
    const lab = make("label", {}, bar);
    this.followBox = make("input", { type: "checkbox", id: "follow" }, lab);
    this.followBox.checked = true;
    lab.appendChild(document.createTextNode(" follow"));
    this.followBox.addEventListener("change", () => { this.follow = this.followBox.checked; this.draw(); });
    const fit = make("button", { title: "the whole path (0)" }, bar, "whole path");
    fit.addEventListener("click", () => this.fitPath());
    const near = make("button", { title: "the body at eight spike lengths across (1)" }, bar, "body");
    near.addEventListener("click", () => this.fitBody());
    this.timeline = make("canvas", { id: "timeline", title: "events; click to seek" }, bar);
    this.timeline.addEventListener("click", e => {
      const r = this.timeline.getBoundingClientRect();
      this.seek(this.t0 + (this.t1 - this.t0) * (e.clientX - r.left) / r.width);
    });
    this.probeOut = make("pre", { id: "probe" }, b);
    this.bindView();
    window.addEventListener("resize", () => this.draw());
  };

  Player.prototype.bindView = function () {
    const c = this.canvas;
    let drag = null;
    c.addEventListener("mousedown", e => { drag = { x: e.clientX, y: e.clientY }; c.classList.add("dragging"); });
    window.addEventListener("mouseup", () => { drag = null; c.classList.remove("dragging"); });
    window.addEventListener("mousemove", e => {
      if (!drag) return;
      this.setFollow(false);
      this.cx -= (e.clientX - drag.x) * this.mpp;
      this.cy += (e.clientY - drag.y) * this.mpp;
      drag = { x: e.clientX, y: e.clientY };
      this.draw();
    });
    c.addEventListener("wheel", e => {
      e.preventDefault();
      const k = Math.exp(e.deltaY * 0.0015);
      if (!this.follow) {
        // Zoom about the pointer: the world point under it stays there.
        const [wx, wy] = this.toWorld(e.clientX, e.clientY);
        this.cx = wx + (this.cx - wx) * k;
        this.cy = wy + (this.cy - wy) * k;
      }
      this.mpp *= k;
      this.draw();
    }, { passive: false });
    window.addEventListener("keydown", e => {
      if (e.target.tagName === "INPUT" && e.target.type !== "range" && e.target.type !== "checkbox") return;
      if (e.key === " ") { e.preventDefault(); this.toggle(); }
      else if (e.key === "+" || e.key === "=") { this.mpp /= 1.25; this.draw(); }
      else if (e.key === "-") { this.mpp *= 1.25; this.draw(); }
      else if (e.key === "0") this.fitPath();
      else if (e.key === "1") this.fitBody();
      else if (e.key === "f") this.setFollow(!this.follow);
      else if (e.key === "ArrowRight") this.stepRow(1);
      else if (e.key === "ArrowLeft") this.stepRow(-1);
    });
  };

  Player.prototype.setFollow = function (on) {
    this.follow = on;
    this.followBox.checked = on;
    this.draw();
  };

  Player.prototype.size = function () {
    return [window.innerWidth || 800, window.innerHeight || 600];
  };

  Player.prototype.toScreen = function (x, y) {
    const [w, h] = this.size();
    return [w / 2 + (x - this.cx) / this.mpp, h / 2 - (y - this.cy) / this.mpp];
  };

  Player.prototype.toWorld = function (sx, sy) {
    const [w, h] = this.size();
    return [this.cx + (sx - w / 2) * this.mpp, this.cy - (sy - h / 2) * this.mpp];
  };

  Player.prototype.fitBody = function () {
    const [w, h] = this.size();
    this.mpp = 8 * this.d.body.spike_length_m / Math.min(w, h);
    this.setFollow(true);
  };

  Player.prototype.fitPath = function () {
    const d = this.d, c = this.col, l = d.body.spike_length_m;
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const r of d.rows) {
      x0 = Math.min(x0, r[c.x_m]); x1 = Math.max(x1, r[c.x_m]);
      y0 = Math.min(y0, r[c.y_m]); y1 = Math.max(y1, r[c.y_m]);
    }
    const [w, h] = this.size();
    this.cx = (x0 + x1) / 2;
    this.cy = (y0 + y1) / 2;
    this.mpp = 1.15 * Math.max((x1 - x0 + 4 * l) / w, (y1 - y0 + 4 * l) / (0.7 * h));
    this.setFollow(false);
  };

  // The index of the last row at or before t (0 before the first).
  Player.prototype.bracket = function (t) {
    const T = this.T;
    if (t <= T[0]) return 0;
    let lo = 0, hi = T.length - 1;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) {
      const m = (lo + hi) >> 1;
      if (T[m] <= t) lo = m; else hi = m;
    }
    return lo;
  };

  // The row at time t: linear between the rows around it, step columns from the earlier.
  Player.prototype.sample = function (t) {
    const rows = this.d.rows, k = this.bracket(t);
    const a = rows[k], b = rows[Math.min(k + 1, rows.length - 1)];
    const span = b[0] - a[0];
    const f = span > 0 ? Math.min(1, Math.max(0, (t - a[0]) / span)) : 0;
    return a.map((v, c) => (this.steps.has(c) ? v : v + f * (b[c] - v)));
  };

  Player.prototype.seek = function (t) {
    this.now = Math.min(this.t1, Math.max(this.t0, t));
    this.draw();
  };

  Player.prototype.stepRow = function (dir) {
    const k = this.bracket(this.now);
    const j = dir > 0 ? Math.min(this.T.length - 1, this.T[k] < this.now ? k + 1 : k + 1) : Math.max(0, this.T[k] < this.now ? k : k - 1);
    this.seek(this.T[j]);
  };

  // One frame of playback: dt simulated seconds on (what the animation loop and the probe call).
  Player.prototype.advance = function (dt) {
    this.now = Math.min(this.t1, this.now + dt);
    if (this.now >= this.t1) this.setPlaying(false);
    this.draw();
  };

  Player.prototype.setPlaying = function (on) {
    this.playing = on;
    this.playButton.textContent = on ? "❚❚ pause" : "▶ play";
  };

  Player.prototype.toggle = function () {
    if (!this.playing && this.now >= this.t1) this.now = this.t0;
    this.setPlaying(!this.playing);
    if (this.playing) {
      let last = null;
      const tick = stamp => {
        if (!this.playing) return;
        if (last !== null) this.advance(Math.min(0.1, (stamp - last) / 1000) * this.speed);
        last = stamp;
        requestAnimationFrame(tick);
      };
      requestAnimationFrame(tick);
    }
  };

  Player.prototype.draw = function () {
    const s = this.sample(this.now), c = this.col, d = this.d;
    const [w, h] = this.size();
    const dpr = window.devicePixelRatio || 1;
    const cv = this.canvas;
    if (cv.width !== Math.round(w * dpr) || cv.height !== Math.round(h * dpr)) {
      cv.width = Math.round(w * dpr);
      cv.height = Math.round(h * dpr);
    }
    if (this.follow) { this.cx = s[c.x_m]; this.cy = s[c.y_m]; }
    const g = cv.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = "#f7f8fa";
    g.fillRect(0, 0, w, h);
    this.drawTerrain(g, w, h);
    this.drawPath(g);
    this.drawBody(g, s);
    this.shown = s;
    this.updateReadout(s);
    this.drawTimeline();
  };

  Player.prototype.drawTerrain = function (g, w, h) {
    const pts = this.d.terrain;
    if (!pts.length) return;
    g.beginPath();
    const first = this.toScreen(pts[0][0], pts[0][1]);
    g.moveTo(first[0], first[1]);
    for (const p of pts) { const q = this.toScreen(p[0], p[1]); g.lineTo(q[0], q[1]); }
    const last = this.toScreen(pts[pts.length - 1][0], pts[pts.length - 1][1]);
    g.lineTo(last[0], h + 10);
    g.lineTo(first[0], h + 10);
    g.closePath();
    g.fillStyle = "#d7cdbe";
    g.fill();
    g.beginPath();
    g.moveTo(first[0], first[1]);
    for (const p of pts) { const q = this.toScreen(p[0], p[1]); g.lineTo(q[0], q[1]); }
    g.strokeStyle = "#786450";
    g.lineWidth = 2;
    g.stroke();
  };

  Player.prototype.drawPath = function (g) {
    const rows = this.d.rows, c = this.col, k = this.bracket(this.now);
    const line = (from, to, colour) => {
      if (to <= from) return;
      g.beginPath();
      for (let i = from; i <= to; i++) {
        const q = this.toScreen(rows[i][c.x_m], rows[i][c.y_m]);
        if (i === from) g.moveTo(q[0], q[1]); else g.lineTo(q[0], q[1]);
      }
      g.strokeStyle = colour;
      g.lineWidth = 1;
      g.stroke();
    };
    line(k, rows.length - 1, "#b9c7e2");
    line(0, k, "#2f5faa");
  };

  Player.prototype.drawBody = function (g, s) {
    const d = this.d, c = this.col, body = d.body;
    const x = s[c.x_m], y = s[c.y_m];
    const psi = body.attitude0_rad + s[c.angle_deg] * Math.PI / 180;
    const [px, py] = this.toScreen(x, y);
    const r = body.radius_m / this.mpp;
    g.beginPath();
    g.arc(px, py, Math.max(r, 1), 0, 2 * Math.PI);
    g.fillStyle = body.schematic ? "rgba(200,60,40,0.10)" : "rgba(200,60,40,0.22)";
    g.fill();
    g.strokeStyle = "rgba(200,60,40,0.85)";
    g.lineWidth = 1.5;
    g.setLineDash(body.schematic ? [4, 3] : []);
    g.stroke();
    g.setLineDash([]);
    body.spike_directions_rad.forEach((dir, i) => {
      const sp = this.spikes[i];
      const a = psi + dir, ux = Math.sin(a), uy = -Math.cos(a);
      const len = sp.length !== undefined ? s[sp.length] : body.spike_length_m;
      const tip = this.toScreen(x + ux * len, y + uy * len);
      g.beginPath();
      g.moveTo(px, py);
      g.lineTo(tip[0], tip[1]);
      g.strokeStyle = i < 2 ? "#a83a22" : "#c8603f";
      g.lineWidth = 2.5;
      g.stroke();
      if (sp.travel !== undefined && s[sp.travel] > 0) {
        // The suspension's travel: the compressed stretch behind the tip.
        const back = this.toScreen(x + ux * (len + s[sp.travel]), y + uy * (len + s[sp.travel]));
        g.beginPath();
        g.moveTo(tip[0], tip[1]);
        g.lineTo(back[0], back[1]);
        g.strokeStyle = "#e0a020";
        g.lineWidth = 5;
        g.stroke();
      }
      if (sp.fx !== undefined && this.fmax > 0) {
        const fx = s[sp.fx], fy = s[sp.fy], f = Math.hypot(fx, fy);
        if (f > 1e-3 * this.fmax) {
          const k = 1.5 * body.spike_length_m / this.fmax / this.mpp;
          this.arrow(g, tip[0], tip[1], tip[0] + fx * k, tip[1] - fy * k, "#158a4a");
          g.beginPath();
          g.arc(tip[0], tip[1], 3, 0, 2 * Math.PI);
          g.fillStyle = "#158a4a";
          g.fill();
        }
      }
    });
    g.beginPath();
    g.arc(px, py, 4, 0, 2 * Math.PI);
    g.fillStyle = COM_COLOUR;
    g.fill();
  };

  Player.prototype.arrow = function (g, x0, y0, x1, y1, colour) {
    const a = Math.atan2(y1 - y0, x1 - x0), head = 6;
    g.beginPath();
    g.moveTo(x0, y0);
    g.lineTo(x1, y1);
    g.lineTo(x1 - head * Math.cos(a - 0.4), y1 - head * Math.sin(a - 0.4));
    g.moveTo(x1, y1);
    g.lineTo(x1 - head * Math.cos(a + 0.4), y1 - head * Math.sin(a + 0.4));
    g.strokeStyle = colour;
    g.lineWidth = 2;
    g.stroke();
  };

  Player.prototype.updateReadout = function (s) {
    const c = this.col, r = this.readout;
    const v = name => (name in c ? s[c[name]] : NaN);
    r.dataset.t = String(this.now);
    r.dataset.x = String(v("x_m"));
    r.dataset.y = String(v("y_m"));
    r.dataset.angle = String(v("angle_deg"));
    const rpm = v("flywheel_rpm");
    const gauge = this.rpmMax > 0 ? Math.min(100, 100 * Math.abs(rpm) / this.rpmMax) : 0;
    const lines = [
      ["t", fmt(this.now, 6) + " s"],
      ["x, y", fmt(v("x_m"), 5) + ", " + fmt(v("y_m"), 5) + " m"],
      ["attitude", fmt(v("angle_deg"), 5) + "°"],
      ["speed", fmt(Math.hypot(v("vx_mps"), v("vy_mps")), 4) + " m/s"],
      ["body rate", fmt(v("rate_radps"), 4) + " rad/s"],
      ["flywheel", "<span class=gauge><span style='width:" + gauge.toFixed(1) + "%'></span></span> " + fmt(rpm, 5) + " rpm"],
      ["contact force", fmt(v("normal_force_N"), 4) + " N normal, " + fmt(v("tangential_force_N"), 4) + " N tangential"],
      ["contacts", (isFinite(v("contacts")) ? v("contacts") : "–") + (v("slipping") === 1 ? ", slipping" : "")],
      ["energy total", fmt(v("energy_total_J"), 6) + " J"],
    ];
    this.table.innerHTML = lines.map(([k, val]) => "<tr><td>" + k + "</td><td>" + val + "</td></tr>").join("");
    const [t0, t1] = [this.t0, this.t1];
    this.clock.textContent = fmt(this.now, 6) + " / " + fmt(t1, 6) + " s";
    this.scrub.value = String(Math.round(100000 * (this.now - t0) / Math.max(t1 - t0, 1e-300)));
    let current = -1;
    this.d.events.forEach((e, i) => { if (e.time_s <= this.now + 1e-12) current = i; });
    this.items.forEach((li, i) => {
      li.className = i === current ? "current" : i < current ? "past" : "";
    });
  };

  Player.prototype.drawTimeline = function () {
    const tl = this.timeline, dpr = window.devicePixelRatio || 1;
    const w = tl.clientWidth || 400, h = tl.clientHeight || 18;
    if (tl.width !== Math.round(w * dpr)) { tl.width = Math.round(w * dpr); tl.height = Math.round(h * dpr); }
    const g = tl.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    g.fillStyle = "#e4e6ea";
    g.fillRect(0, h / 2 - 2, w, 4);
    const span = Math.max(this.t1 - this.t0, 1e-300);
    const colours = { landing: "#c0392b", touchdown: "#e67e22", liftoff: "#2980b9", launch: "#27ae60", rest: "#555", stop: "#000" };
    for (const e of this.d.events) {
      const x = w * (e.time_s - this.t0) / span;
      g.fillStyle = colours[e.kind] || "#8e44ad";
      g.fillRect(Math.round(x) - 1, 1, 2, h - 2);
    }
    g.fillStyle = "#222";
    g.fillRect(w * (this.now - this.t0) / span - 1, 0, 2, h);
  };

  // Plays frame by frame at the page's speed to each time, and writes what the readout shows
  // then, and the event list, into the pre#probe element.
  Player.prototype.probe = function (times) {
    const states = [];
    let frames = 0;
    this.seek(this.t0);
    for (const target of times) {
      if (target < this.now) this.seek(this.t0);
      while (this.now < target && this.now < this.t1) {
        this.advance(Math.min(FRAME_S * this.speed, target - this.now));
        frames++;
      }
      const r = this.readout.dataset;
      states.push({ t: Number(r.t), x_m: Number(r.x), y_m: Number(r.y), angle_deg: Number(r.angle) });
    }
    const events = this.items.map(li => ({
      time_s: li.dataset.t, kind: li.dataset.kind, detail: li.dataset.detail,
    }));
    this.probeOut.textContent = JSON.stringify({ ready_ms: this.readyMs, speed: this.speed, frames, states, events });
  };

  Player.prototype.run = function () {
    const p = new URLSearchParams(location.hash.slice(1));
    if (p.has("speed") && isFinite(Number(p.get("speed"))) && Number(p.get("speed")) > 0) {
      this.speed = Number(p.get("speed"));
      this.speedSelect.value = String(this.speed);
    }
    if (p.has("view")) {
      const v = p.get("view").split(",").map(Number);
      if (v.length === 3 && v.every(isFinite) && v[2] > 0) {
        [this.cx, this.cy, this.mpp] = v;
        this.follow = false;
        this.followBox.checked = false;
      }
    }
    // ms from the navigation's start to the first frame drawn: how long the page takes to open.
    this.seek(this.t0);
    this.readyMs = performance.now();
    if (p.has("probe")) this.probe(p.get("probe").split(",").map(Number).filter(isFinite));
    this.seek(p.has("t") && isFinite(Number(p.get("t"))) ? Number(p.get("t")) : this.t0);
  };

  document.addEventListener("DOMContentLoaded", start);
})();
