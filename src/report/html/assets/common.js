// tirelab's report renderer: the helpers every page kind shares, and the page's entry point.
// The page's numbers all come from the JSON document in #tirelab-data (src/report/html); this
// code only lays them out. window.tirelab exposes the charts (by id) for the browser tests.
"use strict";
(function () {
  const T = (window.tirelab = { charts: {}, chart_ms: {}, render: {}, errors: [], ready: false, selected: null });
  window.addEventListener("error", (e) => T.errors.push(String(e.message)));

  /** An element with attributes (on* are listeners) and children (strings become text). */
  T.el = function (tag, attrs, ...kids) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === null || v === undefined || v === false) continue;
      if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
      else if (k === "class") e.className = v;
      else e.setAttribute(k, v === true ? "" : v);
    }
    for (const k of kids.flat()) {
      if (k === null || k === undefined) continue;
      e.append(k instanceof Node ? k : document.createTextNode(String(k)));
    }
    return e;
  };
  const el = T.el;

  /** A number to `digits` significant digits (the page never shows more than results.json holds). */
  T.fmt = function (x, digits) {
    if (x === null || x === undefined) return "—";
    if (typeof x !== "number") return String(x);
    if (!Number.isFinite(x)) return x > 0 ? "∞" : x < 0 ? "−∞" : "NaN";
    if (x === 0) return "0";
    const d = digits || 4;
    const a = Math.abs(x);
    if (a >= 1e6 || a < 1e-3) return x.toExponential(d - 1).replace(/-/g, "−");
    return String(Number(x.toPrecision(d))).replace(/-/g, "−");
  };
  const fmt = T.fmt;
  T.pct = (x) => (x === null || x === undefined ? "—" : fmt(100 * x, 3) + " %");

  let toc = null;
  /** A titled section of the page, listed in the table of contents. */
  T.section = function (root, id, title, intro) {
    const s = el("section", { id }, el("h2", {}, title), intro ? el("p", { class: "intro" }, intro) : null);
    root.append(s);
    if (toc) toc.append(el("a", { href: "#" + id }, title));
    return s;
  };

  const palette = ["#1f6fb2", "#d9480f", "#2b8a3e", "#862e9c", "#c2255c", "#0b7285", "#e67700", "#5c940d", "#364fc7", "#a61e4d"];
  T.palette = palette;
  const observer = new ResizeObserver((entries) => {
    for (const e of entries) {
      const c = echarts.getInstanceByDom(e.target);
      if (c) c.resize();
    }
  });

  /** The box of chart `id` under `parent`: the one a previous draw made, else a new one. */
  function boxFor(parent, id, cls) {
    const cl = "chart" + (cls ? " " + cls : "");
    let box = document.getElementById("chart-" + id);
    if (!box || !parent.contains(box)) {
      box = el("div", { class: cl, id: "chart-" + id });
      parent.append(box);
    }
    return box;
  }

  function draw(box, id, option) {
    const old = T.charts[id];
    if (old) old.dispose();
    const t0 = performance.now();
    const c = echarts.init(box, null, { renderer: "canvas" });
    c.setOption(Object.assign({ color: palette, animation: false, textStyle: { fontFamily: "inherit" } }, option));
    T.chart_ms[id] = performance.now() - t0;
    T.charts[id] = c;
    observer.observe(box);
    return c;
  }

  /** An ECharts chart in a box under `parent` (drawn now), kept in tirelab.charts[id]. */
  T.chart = function (parent, id, option, cls) {
    return draw(boxFor(parent, id, cls), id, option);
  };

  // Heavy charts far down the page are drawn when they come near the viewport, so that a
  // study of ten thousand evaluations opens at once; tirelab.drawAll() draws the rest now.
  const waiting = new Map();
  const nearby = new IntersectionObserver((entries) => {
    for (const e of entries) if (e.isIntersecting) drawWaiting(e.target);
  }, { rootMargin: "300px" });
  function drawWaiting(box) {
    const f = waiting.get(box);
    if (!f) return;
    waiting.delete(box);
    nearby.unobserve(box);
    f();
  }
  /** T.chart, drawn when its box nears the viewport; then `onDraw(chart)` (its listeners). */
  T.lazyChart = function (parent, id, option, cls, onDraw) {
    const box = boxFor(parent, id, cls);
    const old = T.charts[id];
    if (old) {
      // Already on the page: draw again now.
      const c = draw(box, id, option);
      if (onDraw) onDraw(c);
      return;
    }
    waiting.set(box, () => {
      const c = draw(box, id, option);
      if (onDraw) onDraw(c);
    });
    nearby.observe(box);
  };
  /** Draw every chart still waiting; returns how many charts the page has. */
  T.drawAll = function () {
    for (const box of [...waiting.keys()]) drawWaiting(box);
    return Object.keys(T.charts).length;
  };
  T.waiting = () => waiting.size;

  /** Axis defaults: a named value axis that does not force zero. */
  T.axis = (name, extra) =>
    Object.assign({ type: "value", name, nameLocation: "middle", nameGap: 32, scale: true, splitLine: { lineStyle: { color: "#eef0f3" } } }, extra || {});
  T.grid = (extra) => Object.assign({ left: 70, right: 24, top: 40, bottom: 56, containLabel: false }, extra || {});
  T.tooltip = (formatter) => ({ trigger: "item", confine: true, formatter });

  /**
   * A table. `rows` are arrays of cells (numbers are formatted); `opts.onclick(i)` makes rows
   * clickable; `opts.text` lists the columns aligned left.
   */
  T.table = function (head, rows, opts) {
    const o = opts || {};
    const left = new Set(o.text || [0]);
    const t = el("table", { class: o.class || null },
      el("thead", {}, el("tr", {}, head.map((h, j) => el("th", { class: left.has(j) ? "text" : null }, h)))));
    const body = el("tbody");
    rows.forEach((r, i) => {
      const tr = el("tr", { class: o.onclick ? "clickable" : null, "data-row": i },
        r.map((c, j) => el("td", { class: left.has(j) ? "text" : null }, c instanceof Node ? c : typeof c === "number" ? fmt(c, o.digits) : c)));
      if (o.onclick) tr.addEventListener("click", () => o.onclick(i, tr));
      body.append(tr);
    });
    t.append(body);
    return o.scroll ? el("div", { class: "scroll" }, t) : t;
  };

  /** Label/value pairs as a definition list. */
  T.facts = (pairs) => el("dl", { class: "facts" }, pairs.filter((p) => p).flatMap(([k, v]) => [el("dt", {}, k), el("dd", {}, typeof v === "number" ? fmt(v) : v)]));

  /** A load law F(δ) = c1 δ + c2 δ² + c3 δ³ (δ in cm, F in N; docs/model.md) and its slope. */
  T.law = {
    force: (c, z) => c[0] * z + c[1] * z * z + c[2] * z * z * z,
    slope: (c, z) => c[0] + 2 * c[1] * z + 3 * c[2] * z * z,
  };

  const OK = (b) => (b ? el("span", { class: "ok" }, "yes") : el("span", { class: "fail" }, "no"));
  T.yesno = OK;

  /**
   * The drill-down: one design's laws, γRMS per speed and constraints, in the #design section.
   * spec = { title, facts: [[label, value]], laws: [{ axle, cm: [c1, c2, c3], z_max_cm,
   *   points: [{ label, z_cm }] }], gamma: { speeds_kmh, series: [{ name, values, dashed }] },
   *   constraints: [{ name, value, limit, margin }], tables: [{ title, head, rows }] }
   */
  T.drill = function (spec) {
    const box = document.getElementById("design");
    if (!box) return;
    box.replaceChildren(el("h2", {}, "Design: " + spec.title));
    T.selected = spec;
    box.dataset.design = spec.title;
    if (spec.subtitle) box.append(el("p", { class: "intro" }, spec.subtitle));
    if (spec.facts) box.append(T.facts(spec.facts));
    const row = el("div", { class: "row" });
    box.append(row);
    if (spec.laws && spec.laws.length) {
      const force = [], slope = [];
      spec.laws.forEach((l, k) => {
        const zmax = Math.max(l.z_max_cm || 0, ...(l.points || []).map((p) => p.z_cm || 0)) * 1.1 || 5;
        const n = 80, pts = [], ks = [];
        for (let i = 0; i <= n; i++) {
          const z = (zmax * i) / n;
          pts.push([z, T.law.force(l.cm, z) / 1000]);
          ks.push([z, T.law.slope(l.cm, z)]);
        }
        const color = palette[k % palette.length];
        force.push({ name: l.axle, type: "line", showSymbol: false, data: pts, lineStyle: { color }, itemStyle: { color } });
        slope.push({ name: l.axle, type: "line", showSymbol: false, data: ks, lineStyle: { color }, itemStyle: { color } });
        const marks = (l.points || []).filter((p) => Number.isFinite(p.z_cm));
        if (marks.length) {
          force.push({
            name: l.axle + " static points", type: "scatter", symbolSize: 9, itemStyle: { color },
            data: marks.map((p) => ({ value: [p.z_cm, T.law.force(l.cm, p.z_cm) / 1000], label: p.label })),
            tooltip: { formatter: (q) => `${l.axle}, ${q.data.label}<br>δ = ${fmt(q.value[0])} cm, F = ${fmt(q.value[1])} kN` },
          });
        }
      });
      const lawTip = { trigger: "axis", confine: true, valueFormatter: (v) => fmt(v) };
      T.chart(row, "design-force", {
        title: { text: "Load law F(δ)", textStyle: { fontSize: 13 } }, legend: { top: 0, right: 0 }, tooltip: { trigger: "item", confine: true },
        grid: T.grid(), xAxis: T.axis("deflection δ (cm)", { scale: false }), yAxis: T.axis("F (kN)", { scale: false }), series: force,
      });
      T.chart(row, "design-stiffness", {
        title: { text: "Tangent stiffness k(δ) = dF/dδ", textStyle: { fontSize: 13 } }, legend: { top: 0, right: 0 }, tooltip: lawTip,
        grid: T.grid(), xAxis: T.axis("deflection δ (cm)", { scale: false }), yAxis: T.axis("k (N/cm)"), series: slope,
      });
    }
    if (spec.gamma && spec.gamma.series.length) {
      const g = el("div");
      box.append(g);
      T.chart(g, "design-gamma", {
        title: { text: "γRMS per speed", textStyle: { fontSize: 13 } }, legend: { top: 0, right: 0, type: "scroll", width: "70%" },
        tooltip: { trigger: "axis", confine: true, valueFormatter: (v) => fmt(v) }, grid: T.grid(),
        xAxis: T.axis("speed (km/h)"), yAxis: T.axis("γRMS (m/s²)"),
        series: spec.gamma.series.map((s) => ({
          name: s.name, type: "line", symbolSize: 5, data: spec.gamma.speeds_kmh.map((v, i) => [v, s.values[i]]),
          lineStyle: s.dashed ? { type: "dashed" } : {},
        })),
      });
    }
    if (spec.constraints && spec.constraints.length) {
      box.append(el("h3", {}, "Constraints"), T.table(["constraint", "value", "limit", "margin", "holds"],
        spec.constraints.map((c) => [c.name, c.value, c.limit, c.margin, OK(c.margin === null || c.margin >= 0)]), { class: "constraints" }));
    }
    for (const t of spec.tables || []) box.append(el("h3", {}, t.title), T.table(t.head, t.rows, t.opts));
    if (spec.note) box.append(el("p", { class: "note" }, spec.note));
  };

  /** The header every page shares: what ran, with which version and inputs. */
  function header(root, data) {
    const r = data.results;
    const title = r.study || r.measurement_set || "tirelab";
    root.append(el("header", { class: "page" },
      el("h1", {}, title),
      r.description ? el("p", {}, r.description) : null,
      el("p", {}, `tirelab ${r.tirelab_version || ""} · ${data.kind} report · from ${data.results_file}` +
        (r.study_file ? ` · study file ${r.study_file}` : "") + (r.seed !== undefined && r.seed !== null ? ` · seed ${r.seed}` : ""))));
  }

  function main() {
    const root = document.getElementById("app");
    root.replaceChildren();
    let data;
    try {
      data = JSON.parse(document.getElementById("tirelab-data").textContent);
    } catch (e) {
      root.append(el("p", { class: "fail" }, "The page's data cannot be read: " + e));
      throw e;
    }
    T.data = data;
    header(root, data);
    toc = el("nav", { class: "toc" });
    root.append(toc);
    const render = T.render[data.kind];
    if (!render) throw new Error("no renderer for a " + data.kind + " report");
    const t0 = performance.now();
    render(data, root);
    // How long drawing took (ms), beside the time since navigation: the browser tests print both.
    T.render_ms = performance.now() - t0;
    T.ready = true;
    document.body.dataset.ready = "1";
  }
  T.main = main;
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", main);
  else setTimeout(main, 0);
})();
