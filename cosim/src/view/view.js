// The view of a robot run (cosim view, docs/view.md): the robot drawn to scale from the
// plant's parameters, time controls, linked plots. Everything is drawn here on canvases;
// the run's data is the JSON element "run-data" written by cosim.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("run-data").textContent);
  const time = data.time;
  const series = data.series;
  const frames = time.length;
  const missing = [];

  const COLOURS = {
    sky: "#ffffff", floor: "#555555", body: "#3b6ea5", bodyFallen: "#b03020", wheel: "#333333",
    ray: "#e08a00", measured: "#7a3db8", reference: "#287a3e", estimate: "#e08a00", limit: "#999999",
  };

  // ---- parameters: the run's values, or a stand-in that the page names ----------------
  function parameter(instance, name, standIn, why) {
    const table = data.parameters[instance];
    const entry = table && table[name];
    if (entry && entry.value !== null && Number.isFinite(entry.value)) {
      return entry.value;
    }
    if (why) {
      missing.push(`${instance} parameter ${name}: ${why}`);
    }
    return standIn;
  }

  const l = parameter("plant", "l", 0.3, "drawn with l = 0.3 m");
  const wheelRadius = parameter("plant", "wheel_radius", 0.05, "drawn with a 5 cm wheel");
  const irDistance = parameter("plant", "ir_sensor_distance", 0.05, "sensors drawn 5 cm from the axle");
  const irHeight = parameter("plant", "ir_sensor_height", 0.1, "sensors drawn 10 cm above the floor");
  const tipOver = parameter("plant", "tip_over_angle", null, "no tip-over line on the tilt plot");
  // The body's outline: the plant's body_height / body_width when it has them, else a
  // uniform rod of twice l (its centre of mass is at l) and a fifth of that wide.
  const bodyHeight = parameter("plant", "body_height", 2 * l, null);
  const bodyWidth = parameter("plant", "body_width", Math.max(0.2 * bodyHeight, 2 * irDistance * 0.4), null);
  const countsPerRev = parameter("plant", "encoder_counts_per_rev", null, "wheels drawn without spokes turning");
  const ir = {
    k: parameter("plant", "ir_curve_k", null, "no measured IR distances"),
    v0: parameter("plant", "ir_curve_v0", 0, null),
    bits: parameter("plant", "adc_bits", 12, null),
    reference: parameter("plant", "adc_reference_voltage", 5, null),
  };
  const commandLimit = parameter("controller", "command_limit", null, "no command limits on the plot");
  for (const name of data.missingColumns) {
    missing.push(`column ${name}: not in the CSV, not drawn`);
  }

  // ---- the current frame ---------------------------------------------------------------
  const view = { frame: 0, now: time[0], playing: false, speed: 1, drawn: null };

  function value(role, frame) {
    const values = series[role];
    return values ? values[frame] : null;
  }

  /** The last frame at or before time t (binary search: rows are in time order). */
  function frameAt(t) {
    let low = 0;
    let high = frames - 1;
    if (t <= time[0]) return 0;
    while (low < high) {
      const middle = (low + high + 1) >> 1;
      if (time[middle] <= t) low = middle; else high = middle - 1;
    }
    return low;
  }

  /** The distance an IR sensor reports, from its ADC counts through the sensor's curve. */
  function measuredDistance(counts) {
    if (counts === null || ir.k === null) return null;
    const volts = counts * ir.reference / (2 ** ir.bits - 1);
    return volts > ir.v0 ? ir.k / (volts - ir.v0) : Infinity;
  }

  // ---- the robot -----------------------------------------------------------------------
  const robotCanvas = document.getElementById("robot");

  /** A canvas sized to its box (sharp on high-density screens); draws in CSS pixels. */
  function fit(canvas) {
    const ratio = window.devicePixelRatio || 1;
    const box = canvas.getBoundingClientRect();
    canvas.width = Math.round(box.width * ratio);
    canvas.height = Math.round(box.height * ratio);
    const context = canvas.getContext("2d");
    context.setTransform(ratio, 0, 0, ratio, 0, 0);
    return { context, width: box.width, height: box.height };
  }

  let robotSurface = null;

  /** World (x along +p, y up, metres) to canvas pixels, the camera on the axle. */
  function camera(surface, p) {
    const scale = 0.75 * surface.height / (bodyHeight + wheelRadius);
    const floorY = surface.height - 56;
    const x = (worldX) => surface.width / 2 + (worldX - p) * scale;
    return { scale, floorY, x, point: (worldX, worldY) => ({ x: x(worldX), y: floorY - worldY * scale }) };
  }

  function drawFloor(c, cam, p, width) {
    c.strokeStyle = COLOURS.floor;
    c.fillStyle = COLOURS.floor;
    c.lineWidth = 2;
    c.beginPath();
    c.moveTo(0, cam.floorY);
    c.lineTo(width, cam.floorY);
    c.stroke();
    c.lineWidth = 1;
    c.font = "12px sans-serif";
    c.textAlign = "center";
    const span = width / cam.scale / 2 + 0.1;
    for (let tenth = Math.ceil((p - span) * 10); tenth <= (p + span) * 10; tenth++) {
      const x = cam.x(tenth / 10);
      const major = tenth % 5 === 0;
      c.beginPath();
      c.moveTo(x, cam.floorY);
      c.lineTo(x, cam.floorY + (major ? 12 : 6));
      c.stroke();
      if (major) c.fillText(`${(tenth / 10).toFixed(1)} m`, x, cam.floorY + 26);
    }
  }

  function drawReference(c, cam, reference, width) {
    if (reference === null) return;
    const x = Math.min(Math.max(cam.x(reference), 8), width - 8);
    c.fillStyle = COLOURS.reference;
    c.beginPath();
    c.moveTo(x, cam.floorY);
    c.lineTo(x - 7, cam.floorY + 14);
    c.lineTo(x + 7, cam.floorY + 14);
    c.closePath();
    c.fill();
    c.textAlign = x < 80 ? "left" : x > width - 80 ? "right" : "center";
    c.font = "12px sans-serif";
    c.fillText(`reference ${reference.toFixed(3)} m`, x, cam.floorY + 46);
  }

  function drawWheel(c, cam, axle, angle) {
    const radius = wheelRadius * cam.scale;
    c.strokeStyle = COLOURS.wheel;
    c.fillStyle = "#dddddd";
    c.lineWidth = 3;
    c.beginPath();
    c.arc(axle.x, axle.y, radius, 0, 2 * Math.PI);
    c.fill();
    c.stroke();
    if (angle === null) return;
    c.lineWidth = 2;
    for (let spoke = 0; spoke < 3; spoke++) {
      // The wheel's angle in the world, clockwise on screen while rolling towards +p.
      const a = angle + spoke * 2 * Math.PI / 3;
      c.beginPath();
      c.moveTo(axle.x, axle.y);
      c.lineTo(axle.x + radius * Math.sin(a), axle.y - radius * Math.cos(a));
      c.stroke();
    }
  }

  /** One side's IR pair: the true ray to the floor, and where each sensor's reading puts it. */
  function drawRays(c, cam, sensor, down, readings) {
    // The ray leaves along the body's "down" (−u); it meets the floor after y / cos θ.
    const length = down.y < 0 && sensor.y > 0 ? sensor.y / -down.y : null;
    const at = (d) => cam.point(sensor.x + d * down.x, sensor.y + d * down.y);
    const start = cam.point(sensor.x, sensor.y);
    c.strokeStyle = COLOURS.ray;
    c.lineWidth = 1.5;
    c.setLineDash([5, 4]);
    c.beginPath();
    c.moveTo(start.x, start.y);
    const end = at(length === null ? 2 * bodyHeight : length);
    c.lineTo(end.x, end.y);
    c.stroke();
    c.setLineDash([]);
    const shown = [];
    readings.forEach((distance, index) => {
      if (distance === null) return;
      shown.push(Number.isFinite(distance) ? `${(100 * distance).toFixed(1)}` : "far");
      if (!Number.isFinite(distance)) return;
      const mark = at(distance);
      c.fillStyle = COLOURS.measured;
      c.beginPath();
      c.arc(mark.x + (index === 0 ? -3 : 3), mark.y, 3.5, 0, 2 * Math.PI);
      c.fill();
    });
    return { length, shown };
  }

  /** The IR readings as text in the stage's corner: near the wheel there is no room. */
  function drawReadings(c, rays) {
    c.fillStyle = COLOURS.measured;
    c.font = "13px sans-serif";
    c.textAlign = "left";
    let y = 20;
    for (const side of ["front", "back"]) {
      const ray = rays[side];
      const truth = ray.length === null ? "—" : (100 * ray.length).toFixed(1);
      const measured = ray.shown.length ? ray.shown.join(" / ") : "—";
      c.fillText(`IR ${side}: measured L / R ${measured} cm (dots), ray ${truth} cm (dashed)`, 12, y);
      y += 18;
    }
  }

  function bodyOutline(c, cam, axle, up, forward) {
    const corner = (along, across) => cam.point(
      axle.x + along * up.x + across * forward.x,
      axle.y + along * up.y + across * forward.y);
    const half = bodyWidth / 2;
    const corners = [corner(0, -half), corner(bodyHeight, -half), corner(bodyHeight, half), corner(0, half)];
    c.beginPath();
    corners.forEach((point, i) => (i ? c.lineTo(point.x, point.y) : c.moveTo(point.x, point.y)));
    c.closePath();
  }

  function drawRobot() {
    const surface = robotSurface;
    const c = surface.context;
    const frame = view.frame;
    const theta = value("theta", frame);
    const p = value("p", frame);
    const fallen = value("fallen", frame) === 1;
    c.fillStyle = COLOURS.sky;
    c.fillRect(0, 0, surface.width, surface.height);
    if (theta === null || p === null) {
      // A NaN or infinite θ or p in the CSV (JSON null): nothing to draw at this time.
      c.fillStyle = COLOURS.bodyFallen;
      c.font = "16px sans-serif";
      c.fillText("θ or p is not a finite number in this row: the robot is not drawn", 12, 40);
      view.drawn = null;
      return;
    }
    const cam = camera(surface, p);
    drawFloor(c, cam, p, surface.width);
    drawReference(c, cam, value("reference", frame), surface.width);
    // θ > 0 leans the body towards −p: up u = (−sin θ, cos θ), forward f = (cos θ, sin θ).
    const up = { x: -Math.sin(theta), y: Math.cos(theta) };
    const forward = { x: Math.cos(theta), y: Math.sin(theta) };
    const axleWorld = { x: p, y: wheelRadius };
    const along = (base, d, direction) => ({ x: base.x + d * direction.x, y: base.y + d * direction.y });
    const mount = along(axleWorld, irHeight - wheelRadius, up);
    c.fillStyle = fallen ? COLOURS.bodyFallen : COLOURS.body;
    bodyOutline(c, cam, axleWorld, up, forward);
    c.fill();
    const down = { x: -up.x, y: -up.y };
    const rays = {};
    for (const [side, sign] of [["front", 1], ["back", -1]]) {
      const sensor = along(mount, sign * irDistance, forward);
      const readings = [`ir_${side}_left`, `ir_${side}_right`].map((role) => measuredDistance(value(role, frame)));
      rays[side] = drawRays(c, cam, sensor, down, readings);
      const px = cam.point(sensor.x, sensor.y);
      c.fillStyle = "#222222";
      c.fillRect(px.x - 5, px.y - 4, 10, 8);
    }
    const ends = [-irDistance, irDistance].map((d) => along(mount, d, forward)).map((w) => cam.point(w.x, w.y));
    c.strokeStyle = "#222222";
    c.lineWidth = 3;
    c.beginPath();
    c.moveTo(ends[0].x, ends[0].y);
    c.lineTo(ends[1].x, ends[1].y);
    c.stroke();
    const encoder = value("encoder", frame);
    const known = encoder !== null && countsPerRev !== null;
    const wheelAngle = known ? encoder * 2 * Math.PI / countsPerRev - theta : null;
    const axle = cam.point(axleWorld.x, axleWorld.y);
    drawWheel(c, cam, axle, wheelAngle);
    const com = cam.point(axleWorld.x + l * up.x, axleWorld.y + l * up.y);
    c.fillStyle = "#ffffff";
    c.beginPath();
    c.arc(com.x, com.y, 4, 0, 2 * Math.PI);
    c.fill();
    const top = cam.point(axleWorld.x + bodyHeight * up.x, axleWorld.y + bodyHeight * up.y);
    const probe = cam.point(axleWorld.x + 0.6 * l * up.x, axleWorld.y + 0.6 * l * up.y);
    drawReadings(c, rays);
    const rayLengths = { front: rays.front.length, back: rays.back.length };
    view.drawn = { theta, p, fallen, axle, top, com, probe, scale: cam.scale, wheelAngle, rayLengths };
  }

  // ---- plots ---------------------------------------------------------------------------
  const PLOTS = [
    { title: "tilt θ, rad",
      lines: [["theta", "plant θ (true)", COLOURS.body], ["tilt_estimate", estimateLabel(), COLOURS.estimate]],
      limits: tipOver === null ? [] : [tipOver, -tipOver], limitsInRange: false },
    { title: "position p, m",
      lines: [["p", "plant p", COLOURS.body], ["reference", referenceLabel(), COLOURS.reference]],
      limits: [], limitsInRange: false },
    { title: "motor command", lines: [["motor_command", "controller's command", COLOURS.body]],
      limits: commandLimit === null ? [] : [commandLimit, -commandLimit], limitsInRange: true },
  ];
  /** The estimate's legend names its column (the estimator's output or the IR angle). */
  function estimateLabel() {
    const column = data.columns.tilt_estimate;
    return column ? `controller's estimate (${column.split(".").pop()})` : "controller's estimate";
  }

  /** The reference's legend says where it came from when it was not recorded. */
  function referenceLabel() {
    const sources = { signal: "the system's signal", "start value": "its start value, not recorded" };
    const from = sources[data.referenceFrom];
    return from ? `reference (${from})` : "reference";
  }
  const MARGIN = { left: 64, right: 12, top: 20, bottom: 22 };

  function range(plot) {
    let low = Infinity;
    let high = -Infinity;
    for (const [role] of plot.lines) {
      for (const v of series[role] || []) {
        if (v !== null && Number.isFinite(v)) { low = Math.min(low, v); high = Math.max(high, v); }
      }
    }
    if (plot.limitsInRange) for (const v of plot.limits) { low = Math.min(low, v); high = Math.max(high, v); }
    if (!Number.isFinite(low)) { low = -1; high = 1; }
    if (high - low < 1e-12) { low -= 0.5; high += 0.5; }
    const pad = 0.05 * (high - low);
    return [low - pad, high + pad];
  }

  /** Round tick values (steps of 1, 2 or 5 times a power of ten) across [low, high]. */
  function ticks(low, high, count) {
    const raw = (high - low) / count;
    const power = 10 ** Math.floor(Math.log10(raw));
    const step = [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw);
    const values = [];
    for (let v = Math.ceil(low / step) * step; v <= high + 1e-9 * step; v += step) {
      values.push(Math.abs(v) < 1e-12 * step ? 0 : v);
    }
    return values;
  }

  function label(v) {
    const extreme = Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-3 && v !== 0);
    return extreme ? v.toExponential(1) : String(Number(v.toPrecision(4)));
  }

  function plotScales(plot, width, height) {
    const [low, high] = plot.range;
    const t0 = time[0];
    const t1 = time[frames - 1] > t0 ? time[frames - 1] : t0 + 1;
    return {
      x: (t) => MARGIN.left + (t - t0) / (t1 - t0) * (width - MARGIN.left - MARGIN.right),
      t: (x) => t0 + (x - MARGIN.left) / (width - MARGIN.left - MARGIN.right) * (t1 - t0),
      y: (v) => MARGIN.top + (high - v) / (high - low) * (height - MARGIN.top - MARGIN.bottom),
    };
  }

  /** The plot without its cursor, drawn once per size into an offscreen canvas. */
  function drawPlotBackground(plot) {
    const surface = fit(plot.canvas);
    const ratio = window.devicePixelRatio || 1;
    const offscreen = document.createElement("canvas");
    offscreen.width = plot.canvas.width;
    offscreen.height = plot.canvas.height;
    const c = offscreen.getContext("2d");
    c.setTransform(ratio, 0, 0, ratio, 0, 0);
    const s = plotScales(plot, surface.width, surface.height);
    c.fillStyle = "#ffffff";
    c.fillRect(0, 0, surface.width, surface.height);
    c.strokeStyle = "#cccccc";
    const inner = { width: surface.width - MARGIN.left - MARGIN.right, height: surface.height - MARGIN.top - MARGIN.bottom };
    c.strokeRect(MARGIN.left, MARGIN.top, inner.width, inner.height);
    c.fillStyle = "#444444";
    c.font = "11px sans-serif";
    c.textAlign = "right";
    const right = surface.width - MARGIN.right;
    for (const v of ticks(plot.range[0], plot.range[1], 4)) {
      c.fillStyle = "#444444";
      c.fillText(label(v), MARGIN.left - 4, s.y(v) + 4);
      c.fillStyle = "#eeeeee";
      c.fillRect(MARGIN.left, s.y(v), right - MARGIN.left, 1);
    }
    c.textAlign = "center";
    c.fillStyle = "#444444";
    for (const t of ticks(time[0], time[frames - 1], 10)) {
      c.fillText(`${label(t)} s`, s.x(t), surface.height - 6);
    }
    c.setLineDash([4, 4]);
    c.strokeStyle = COLOURS.limit;
    for (const v of plot.limits) {
      if (v < plot.range[0] || v > plot.range[1]) continue;
      c.beginPath();
      c.moveTo(MARGIN.left, s.y(v));
      c.lineTo(surface.width - MARGIN.right, s.y(v));
      c.stroke();
    }
    c.setLineDash([]);
    let legend = MARGIN.left + 4;
    c.textAlign = "left";
    c.fillStyle = "#222222";
    c.fillText(plot.title, legend, 13);
    legend += c.measureText(plot.title).width + 16;
    for (const [role, label, colour] of plot.lines) {
      const values = series[role];
      if (!values) continue;
      c.strokeStyle = colour;
      c.lineWidth = 1.5;
      c.beginPath();
      let pen = false;
      values.forEach((v, i) => {
        if (v === null || !Number.isFinite(v)) { pen = false; return; }
        if (pen) c.lineTo(s.x(time[i]), s.y(v)); else c.moveTo(s.x(time[i]), s.y(v));
        pen = true;
      });
      c.stroke();
      c.fillStyle = colour;
      c.fillText(label, legend, 13);
      legend += c.measureText(label).width + 16;
    }
    plot.surface = surface;
    plot.background = offscreen;
    plot.scales = s;
  }

  function drawPlotCursor(plot) {
    const { context: c, height } = plot.surface;
    c.setTransform(1, 0, 0, 1, 0, 0);
    c.drawImage(plot.background, 0, 0);
    const ratio = window.devicePixelRatio || 1;
    c.setTransform(ratio, 0, 0, ratio, 0, 0);
    const x = plot.scales.x(view.now);
    c.strokeStyle = "#d02020";
    c.lineWidth = 1;
    c.beginPath();
    c.moveTo(x, MARGIN.top);
    c.lineTo(x, height - MARGIN.bottom);
    c.stroke();
  }

  function buildPlots() {
    const holder = document.getElementById("plots");
    for (const plot of PLOTS) {
      plot.canvas = document.createElement("canvas");
      plot.canvas.className = "plot";
      plot.canvas.setAttribute("aria-label", plot.title);
      plot.range = range(plot);
      holder.appendChild(plot.canvas);
      plot.canvas.addEventListener("click", (event) => {
        const box = plot.canvas.getBoundingClientRect();
        seek(plot.scales.t(event.clientX - box.left));
      });
    }
  }

  // ---- time controls -------------------------------------------------------------------
  const slider = document.getElementById("slider");
  const playButton = document.getElementById("play");
  const speedSelect = document.getElementById("speed");
  const speeds = Array.from(speedSelect.options).map((o) => Number(o.value));

  function show() {
    drawRobot();
    PLOTS.forEach(drawPlotCursor);
    slider.value = String(view.frame);
    const shown = (role, digits) => {
      const v = value(role, view.frame);
      return v === null ? "—" : v.toFixed(digits);
    };
    document.getElementById("clock").textContent =
      `t = ${view.now.toFixed(3)} s · θ = ${shown("theta", 4)} rad · p = ${shown("p", 3)} m`;
    const fallen = value("fallen", view.frame) === 1 && data.headline.fellAt !== null;
    const banner = document.getElementById("fallen-banner");
    banner.hidden = !fallen;
    banner.textContent = fallen ? `FALLEN at t = ${data.headline.fellAt.toFixed(3)} s` : "";
    playButton.textContent = view.playing ? "Pause" : "Play";
  }

  function seekFrame(frame) {
    view.frame = Math.min(Math.max(Math.round(frame), 0), frames - 1);
    view.now = time[view.frame];
    show();
  }

  function seek(t) {
    view.frame = frameAt(t);
    view.now = Math.min(Math.max(t, time[0]), time[frames - 1]);
    show();
  }

  let lastTick = null;
  function tick(stamp) {
    if (!view.playing) return;
    if (lastTick !== null) {
      const now = view.now + (stamp - lastTick) / 1000 * view.speed;
      if (now >= time[frames - 1]) {
        view.playing = false;
        seekFrame(frames - 1);
        return;
      }
      seek(now);
    }
    lastTick = stamp;
    requestAnimationFrame(tick);
  }

  function play() {
    if (view.playing) return;
    if (view.frame >= frames - 1) seekFrame(0);
    view.playing = true;
    lastTick = null;
    show();
    requestAnimationFrame(tick);
  }

  function pause() {
    view.playing = false;
    show();
  }

  function setSpeed(speed) {
    view.speed = speed;
    speedSelect.value = String(speed);
  }

  function changeSpeed(direction) {
    const index = speeds.indexOf(view.speed) + direction;
    if (index >= 0 && index < speeds.length) setSpeed(speeds[index]);
  }

  function onKey(event) {
    if (event.target.tagName === "SELECT" || event.target.tagName === "INPUT") {
      if (event.key !== " ") return;
    }
    const actions = {
      " ": () => (view.playing ? pause() : play()),
      ArrowLeft: () => (event.shiftKey ? seek(view.now - 1) : seekFrame(view.frame - 1)),
      ArrowRight: () => (event.shiftKey ? seek(view.now + 1) : seekFrame(view.frame + 1)),
      Home: () => seekFrame(0),
      End: () => seekFrame(frames - 1),
      "[": () => changeSpeed(-1), "-": () => changeSpeed(-1),
      "]": () => changeSpeed(1), "+": () => changeSpeed(1),
    };
    const action = actions[event.key];
    if (action) {
      event.preventDefault();
      action();
    }
  }

  // ---- the text around the pictures ----------------------------------------------------
  function headline() {
    const h = data.headline;
    const parts = [];
    if (h.maxAbsTheta !== null) {
      parts.push(`max |θ| = ${h.maxAbsTheta.toFixed(4)} rad at t = ${h.maxAbsThetaAt.toFixed(3)} s`);
    }
    const fell = document.createElement("span");
    fell.className = h.fellAt === null ? "stood" : "fell";
    fell.textContent = h.fellAt === null ? "did not fall" : `fell at t = ${h.fellAt.toFixed(3)} s`;
    parts.push(fell);
    const shown = frames < data.rows ? ` (${frames} drawn, every peak kept)` : "";
    parts.push(`${h.start} s to ${h.stop} s, ${data.rows} rows${shown}`);
    // Text and elements only, never HTML made of data (docs/view.md).
    document.getElementById("headline").replaceChildren(...parts.flatMap((part, i) => (i ? [" · ", part] : [part])));
    document.getElementById("title").textContent = data.title;
    document.title = `cosim view: ${data.title}`;
  }

  function parameterTables() {
    const holder = document.getElementById("parameters");
    for (const role of ["plant", "controller"]) {
      const table = data.parameters[role];
      if (!table) continue;
      const element = document.createElement("table");
      const head = element.insertRow();
      const heading = head.appendChild(document.createElement("th"));
      heading.colSpan = 3;
      heading.textContent = `${role} (${role === "plant" ? data.plant : data.controller})`;
      for (const [name, entry] of Object.entries(table)) {
        const row = element.insertRow();
        row.className = entry.set ? "set" : "";
        row.insertCell().textContent = name;
        const cell = row.insertCell();
        cell.className = "value";
        const value = entry.value === null ? "?" : String(entry.value);
        cell.textContent = entry.item ? `${entry.item} (${value})` : value;
        row.insertCell().textContent = entry.unit || "";
      }
      holder.appendChild(element);
    }
    const note = document.createElement("p");
    note.textContent = "Bold: set by the system or --param; the others are the model description's start values.";
    holder.appendChild(note);
  }

  function missingNotice() {
    if (!data.parameters.plant) {
      missing.unshift(`the system has no instance ${data.plant}: its parameters are unknown`);
    }
    const element = document.getElementById("missing");
    if (!missing.length) return;
    element.hidden = false;
    const bold = document.createElement("b");
    bold.textContent = "Not in this run:";
    element.replaceChildren(bold, " ");
    const list = document.createElement("ul");
    for (const text of missing) list.appendChild(document.createElement("li")).textContent = text;
    element.appendChild(list);
  }

  function layout() {
    robotSurface = fit(robotCanvas);
    PLOTS.forEach(drawPlotBackground);
    show();
  }

  headline();
  missingNotice();
  parameterTables();
  buildPlots();
  slider.max = String(frames - 1);
  slider.addEventListener("input", () => seekFrame(Number(slider.value)));
  playButton.addEventListener("click", () => (view.playing ? pause() : play()));
  document.getElementById("back").addEventListener("click", () => seekFrame(view.frame - 1));
  document.getElementById("forward").addEventListener("click", () => seekFrame(view.frame + 1));
  speedSelect.addEventListener("change", () => setSpeed(Number(speedSelect.value)));
  document.addEventListener("keydown", onKey);
  window.addEventListener("resize", layout);
  layout();

  /** Where a canvas point is in the window, CSS pixels (for screenshots). */
  function inWindow(point) {
    const box = robotCanvas.getBoundingClientRect();
    return { x: box.left + point.x, y: box.top + point.y };
  }

  // The test hook (docs/view.md): what is drawn now, read-only, and the same moves the
  // controls make.
  window.robotView = {
    state() {
      const d = view.drawn;
      if (d === null) return { time: view.now, frame: view.frame, frames, rows: data.rows, drawn: false };
      return {
        drawn: true, time: view.now, frame: view.frame, frames, rows: data.rows,
        playing: view.playing, speed: view.speed,
        theta: d.theta, p: d.p, fallen: d.fallen, fallenBannerShown: !document.getElementById("fallen-banner").hidden,
        // The drawn body's angle from the vertical, from its drawn axle and top (canvas y down):
        // positive when the top is left of the axle, towards −p.
        bodyAngle: Math.atan2(d.axle.x - d.top.x, d.axle.y - d.top.y),
        axleToCentreOfMass: Math.hypot(d.com.x - d.axle.x, d.com.y - d.axle.y) / d.scale,
        pixelsPerMetre: d.scale, wheelAngle: d.wheelAngle, rayLengths: d.rayLengths, headline: data.headline,
        bodyProbe: inWindow(d.probe), skyProbe: inWindow({ x: 8, y: 8 }),
        bodyColour: d.fallen ? COLOURS.bodyFallen : COLOURS.body, skyColour: COLOURS.sky,
        missing: missing.slice(),
      };
    },
    seek, seekFrame, play, pause, setSpeed,
  };
})();
