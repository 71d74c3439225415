// The view of a sweep (cosim view-sweep, docs/view.md): the heat map of a metric over two
// varied parameters, or a line plot over one, one drawn cell per run; hover a run for its
// values and the command that writes its view, click it to open that view. Everything is
// drawn here on a canvas; the rows are the JSON element "sweep-data" written by cosim.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("sweep-data").textContent);
  const canvas = document.getElementById("map");
  const tooltip = document.getElementById("tooltip");
  const MARGIN = { left: 90, right: 130, top: 24, bottom: 64 };
  const NO_VALUE = "#c8c8c8";
  const FAILED = "#8c8c8c";
  const FELL = "#d02010";
  // Runs that fell are not on the colour scale: their own pale red, crossed out.
  const FELL_FILL = "#f3c4bd";
  // A viridis-like ramp, the same stops as `cosim plot-sweep`.
  const STOPS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const view = {
    metric: data.metric, x: data.x, y: data.y, log: false, cells: [], scale: null, kind: null,
    hovered: null, pinned: false, copied: null, defaultPoint: null,
  };

  function ramp(u) {
    const scaled = Math.min(Math.max(u, 0), 1) * 4;
    const i = Math.min(Math.floor(scaled), 3);
    const f = scaled - i;
    const mix = (k) => Math.round(STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f);
    return "#" + [0, 1, 2].map((k) => mix(k).toString(16).padStart(2, "0")).join("");
  }

  /** Four significant digits, as the axis labels of `cosim plot-sweep`. */
  function short(value) {
    return value === null ? "–" : String(Number(value.toPrecision(4)));
  }

  function levels(values) {
    const finite = values.filter((v) => v !== null);
    return Array.from(new Set(finite)).sort((a, b) => a - b);
  }

  // Each level's position, found in constant time (a random design has a level per run).
  const positions = (levels) => new Map(levels.map((value, i) => [value, i]));

  // Least and greatest of many numbers (spreading 10⁵ of them into Math.min throws).
  function extent(values) {
    let lo = Infinity;
    let hi = -Infinity;
    for (const v of values) {
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    return [lo, hi];
  }

  const column = (name) => data.runs.map((r) => r.values[data.varied.indexOf(name)]);
  const metricOf = (run) => run.metrics[data.metrics.indexOf(view.metric)];
  /** A run on the colour scale: it neither failed nor stopped early (fell). */
  const stayedUp = (run) => run.error === null && run.stoppedAt === null;
  const defaultOf = (name) => (data.defaults[data.varied.indexOf(name)] ?? null);

  /** Pixels of a value along a to-scale axis over the values' range (5 % either side). */
  function linearAxis(values, from, to) {
    let [lo, hi] = extent(values.filter((v) => v !== null));
    if (!(hi > lo)) { lo = Number.isFinite(lo) ? lo - 0.5 : 0; hi = lo + 1; }
    const pad = 0.05 * (hi - lo);
    [lo, hi] = [lo - pad, hi + pad];
    return { lo, hi, at: (v) => from + (v - lo) / (hi - lo) * (to - from) };
  }

  // ---- the cells: where each run is drawn ------------------------------------------------
  function cellsOfHeatMap(box) {
    const xs = levels(column(view.x));
    const ys = levels(column(view.y));
    const [xAt, yAt] = [positions(xs), positions(ys)];
    const [xColumn, yColumn] = [data.varied.indexOf(view.x), data.varied.indexOf(view.y)];
    const groups = new Map();
    data.runs.forEach((run) => {
      const ix = xAt.get(run.values[xColumn]);
      const iy = yAt.get(run.values[yColumn]);
      const key = ix * ys.length + iy;
      if (!groups.has(key)) groups.set(key, { ix, iy, runs: [] });
      groups.get(key).runs.push(run);
    });
    const w = box.width / xs.length;
    const h = box.height / ys.length;
    const cells = [];
    for (const group of groups.values()) {
      group.runs.forEach((run, k) => {
        const width = w / group.runs.length;
        cells.push({ run, left: box.left + group.ix * w + k * width, top: box.top + box.height - (group.iy + 1) * h, width, height: h });
      });
    }
    // The default between the levels it falls among, as the levels are evenly spaced.
    const place = (levels, v) => {
      if (v === null || v < levels[0] || v > levels[levels.length - 1]) return null;
      const i = Math.min(levels.findIndex((l) => l >= v), levels.length - 1);
      return i === 0 ? 0.5 : i - 0.5 + (v - levels[i - 1]) / (levels[i] - levels[i - 1]);
    };
    const [dx, dy] = [place(xs, defaultOf(view.x)), place(ys, defaultOf(view.y))];
    const defaultAt = dx === null || dy === null ? null : { x: box.left + dx * w, y: box.top + box.height - dy * h };
    return { cells, xs, ys, defaultAt };
  }

  /** A dot per run: to scale along x, and along y (scatter) or by the metric (line). */
  function cellsOfDots(box, yValues) {
    const xAxis = linearAxis(column(view.x), box.left, box.left + box.width);
    const yAxis = linearAxis(yValues, box.top + box.height, box.top);
    const cells = data.runs.map((run, i) => {
      const [cx, v] = [xAxis.at(run.values[data.varied.indexOf(view.x)]), yValues[i]];
      const cy = v === null ? box.top + box.height - 6 : yAxis.at(v);
      return { run, left: cx - 6, top: cy - 6, width: 12, height: 12 };
    });
    const [dx, dy] = [defaultOf(view.x), view.y ? defaultOf(view.y) : null];
    const inside = (v, a) => v !== null && v >= a.lo && v <= a.hi;
    let defaultAt = null;
    if (inside(dx, xAxis) && (!view.y || inside(dy, yAxis))) {
      defaultAt = { x: xAxis.at(dx), y: view.y ? yAxis.at(dy) : null };
    }
    return { cells, xAxis, yAxis, defaultAt };
  }

  // ---- the colour scale ------------------------------------------------------------------
  /** The scale over the runs that stayed up; log when asked and every value is positive. */
  function colourScale() {
    const values = data.runs.filter(stayedUp).map(metricOf).filter((v) => v !== null);
    let [lo, hi] = extent(values);
    if (!(hi > lo)) { lo = values.length ? lo - 0.5 : 0; hi = lo + 1; }
    const canLog = values.length > 0 && lo > 0;
    const log = view.log && canLog;
    const f = log ? Math.log10 : (v) => v;
    return { min: lo, max: hi, log, canLog, unit: (v) => (f(v) - f(lo)) / (f(hi) - f(lo)) };
  }

  function colourOf(run, scale) {
    if (run.error !== null) return FAILED;
    if (!stayedUp(run)) return FELL_FILL;
    const value = metricOf(run);
    return value === null ? NO_VALUE : ramp(scale.unit(value));
  }

  // ---- drawing ---------------------------------------------------------------------------
  function drawCell(ctx, cell, round) {
    ctx.fillStyle = cell.colour;
    if (round) {
      ctx.beginPath();
      ctx.arc(cell.left + 6, cell.top + 6, 5, 0, 2 * Math.PI);
      ctx.fill();
    } else {
      ctx.fillRect(cell.left, cell.top, cell.width, cell.height);
    }
    const cx = cell.left + cell.width / 2;
    const cy = cell.top + cell.height / 2;
    if (cell.run.error !== null) {
      ctx.strokeStyle = "#ffffff";
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(cell.left, cell.top + cell.height);
      ctx.lineTo(cell.left + cell.width, cell.top);
      ctx.stroke();
    }
    if (cell.run.stoppedAt !== null) {
      const r = 0.3 * Math.min(cell.width, cell.height) + (round ? 2 : 0);
      ctx.strokeStyle = FELL;
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(cx - r, cy - r);
      ctx.lineTo(cx + r, cy + r);
      ctx.moveTo(cx - r, cy + r);
      ctx.lineTo(cx + r, cy - r);
      ctx.stroke();
    }
    if (cell.run.viewed) {
      ctx.fillStyle = "#ffffff";
      ctx.strokeStyle = "#222222";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.arc(cell.left + cell.width - 6, cell.top + 6, 3.5, 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
    }
  }

  /** The labels of a heat map's levels, every one where there is room. */
  function drawLevels(ctx, box, xs, ys) {
    ctx.textAlign = "center";
    const every = Math.ceil(xs.length / 12);
    xs.forEach((v, i) => {
      if (i % every === 0) ctx.fillText(short(v), box.left + (i + 0.5) * box.width / xs.length, box.top + box.height + 16);
    });
    ctx.textAlign = "right";
    const everyY = Math.ceil(ys.length / 16);
    ys.forEach((v, i) => {
      if (i % everyY === 0) ctx.fillText(short(v), box.left - 6, box.top + box.height - (i + 0.5) * box.height / ys.length + 4);
    });
  }

  /** The ticks of to-scale axes (docs/view.md, "Ticks"). */
  function drawScales(ctx, box, laid) {
    ctx.textAlign = "center";
    const xTicks = axis.ticks(laid.xAxis.lo, laid.xAxis.hi);
    xTicks.values.forEach((v, i) => ctx.fillText(xTicks.labels[i], laid.xAxis.at(v), box.top + box.height + 16));
    ctx.textAlign = "right";
    const yTicks = axis.ticks(laid.yAxis.lo, laid.yAxis.hi);
    yTicks.values.forEach((v, i) => ctx.fillText(yTicks.labels[i], box.left - 6, laid.yAxis.at(v) + 4));
    view.ticks = { x: xTicks.labels, y: yTicks.labels };
  }

  function drawAxes(ctx, box, laid) {
    ctx.fillStyle = "#222222";
    ctx.font = "12px sans-serif";
    if (view.kind === "heat map") drawLevels(ctx, box, laid.xs, laid.ys); else drawScales(ctx, box, laid);
    ctx.textAlign = "center";
    ctx.fillText(view.x, box.left + box.width / 2, box.top + box.height + 40);
    ctx.save();
    ctx.translate(18, box.top + box.height / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.fillText(view.y || view.metric, 0, 0);
    ctx.restore();
    ctx.strokeStyle = "#888888";
    ctx.lineWidth = 1;
    ctx.strokeRect(box.left - 0.5, box.top - 0.5, box.width + 1, box.height + 1);
  }

  function drawColourBar(ctx, box, scale) {
    const left = box.left + box.width + 24;
    const steps = 64;
    for (let i = 0; i < steps; i++) {
      ctx.fillStyle = ramp((i + 0.5) / steps);
      ctx.fillRect(left, box.top + box.height * (1 - (i + 1) / steps), 18, box.height / steps + 0.5);
    }
    ctx.fillStyle = "#222222";
    ctx.textAlign = "left";
    const at = (u) => (scale.log ? scale.min * (scale.max / scale.min) ** u : scale.min + (scale.max - scale.min) * u);
    for (let k = 0; k <= 4; k++) {
      ctx.fillText(short(at(k / 4)), left + 24, box.top + box.height * (1 - k / 4) + 4);
    }
    ctx.save();
    ctx.translate(left + 92, box.top + box.height / 2);
    ctx.rotate(Math.PI / 2);
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.fillText(`${view.metric}${scale.log ? " (log)" : ""}, runs that stayed up`, 0, 0);
    ctx.restore();
  }

  function drawMeans(ctx, cells) {
    const byX = new Map();
    for (const cell of cells) {
      const value = metricOf(cell.run);
      if (value === null) continue;
      const x = cell.left + 6;
      if (!byX.has(x)) byX.set(x, []);
      byX.get(x).push(cell.top + 6);
    }
    const points = Array.from(byX.entries()).sort((a, b) => a[0] - b[0]);
    ctx.strokeStyle = "#3b6ea5";
    ctx.lineWidth = 2;
    ctx.beginPath();
    points.forEach(([x, ys], i) => {
      const y = ys.reduce((a, b) => a + b, 0) / ys.length;
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    });
    ctx.stroke();
  }

  /** The system's default point: a ring (a vertical line on a line plot). */
  function drawDefault(ctx, box, at) {
    view.defaultPoint = at;
    if (at === null) return;
    ctx.lineWidth = 2;
    for (const [colour, width] of [["#ffffff", 5], ["#111111", 2]]) {
      ctx.strokeStyle = colour;
      ctx.lineWidth = width;
      ctx.beginPath();
      if (at.y === null) {
        ctx.moveTo(at.x, box.top);
        ctx.lineTo(at.x, box.top + box.height);
      } else {
        ctx.arc(at.x, at.y, DEFAULT_RADIUS, 0, 2 * Math.PI);
      }
      ctx.stroke();
    }
  }
  const DEFAULT_RADIUS = 8;

  function draw() {
    const ratio = window.devicePixelRatio || 1;
    const width = canvas.clientWidth;
    const height = canvas.clientHeight;
    canvas.width = Math.round(width * ratio);
    canvas.height = Math.round(height * ratio);
    const ctx = canvas.getContext("2d");
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, width, height);
    const box = { left: MARGIN.left, top: MARGIN.top, width: width - MARGIN.left - MARGIN.right, height: height - MARGIN.top - MARGIN.bottom };
    const scale = colourScale();
    view.scale = scale;
    document.getElementById("log").disabled = !scale.canLog;
    view.kind = !view.y ? "line" : data.grid ? "heat map" : "scatter";
    const laid = view.kind === "heat map" ? cellsOfHeatMap(box)
      : cellsOfDots(box, view.y ? column(view.y) : data.runs.map(metricOf));
    view.cells = laid.cells;
    view.ticks = null;
    for (const cell of view.cells) cell.colour = colourOf(cell.run, scale);
    if (view.kind === "line") drawMeans(ctx, view.cells);
    for (const cell of view.cells) drawCell(ctx, cell, view.kind !== "heat map");
    drawAxes(ctx, box, laid);
    drawColourBar(ctx, box, scale);
    drawDefault(ctx, box, laid.defaultAt);
    drawHeadline();
    drawKey();
  }

  /** The key under the map: what the default point is. */
  function drawKey() {
    const named = [view.x, view.y].filter((n) => n).map((n) => `${n} = ${short(defaultOf(n))}`);
    const where = view.defaultPoint === null ? "outside the drawn range" : "the black ring";
    document.getElementById("default-key").textContent = `The system's default (${named.join(", ")}): ${where}.`;
  }

  // ---- the headline and the menus --------------------------------------------------------
  function drawHeadline() {
    const runs = data.runs;
    const stopped = runs.filter((r) => r.stoppedAt !== null).length;
    const failed = runs.filter((r) => r.error !== null).length;
    const parts = [`${runs.length} runs` + (runs.length < data.studyRuns ? ` of the study's ${data.studyRuns}` : "")];
    if (data.stopWhen) parts.push(`stopped early (${data.stopWhen}): ${stopped}`);
    parts.push(`failed: ${failed}`);
    const goal = data.best && data.best.metric === view.metric ? data.best.goal : "min";
    const ranked = runs.filter((r) => metricOf(r) !== null)
      .sort((a, b) => (goal === "min" ? 1 : -1) * (metricOf(a) - metricOf(b)));
    if (ranked.length) parts.push(`${goal} ${view.metric}: run ${ranked[0].run} (${short(metricOf(ranked[0]))})`);
    document.getElementById("headline").textContent = parts.join(" · ");
  }

  function fillMenu(id, names, chosen, none) {
    const menu = document.getElementById(id);
    menu.replaceChildren();
    for (const name of (none ? [""] : []).concat(names)) {
      const option = document.createElement("option");
      option.value = name;
      option.textContent = name || "(none: a line plot)";
      option.selected = name === (chosen || "");
      menu.appendChild(option);
    }
    menu.addEventListener("change", () => {
      const value = menu.value || null;
      show(id === "metric" ? value : view.metric, id === "x" ? value : view.x, id === "y" ? value : view.y);
    });
  }

  function show(metric, x, y) {
    view.metric = metric;
    view.x = x;
    view.y = y === x ? null : y;
    document.getElementById("y").value = view.y || "";
    hideTooltip(true);
    draw();
  }

  function setLog(log) {
    view.log = log;
    document.getElementById("log").checked = log;
    draw();
  }

  // ---- hover, pin, copy ------------------------------------------------------------------
  function cellAt(event) {
    const rect = canvas.getBoundingClientRect();
    const x = event.clientX - rect.left;
    const y = event.clientY - rect.top;
    return view.cells.find((c) => x >= c.left && x < c.left + c.width && y >= c.top && y < c.top + c.height) || null;
  }

  function row(name, value, strong) {
    const tr = document.createElement("tr");
    for (const text of [name, value]) {
      const td = document.createElement("td");
      td.textContent = text;
      if (strong) td.style.fontWeight = "bold";
      tr.appendChild(td);
    }
    return tr;
  }

  /** Copies the run's command: the clipboard API, else the selection's copy command. */
  function copyCommand(run, button) {
    const done = (result) => {
      view.copied = { run: run.run, text: run.command, result };
      button.textContent = result === "copied" ? "Copied" : "Not copied: select the command";
    };
    const fallback = () => {
      const area = document.createElement("textarea");
      area.value = run.command;
      document.body.appendChild(area);
      area.select();
      const copied = document.execCommand("copy");
      area.remove();
      done(copied ? "copied" : "failed");
    };
    if (navigator.clipboard && window.isSecureContext) {
      navigator.clipboard.writeText(run.command).then(() => done("copied"), fallback);
    } else {
      fallback();
    }
  }

  /** What a pinned tooltip adds: the copy button and the link to the view. */
  function pinnedActions(run) {
    const actions = document.createElement("div");
    actions.className = "actions";
    const button = document.createElement("button");
    button.id = "copy";
    button.textContent = "Copy command";
    button.addEventListener("click", (event) => {
      event.stopPropagation();
      copyCommand(run, button);
    });
    actions.appendChild(button);
    if (run.viewed) {
      const open = document.createElement("a");
      open.id = "open";
      open.href = run.href;
      open.textContent = "Open the view";
      actions.appendChild(open);
    }
    return actions;
  }

  function showTooltip(cell, event, pinned) {
    const run = cell.run;
    const title = document.createElement("strong");
    title.textContent = `run ${run.run}`;
    const table = document.createElement("table");
    data.varied.forEach((name, i) => table.appendChild(row(name, short(run.values[i]), name === view.x || name === view.y)));
    data.metrics.forEach((name, i) => table.appendChild(row(name, run.metrics[i] === null ? "–" : String(run.metrics[i]), name === view.metric)));
    const note = document.createElement("div");
    if (run.stoppedAt !== null) {
      note.className = "fell";
      note.textContent = `stopped early at t = ${run.stoppedAt} s`;
    }
    if (run.error !== null) note.textContent = `failed: ${run.error}`;
    const link = document.createElement("div");
    link.textContent = run.viewed ? `view: ${run.href}` : `view: ${run.href}, not written yet: run`;
    const command = document.createElement("code");
    command.textContent = run.command;
    const hint = document.createElement("div");
    hint.className = "hint";
    hint.textContent = pinned ? "Esc or a click elsewhere: unpin" : "click: pin, to copy the command or open the view";
    const parts = [title, table, note, link, command];
    tooltip.replaceChildren(...parts, ...(pinned ? [pinnedActions(run)] : []), hint);
    tooltip.hidden = false;
    tooltip.classList.toggle("pinned", pinned);
    const stage = document.getElementById("stage").getBoundingClientRect();
    const x = event.clientX - stage.left + 16;
    tooltip.style.left = `${Math.min(x, stage.width - tooltip.offsetWidth - 4)}px`;
    tooltip.style.top = `${event.clientY - stage.top + 16}px`;
    view.hovered = run.run;
    view.pinned = pinned;
  }

  /** Hides the tooltip; a pinned one only when asked (`unpin`). */
  function hideTooltip(unpin) {
    if (view.pinned && !unpin) return;
    tooltip.hidden = true;
    view.hovered = null;
    view.pinned = false;
  }

  canvas.addEventListener("mousemove", (event) => {
    if (view.pinned) return;
    const cell = cellAt(event);
    if (cell) showTooltip(cell, event, false); else hideTooltip(false);
  });
  canvas.addEventListener("mouseleave", () => hideTooltip(false));
  canvas.addEventListener("click", (event) => {
    const cell = cellAt(event);
    if (cell) showTooltip(cell, event, true); else hideTooltip(true);
  });
  document.addEventListener("keydown", (event) => {
    if (event.key === "Escape") hideTooltip(true);
  });
  window.addEventListener("resize", draw);

  document.getElementById("title").textContent = `${data.title} (study ${data.study})`;
  fillMenu("metric", data.metrics, view.metric, false);
  fillMenu("x", data.varied, view.x, false);
  fillMenu("y", data.varied, view.y, true);
  document.getElementById("log").addEventListener("change", (event) => setLog(event.target.checked));
  draw();

  // ---- the test hook (docs/view.md) ------------------------------------------------------
  function inWindow(x, y) {
    const rect = canvas.getBoundingClientRect();
    return { x: Math.round(rect.left + x), y: Math.round(rect.top + y) };
  }

  function tooltipState() {
    if (tooltip.hidden) return { shown: false, run: null, pinned: false };
    const box = tooltip.getBoundingClientRect();
    return {
      shown: true, run: view.hovered, pinned: view.pinned, text: tooltip.textContent,
      command: tooltip.querySelector("code").textContent,
      box: { left: box.left, top: box.top, right: box.right, bottom: box.bottom },
    };
  }

  function defaultState() {
    const at = view.defaultPoint;
    const values = [view.x, view.y].filter((n) => n).map(defaultOf);
    if (at === null) return { values, shown: false };
    const rect = canvas.getBoundingClientRect();
    return { values, shown: true, x: rect.left + at.x, y: at.y === null ? null : rect.top + at.y, radius: DEFAULT_RADIUS };
  }

  window.sweepView = {
    state() {
      const scale = view.scale;
      return {
        metric: view.metric, x: view.x, y: view.y, kind: view.kind,
        runs: data.runs.length, cells: view.cells.length,
        colourScale: { min: scale.min, max: scale.max, log: scale.log, canLog: scale.canLog },
        fallenColour: FELL_FILL, ticks: view.ticks, defaultPoint: defaultState(), copied: view.copied,
        drawnCells: view.cells.map((c) => ({
          run: c.run.run, colour: c.colour, href: c.run.href, command: c.run.command,
          fallen: c.run.stoppedAt !== null, viewed: c.run.viewed,
          centre: inWindow(c.left + c.width / 2, c.top + c.height / 2),
          // A point inside the cell that no mark covers (left of the cross, below the dot).
          probe: inWindow(c.left + Math.max(0.12 * c.width, Math.min(2, c.width / 2)), c.top + c.height / 2),
        })),
        tooltip: tooltipState(),
      };
    },
    show, setLog,
  };
})();
