// OzoNav live robot display: draws the scene timeline that Python sent once.
//
// THE RULE of ozonav.display: this player computes no scene geometry. It receives the items of
// scene.timeline() (shapes in millimetres, each visible during [t_on, t_off) seconds since Start)
// and on every animation frame draws those whose window holds the wall-clock time since Start.
// What it does compute is rasterisation: each shape is turned once, at load, into integer
// device-pixel rectangles (a pixel is painted when its centre lies inside the shape), so the
// robots see solid colors with no anti-aliased fringe, and a frame is a list of fillRect calls.

const PREVIEW_T = -1e-6;   // any t < 0 shows the preview (arrows, no following lines)
const BUCKET_S = 0.25;     // time buckets for finding the visible items of a frame quickly
const MAX_GAPS = 20000;    // frame gaps kept for the statistics (about 5 minutes at 60 Hz)
const STATS_EVERY_MS = 1000;

function floats(view, Type) {
  // Copy: a buffer from the comm may not be aligned for Float64Array.
  const bytes = view.buffer.slice(view.byteOffset, view.byteOffset + view.byteLength);
  return new Type(bytes);
}

function decode(scene) {
  return {
    sizeMm: scene.size_mm,
    duration: scene.duration,
    pxPerMm: scene.px_per_mm,
    dpr: scene.device_pixel_ratio,
    palette: scene.palette,
    layers: scene.layers,
    code: floats(scene.code, Uint8Array),
    kind: floats(scene.kind, Uint8Array),
    color: floats(scene.color, Uint16Array),
    layer: floats(scene.layer, Uint16Array),
    width: floats(scene.width, Float32Array),
    caps: floats(scene.caps, Uint8Array),
    tOn: floats(scene.t_on, Float64Array),
    tOff: floats(scene.t_off, Float64Array),
    start: floats(scene.start, Uint32Array),
    coords: floats(scene.coords, Float32Array),
  };
}

// ---- rasterisation: shape in mm -> rectangles [x, y, w, h] in device pixels -------------------

// A pixel is painted when its centre lies inside the shape, boundary included (as covers()).
function firstCentre(v) { return Math.ceil(v - 0.5); }      // first pixel with centre >= v
function endCentre(v) { return Math.floor(v - 0.5) + 1; }   // one past the last with centre <= v

class Rects {
  constructor() { this.r = []; }
  add(x0, x1, y0, y1) {   // half-open pixel ranges
    if (x1 > x0 && y1 > y0) this.r.push(x0, y0, x1 - x0, y1 - y0);
  }
  span(y, xa, xb) { this.add(firstCentre(xa), endCentre(xb), y, y + 1); }
  merged() {
    // Stack one-row spans with the same x range into one rectangle: fewer fillRect calls.
    const r = this.r, out = [];
    for (let i = 0; i < r.length; i += 4) {
      const n = out.length;
      if (n && r[i + 3] === 1 && out[n - 4] === r[i] && out[n - 2] === r[i + 2]
          && out[n - 3] + out[n - 1] === r[i + 1]) {
        out[n - 1] += 1;
      } else {
        out.push(r[i], r[i + 1], r[i + 2], r[i + 3]);
      }
    }
    return Int32Array.from(out);
  }
}

function fillPolygon(rects, pts) {
  // Even-odd scanline fill sampled at pixel centres; pts = [x0, y0, x1, y1, ...] in pixels.
  const n = pts.length / 2;
  if (n < 3) return;
  let ymin = Infinity, ymax = -Infinity;
  for (let i = 0; i < n; i++) { ymin = Math.min(ymin, pts[2 * i + 1]); ymax = Math.max(ymax, pts[2 * i + 1]); }
  const xs = [];
  for (let y = firstCentre(ymin); y + 0.5 <= ymax; y++) {
    const yc = y + 0.5;
    xs.length = 0;
    for (let i = 0, j = n - 1; i < n; j = i++) {
      const xi = pts[2 * i], yi = pts[2 * i + 1], xj = pts[2 * j], yj = pts[2 * j + 1];
      if ((yi <= yc) !== (yj <= yc)) xs.push(xi + (yc - yi) * (xj - xi) / (yj - yi));
    }
    xs.sort((a, b) => a - b);
    for (let k = 0; k + 1 < xs.length; k += 2) rects.span(y, xs[k], xs[k + 1]);
  }
}

function strokePolyline(rects, p, hw, roundCaps) {
  // As geometry.Polyline covers: a rectangle of the line's width per segment (butt ends) and a
  // disc of the same width at every inner point (round joins), and at the ends with round caps.
  const n = p.length / 2;
  for (let i = 0; i + 1 < n; i++) {
    const ax = p[2 * i], ay = p[2 * i + 1], bx = p[2 * i + 2], by = p[2 * i + 3];
    const len = Math.hypot(bx - ax, by - ay);
    if (len === 0) continue;
    if (ax === bx || ay === by) {   // axis-aligned: one exact integer rectangle
      const ex = ay === by ? 0 : hw, ey = ax === bx ? 0 : hw;
      rects.add(firstCentre(Math.min(ax, bx) - ex), endCentre(Math.max(ax, bx) + ex),
                firstCentre(Math.min(ay, by) - ey), endCentre(Math.max(ay, by) + ey));
    } else {
      const nx = -(by - ay) / len * hw, ny = (bx - ax) / len * hw;
      fillPolygon(rects, [ax + nx, ay + ny, bx + nx, by + ny, bx - nx, by - ny, ax - nx, ay - ny]);
    }
  }
  for (let i = roundCaps ? 0 : 1; i < (roundCaps ? n : n - 1); i++) fillCircle(rects, p[2 * i], p[2 * i + 1], hw);
}

function fillCircle(rects, cx, cy, r) {
  for (let y = firstCentre(cy - r); y + 0.5 <= cy + r; y++) {
    const dy = y + 0.5 - cy, dx = Math.sqrt(Math.max(0, r * r - dy * dy));
    rects.span(y, cx - dx, cx + dx);
  }
}

function rasterise(sc) {
  const k = sc.pxPerMm, n = sc.kind.length, out = new Array(n), boxes = new Float64Array(4 * n);
  for (let i = 0; i < n; i++) {
    const c = sc.coords.subarray(sc.start[i], sc.start[i + 1]);
    const rects = new Rects(), hw = sc.width[i] * k / 2;
    switch (sc.kind[i]) {
      case 0: strokePolyline(rects, Array.from(c, (v) => v * k), hw, sc.caps[i] === 1); break;
      case 1: fillCircle(rects, c[0] * k, c[1] * k, c[2] * k); break;
      case 2: fillPolygon(rects, Array.from(c, (v) => v * k)); break;
    }
    const r = rects.merged();
    out[i] = r;
    let bx0 = Infinity, by0 = Infinity, bx1 = -Infinity, by1 = -Infinity;
    for (let j = 0; j < r.length; j += 4) {
      bx0 = Math.min(bx0, r[j]); by0 = Math.min(by0, r[j + 1]);
      bx1 = Math.max(bx1, r[j] + r[j + 2]); by1 = Math.max(by1, r[j + 1] + r[j + 3]);
    }
    boxes.set([bx0, by0, bx1, by1], 4 * i);
  }
  return { rects: out, boxes };
}

// ---- which items are visible when --------------------------------------------------------------

function index(sc) {
  // The items always visible at the front of the draw order form the static background (the
  // map layer); the rest are listed, in draw order, in every time bucket their window touches.
  const n = sc.kind.length;
  let nStatic = 0;
  while (nStatic < n && sc.tOn[nStatic] === -Infinity && sc.tOff[nStatic] === Infinity) nStatic++;
  const nb = Math.max(1, Math.ceil(sc.duration / BUCKET_S)) + 2;   // [t<0], ..., [t>=end]
  const bucketOf = (t) => (t < 0 ? 0 : Math.min(nb - 1, 1 + Math.floor(t / BUCKET_S)));
  const buckets = Array.from({ length: nb }, () => []);
  const events = new Set();
  for (let i = nStatic; i < n; i++) {
    const a = sc.tOn[i], b = sc.tOff[i];
    if (!(b > a)) continue;
    if (Number.isFinite(a)) events.add(a);
    if (Number.isFinite(b)) events.add(b);
    const last = b === Infinity ? nb - 1 : bucketOf(b - 1e-9);
    for (let q = bucketOf(a); q <= last; q++) buckets[q].push(i);
  }
  return { nStatic, buckets, bucketOf, events: Float64Array.from(events).sort() };
}

function eventSlot(events, t) {
  // How many window boundaries are <= t: the visible set is constant between two boundaries.
  let lo = 0, hi = events.length;
  while (lo < hi) { const mid = (lo + hi) >> 1; if (events[mid] <= t) lo = mid + 1; else hi = mid; }
  return lo;
}

function percentile(sorted, p) {
  if (!sorted.length) return null;
  return sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))];
}

// ---- the widget view ----------------------------------------------------------------------------

function render({ model, el }) {
  el.classList.add("ozonav-live");
  el.innerHTML = `
    <div class="ozonav-controls">
      <button data-act="start">Start</button><button data-act="pause">Pause</button>
      <button data-act="restart">Restart</button><button data-act="fullscreen">Full screen</button>
      <input type="range" class="ozonav-slider" min="0" step="0.01" value="0">
      <span class="ozonav-time"></span>
    </div>
    <div class="ozonav-stage"><canvas class="ozonav-canvas"></canvas></div>`;
  const stage = el.querySelector(".ozonav-stage");
  // One visible canvas (one layer for the compositor); the map layer waits in an offscreen copy
  // that each frame restores under the items it drew before.
  const view = el.querySelector(".ozonav-canvas"), base = document.createElement("canvas");
  // Opaque contexts: the compositor need not blend the canvas with the page behind it.
  const vg = view.getContext("2d", { alpha: false }), bgc = base.getContext("2d", { alpha: false });
  const slider = el.querySelector(".ozonav-slider"), label = el.querySelector(".ozonav-time");
  const buttons = Object.fromEntries([...el.querySelectorAll("button")].map((b) => [b.dataset.act, b]));

  let sc, ras, idx;
  let t0 = null;             // performance.now() of t = 0 while running
  let epoch0 = null;         // Date.now() at the same instant: an independent wall clock
  let lastSlot = -1, lastText = null, dirty = true, shown = null;
  let offset = [0, 0], fits = true;
  let frames = 0, runStartTs = null, prevTs = null, gaps = [], late = [], drawMs = [];
  let clockErr = 0, maxClockErr = 0;
  let codeNow = new Map(), codeRuns = {}, codeCut = 0;
  let lastStatsTs = 0, rafId = null, errors = [], prevState = null, loadMs = null;

  function load() {
    const began = performance.now();
    sc = decode(model.get("scene"));
    ras = rasterise(sc);
    idx = index(sc);
    loadMs = performance.now() - began;
    slider.max = String(sc.duration);
    // A still scene (the calibration view) has nothing to start: only Full screen remains.
    for (const node of [buttons.start, buttons.pause, buttons.restart, slider, label]) {
      node.style.display = sc.duration > 0 ? "" : "none";
    }
    layout();
  }

  function layout() {
    // Backing store in device pixels at the configured density: 1 mm = pxPerMm device pixels,
    // and the CSS size divides by the browser's devicePixelRatio so the browser does not scale.
    const dpr = window.devicePixelRatio || 1;
    const full = document.fullscreenElement === stage;
    const w = Math.round(sc.sizeMm[0] * sc.pxPerMm), h = Math.round(sc.sizeMm[1] * sc.pxPerMm);
    const W = full ? Math.round(stage.clientWidth * dpr) : w;
    const H = full ? Math.round(stage.clientHeight * dpr) : h;
    offset = [Math.max(0, Math.floor((W - w) / 2)), Math.max(0, Math.floor((H - h) / 2))];
    fits = w <= W && h <= H;   // false: the screen is too small for the map at physical scale
    for (const c of [view, base]) { c.width = W; c.height = H; }
    view.style.width = `${W / dpr}px`; view.style.height = `${H / dpr}px`;
    const g = bgc;
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.fillStyle = "#ffffff";
    g.fillRect(0, 0, W, H);
    g.translate(offset[0], offset[1]);
    for (let i = 0; i < idx.nStatic; i++) paint(g, i);
    dirty = true; shown = null;
  }

  function paint(g, i) {
    const r = ras.rects[i];
    g.fillStyle = sc.palette[sc.color[i]];
    for (let j = 0; j < r.length; j += 4) g.fillRect(r[j], r[j + 1], r[j + 2], r[j + 3]);
  }

  function visible(t) {
    const list = idx.buckets[idx.bucketOf(t)], out = [];
    for (const i of list) if (sc.tOn[i] <= t && t < sc.tOff[i]) out.push(i);
    return out;
  }

  function draw(t) {
    const g = vg, b = ras.boxes, [ox, oy] = offset;
    g.setTransform(1, 0, 0, 1, 0, 0);
    if (shown === null) g.drawImage(base, 0, 0);
    else {
      for (const i of shown) {   // put the map back where the last frame drew
        const x = b[4 * i] + ox, y = b[4 * i + 1] + oy, w = b[4 * i + 2] - b[4 * i], h = b[4 * i + 3] - b[4 * i + 1];
        if (w > 0 && h > 0) g.drawImage(base, x, y, w, h, x, y, w, h);
      }
    }
    g.setTransform(1, 0, 0, 1, ox, oy);
    const items = visible(t);
    for (const i of items) paint(g, i);
    shown = items;
    return items;
  }

  function trackCodes(items, ts) {
    // Per code position (circle centre), the color shown; a run ends when the next displayed
    // frame shows another color. A run cut short by the code disappearing is counted apart.
    const now = new Map();
    for (const i of items) {
      if (!sc.code[i]) continue;
      const c = sc.coords.subarray(sc.start[i], sc.start[i] + 2);
      now.set(`${c[0].toFixed(2)},${c[1].toFixed(2)}`, sc.palette[sc.color[i]]);
    }
    for (const [key, run] of codeNow) {
      const color = now.get(key);
      if (color === run.color) continue;
      if (color === undefined) codeCut++;
      else (codeRuns[run.color] = codeRuns[run.color] || []).push(ts - run.since);
    }
    const next = new Map();
    for (const [key, color] of now) {
      const run = codeNow.get(key);
      next.set(key, run && run.color === color ? run : { color, since: ts });
    }
    codeNow = next;
  }

  function currentT(ts) {
    const state = model.get("state");
    if (state === "running") return (ts - t0) / 1000;
    if (state === "paused") return model.get("time");
    return PREVIEW_T;
  }

  function frame(ts) {
    rafId = requestAnimationFrame(frame);
    try {
      const state = model.get("state");
      // The clock is the wall clock since Start, read now: a late callback shows the moment it
      // draws, not its frame's planned start, and a frame never shows anything but "now".
      const now = performance.now();
      const t = currentT(now);
      if (state === "running") {
        if (runStartTs === null) runStartTs = ts;
        if (prevTs !== null && gaps.length < MAX_GAPS) { gaps.push(ts - prevTs); late.push(now - ts); }
        prevTs = ts; frames++;
        clockErr = t - (Date.now() - epoch0) / 1000;
        maxClockErr = Math.max(maxClockErr, Math.abs(clockErr));
      }
      // A looping display (demonstrations, the benchmark) replays the plan after a 1 s pause.
      const st = model.get("loop") && t >= 0 ? t % (sc.duration + 1) : t;
      const slot = st < 0 ? -1 : eventSlot(idx.events, st);
      if (dirty || slot !== lastSlot) {
        const items = draw(st);
        if (state === "running" && drawMs.length < MAX_GAPS) drawMs.push(performance.now() - now);
        if (state === "running") trackCodes(items, ts);
        lastSlot = slot; dirty = false;
      }
      // The label and slider change ten times a second, not every frame: less page to repaint.
      const text = t < 0 ? `preview · ${sc.duration.toFixed(1)} s plan`
        : `t = ${st.toFixed(1)} s / ${sc.duration.toFixed(1)} s`;
      if (text !== lastText) {
        lastText = text;
        label.textContent = text;
        if (state === "running") slider.value = String(Math.min(st, sc.duration));
      }
      if (state === "running" && ts - lastStatsTs >= STATS_EVERY_MS) {
        lastStatsTs = ts;
        model.set("time", t);
        model.set("stats", stats(ts));
        model.save_changes();
      }
    } catch (err) {
      errors.push(String(err));
      throw err;
    }
  }

  function stats(ts) {
    const sorted = Float64Array.from(gaps).sort();
    const elapsed = runStartTs === null ? 0 : ts - runStartTs;
    const codes = {};
    for (const [color, runs] of Object.entries(codeRuns)) {
      const s = Float64Array.from(runs).sort();
      codes[color] = {
        count: s.length, mean_ms: s.reduce((a, b) => a + b, 0) / s.length,
        min_ms: s[0], max_ms: s[s.length - 1],
        within_17ms: s.filter((d) => Math.abs(d - 50) <= 17).length,
      };
    }
    return {
      t: { running: t0 === null ? null : (ts - t0) / 1000, paused: model.get("time"), preview: null }[model.get("state")],
      state: model.get("state"),
      frames, elapsed_s: elapsed / 1000,
      fps: elapsed > 0 ? (frames - 1) / (elapsed / 1000) : null,
      p50_gap_ms: percentile(sorted, 0.5), p95_gap_ms: percentile(sorted, 0.95),
      max_gap_ms: sorted.length ? sorted[sorted.length - 1] : null,
      // How long after its frame began a callback ran, and how long drawing took.
      p95_late_ms: percentile(Float64Array.from(late).sort(), 0.95),
      p95_draw_ms: percentile(Float64Array.from(drawMs).sort(), 0.95),
      load_ms: loadMs, items: sc.kind.length,   // decoding and rasterising the timeline once
      clock_error_ms: clockErr * 1000, max_clock_error_ms: maxClockErr * 1000,
      start_epoch_ms: epoch0, canvas_px: [view.width, view.height],
      device_pixel_ratio: window.devicePixelRatio || 1,
      configured_device_pixel_ratio: sc.dpr,
      fullscreen: document.fullscreenElement === stage, fits,
      codes, code_runs_cut: codeCut, errors: errors.slice(-5),
    };
  }

  function resetStats() {
    frames = 0; runStartTs = null; prevTs = null; gaps = []; late = []; drawMs = []; clockErr = 0; maxClockErr = 0;
    codeNow = new Map(); codeRuns = {}; codeCut = 0;
  }

  function onState() {
    const state = model.get("state");
    if (state === "running") {
      t0 = performance.now() - Math.max(0, model.get("time")) * 1000;
      epoch0 = Date.now() - Math.max(0, model.get("time")) * 1000;
      if (model.get("time") <= 0) resetStats();
      prevTs = null; runStartTs = null; frames = 0; gaps = []; late = []; drawMs = [];
    } else if (state === "paused" && t0 !== null && prevState === "running") {
      model.set("time", (performance.now() - t0) / 1000);
      model.set("stats", stats(performance.now()));
      model.save_changes();
    } else if (state === "preview") {
      t0 = null; resetStats();
      slider.value = "0";
    }
    prevState = state;
    slider.disabled = state === "running";
    buttons.start.disabled = state === "running";
    buttons.pause.disabled = state !== "running";
    dirty = true;
  }

  function act(what) {
    const state = model.get("state");
    if (what === "start" && state !== "running") {
      if (state === "preview") model.set("time", 0);
      model.set("state", "running");
    } else if (what === "pause" && state === "running") {
      model.set("state", "paused");
    } else if (what === "restart") {
      model.set("time", 0);
      model.set("state", "preview");
    } else return;
    model.save_changes();
  }

  for (const what of ["start", "pause", "restart"]) buttons[what].addEventListener("click", () => act(what));
  buttons.fullscreen.addEventListener("click", () => {
    // Must run inside the click handler: browsers allow full screen only after a user gesture.
    stage.requestFullscreen().catch((err) => errors.push(`fullscreen: ${err}`));
  });
  const onFullscreen = () => layout();
  document.addEventListener("fullscreenchange", onFullscreen);
  // Browser zoom changes devicePixelRatio: keep one canvas pixel on one device pixel.
  let dprNow = window.devicePixelRatio;
  const onResize = () => {
    if (window.devicePixelRatio !== dprNow || document.fullscreenElement === stage) {
      dprNow = window.devicePixelRatio;
      layout();
    }
  };
  window.addEventListener("resize", onResize);
  const onKey = (ev) => {
    // In full screen the buttons are hidden: Space starts or pauses, R restarts.
    if (document.fullscreenElement !== stage) return;
    if (ev.key === " ") { act(model.get("state") === "running" ? "pause" : "start"); ev.preventDefault(); }
    if (ev.key === "r" || ev.key === "R") act("restart");
  };
  document.addEventListener("keydown", onKey);
  slider.addEventListener("input", () => {
    if (model.get("state") === "running") return;
    model.set("time", Number(slider.value));
    model.set("state", "paused");
    model.save_changes();
  });
  model.on("change:state", onState);
  model.on("change:time", () => { if (model.get("state") !== "running") { dirty = true; slider.value = String(model.get("time")); } });
  model.on("change:scene", load);
  model.on("msg:custom", (msg) => {
    if (msg && msg.kind === "stats") { model.set("stats", stats(performance.now())); model.save_changes(); }
  });

  // For the browser test and the benchmark: read the player's own figures without the kernel.
  stage.ozonavStats = () => stats(performance.now());

  load();
  onState();
  rafId = requestAnimationFrame(frame);
  return () => {
    cancelAnimationFrame(rafId);
    document.removeEventListener("fullscreenchange", onFullscreen);
    window.removeEventListener("resize", onResize);
    document.removeEventListener("keydown", onKey);
  };
}

export default { render };
