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
    sensor: "#222222", gap: "#d02020",
  };

  // ---- parameters: the run's values, or a stand-in that the page names ----------------
  // The runs drawn: this one, then those it is compared with (`cosim view a.csv b.csv`).
  const runs = [data].concat(data.compare || []);

  function parameter(run, instance, name, standIn, why) {
    const table = run.parameters[instance];
    const entry = table && table[name];
    if (entry && entry.value !== null && Number.isFinite(entry.value)) {
      return entry.value;
    }
    if (why && run === data) {
      missing.push(`${instance} parameter ${name}: ${why}`);
    }
    return standIn;
  }

  /** A run's robot, to scale: its plant's geometry and sensor curve. */
  function geometryOf(run) {
    const plant = (name, standIn, why) => parameter(run, "plant", name, standIn, why);
    const l = plant("l", 0.3, "drawn with l = 0.3 m");
    const irDistance = plant("ir_sensor_distance", 0.05, "sensors drawn 5 cm from the axle");
    // The body's outline: the plant's body_height / body_width when it has them, else a
    // uniform rod of twice l (its centre of mass is at l) and a fifth of that wide.
    const bodyHeight = plant("body_height", 2 * l, null);
    return {
      l, irDistance, bodyHeight,
      wheelRadius: plant("wheel_radius", 0.05, "drawn with a 5 cm wheel"),
      irHeight: plant("ir_sensor_height", 0.1, "sensors drawn 10 cm above the floor"),
      bodyWidth: plant("body_width", Math.max(0.2 * bodyHeight, 2 * irDistance * 0.4), null),
      countsPerRev: plant("encoder_counts_per_rev", null, "wheels drawn without spokes turning"),
      backlash: plant("backlash", null, null),
      ir: {
        k: plant("ir_curve_k", null, "no measured IR distances"),
        v0: plant("ir_curve_v0", 0, null),
        bits: plant("adc_bits", 12, null),
        reference: plant("adc_reference_voltage", 5, null),
      },
    };
  }
  for (const run of runs) run.geometry = geometryOf(run);
  const shape = data.geometry;
  const tipOver = parameter(data, "plant", "tip_over_angle", null, "no tip-over line on the tilt plot");
  const commandLimit = parameter(data, "controller", "command_limit", null, "no command limits on the plot");
  for (const name of data.missingColumns) {
    missing.push(`column ${name}: not in the CSV, not drawn`);
  }

  // ---- the current frame ---------------------------------------------------------------
  const view = { frame: 0, now: time[0], playing: false, speed: 1, drawn: null, inset: null, zoom: 1, pan: { x: 0, y: 0 } };

  function value(role, frame, run = data) {
    const values = run.series[role];
    return values ? values[frame] : null;
  }

  /** The last frame of `run` at or before time t (binary search: rows are in time order). */
  function frameAt(t, run = data) {
    const time = run.time;
    let low = 0;
    let high = time.length - 1;
    if (t <= time[0]) return 0;
    while (low < high) {
      const middle = (low + high + 1) >> 1;
      if (time[middle] <= t) low = middle; else high = middle - 1;
    }
    return low;
  }

  // The controller reads any IR distance beyond 1 m as 1 m (controller/src/algorithm.rs):
  // a reading beyond it is out of range, whatever number the curve gives.
  const IR_RANGE = 1;
  const SENSORS = [["ir_front_left", "front left"], ["ir_front_right", "front right"],
    ["ir_back_left", "back left"], ["ir_back_right", "back right"]];
  const outOfRange = (distance) => distance !== null && !(distance <= IR_RANGE);

  /** The distance an IR sensor reports, from its ADC counts through the sensor's curve. */
  function measuredDistance(counts, ir = shape.ir) {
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

  /** World (x along +p, y up, metres) to canvas pixels: `scale` px/m, the world's x
   *  `centre` in the middle, the floor `floorY` px down. */
  function camera(surface, centre, scale, floorY) {
    const x = (worldX) => surface.width / 2 + (worldX - centre) * scale;
    return { scale, floorY, centre, x, point: (worldX, worldY) => ({ x: x(worldX), y: floorY - worldY * scale }) };
  }

  /** The stage's camera: on the axle, the whole robot in height, zoomed and panned. */
  function stageCamera(surface, p) {
    const scale = view.zoom * 0.75 * surface.height / (shape.bodyHeight + shape.wheelRadius);
    return camera(surface, p - view.pan.x / scale, scale, surface.height - 56 + view.pan.y);
  }

  function drawFloor(c, cam, width) {
    const p = cam.centre;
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

  function drawWheel(c, cam, axle, angle, g) {
    const radius = g.wheelRadius * cam.scale;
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
  function drawRays(c, cam, sensor, down, readings, g) {
    // The ray leaves along the body's "down" (−u); it meets the floor after y / cos θ.
    const length = down.y < 0 && sensor.y > 0 ? sensor.y / -down.y : null;
    const at = (d) => cam.point(sensor.x + d * down.x, sensor.y + d * down.y);
    const start = cam.point(sensor.x, sensor.y);
    c.strokeStyle = COLOURS.ray;
    c.lineWidth = 1.5;
    c.setLineDash([5, 4]);
    c.beginPath();
    c.moveTo(start.x, start.y);
    const end = at(length === null ? 2 * g.bodyHeight : length);
    c.lineTo(end.x, end.y);
    c.stroke();
    c.setLineDash([]);
    const shown = [];
    readings.forEach((distance, index) => {
      if (distance === null) return;
      shown.push(outOfRange(distance) ? "out of range" : `${(100 * distance).toFixed(1)}`);
      if (outOfRange(distance)) return;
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

  function bodyOutline(c, cam, axle, up, forward, g) {
    const corner = (along, across) => cam.point(
      axle.x + along * up.x + across * forward.x,
      axle.y + along * up.y + across * forward.y);
    const half = g.bodyWidth / 2;
    const corners = [corner(0, -half), corner(g.bodyHeight, -half), corner(g.bodyHeight, half), corner(0, half)];
    c.beginPath();
    corners.forEach((point, i) => (i ? c.lineTo(point.x, point.y) : c.moveTo(point.x, point.y)));
    c.closePath();
  }

  /** Run `run`'s robot at its row `frame`, in its own geometry: what was drawn, where. */
  function drawBody(c, cam, run, frame) {
    const g = run.geometry;
    const [theta, p] = [value("theta", frame, run), value("p", frame, run)];
    const fallen = value("fallen", frame, run) === 1;
    // θ > 0 leans the body towards −p: up u = (−sin θ, cos θ), forward f = (cos θ, sin θ).
    const up = { x: -Math.sin(theta), y: Math.cos(theta) };
    const forward = { x: Math.cos(theta), y: Math.sin(theta) };
    const axleWorld = { x: p, y: g.wheelRadius };
    const along = (base, d, direction) => ({ x: base.x + d * direction.x, y: base.y + d * direction.y });
    const mount = along(axleWorld, g.irHeight - g.wheelRadius, up);
    c.fillStyle = fallen ? COLOURS.bodyFallen : COLOURS.body;
    bodyOutline(c, cam, axleWorld, up, forward, g);
    c.fill();
    const down = { x: -up.x, y: -up.y };
    const rays = {};
    const sensors = {};
    for (const [side, sign] of [["front", 1], ["back", -1]]) {
      const sensor = along(mount, sign * g.irDistance, forward);
      const readings = [`ir_${side}_left`, `ir_${side}_right`].map((role) => measuredDistance(value(role, frame, run), g.ir));
      rays[side] = drawRays(c, cam, sensor, down, readings, g);
      const px = cam.point(sensor.x, sensor.y);
      sensors[side] = px;
      c.fillStyle = COLOURS.sensor;
      c.fillRect(px.x - 5, px.y - 4, 10, 8);
    }
    const ends = [-g.irDistance, g.irDistance].map((d) => along(mount, d, forward)).map((w) => cam.point(w.x, w.y));
    c.strokeStyle = COLOURS.sensor;
    c.lineWidth = 3;
    c.beginPath();
    c.moveTo(ends[0].x, ends[0].y);
    c.lineTo(ends[1].x, ends[1].y);
    c.stroke();
    const encoder = value("encoder", frame, run);
    const known = encoder !== null && g.countsPerRev !== null;
    const wheelAngle = known ? encoder * 2 * Math.PI / g.countsPerRev - theta : null;
    const axle = cam.point(axleWorld.x, axleWorld.y);
    drawWheel(c, cam, axle, wheelAngle, g);
    const com = cam.point(axleWorld.x + g.l * up.x, axleWorld.y + g.l * up.y);
    c.fillStyle = "#ffffff";
    c.beginPath();
    c.arc(com.x, com.y, 4, 0, 2 * Math.PI);
    c.fill();
    const top = cam.point(axleWorld.x + g.bodyHeight * up.x, axleWorld.y + g.bodyHeight * up.y);
    const probe = cam.point(axleWorld.x + 0.6 * g.l * up.x, axleWorld.y + 0.6 * g.l * up.y);
    const rayLengths = { front: rays.front.length, back: rays.back.length };
    return { theta, p, fallen, axle, top, com, probe, scale: cam.scale, wheelAngle, rayLengths, rays, sensors };
  }

  /** The floor, the reference, the compared runs' robots (translucent) and this run's. */
  function drawScene(surface, cam) {
    const c = surface.context;
    drawFloor(c, cam, surface.width);
    drawReference(c, cam, value("reference", view.frame), surface.width);
    for (const run of runs.slice(1)) {
      const frame = frameAt(view.now, run);
      if (value("theta", frame, run) === null || value("p", frame, run) === null) continue;
      c.globalAlpha = 0.35;
      drawBody(c, cam, run, frame);
      c.globalAlpha = 1;
    }
    return drawBody(c, cam, data, view.frame);
  }

  function drawRobot() {
    const surface = robotSurface;
    const c = surface.context;
    const frame = view.frame;
    const [theta, p] = [value("theta", frame), value("p", frame)];
    c.fillStyle = COLOURS.sky;
    c.fillRect(0, 0, surface.width, surface.height);
    if (theta === null || p === null) {
      // A NaN or infinite θ or p in the CSV (JSON null): nothing to draw at this time.
      c.fillStyle = COLOURS.bodyFallen;
      c.font = "16px sans-serif";
      c.fillText("θ or p is not a finite number in this row: the robot is not drawn", 12, 40);
      view.drawn = null;
      view.inset = null;
      return;
    }
    view.drawn = drawScene(surface, stageCamera(surface, p));
    drawReadings(c, view.drawn.rays);
    drawInset(p);
  }

  // ---- the inset: the base magnified, following the robot ------------------------------
  const insetCanvas = document.getElementById("inset");
  let insetSurface = null;

  /** The inset's camera on the axle: the sensor bar and the wheel fill it. */
  function insetCamera(surface, p) {
    const span = Math.max(4.4 * shape.irDistance, 3 * shape.wheelRadius);
    const tall = 1.4 * Math.max(shape.irHeight, 2 * shape.wheelRadius);
    return camera(surface, p, Math.min(surface.width / span, (surface.height - 40) / tall), surface.height - 30);
  }

  /** The gear play at the hub: a red wedge `backlash` wide on the first spoke. */
  function drawBacklash(c, cam, drawn) {
    const play = shape.backlash;
    if (play === null || !(play > 0) || drawn.wheelAngle === null) return false;
    // A spoke at wheel angle a points along (sin a, −cos a) on the canvas: angle a − π/2.
    const at = drawn.wheelAngle - Math.PI / 2;
    const radius = 0.7 * shape.wheelRadius * cam.scale;
    c.fillStyle = COLOURS.gap;
    c.beginPath();
    c.moveTo(drawn.axle.x, drawn.axle.y);
    c.arc(drawn.axle.x, drawn.axle.y, radius, at - play / 2, at + play / 2);
    c.closePath();
    c.fill();
    return true;
  }

  function drawBacklashLabel(c) {
    c.fillStyle = COLOURS.gap;
    c.font = "12px sans-serif";
    c.textAlign = "left";
    c.fillText(`backlash gap ${shape.backlash} rad (red wedge on the hub)`, 6, 30);
  }

  function drawInset(p) {
    const surface = insetSurface;
    const c = surface.context;
    c.fillStyle = COLOURS.sky;
    c.fillRect(0, 0, surface.width, surface.height);
    const cam = insetCamera(surface, p);
    const drawn = drawScene(surface, cam);
    const backlash = drawBacklash(c, cam, drawn);
    c.fillStyle = "rgba(255, 255, 255, 0.85)";
    c.fillRect(1, 1, surface.width - 2, 36);
    if (backlash) drawBacklashLabel(c);
    c.fillStyle = "#222222";
    c.font = "12px sans-serif";
    c.textAlign = "left";
    c.fillText(`the base, ×${(cam.scale / view.drawn.scale).toFixed(1)}: sensors, rays, floor marks`, 6, 14);
    c.strokeStyle = "#888888";
    c.lineWidth = 1;
    c.strokeRect(0.5, 0.5, surface.width - 1, surface.height - 1);
    view.inset = { drawn, scale: cam.scale, backlash };
  }

  // ---- zoom and pan on the stage -------------------------------------------------------
  function zoomBy(factor) {
    view.zoom = Math.min(Math.max(view.zoom * factor, 1), 10);
    show();
  }

  function panBy(dx, dy) {
    view.pan = { x: view.pan.x + dx, y: view.pan.y + dy };
    show();
  }

  function resetZoom() {
    view.zoom = 1;
    view.pan = { x: 0, y: 0 };
    show();
  }

  let dragged = null;
  robotCanvas.addEventListener("wheel", (event) => {
    event.preventDefault();
    zoomBy(event.deltaY < 0 ? 1.25 : 0.8);
  }, { passive: false });
  robotCanvas.addEventListener("pointerdown", (event) => {
    dragged = { x: event.clientX, y: event.clientY };
    robotCanvas.setPointerCapture(event.pointerId);
  });
  robotCanvas.addEventListener("pointermove", (event) => {
    if (dragged === null) return;
    panBy(event.clientX - dragged.x, event.clientY - dragged.y);
    dragged = { x: event.clientX, y: event.clientY };
  });
  robotCanvas.addEventListener("pointerup", () => { dragged = null; });
  robotCanvas.addEventListener("dblclick", resetZoom);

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
  // One colour per run when runs are compared (the first is this run's).
  const RUN_COLOURS = ["#3b6ea5", "#d0542c", "#2f9e44", "#8e44ad", "#b8860b"];

  function range(plot) {
    let low = Infinity;
    let high = -Infinity;
    for (const run of runs) {
      for (const [role] of plot.lines) {
        for (const v of run.series[role] || []) {
          if (v !== null && Number.isFinite(v)) { low = Math.min(low, v); high = Math.max(high, v); }
        }
      }
    }
    if (plot.limitsInRange) for (const v of plot.limits) { low = Math.min(low, v); high = Math.max(high, v); }
    if (!Number.isFinite(low)) { low = -1; high = 1; }
    if (high - low < 1e-12) { low -= 0.5; high += 0.5; }
    const pad = 0.05 * (high - low);
    return [low - pad, high + pad];
  }

  function plotScales(plot, width, height) {
    const [low, high] = plot.range;
    const t0 = Math.min(...runs.map((run) => run.time[0]));
    const last = Math.max(...runs.map((run) => run.time[run.time.length - 1]));
    const t1 = last > t0 ? last : t0 + 1;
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
    const yTicks = axis.ticks(plot.range[0], plot.range[1]);
    yTicks.values.forEach((v, i) => {
      c.fillStyle = "#444444";
      c.fillText(yTicks.labels[i], MARGIN.left - 4, s.y(v) + 4);
      c.fillStyle = "#eeeeee";
      c.fillRect(MARGIN.left, s.y(v), right - MARGIN.left, 1);
    });
    c.textAlign = "center";
    c.fillStyle = "#444444";
    const tTicks = axis.ticks(s.t(MARGIN.left), s.t(surface.width - MARGIN.right));
    tTicks.values.forEach((t, i) => c.fillText(`${tTicks.labels[i]} s`, s.x(t), surface.height - 6));
    plot.tickLabels = { y: yTicks.labels, time: tTicks.labels };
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
    drawLines(c, s, plot);
    plot.surface = surface;
    plot.background = offscreen;
    plot.scales = s;
  }

  /** A plot's lines and its legend: one colour per run when runs are compared, the
   *  plot's second line dashed then. */
  function drawLines(c, s, plot) {
    let legend = MARGIN.left + 4;
    c.textAlign = "left";
    c.fillStyle = "#222222";
    c.fillText(plot.title, legend, 13);
    legend += c.measureText(plot.title).width + 16;
    const compared = runs.length > 1;
    plot.lines.forEach(([role, label, colour], line) => {
      runs.forEach((run, index) => {
        const values = run.series[role];
        if (!values) return;
        c.strokeStyle = compared ? RUN_COLOURS[index % RUN_COLOURS.length] : colour;
        c.lineWidth = 1.5;
        c.setLineDash(compared && line > 0 ? [5, 3] : []);
        c.beginPath();
        let pen = false;
        values.forEach((v, i) => {
          if (v === null || !Number.isFinite(v)) { pen = false; return; }
          if (pen) c.lineTo(s.x(run.time[i]), s.y(v)); else c.moveTo(s.x(run.time[i]), s.y(v));
          pen = true;
        });
        c.stroke();
      });
      c.setLineDash([]);
      if (!data.series[role] && !compared) return;
      const text = compared ? `${line > 0 ? "dashed" : "solid"}: ${label}` : label;
      c.fillStyle = compared ? "#222222" : colour;
      c.fillText(text, legend, 13);
      legend += c.measureText(text).width + 16;
    });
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
    const readout = document.getElementById("readout");
    readout.textContent = fallen ? fallReadout(view.frame) : "";
    readout.hidden = !fallen;
    playButton.textContent = view.playing ? "Pause" : "Play";
  }

  /** After the fall, what the sensors and the controller are doing, and why (docs/view.md). */
  function fallReadout(frame) {
    const out = SENSORS.filter(([role]) => outOfRange(measuredDistance(value(role, frame)))).map(([, name]) => name);
    const parts = [`Fallen at t = ${data.headline.fellAt.toFixed(3)} s: the robot lies on the floor.`];
    parts.push(out.length
      ? `IR sensors out of range (beyond ${IR_RANGE} m, read as ${IR_RANGE} m by the controller): ${out.join(", ")}.`
      : "Every IR sensor still reads a distance in range.");
    const [estimate, command] = [value("tilt_estimate", frame), value("motor_command", frame)];
    if (command === null) return parts.join(" ");
    const atLimit = commandLimit !== null && Math.abs(command) >= commandLimit ? `, at its limit ±${commandLimit}` : "";
    const why = out.length === SENSORS.length
      ? "with every IR sensor out of range, front − back is 0, so the IR tilt is 0 and the command comes from the controller's other terms (position, speed, integrals, inertial sensors)"
      : "it acts on the readings of a body that can no longer balance";
    const shownEstimate = estimate === null ? "not recorded" : `${estimate.toFixed(4)} rad`;
    const sign = command > 0 ? "+" : "";
    parts.push(`The controller still runs: estimate ${shownEstimate}, command ${sign}${command.toFixed(1)}${atLimit}; ${why}.`);
    return parts.join(" ");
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
        if (exportState.recorder) exportState.recorder.stop();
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

  // ---- export: the frame as PNG, the animation as WebM (the browser's own encoders) -------
  const exportState = { exported: null, recorder: null };

  /** Offers `blob` as a download named `name`, and keeps what it was for the test hook. */
  function offer(blob, name) {
    const link = document.createElement("a");
    link.href = URL.createObjectURL(blob);
    link.download = name;
    document.body.appendChild(link);
    link.click();
    link.remove();
    setTimeout(() => URL.revokeObjectURL(link.href), 60000);
    blob.slice(0, 8).arrayBuffer().then((head) => {
      exportState.exported = { name, type: blob.type, size: blob.size, head: Array.from(new Uint8Array(head)) };
    });
  }

  const stem = () => data.title.replace(/^.*[\\/]/, "").replace(/\.csv$/i, "");

  function savePng() {
    robotCanvas.toBlob((blob) => offer(blob, `${stem()}-t${view.now.toFixed(3)}s.png`), "image/png");
  }

  /** Starts recording and playing; a second click, or the end of the run, stops it. */
  function toggleRecording() {
    const button = document.getElementById("record");
    if (exportState.recorder) {
      exportState.recorder.stop();
      return;
    }
    const recorder = new MediaRecorder(robotCanvas.captureStream(30), { mimeType: "video/webm" });
    const chunks = [];
    recorder.ondataavailable = (event) => chunks.push(event.data);
    recorder.onstop = () => {
      exportState.recorder = null;
      button.textContent = "Record video";
      offer(new Blob(chunks, { type: recorder.mimeType }), `${stem()}.webm`);
    };
    exportState.recorder = recorder;
    button.textContent = "Stop recording";
    recorder.start(250);
    play();
  }

  // ---- compared runs: what differs between them -----------------------------------------
  /** The parameters (role, name) whose values are not the same in every run. */
  function differingParameters() {
    const differing = [];
    for (const role of ["plant", "controller"]) {
      const tables = runs.map((run) => run.parameters[role] || {});
      const names = new Set(tables.flatMap((table) => Object.keys(table)));
      for (const name of names) {
        const values = tables.map((table) => (table[name] ? table[name].value : null));
        if (values.some((v) => v !== values[0])) differing.push([role, name]);
      }
    }
    return differing;
  }

  /** A run's legend: its file and its values of the differing parameters. */
  function runLabel(run, differing) {
    if (!differing.length) return `${run.title} (the same parameters as the others)`;
    const values = differing.map(([role, name]) => {
      const entry = (run.parameters[role] || {})[name];
      const instance = role === "plant" ? run.plant : run.controller;
      return `${instance}.${name} = ${entry && entry.value !== null ? entry.value : "?"}`;
    });
    return `${run.title}: ${values.join(", ")}`;
  }

  function runsLegend() {
    if (runs.length < 2) return;
    const differing = differingParameters();
    const holder = document.getElementById("runs");
    holder.hidden = false;
    const items = runs.map((run, index) => {
      const item = document.createElement("li");
      const swatch = item.appendChild(document.createElement("span"));
      swatch.className = "swatch";
      swatch.style.background = RUN_COLOURS[index % RUN_COLOURS.length];
      item.appendChild(document.createTextNode(`${runLabel(run, differing)}${index ? " (translucent robot)" : ""}`));
      run.label = item.textContent;
      return item;
    });
    const title = document.createElement("b");
    title.textContent = `${runs.length} runs compared, one colour each:`;
    const list = document.createElement("ul");
    list.replaceChildren(...items);
    holder.replaceChildren(title, list);
  }

  function comparedState(run) {
    const frame = frameAt(view.now, run);
    return { title: run.title, label: run.label, frame, theta: value("theta", frame, run), p: value("p", frame, run) };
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
    if (data.sweepPage !== null) {
      const link = document.createElement("a");
      link.href = data.sweepPage;
      link.textContent = `← the sweep's page (${data.sweepPage.slice(3)})`;
      document.getElementById("sweep-link").replaceChildren(link);
      document.getElementById("sweep-link").hidden = false;
    }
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
    insetSurface = fit(insetCanvas);
    PLOTS.forEach(drawPlotBackground);
    show();
  }

  headline();
  runsLegend();
  missingNotice();
  parameterTables();
  buildPlots();
  slider.max = String(frames - 1);
  slider.addEventListener("input", () => seekFrame(Number(slider.value)));
  playButton.addEventListener("click", () => (view.playing ? pause() : play()));
  document.getElementById("back").addEventListener("click", () => seekFrame(view.frame - 1));
  document.getElementById("forward").addEventListener("click", () => seekFrame(view.frame + 1));
  document.getElementById("save-png").addEventListener("click", savePng);
  document.getElementById("record").addEventListener("click", toggleRecording);
  speedSelect.addEventListener("change", () => setSpeed(Number(speedSelect.value)));
  document.addEventListener("keydown", onKey);
  window.addEventListener("resize", layout);
  layout();

  /** Where a point of a canvas (the stage's, or the inset's) is in the window, CSS pixels. */
  function inWindow(point, canvas = robotCanvas) {
    const box = canvas.getBoundingClientRect();
    return { x: box.left + point.x, y: box.top + point.y };
  }

  /** What the inset draws now (docs/view.md, the test hook). */
  function insetState() {
    const inset = view.inset;
    if (inset === null) return null;
    const { drawn } = inset;
    return {
      pixelsPerMetre: inset.scale, backlashShown: inset.backlash, bodyAngle: Math.atan2(drawn.axle.x - drawn.top.x, drawn.axle.y - drawn.top.y),
      axle: inWindow(drawn.axle, insetCanvas), centre: inWindow({ x: insetSurface.width / 2, y: 0 }, insetCanvas),
      sensors: { front: inWindow(drawn.sensors.front, insetCanvas), back: inWindow(drawn.sensors.back, insetCanvas) },
      sensorColour: COLOURS.sensor,
    };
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
        missing: missing.slice(), readout: document.getElementById("readout").textContent,
        plots: PLOTS.map((plot) => ({ title: plot.title, ticks: plot.tickLabels })),
        exported: exportState.exported, recording: exportState.recorder !== null,
        zoom: view.zoom, inset: insetState(), compared: runs.slice(1).map((run) => comparedState(run)),
        runLabels: runs.map((run) => run.label || null),
      };
    },
    seek, seekFrame, play, pause, setSpeed, ticks: axis.ticks, zoomBy, panBy, resetZoom,
  };
})();
