// The parametric page (chapter 5 and its variants): γRMS per speed of every configuration, the
// summary of each (means, critical speed, EN 13059 values), the study's statements with their
// verdicts, its figures redrawn from the numbers, and the drill-down of any configuration.
"use strict";
(function () {
  const T = window.tirelab, el = T.el, fmt = T.fmt;
  const WHEELS = ["FL", "FR", "RL", "RR"]; // docs/model.md: the order of every 4-wheel array
  const cm = (m) => (m === null || m === undefined ? null : m * 100); // metres in results.json, cm on the page
  const lawText = (c) => c.map((x) => fmt(x)).join(" / ");

  /** Every configuration name a statement's check (from the study file) refers to. */
  function namesIn(check, known) {
    const out = [];
    const walk = (v) => {
      if (typeof v === "string") {
        if (known.has(v) && !out.includes(v)) out.push(v);
      } else if (Array.isArray(v)) v.forEach(walk);
      else if (v && typeof v === "object") Object.values(v).forEach(walk);
    };
    walk(check);
    return out;
  }

  /** The largest ground deflection one axle reaches over the sweep (cm): the range of its law plot. */
  function reachedCm(c, wheels) {
    let z = 0;
    for (const row of c.max_deflection_m || []) for (const w of wheels) if (Number.isFinite(row[w])) z = Math.max(z, row[w]);
    for (const w of wheels) if (c.equilibrium && Number.isFinite(c.equilibrium.deflections_m[w])) z = Math.max(z, c.equilibrium.deflections_m[w]);
    return cm(z);
  }

  const sameSpeeds = (a, b) => a.length === b.length && a.every((v, i) => v === b[i]);

  /** The static file a figure was also written to (src/report/parametric.rs names it so). */
  const svgName = (id) => id.replace(/[^A-Za-z0-9_-]/g, "_") + ".svg";

  T.render.parametric = function (data, root) {
    const R = data.results;
    const C = R.configurations || [];
    const names = C.map((c) => c.name);
    const byName = new Map(names.map((n, i) => [n, i]));
    const known = new Set(names);
    const rawFigures = (R.inputs && R.inputs.figures) || [];
    const figures = rawFigures.map((f) => ({ ...f, members: (f.variants || names).filter((n) => known.has(n)) }));
    const rawStatements = (R.inputs && R.inputs.statements) || [];
    const statements = (R.statements || []).map((s, i) => ({ ...s, members: rawStatements[i] ? namesIn(rawStatements[i].check, known) : [] }));
    let selected = null;
    const rowsById = {}; // table rows to mark the selected configuration

    // The study at a glance.
    const agree = statements.filter((s) => s.agrees).length;
    const over = T.section(root, "overview", "Study",
      "What was run: every configuration is the study's base with its variant's changes, swept over the speeds below on the EN 13059 obstacle track.");
    const speeds = C.length ? C[0].speeds_kmh : [];
    over.append(T.facts([
      ["configurations", C.length],
      ["simulations", R.runs],
      ["speeds (km/h)", speeds.length ? `${fmt(speeds[0])}–${fmt(speeds[speeds.length - 1])} (${speeds.length} speeds)` : "—"],
      statements.length ? ["statements", el("span", {}, `${agree} of ${statements.length} agree with the report`)] : null,
      R.method ? ["integrator", `${R.method.method}, tolerance ${fmt(R.method.tolerance)}, max step ${fmt(R.method.max_step_s)} s`] : null,
      R.sample_rate_hz ? ["output sample rate (Hz)", R.sample_rate_hz] : null,
      R.gamma ? ["γRMS", `low-pass ${fmt(R.gamma.lowpass_hz)} Hz (order ${R.gamma.lowpass_order}), window ${fmt(R.gamma.window_s)} s`] : null,
      R.inputs && R.inputs.base ? ["base", `tire ${R.inputs.base.tire || "—"}, speeds ${R.inputs.base.speeds_kmh || "—"}`] : null,
    ]));
    over.append(el("p", { class: "note" }, "No measured γRMS per speed is in this study's results: the report's figures are checked through its statements, below."));

    // γRMS per speed, one line per configuration.
    const gs = T.section(root, "gamma", "γRMS per speed",
      "One line per configuration. Pick a figure or a statement's configurations to show only them, click a name in the legend to hide it, click a line for its drill-down.");
    const groups = [{ label: "all configurations", members: names }]
      .concat(figures.filter((f) => f.members.length).map((f) => ({ label: `figure ${f.id}: ${f.title}`, members: f.members })))
      .concat(statements.map((s, i) => ({ label: `statement ${i + 1}: ${s.text}`, members: s.members })).filter((g) => g.members.length));
    const pick = el("select", { id: "gamma-group" }, groups.map((g, i) => el("option", { value: i }, g.label.length > 110 ? g.label.slice(0, 108) + "…" : g.label)));
    gs.append(el("div", { class: "controls" }, el("label", {}, "show ", pick)));
    const gBox = el("div");
    gs.append(gBox);
    const dash = (k) => (k < 10 ? "solid" : k < 20 ? "dashed" : "dotted");
    const gChart = T.chart(gBox, "gamma", {
      legend: { top: 0, type: "scroll", width: "92%" },
      grid: T.grid({ top: 50 }),
      tooltip: T.tooltip((p) => `<b>${p.seriesName}</b><br>${fmt(p.value[0])} km/h: γRMS ${fmt(p.value[1])} m/s²`),
      xAxis: T.axis("speed (km/h)"), yAxis: T.axis("γRMS (m/s²)"),
      series: C.map((c, k) => ({
        name: c.name, type: "line", symbolSize: 5, triggerLineEvent: true, emphasis: { focus: "series" },
        lineStyle: { type: dash(k) }, data: c.speeds_kmh.map((v, i) => [v, c.gamma_rms_ms2[i]]),
      })),
    }, "tall");
    gChart.on("click", (p) => {
      if (p.componentType === "series" && C[p.seriesIndex]) open(p.seriesIndex);
    });
    function showGroup(i) {
      const m = new Set(groups[i].members);
      gChart.setOption({ legend: { selected: Object.fromEntries(names.map((n) => [n, m.has(n)])) } });
    }
    pick.addEventListener("change", () => showGroup(Number(pick.value)));

    // Mean, max and EN 13059 per configuration.
    const ms = T.section(root, "summary", "Mean γRMS, max γRMS and EN 13059 a_w",
      "The report's criterion (mean γRMS over the speeds), the largest γRMS and the EN 13059 Wk-weighted RMS at 10 km/h, per configuration. Click a bar for its drill-down.");
    const hasEn = C.some((c) => c.en13059);
    const sChart = T.chart(ms, "summary", {
      legend: { top: 0 }, grid: T.grid({ bottom: 80 }),
      tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => fmt(v) + " m/s²" },
      xAxis: { type: "category", data: names, axisLabel: { rotate: 40, interval: 0, fontSize: 11 } },
      yAxis: T.axis("m/s²", { scale: false, nameGap: 40 }),
      series: [
        { name: "mean γRMS", type: "bar", data: C.map((c) => c.mean_gamma_rms_ms2) },
        { name: "max γRMS", type: "bar", data: C.map((c) => c.max_gamma_rms_ms2) },
      ].concat(hasEn ? [{ name: "EN 13059 a_w at 10 km/h", type: "bar", data: C.map((c) => (c.en13059 ? c.en13059.aw_ms2 : null)) }] : []),
    }, "tall");
    sChart.on("click", (p) => p.componentType === "series" && open(p.dataIndex));

    // The summary table, sortable by any column.
    const ts = T.section(root, "configurations", "Configurations",
      "Every configuration's laws, static deflections and results (the EN 13059 MTVV, VDV and crest factor are in the drill-down). Click a column heading to sort by it, a row for its drill-down.");
    const cols = [
      ["configuration", (c) => c.name],
      ["tire", (c) => c.tire],
      ["payload (kg)", (c) => c.payload_kg],
      ["front law c1 / c2 / c3 (N/cm, N/cm², N/cm³)", (c) => lawText(c.front_law_cm), (c) => c.front_law_cm[0]],
      ["rear law c1 / c2 / c3", (c) => lawText(c.rear_law_cm), (c) => c.rear_law_cm[0]],
      ["damping front / rear (N s/m)", (c) => lawText(c.damping_n_s_per_m), (c) => c.damping_n_s_per_m[0]],
      ["static δ FL / FR / RL / RR (cm)", (c) => c.equilibrium.deflections_m.map((d) => fmt(cm(d), 3)).join(" / "), (c) => c.equilibrium.deflections_m[0]],
      ["mean γRMS (m/s²)", (c) => c.mean_gamma_rms_ms2],
      ["max γRMS (m/s²)", (c) => c.max_gamma_rms_ms2],
      ["critical speed (km/h)", (c) => c.critical_speed_kmh],
      ["EN 13059 a_w (m/s²)", (c) => (c.en13059 ? c.en13059.aw_ms2 : null)],
    ];
    let order = C.map((_, i) => i), sortCol = -1, sortDir = 1;
    const tBox = el("div");
    ts.append(tBox);
    function drawTable() {
      const t = T.table(cols.map((k, j) => k[0] + (j === sortCol ? (sortDir > 0 ? " ▲" : " ▼") : "")),
        order.map((i) => cols.map((k) => k[1](C[i]))), { text: [0, 1, 3, 4, 5, 6], onclick: (r) => open(order[r]), scroll: C.length > 30 });
      // Laws and deflections read as one token each: a wrapped "5788 / 1024 / −86" is hard to scan.
      t.querySelectorAll("td").forEach((td) => (td.style.whiteSpace = "nowrap"));
      t.querySelectorAll("th").forEach((th, j) => {
        th.style.cursor = "pointer";
        th.title = "sort by this column";
        th.addEventListener("click", () => {
          sortDir = sortCol === j ? -sortDir : 1;
          sortCol = j;
          const key = cols[j][2] || cols[j][1];
          order = C.map((_, i) => i).sort((a, b) => {
            const x = key(C[a]), y = key(C[b]);
            if (x === y) return a - b;
            if (x === null || x === undefined) return 1;
            if (y === null || y === undefined) return -1;
            return (typeof x === "number" ? x - y : String(x).localeCompare(String(y))) * sortDir;
          });
          drawTable();
        });
      });
      t.querySelectorAll("tbody tr").forEach((tr, r) => {
        rowsById[order[r]] = tr;
        if (order[r] === selected) tr.classList.add("selected");
      });
      tBox.replaceChildren(el("div", { style: "overflow-x: auto" }, t));
    }
    drawTable();

    // The statements and their verdicts.
    if (statements.length) {
      const ss = T.section(root, "statements", "Statements",
        `What the report says, checked against this study's numbers: ${agree} of ${statements.length} agree. Click a statement to show its configurations in the γRMS chart.`);
      ss.append(T.table(["#", "statement", "source", "check", "verdict", "finding"],
        statements.map((s, i) => [String(i + 1), s.text, s.source, el("code", {}, s.check),
          s.agrees ? el("span", { class: "ok" }, "agrees") : el("span", { class: "fail" }, "does not agree"), s.finding]),
        {
          text: [0, 1, 2, 3, 4, 5],
          onclick: (i) => {
            const g = groups.findIndex((x) => x.label.startsWith(`statement ${i + 1}:`));
            if (g < 0) return;
            pick.value = String(g);
            showGroup(g);
            gs.scrollIntoView({ behavior: "smooth", block: "start" });
          },
        }));
    }

    // The study's figures, redrawn from the numbers.
    if (figures.length) {
      const fs = T.section(root, "figures", "Figures",
        "The figures the study file asks for, drawn from results.json (the folder also holds each as an SVG file). Click a line or a bar for its configuration's drill-down.");
      const fpick = el("select", { id: "figure-pick" }, figures.map((f, i) => el("option", { value: i }, `${f.id}: ${f.title}`)));
      const fnote = el("span", { class: "note" });
      fs.append(el("div", { class: "controls" }, el("label", {}, "figure ", fpick), fnote));
      const fBox = el("div");
      fs.append(fBox);
      T.showFigure = (i) => {
        fpick.value = String(i);
        drawFigure(figures[i], fBox, fnote);
      };
      fpick.addEventListener("change", () => T.showFigure(Number(fpick.value)));
      T.showFigure(0);
    }

    // The drill-down.
    const design = el("section", { id: "design" });
    root.append(design);
    const toc = root.querySelector("nav.toc");
    if (toc) toc.append(el("a", { href: "#design" }, "Configuration drill-down"));

    let compareWith = null; // the drill-down's comparison set, kept across configurations
    function open(k, keep) {
      if (!C[k]) return;
      selected = k;
      Object.values(rowsById).forEach((tr) => tr.classList.remove("selected"));
      if (rowsById[k]) rowsById[k].classList.add("selected");
      if (!keep) compareWith = null;
      T.drill(configSpec(k));
      decorate(k);
    }
    T.openConfiguration = (name) => open(byName.get(name));

    /** The figures a configuration appears in. */
    const figuresOf = (name) => figures.filter((f) => f.members.includes(name));

    /** The comparison choices of the drill-down's γRMS chart: its figures, then every configuration. */
    function comparisons(k) {
      const c = C[k];
      // Figures with the same configurations are one choice; the whole study is its own.
      const out = [];
      const all = names.slice().sort().join("\u0000");
      for (const f of figuresOf(c.name).filter((x) => x.members.length > 1)) {
        const key = f.members.slice().sort().join("\u0000");
        if (key === all) continue;
        const o = out.find((x) => x.key === key);
        if (o) o.label += ", " + f.id;
        else out.push({ key, label: "figure " + f.id, members: f.members });
      }
      out.forEach((o) => o.label.includes(",") && (o.label = o.label.replace(/^figure /, "figures ")));
      out.push({ label: "every configuration", members: names });
      out.push({ label: "none", members: [] });
      return out;
    }

    function configSpec(k) {
      const c = C[k], eq = c.equilibrium, en = c.en13059;
      const choices = comparisons(k);
      const cmp = choices.find((x) => x.label === compareWith) || choices[0];
      compareWith = cmp.label;
      const others = cmp.members.filter((n) => n !== c.name).map((n) => C[byName.get(n)]).filter((o) => o && sameSpeeds(o.speeds_kmh, c.speeds_kmh));
      const figs = figuresOf(c.name);
      const facts = [
        ["tire set / vehicle", `${c.tire} on ${c.vehicle}`],
        ["payload (kg)", c.payload_kg],
        ["mean γRMS (m/s²)", c.mean_gamma_rms_ms2],
        ["max γRMS (m/s²)", c.max_gamma_rms_ms2],
        ["critical speed (km/h)", c.critical_speed_kmh],
        en ? ["EN 13059 at 10 km/h", `a_w ${fmt(en.aw_ms2)} m/s², MTVV ${fmt(en.mtvv_ms2)} m/s², VDV ${fmt(en.vdv_ms175)} m/s^1.75, crest factor ${fmt(en.crest_factor)}`] : null,
        ["damping front / rear (N s/m)", lawText(c.damping_n_s_per_m)],
        ["shock advance front / rear (m)", lawText(c.shock_advance_m)],
        ["static pose", `heave ${fmt(cm(eq.heave_m))} cm, pitch ${fmt(eq.pitch_rad)} rad, roll ${fmt(eq.roll_rad)} rad (${eq.newton_iterations} Newton iterations)`],
        ["right-hand side evaluations", c.rhs_evals],
        ["figures", figs.length ? figs.map((f) => f.id).join(", ") : "none"],
      ];
      const inStatements = statements.map((s, i) => [i, s]).filter(([, s]) => s.members.includes(c.name));
      const law = (axle, cmC, w) => ({
        axle, cm: cmC, z_max_cm: reachedCm(c, w),
        points: w.map((j) => ({ label: `static, ${WHEELS[j]} (${fmt(eq.wheel_loads_n[j])} N)`, z_cm: cm(eq.deflections_m[j]) })),
      });
      const tables = [
        { title: "Static equilibrium", head: ["wheel", "load (N)", "deflection (cm)", "tangent stiffness (N/cm)"],
          rows: WHEELS.map((w, j) => [w, eq.wheel_loads_n[j], cm(eq.deflections_m[j]), eq.stiffness_n_per_m[j] / 100]) },
        { title: "Load laws and damping", head: ["axle", "c1 (N/cm)", "c2 (N/cm²)", "c3 (N/cm³)", "damping (N s/m)", "shock advance (m)"],
          rows: [["front", ...c.front_law_cm, c.damping_n_s_per_m[0], c.shock_advance_m[0]], ["rear", ...c.rear_law_cm, c.damping_n_s_per_m[1], c.shock_advance_m[1]]] },
        { title: "Per speed: γRMS and dynamic ground deflection (cm; negative: the tire left the ground)",
          head: ["speed (km/h)", "γRMS (m/s²)", ...WHEELS.map((w) => "max " + w), ...WHEELS.map((w) => "min " + w)],
          rows: c.speeds_kmh.map((v, i) => [v, c.gamma_rms_ms2[i], ...c.max_deflection_m[i].map(cm), ...c.min_deflection_m[i].map(cm)]), opts: { text: [] } },
      ];
      if (inStatements.length) tables.push({ title: "Statements that use it", head: ["#", "statement", "verdict"],
        rows: inStatements.map(([i, s]) => [String(i + 1), s.text, s.agrees ? el("span", { class: "ok" }, "agrees") : el("span", { class: "fail" }, "does not agree")]), opts: { text: [0, 1, 2] } });
      return {
        title: c.name,
        subtitle: "Load laws F(δ) = c1 δ + c2 δ² + c3 δ³ over the deflection the sweep reaches, with the static point of each wheel; γRMS against " +
          (cmp.members.length ? cmp.label + " (dashed)" : "no other configuration") + ".",
        facts,
        laws: [law("front", c.front_law_cm, [0, 1]), law("rear", c.rear_law_cm, [2, 3])],
        gamma: { speeds_kmh: c.speeds_kmh, series: [{ name: c.name, values: c.gamma_rms_ms2 }].concat(others.map((o) => ({ name: o.name, values: o.gamma_rms_ms2, dashed: true }))) },
        tables,
      };
    }

    /** What T.drill does not draw: the comparison picker, the deflection chart and the figure links. */
    function decorate(k) {
      const c = C[k];
      const gChartBox = document.getElementById("chart-design-gamma");
      const choices = comparisons(k);
      const sel = el("select", { id: "design-compare" }, choices.map((x) => el("option", { value: x.label, selected: x.label === compareWith }, x.label)));
      sel.addEventListener("change", () => {
        compareWith = sel.value;
        open(k, true);
      });
      const ctl = el("div", { class: "controls" }, el("label", {}, "compare γRMS with ", sel));
      const defl = el("div");
      const figs = figuresOf(c.name);
      const links = figs.length && T.showFigure ? el("p", { class: "note" }, "Its figures: ", ...figs.flatMap((f, n) => [n ? ", " : "",
        el("a", { href: "#figures", onclick: () => T.showFigure(figures.indexOf(f)) }, f.id)])) : null;
      if (gChartBox) gChartBox.parentNode.before(ctl);
      const box = document.getElementById("design");
      const firstTable = box.querySelector("h3");
      box.insertBefore(defl, firstTable);
      if (links) box.insertBefore(links, defl);
      drawDeflection(defl, "design-deflection", c, "Dynamic ground deflection per speed");
    }

    if (C.length) open(0);
    else design.append(el("p", { class: "note" }, "This study has no configurations."));
  };

  /** Max and min ground deflection of each wheel per speed (cm), with its static deflection. */
  function drawDeflection(parent, id, c, title) {
    const series = [];
    // δ = 0 marked on the first series: below it the tire has left the ground.
    const zero = { silent: true, symbol: "none", lineStyle: { color: "#888", type: "dotted" }, label: { formatter: "δ = 0", position: "insideEndTop" }, data: [{ yAxis: 0 }] };
    WHEELS.forEach((w, j) => {
      const color = T.palette[j];
      series.push({ name: w + " max", type: "line", symbolSize: 4, data: c.speeds_kmh.map((v, i) => [v, cm(c.max_deflection_m[i][j])]), lineStyle: { color }, itemStyle: { color }, markLine: j === 0 ? zero : undefined });
      series.push({ name: w + " min", type: "line", symbolSize: 4, data: c.speeds_kmh.map((v, i) => [v, cm(c.min_deflection_m[i][j])]), lineStyle: { color, type: "dashed" }, itemStyle: { color } });
    });
    return T.chart(parent, id, {
      title: { text: title, textStyle: { fontSize: 13 } }, legend: { top: 22, type: "scroll" }, grid: T.grid({ top: 60 }),
      tooltip: { trigger: "axis", confine: true, valueFormatter: (v) => fmt(v) + " cm" },
      xAxis: T.axis("speed (km/h)"), yAxis: T.axis("ground deflection (cm)", { scale: false }),
      series,
    });
  }

  /** One of the study's figures (docs: FigureKind), from the configurations' numbers. */
  function drawFigure(f, box, note) {
    const R = T.data.results;
    const C = R.configurations;
    const cs = f.members.map((n) => C.find((c) => c.name === n));
    // The previous figure's charts go with their boxes: tirelab.charts lists only what is drawn.
    for (const id of Object.keys(T.charts)) if (/^figure(-\d+)?$/.test(id)) {
      T.charts[id].dispose();
      delete T.charts[id];
    }
    box.replaceChildren();
    note.textContent = `${cs.length} configurations · static file ${svgName(f.id)}`;
    const click = (c) => c.on("click", (p) => {
      if (p.componentType !== "series") return;
      const name = f.kind === "mean_gamma" || f.kind === "en13059" ? cs[p.dataIndex] && cs[p.dataIndex].name : (p.seriesName || "").replace(/ (front|rear)$/, "");
      if (name && T.openConfiguration) T.openConfiguration(name);
    });
    const title = { text: `${f.id} — ${f.title}`, textStyle: { fontSize: 13 } };
    if (f.kind === "gamma_vs_speed") {
      click(T.chart(box, "figure", {
        title, legend: { top: 24, type: "scroll" }, grid: T.grid({ top: 64 }),
        tooltip: T.tooltip((p) => `<b>${p.seriesName}</b><br>${fmt(p.value[0])} km/h: γRMS ${fmt(p.value[1])} m/s²`),
        xAxis: T.axis("speed (km/h)"), yAxis: T.axis("γRMS (m/s²)"),
        series: cs.map((c) => ({ name: c.name, type: "line", symbolSize: 5, triggerLineEvent: true, emphasis: { focus: "series" }, data: c.speeds_kmh.map((v, i) => [v, c.gamma_rms_ms2[i]]) })),
      }, "tall"));
    } else if (f.kind === "mean_gamma" || f.kind === "en13059") {
      const mean = f.kind === "mean_gamma";
      const label = mean ? "mean γRMS over the speeds (m/s²)" : "EN 13059 a_w at 10 km/h (m/s²)";
      click(T.chart(box, "figure", {
        title, grid: T.grid({ bottom: 100, top: 50 }),
        tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => fmt(v) + " m/s²" },
        xAxis: { type: "category", data: cs.map((c) => c.name), axisLabel: { rotate: cs.length > 6 ? 35 : 0, interval: 0 } },
        yAxis: T.axis(label, { scale: false, nameGap: 40 }),
        series: [{ name: label, type: "bar", barMaxWidth: 48, label: { show: true, position: "top", formatter: (p) => fmt(p.value, 3) },
          data: cs.map((c) => (mean ? c.mean_gamma_rms_ms2 : c.en13059 ? c.en13059.aw_ms2 : null)) }],
      }, "tall"));
    } else if (f.kind === "load_curves") {
      // The figure's own range when the study file gives one, else the deflection its configurations reach.
      let zmax = f.max_deflection_cm;
      if (!(zmax > 0)) zmax = 1.1 * Math.max(...cs.map((c) => Math.max(reachedCm(c, [0, 1]), reachedCm(c, [2, 3]))));
      const n = 100, series = [];
      const curve = (law) => Array.from({ length: n + 1 }, (_, i) => [(zmax * i) / n, T.law.force(law, (zmax * i) / n) / 1000]);
      cs.forEach((c, k) => {
        const color = T.palette[k % T.palette.length];
        const same = c.front_law_cm.every((x, i) => x === c.rear_law_cm[i]);
        series.push({ name: same ? c.name : c.name + " front", type: "line", showSymbol: false, data: curve(c.front_law_cm), lineStyle: { color }, itemStyle: { color }, triggerLineEvent: true });
        if (!same) series.push({ name: c.name + " rear", type: "line", showSymbol: false, data: curve(c.rear_law_cm), lineStyle: { color, type: "dashed" }, itemStyle: { color }, triggerLineEvent: true });
      });
      click(T.chart(box, "figure", {
        title, legend: { top: 24, type: "scroll" }, grid: T.grid({ top: 64 }),
        tooltip: { trigger: "axis", confine: true, valueFormatter: (v) => fmt(v) + " kN" },
        xAxis: T.axis("deflection δ (cm)", { scale: false }), yAxis: T.axis("load F (kN)", { scale: false }), series,
      }, "tall"));
    } else if (f.kind === "deflection") {
      const row = el("div", { class: "row" });
      box.append(row);
      // One panel per configuration, as the static figure has.
      cs.forEach((c, k) => {
        const cell = el("div");
        row.append(cell);
        drawDeflection(cell, "figure-" + k, c, `${f.id}: ${c.name}`);
      });
    } else {
      box.append(el("p", { class: "note" }, `This page does not draw figures of kind "${f.kind}".`));
    }
  }
})();
