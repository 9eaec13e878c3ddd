// OzoNav camera widget: the page's webcam -> JPEG frames to the kernel; poses back, drawn on the map.
//
// The kernel does the detecting (ozonav.camera.detect.Tracker through widgets/camera.py). This
// file only: asks for the webcam, grabs a frame at most `rate` times a second with its capture
// time, sends it as a JPEG buffer (one at a time: while a frame is on its way, newer ones are
// skipped, so a slow kernel makes fewer poses, never older ones), and draws the poses that come
// back over the map's picture. The status line is the kernel's words (`status`, `problem`);
// before the kernel answered, the page says what it knows itself.

const BUSY_MS = 2000;             // no answer for this long: say the kernel is busy
const GIVE_UP_MS = 10000;         // no answer for this long: the frame is lost (a restarted kernel), send anew
const ROBOT_RADIUS_MM = 16;      // an Evo is about 32 mm across
// The JPEG encoder runs in a worker: a canvas's toBlob encodes in the page's idle time, and a page
// animating the display at 60 fps has little of it (seconds per frame on a loaded machine).
const ENCODER = `self.onmessage = async (e) => {
  const { bitmap, quality, seq } = e.data;
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  canvas.getContext("2d").drawImage(bitmap, 0, 0);
  bitmap.close();
  const buffer = await (await canvas.convertToBlob({ type: "image/jpeg", quality })).arrayBuffer();
  self.postMessage({ seq, buffer }, [buffer]);
};`;

/** A worker that turns ImageBitmaps into JPEG buffers, or null where the browser has none. */
function encoder() {
  if (typeof Worker !== "function" || typeof OffscreenCanvas !== "function" || typeof createImageBitmap !== "function") return null;
  try {
    const url = URL.createObjectURL(new Blob([ENCODER], { type: "text/javascript" }));
    const worker = new Worker(url);
    URL.revokeObjectURL(url);
    return worker;
  } catch (err) {
    return null;
  }
}
const KEEP = 2000;

const HTML = `
  <div class="ozonav-camera-controls">
    <button data-act="pause">Pause</button><button data-act="retry">Retry</button>
    <span class="ozonav-camera-figures"></span>
  </div>
  <div class="ozonav-camera-row">
    <video class="ozonav-camera-video" muted playsinline></video>
    <canvas class="ozonav-camera-map"></canvas>
  </div>
  <div class="ozonav-camera-status" role="status"></div>`;

function percentile(values, p) {
  if (!values.length) return null;
  const s = Float64Array.from(values).sort();
  return s[Math.min(s.length - 1, Math.floor(p * s.length))];
}

/** Epoch milliseconds (the clock of Python's time.time() on the same computer). */
const epochMs = (perfMs) => performance.timeOrigin + perfMs;

/**
 * anywidget's entry point: one CameraView.
 * Model traits read: source, rate, width, height, quality, active, backdrop, status, problem.
 * Written: active, page_stats (inside frame messages). Messages sent: {kind: "frame", seq, t_ms, page}
 * + one JPEG buffer; {kind: "camera-started" | "camera-ended"}; {kind: "camera-error", name, message}.
 * Received: {kind: "observed", seq, t_ms, poses, screen_found, messages}.
 * @param {{model: any, el: HTMLElement}} ctx
 */
function render({ model, el }) {
  el.classList.add("ozonav-camera");
  el.innerHTML = HTML;
  const $ = (sel) => el.querySelector(sel);
  const video = $(".ozonav-camera-video"), map = $(".ozonav-camera-map"), statusLine = $(".ozonav-camera-status");
  const figuresLine = $(".ozonav-camera-figures");
  const grab = document.createElement("canvas"), gg = grab.getContext("2d");
  const worker = encoder(), pending = new Map();   // seq -> the frame's {t_ms, began}
  const mg = map.getContext("2d");
  const backdrop = new Image();
  let stream = null, inFlight = null, seq = 0, lastSent = -Infinity, frameHandle = null, localProblem = "";
  let poses = [], screenFound = false, gone = false;
  const page = { grabbed: 0, skipped_busy: 0, replies: 0, timeouts: 0, rtt_ms: [], encode_ms: [], video: null };

  function showStatus() {
    // The kernel's words once it answered; the page's own until then (e.g. the kernel is busy).
    const problem = model.get("problem") || localProblem;
    statusLine.textContent = problem || model.get("status");
    statusLine.classList.toggle("ozonav-camera-problem", !!problem);
  }

  function drawMap() {
    const bd = model.get("backdrop") || {};
    const size = bd.size_mm || [1, 1];
    const w = 480, h = Math.max(1, Math.round(w * size[1] / size[0])), s = w / size[0];
    if (map.width !== w || map.height !== h) { map.width = w; map.height = h; }
    mg.fillStyle = "#ffffff";
    mg.fillRect(0, 0, w, h);
    if (backdrop.complete && backdrop.naturalWidth) mg.drawImage(backdrop, 0, 0, w, h);
    if (!screenFound && model.get("status") !== "waiting for the camera") {
      mg.fillStyle = "rgba(255, 255, 255, 0.6)";
      mg.fillRect(0, 0, w, h);
    }
    for (const p of poses) {
      const x = p.x_mm * s, y = p.y_mm * s, r = ROBOT_RADIUS_MM * s, a = p.heading_deg * Math.PI / 180;
      mg.beginPath();
      mg.arc(x, y, r, 0, 2 * Math.PI);
      mg.fillStyle = p.confidence >= 0.5 ? "rgba(20, 60, 200, 0.75)" : "rgba(200, 120, 20, 0.75)";
      mg.fill();
      mg.beginPath();   // heading: screen mm, y down (as the display draws)
      mg.moveTo(x, y);
      mg.lineTo(x + 1.6 * r * Math.cos(a), y + 1.6 * r * Math.sin(a));
      mg.strokeStyle = "#000000";
      mg.lineWidth = 2;
      mg.stroke();
      mg.fillStyle = "#ffffff";
      mg.font = `bold ${Math.max(10, Math.round(r))}px sans-serif`;
      mg.textAlign = "center"; mg.textBaseline = "middle";
      mg.fillText(String(p.robot), x, y);
    }
  }

  function pageFigures() {
    return { grabbed: page.grabbed, skipped_busy: page.skipped_busy, replies: page.replies,
             timeouts: page.timeouts, p50_round_trip_ms: percentile(page.rtt_ms, 0.5),
             p95_round_trip_ms: percentile(page.rtt_ms, 0.95), p95_encode_ms: percentile(page.encode_ms, 0.95),
             video: page.video, encoder: worker ? "worker" : "toBlob" };
  }

  function fail(name, message) {
    localProblem = name === "NotAllowedError" ? "camera permission denied" : `camera: ${name}`;
    showStatus();
    model.send({ kind: "camera-error", name, message: String(message || "") });
  }

  async function start() {
    stop();
    localProblem = "";
    if (model.get("source") !== "browser") { video.hidden = true; showStatus(); return; }
    if (!(navigator.mediaDevices && navigator.mediaDevices.getUserMedia)) { fail("NoMediaDevices", ""); return; }
    try {
      stream = await navigator.mediaDevices.getUserMedia({ audio: false, video: {
        width: { ideal: model.get("width") }, height: { ideal: model.get("height") },
        frameRate: { ideal: Math.max(model.get("rate"), 15) } } });
    } catch (err) {
      fail(err && err.name ? err.name : "Error", err && err.message);
      return;
    }
    if (gone) { stop(); return; }
    const track = stream.getVideoTracks()[0];
    track.addEventListener("ended", () => model.send({ kind: "camera-ended" }));
    const settings = track.getSettings();
    page.video = [settings.width, settings.height, settings.frameRate];
    video.srcObject = stream;
    await video.play().catch(() => {});
    model.send({ kind: "camera-started", settings: page.video });
    schedule();
  }

  function stop() {
    if (frameHandle !== null && video.cancelVideoFrameCallback) video.cancelVideoFrameCallback(frameHandle);
    frameHandle = null;
    if (stream) for (const t of stream.getTracks()) t.stop();
    stream = null;
    inFlight = null;
  }

  function schedule() {
    if (stream && !gone) frameHandle = video.requestVideoFrameCallback(onFrame);
  }

  function onFrame(now, meta) {
    schedule();
    if (!model.get("active") || !video.videoWidth) return;
    if (inFlight !== null) {
      const waited = performance.now() - inFlight.sentAt;
      if (waited >= BUSY_MS && !localProblem) {
        localProblem = "the kernel is busy (a cell is running): poses resume when it is idle";
        showStatus();
      }
      if (waited < GIVE_UP_MS) { page.skipped_busy++; return; }
      page.timeouts++;
      inFlight = null;
    }
    if (now - lastSent < 1000 / model.get("rate") - 2) return;
    lastSent = now;
    // The frame's capture time where the browser knows it (a webcam's), else when it was presented.
    const captured = epochMs(meta && meta.captureTime ? meta.captureTime : now);
    const began = performance.now();
    const mine = { seq: ++seq, t_ms: captured, sentAt: began, began };
    inFlight = mine;
    page.grabbed++;
    if (worker) {
      pending.set(mine.seq, mine);
      createImageBitmap(video).then((bitmap) => worker.postMessage(
        { bitmap, quality: model.get("quality"), seq: mine.seq }, [bitmap]))
        .catch(() => { pending.delete(mine.seq); if (inFlight === mine) inFlight = null; });
      return;
    }
    grab.width = video.videoWidth; grab.height = video.videoHeight;
    gg.drawImage(video, 0, 0);
    grab.toBlob(async (blob) => {
      if (!blob || inFlight !== mine) { if (inFlight === mine) inFlight = null; return; }
      send(mine, await blob.arrayBuffer());
    }, "image/jpeg", model.get("quality"));
  }

  function send(frame, buffer) {
    if (page.encode_ms.length < KEEP) page.encode_ms.push(performance.now() - frame.began);
    model.send({ kind: "frame", seq: frame.seq, t_ms: frame.t_ms, page: pageFigures() }, undefined, [buffer]);
  }

  if (worker) {
    worker.onmessage = (e) => {
      const frame = pending.get(e.data.seq);
      pending.delete(e.data.seq);
      if (frame && inFlight === frame) send(frame, e.data.buffer);
    };
  }

  function onMessage(msg) {
    if (!msg || msg.kind !== "observed") return;
    if (msg.seq !== undefined && msg.seq !== null) {   // the answer to a frame of this page
      page.replies++;
      if (page.rtt_ms.length >= KEEP) page.rtt_ms.shift();
      page.rtt_ms.push(epochMs(performance.now()) - msg.t_ms);
      if (inFlight !== null && msg.seq >= inFlight.seq) inFlight = null;
      if (localProblem.startsWith("the kernel is busy")) localProblem = "";
      showStatus();
    }
    if (msg.poses) { poses = msg.poses; screenFound = msg.screen_found; }
    drawMap();
    const p95 = percentile(page.rtt_ms, 0.95);
    figuresLine.textContent = p95 === null ? "" : `${page.replies} frames · round trip p95 ${p95.toFixed(0)} ms`;
  }

  const pauseButton = $("[data-act=pause]");
  const showActive = () => { pauseButton.textContent = model.get("active") ? "Pause" : "Resume"; };
  pauseButton.addEventListener("click", () => { model.set("active", !model.get("active")); model.save_changes(); });
  $("[data-act=retry]").addEventListener("click", () => { start(); });
  backdrop.onload = drawMap;
  const loadBackdrop = () => { backdrop.src = (model.get("backdrop") || {}).png || ""; drawMap(); };
  model.on("msg:custom", onMessage);
  model.on("change:status", showStatus);
  model.on("change:problem", showStatus);
  model.on("change:active", showActive);
  model.on("change:backdrop", loadBackdrop);
  model.on("change:source", start);

  // For the browser test and the benchmark: the page's figures and what it shows, without the kernel.
  el.ozonavCamera = () => ({ ...pageFigures(), status: statusLine.textContent,
    problem: statusLine.classList.contains("ozonav-camera-problem"), poses, screen_found: screenFound });

  loadBackdrop();
  showActive();
  showStatus();
  start();
  return () => { gone = true; stop(); if (worker) worker.terminate(); };
}

export default { render };
