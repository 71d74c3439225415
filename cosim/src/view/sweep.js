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
  // A viridis-like ramp, the same stops as `cosim plot-sweep`.
  const STOPS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const view = { metric: data.metric, x: data.x, y: data.y, cells: [], scale: null, hovered: null };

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
    return { cells, xs, ys };
  }

  function cellsOfLine(box, lo, hi) {
    const xs = levels(column(view.x));
    const xAt = positions(xs);
    const xColumn = data.varied.indexOf(view.x);
    const w = box.width / xs.length;
    const cells = data.runs.map((run) => {
      const ix = xAt.get(run.values[xColumn]);
      const value = metricOf(run);
      const u = value === null ? 0 : (value - lo) / (hi - lo);
      const cx = box.left + (ix + 0.5) * w;
      const cy = value === null ? box.top + box.height - 6 : box.top + box.height * (1 - u);
      return { run, left: cx - 6, top: cy - 6, width: 12, height: 12 };
    });
    return { cells, xs };
  }

  // ---- drawing ---------------------------------------------------------------------------
  function colourOf(run, lo, hi) {
    const value = metricOf(run);
    if (run.error !== null) return FAILED;
    return value === null ? NO_VALUE : ramp((value - lo) / (hi - lo));
  }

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

  function drawAxes(ctx, box, xs, ys, lo, hi) {
    ctx.fillStyle = "#222222";
    ctx.font = "12px sans-serif";
    ctx.textAlign = "center";
    const every = Math.ceil(xs.length / 12);
    xs.forEach((v, i) => {
      if (i % every === 0) ctx.fillText(short(v), box.left + (i + 0.5) * box.width / xs.length, box.top + box.height + 16);
    });
    ctx.fillText(view.x, box.left + box.width / 2, box.top + box.height + 40);
    ctx.textAlign = "right";
    if (ys) {
      const everyY = Math.ceil(ys.length / 16);
      ys.forEach((v, i) => {
        if (i % everyY === 0) ctx.fillText(short(v), box.left - 6, box.top + box.height - (i + 0.5) * box.height / ys.length + 4);
      });
    } else {
      for (let k = 0; k <= 4; k++) {
        ctx.fillText(short(lo + (hi - lo) * k / 4), box.left - 6, box.top + box.height * (1 - k / 4) + 4);
      }
    }
    ctx.save();
    ctx.translate(18, box.top + box.height / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textAlign = "center";
    ctx.fillText(ys ? view.y : view.metric, 0, 0);
    ctx.restore();
    ctx.strokeStyle = "#888888";
    ctx.lineWidth = 1;
    ctx.strokeRect(box.left - 0.5, box.top - 0.5, box.width + 1, box.height + 1);
  }

  function drawColourBar(ctx, box, lo, hi) {
    const left = box.left + box.width + 24;
    const steps = 64;
    for (let i = 0; i < steps; i++) {
      ctx.fillStyle = ramp((i + 0.5) / steps);
      ctx.fillRect(left, box.top + box.height * (1 - (i + 1) / steps), 18, box.height / steps + 0.5);
    }
    ctx.fillStyle = "#222222";
    ctx.textAlign = "left";
    for (let k = 0; k <= 4; k++) {
      ctx.fillText(short(lo + (hi - lo) * k / 4), left + 24, box.top + box.height * (1 - k / 4) + 4);
    }
    ctx.save();
    ctx.translate(left + 92, box.top + box.height / 2);
    ctx.rotate(Math.PI / 2);
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.fillText(view.metric, 0, 0);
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
    const values = data.runs.map(metricOf).filter((v) => v !== null);
    let [lo, hi] = extent(values);
    if (!(hi > lo)) { lo = values.length ? lo - 0.5 : 0; hi = lo + 1; }
    view.scale = { min: lo, max: hi };
    const laid = view.y ? cellsOfHeatMap(box) : cellsOfLine(box, lo, hi);
    view.cells = laid.cells;
    for (const cell of view.cells) cell.colour = colourOf(cell.run, lo, hi);
    if (!view.y) drawMeans(ctx, view.cells);
    for (const cell of view.cells) drawCell(ctx, cell, !view.y);
    drawAxes(ctx, box, laid.xs, laid.ys, lo, hi);
    drawColourBar(ctx, box, lo, hi);
    drawHeadline();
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
    hideTooltip();
    draw();
  }

  // ---- hover and click -------------------------------------------------------------------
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

  function showTooltip(cell, event) {
    const run = cell.run;
    const title = document.createElement("strong");
    title.textContent = `run ${run.run}`;
    const table = document.createElement("table");
    data.varied.forEach((name, i) => table.appendChild(row(name, short(run.values[i]), name === view.x || name === view.y)));
    data.metrics.forEach((name, i) => table.appendChild(row(name, run.metrics[i] === null ? "–" : String(run.metrics[i]), name === view.metric)));
    const parts = [title, table];
    const note = document.createElement("div");
    if (run.stoppedAt !== null) {
      note.className = "fell";
      note.textContent = `stopped early at t = ${run.stoppedAt} s`;
    }
    if (run.error !== null) note.textContent = `failed: ${run.error}`;
    const link = document.createElement("div");
    link.textContent = run.viewed ? `view: ${run.href} (click)` : `view: ${run.href}, not written yet: run`;
    const command = document.createElement("code");
    command.textContent = run.command;
    tooltip.replaceChildren(...parts, note, link, command);
    tooltip.hidden = false;
    const stage = document.getElementById("stage").getBoundingClientRect();
    const x = event.clientX - stage.left + 16;
    tooltip.style.left = `${Math.min(x, stage.width - tooltip.offsetWidth - 4)}px`;
    tooltip.style.top = `${event.clientY - stage.top + 16}px`;
    view.hovered = run.run;
  }

  function hideTooltip() {
    tooltip.hidden = true;
    view.hovered = null;
  }

  canvas.addEventListener("mousemove", (event) => {
    const cell = cellAt(event);
    if (cell) showTooltip(cell, event); else hideTooltip();
  });
  canvas.addEventListener("mouseleave", hideTooltip);
  canvas.addEventListener("click", (event) => {
    const cell = cellAt(event);
    if (cell) window.location.href = cell.run.href;
  });
  window.addEventListener("resize", draw);

  document.getElementById("title").textContent = `${data.title} (study ${data.study})`;
  fillMenu("metric", data.metrics, view.metric, false);
  fillMenu("x", data.varied, view.x, false);
  fillMenu("y", data.varied, view.y, true);
  draw();

  // ---- the test hook (docs/view.md) ------------------------------------------------------
  function inWindow(x, y) {
    const rect = canvas.getBoundingClientRect();
    return { x: Math.round(rect.left + x), y: Math.round(rect.top + y) };
  }

  function tooltipState() {
    if (tooltip.hidden) return { shown: false, run: null };
    const box = tooltip.getBoundingClientRect();
    return {
      shown: true, run: view.hovered, text: tooltip.textContent, command: tooltip.querySelector("code").textContent,
      box: { left: box.left, top: box.top, right: box.right, bottom: box.bottom },
    };
  }

  window.sweepView = {
    state() {
      return {
        metric: view.metric, x: view.x, y: view.y, kind: view.y ? "heat map" : "line",
        runs: data.runs.length, cells: view.cells.length, colourScale: view.scale,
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
    show,
  };
})();
