// The optimisation page: recommended designs, every evaluation and the best so far per run, the
// Pareto front and its hypervolume (several objectives), parallel coordinates with brushing, and
// the drill-down of any design. Evaluations come from the runs' journals, decoded in Rust.
"use strict";
(function () {
  const T = window.tirelab, el = T.el, fmt = T.fmt;

  /** Static points and the plotted range of one axle's law, from a design's constraint values. */
  function lawOf(axle, cm, named) {
    const points = [];
    let zmax = 0;
    for (const [name, c] of named) {
      if (!name.endsWith("_" + axle) || c.value === null || !Number.isFinite(c.value)) continue;
      if (name === "static_deflection_max_" + axle) points.push({ label: "static, unladen (design load)", z_cm: c.value });
      else if (/^static_deflection_(?!max|min)/.test(name)) points.push({ label: "static, " + name.slice(18, -axle.length - 1), z_cm: c.value });
      else if (name === "working_range_" + axle) zmax = Math.max(zmax, c.value, c.limit || 0);
      else if (name === "capacity_deflection_" + axle) zmax = Math.max(zmax, c.value);
    }
    return { axle, cm, points, z_max_cm: zmax };
  }

  function refSeries(R, speeds) {
    const s = [];
    if (R.reference && R.reference.gamma_rms_ms2) s.push({ name: "reference: " + R.reference.name, values: R.reference.gamma_rms_ms2, dashed: true });
    for (const r of R.recommended || []) if (r.gamma_rms_ms2 && r.speeds_kmh.length === speeds.length) s.push({ name: "recommended: " + r.name, values: r.gamma_rms_ms2, dashed: true });
    return s;
  }

  /** Column `c` at row `i` (the document stores evaluations by column, src/report/html). */
  const at = (c, i) => (Array.isArray(c) ? c[i] : c);
  const rowOfColumns = (cols, i) => cols.map((c) => c[i]);

  function constraintsOf(E, i) {
    return E.constraints.map((c) => ({ name: c.name, value: c.value[i], limit: at(c.limit, i), margin: c.margin[i] }));
  }

  /** The drill-down of evaluation `i` of run `E` (`extra`: a Pareto member's own facts). */
  function evaluationSpec(R, E, i, extra) {
    const d = rowOfColumns(E.design, i);
    const cons = constraintsOf(E, i);
    const named = cons.map((c) => [c.name, c]);
    const speeds = R.reference.speeds_kmh;
    const facts = [["run", `${E.run} (${E.optimiser})`], ["evaluation", E.index[i]],
      ["feasible", T.yesno(E.feasible[i])], ["objective", E.objective[i]]];
    if (E.objectives && E.objective_names) E.objective_names.forEach((n, k) => facts.push(["objective " + n, E.objectives[k][i]]));
    facts.push(["violation", E.violation[i]]);
    if (E.failed[i]) facts.push(["simulation failed", E.failed[i]]);
    const tips = cons.filter((c) => /tip/.test(c.name));
    for (const t of tips) facts.push([t.name.replace(/_/g, " ") + " (deg)", t.value]);
    return {
      title: extra && extra.title ? extra.title : `${E.run} #${E.index[i]}`,
      subtitle: extra && extra.subtitle,
      facts: facts.concat((extra && extra.facts) || []),
      laws: [lawOf("front", d.slice(0, 3), named), lawOf("rear", d.slice(3, 6), named)],
      gamma: { speeds_kmh: speeds, series: [{ name: "this design (first load case)", values: rowOfColumns(E.gamma_rms_ms2, i) }].concat(refSeries(R, speeds)) },
      constraints: cons,
      tables: [{ title: "Design variables", head: ["variable", "value", "unit"], rows: E.variables.map((v, k) => [v.name, E.x[k][i], v.unit]) },
        { title: "Load laws and damping", head: E.design_columns.map((c) => c), rows: [d], opts: { text: [] } }],
    };
  }

  function recommendedSpec(R, r) {
    const named = (r.constraints || []).map((c) => [c.name, c]);
    const facts = [["optimiser", `${r.optimiser}, seed ${r.seed}`], ["tire file", r.tire_file], r.seat_file ? ["seat file", r.seat_file] : null,
      ["objective", r.objective], ["mean γRMS (m/s²)", r.mean_gamma_rms_ms2], ["improvement on the reference", T.pct(r.improvement)],
      r.laden_mean_gamma_rms_ms2 !== null && r.laden_mean_gamma_rms_ms2 !== undefined ? ["laden mean γRMS (m/s²)", r.laden_mean_gamma_rms_ms2] : null,
      ["feasible", T.yesno(r.feasible)], ["evaluations", r.evaluations], ["certified range (cm)", (r.certified_range_cm || []).map((x) => fmt(x)).join(" / ")]];
    if (r.robust) facts.push(["robust: nominal / mean / q" + fmt(r.robust.quantile), [r.robust.nominal, r.robust.mean, r.robust.quantile_value].map((x) => fmt(x)).join(" / ")]);
    const tables = [];
    if (r.stability) tables.push({ title: "Stability (tilt table)", head: ["case", "lateral lift (deg)", "lateral tip (deg)", "forward tip (deg)"],
      rows: r.stability.map((s) => [s.name, s.lateral_lift_deg, s.lateral_tip_deg, s.forward_tip_deg === undefined ? "—" : s.forward_tip_deg]) });
    if (r.load_cases) tables.push({ title: "Load cases", head: ["case", "payload (kg)", "weight", "mean γRMS (m/s²)"], rows: r.load_cases.map((c) => [c.name, c.payload_kg, c.weight, c.mean_gamma_rms_ms2]) });
    const d = r.design;
    tables.push({ title: "Load laws and damping", head: ["axle", "c1 (N/cm)", "c2 (N/cm²)", "c3 (N/cm³)", "damping (N s/m)"],
      rows: [["front", ...d.front_cm, d.front_damping_n_s_per_m], ["rear", ...d.rear_cm, d.rear_damping_n_s_per_m]] });
    if (d.seat && Object.keys(d.seat).length) tables.push({ title: "Seat", head: ["parameter", "value"], rows: Object.entries(d.seat).map(([k, v]) => [k, v]) });
    return {
      title: "recommended " + r.name, facts,
      laws: [lawOf("front", d.front_cm, named), lawOf("rear", d.rear_cm, named)],
      gamma: { speeds_kmh: r.speeds_kmh, series: [{ name: r.name, values: r.gamma_rms_ms2 }].concat(refSeries(R, r.speeds_kmh).filter((s) => s.name !== "recommended: " + r.name)) },
      constraints: r.constraints || [], tables,
    };
  }

  function byRun(EV) {
    const m = {};
    EV.forEach((E, k) => (m[E.run] = k));
    return m;
  }

  T.render.optimise = function (data, root) {
    const R = data.results, EV = data.evaluations || [];
    const runIndex = byRun(EV);
    const open = (run, i, extra) => T.drill(evaluationSpec(R, EV[runIndex[run]], i, extra));
    const rowOf = (run, index) => EV[runIndex[run]].index.indexOf(index);
    let showInfeasible = true;

    // Recommended designs.
    const rec = T.section(root, "recommended", "Recommended designs",
      "Each run's recommended design re-simulated at its own equilibrium (results.json); click a row for its drill-down.");
    const recRows = (R.recommended || []).map((r) => [r.name, r.optimiser, r.objective, r.mean_gamma_rms_ms2, T.pct(r.improvement), T.yesno(r.feasible), r.tire_file]);
    rec.append(T.table(["run", "optimiser", "objective", "mean γRMS (m/s²)", "improvement", "feasible", "tire file"], recRows,
      { text: [0, 1, 6], onclick: (i) => T.drill(recommendedSpec(R, R.recommended[i])) }));
    rec.append(el("p", { class: "note" }, `Reference truck: ${R.reference.name}, mean γRMS ${fmt(R.reference.mean_gamma_rms_ms2)} m/s²` +
      (R.reference.laden_mean_gamma_rms_ms2 ? `, laden ${fmt(R.reference.laden_mean_gamma_rms_ms2)} m/s² (${fmt(R.reference.laden_payload_kg)} kg)` : "") + "."));

    // A robust study: each recommended design's objective over the sample of tolerances and
    // payloads, beside its nominal value.
    const robust = (R.recommended || []).filter((r) => r.robust && r.robust.samples);
    if (robust.length) {
      const rb = T.section(root, "robust", "Robustness",
        "Each recommended design's objective over the robust sample (tolerances and payloads, results.json's robust.samples): one point per sample member; the bar marks its mean, the diamond the quantile the robust objective uses, the triangle the nominal value.");
      const names = robust.map((r) => r.name);
      T.chart(rb, "robust", {
        grid: T.grid({ left: 110 }), legend: { top: 0 }, tooltip: T.tooltip((p) => `${p.seriesName}: ${fmt(p.value[0])}`),
        xAxis: T.axis("objective"), yAxis: { type: "category", data: names, inverse: true },
        series: [
          { name: "sample", type: "scatter", symbolSize: 6, itemStyle: { opacity: 0.6 }, data: robust.flatMap((r) => r.robust.samples.map((v) => [v, r.name])) },
          { name: "mean", type: "scatter", symbol: "rect", symbolSize: [3, 18], data: robust.map((r) => [r.robust.mean, r.name]) },
          { name: "quantile " + fmt(robust[0].robust.quantile), type: "scatter", symbol: "diamond", symbolSize: 12, data: robust.map((r) => [r.robust.quantile_value, r.name]) },
          { name: "nominal", type: "scatter", symbol: "triangle", symbolSize: 12, itemStyle: { color: "#000" }, data: robust.map((r) => [r.robust.nominal, r.name]) },
        ],
      }, "short");
      rb.append(T.table(["design", "from", "nominal", "mean", "quantile", "q value", "samples"],
        robust.map((r) => [r.name, r.design_from ? r.design_from + "'s design" : "its own search", r.robust.nominal, r.robust.mean, r.robust.quantile, r.robust.quantile_value, r.robust.samples.length]),
        { text: [0, 1] }));
      // Nominal against robust runs on the sample statistic, beside what the seed alone changes.
      const C = R.robust_comparison;
      if (C) {
        const v = (x) => (x === null || x === undefined ? "none feasible" : x);
        rb.append(el("h3", {}, "Nominal and robust runs on the sample " + C.statistic));
        rb.append(T.table(["run", "seed", "objective", "own search's design", "recommended", "from"],
          C.runs.map((r) => [r.name, r.seed, r.robust_objective ? "robust" : "nominal", v(r.own_value), v(r.recommended_value), r.design_from || ""]),
          { text: [0, 2, 5] }));
        rb.append(el("p", { class: "verdict", id: "robust-verdict" }, C.verdict));
      }
    }

    // Every evaluation and the best so far.
    const evs = T.section(root, "evaluations", "Evaluations and best so far",
      "Every simulated design of every run: filled points are feasible, hollow ones break a constraint; the line is the run's best feasible objective so far. Click a point for its drill-down.");
    const toggle = el("input", { type: "checkbox", id: "show-infeasible", checked: true });
    evs.append(el("div", { class: "controls" }, el("label", {}, toggle, " show infeasible designs")));
    const evBox = el("div");
    evs.append(evBox);
    function drawEvaluations() {
      const series = [];
      let plotted = 0;
      EV.forEach((E, k) => {
        const color = T.palette[k % T.palette.length];
        const feas = [], infeas = [];
        E.index.forEach((idx, i) => {
          if (E.objective[i] === null) return;
          (E.feasible[i] ? feas : infeas).push([idx + 1, E.objective[i], i]);
        });
        plotted += feas.length + (showInfeasible ? infeas.length : 0);
        series.push({ name: E.run, id: E.run + ":feasible", type: "scatter", symbolSize: 5, data: feas, itemStyle: { color }, large: true, largeThreshold: 2000, progressive: 0 });
        if (showInfeasible) series.push({ name: E.run, id: E.run + ":infeasible", type: "scatter", symbolSize: 5, symbol: "emptyCircle", data: infeas, itemStyle: { color, opacity: 0.6 }, large: true, largeThreshold: 2000, progressive: 0 });
        const run = R.runs.find((r) => r.name === E.run);
        if (run) series.push({ name: E.run, id: E.run + ":best", type: "line", step: "end", showSymbol: false, data: run.best_so_far.map((b, i) => [i + 1, b]).filter((p) => p[1] !== null), lineStyle: { color, width: 2 }, z: 5, silent: true });
      });
      const c = T.chart(evBox, "evaluations", {
        legend: { top: 0, type: "scroll" }, grid: T.grid(), tooltip: T.tooltip((p) => `${p.seriesName} #${p.value[0] - 1}<br>objective ${fmt(p.value[1])}`),
        dataZoom: [{ type: "inside" }, { type: "slider", height: 16, bottom: 4, showDataShadow: false }],
        xAxis: T.axis("evaluation", { scale: false, nameGap: 26 }), yAxis: T.axis("objective"), series,
      }, "tall");
      c.on("click", (p) => {
        if (p.seriesType === "scatter") open(p.seriesId.split(":")[0], p.value[2]);
      });
      T.counts.evaluations = plotted;
    }
    T.counts = T.counts || {};
    drawEvaluations();
    toggle.addEventListener("change", () => {
      showInfeasible = toggle.checked;
      drawEvaluations();
      drawParallel();
    });
    const failed = EV.reduce((s, E) => s + E.objective.filter((o) => o === null).length, 0);
    if (failed) evs.append(el("p", { class: "note" }, `${failed} evaluations failed to simulate and are not plotted.`));

    // The Pareto front.
    if (R.pareto && R.objectives && R.objectives.length >= 2) paretoSection(R, root, open, rowOf, EV);

    // Parallel coordinates with brushing.
    const par = T.section(root, "parallel", "Parallel coordinates",
      "One line per evaluation over its design variables, objective(s), total violation and constraint margins (positive: the constraint holds). " +
      "Drag along an axis to brush a range (several axes: all must hold); the designs that remain are counted and the best 50 listed below. " +
      "The margins shown at first are those of the constraints some evaluation breaks; add any other below.");
    const pick = el("select", { id: "parallel-run" }, EV.map((E) => el("option", { value: E.run }, E.run)));
    const count = el("span", { class: "note", id: "brushed-count" });
    const chooser = el("details", { id: "parallel-margins" }, el("summary", {}, "constraint margins on the axes"));
    par.append(el("div", { class: "controls" }, el("label", {}, "run ", pick), count), chooser);
    const parBox = el("div"), list = el("div", { id: "brushed" });
    par.append(parBox, list);
    let marginsShown = {};
    function chooseMargins(E) {
      if (!marginsShown[E.run]) marginsShown[E.run] = new Set(E.constraints.filter((c) => c.broken > 0).map((c) => c.name));
      const shown = marginsShown[E.run];
      chooser.replaceChildren(chooser.firstChild, el("div", { class: "controls" }, E.constraints.map((c) => {
        const box = el("input", { type: "checkbox", "data-constraint": c.name, checked: shown.has(c.name) });
        box.addEventListener("change", () => {
          if (box.checked) shown.add(c.name);
          else shown.delete(c.name);
          drawParallel();
        });
        return el("label", {}, box, ` ${c.name} (${c.broken} broken)`);
      })));
      return E.constraints.filter((c) => shown.has(c.name));
    }
    function drawParallel() {
      const E = EV[runIndex[pick.value]];
      if (!E) return;
      const margins = chooseMargins(E);
      const cols = [], axes = [];
      E.variables.forEach((v, k) => { axes.push(`${v.name} (${v.unit})`); cols.push(E.x[k]); });
      if (E.objective_names && E.objectives) E.objective_names.forEach((n, k) => { axes.push("objective " + n); cols.push(E.objectives[k]); });
      else { axes.push("objective"); cols.push(E.objective); }
      axes.push("violation"); cols.push(E.violation);
      margins.forEach((c) => { axes.push("margin " + c.name); cols.push(c.margin); });
      const feas = [], infeas = [];
      for (let i = 0; i < E.n; i++) {
        if (E.objective[i] === null) continue;
        if (!showInfeasible && !E.feasible[i]) continue;
        const v = new Array(cols.length + 1);
        for (let k = 0; k < cols.length; k++) v[k] = cols[k][i];
        v[cols.length] = i; // the row, on a dimension no axis shows
        (E.feasible[i] ? feas : infeas).push(v);
      }
      const all = feas.concat(infeas);
      T.lazyChart(parBox, "parallel", {
        parallel: { left: 60, right: 90, top: 80, bottom: 30, parallelAxisDefault: { nameRotate: 30, nameTextStyle: { fontSize: 10 }, scale: true, axisLabel: { fontSize: 10 } } },
        parallelAxis: axes.map((name, dim) => ({ dim, name })),
        legend: { top: 0 }, tooltip: { trigger: "item", confine: true, formatter: (p) => `${E.run} #${E.index[p.value[cols.length]]}` },
        series: [
          { name: "feasible", type: "parallel", data: feas, lineStyle: { width: 1, opacity: 0.35, color: T.palette[0] }, inactiveOpacity: 0.03, activeOpacity: 0.8, progressive: 0 },
          { name: "infeasible", type: "parallel", data: infeas, lineStyle: { width: 1, opacity: 0.25, color: "#c92a2a" }, inactiveOpacity: 0.02, activeOpacity: 0.6, progressive: 0 },
        ],
      }, "tall", (c) => {
        c.on("axisareaselected", () => listBrushed(c, E, axes.length, all));
        c.on("click", (p) => p.value && open(E.run, p.value[cols.length]));
        listBrushed(c, E, axes.length, all);
      });
    }
    function listBrushed(c, E, n, all) {
      const intervals = [];
      for (let k = 0; k < n; k++) {
        const ax = c.getModel().getComponent("parallelAxis", k);
        intervals.push(ax && ax.activeIntervals ? ax.activeIntervals : []);
      }
      const inside = all.filter((v) => intervals.every((iv, k) => !iv.length || iv.some(([a, b]) => v[k] !== null && v[k] >= a && v[k] <= b)));
      const rowOf = (v) => v[n];
      T.brushed = inside.map((v) => E.index[rowOf(v)]);
      count.textContent = `${inside.length} of ${all.length} designs within the brushed ranges`;
      const shown = inside.map(rowOf).sort((a, b) => (E.objective[a] ?? Infinity) - (E.objective[b] ?? Infinity)).slice(0, 50);
      list.replaceChildren(T.table(["evaluation", "feasible", "objective", ...E.variables.map((v) => v.name)],
        shown.map((i) => [`${E.run} #${E.index[i]}`, T.yesno(E.feasible[i]), E.objective[i], ...E.x.map((col) => col[i])]),
        { onclick: (k) => open(E.run, shown[k]), scroll: true }),
        inside.length > 50 ? el("p", { class: "note" }, "The 50 with the lowest objective are listed.") : "");
    }
    pick.addEventListener("change", drawParallel);
    drawParallel();

    // The drill-down.
    const design = el("section", { id: "design" });
    root.append(design);
    const toc = root.querySelector("nav.toc");
    if (toc) toc.append(el("a", { href: "#design" }, "Design drill-down"));
    if (R.recommended && R.recommended.length) T.drill(recommendedSpec(R, R.recommended[0]));
    else design.append(el("p", { class: "note" }, "Click a point or a row to see its design."));
  };

  function paretoSection(R, root, open, rowOf, EV) {
    const names = R.objectives.map((o) => o.name);
    const label = (k) => `${names[k]} (${R.objectives[k].sense})`;
    const sec = T.section(root, "pareto", "Pareto front",
      `The non-dominated feasible designs over ${names.join(", ")}` + (names.length > 2 ? " — every pair of objectives" : "") +
      `; ★ marks the reference truck, ◆ the knee (${R.knee ? R.knee.name : "none"}). Hover a point for its figures, click it for its drill-down.`);
    const members = R.pareto.map((p, i) => ({ i, v: names.map((n) => p.objectives[n]) }));
    // Each run's colour, as in the evaluations chart.
    const runColor = {};
    EV.forEach((E, k) => (runColor[E.run] = T.palette[k % T.palette.length]));
    const ref = R.hypervolume && R.hypervolume.reference_truck ? names.map((n) => R.hypervolume.reference_truck[n]) : null;
    const pairs = [];
    for (let a = 0; a < names.length; a++) for (let b = a + 1; b < names.length; b++) pairs.push([a, b]);
    const n = pairs.length, cols = Math.min(n, 3), rowsN = Math.ceil(n / cols);
    const grids = [], xAxis = [], yAxis = [], series = [];
    pairs.forEach(([a, b], g) => {
      const c = g % cols, r = Math.floor(g / cols);
      grids.push({ left: `${(c * 100) / cols + 6}%`, width: `${100 / cols - 9}%`, top: `${(r * 100) / rowsN + 8}%`, height: `${100 / rowsN - 18}%` });
      xAxis.push(T.axis(label(a), { gridIndex: g, nameGap: 24 }));
      yAxis.push(T.axis(label(b), { gridIndex: g, nameGap: 44 }));
      series.push({
        name: "front", id: "front-" + g, type: "scatter", xAxisIndex: g, yAxisIndex: g, symbolSize: 7,
        data: members.map((m) => [m.v[a], m.v[b], m.i]), itemStyle: { color: (p) => runColor[R.pareto[p.data[2]].run] },
      });
      const knee = members.filter((m) => R.pareto[m.i].knee);
      if (knee.length) series.push({ name: "knee", type: "scatter", xAxisIndex: g, yAxisIndex: g, symbol: "diamond", symbolSize: 16, z: 4, silent: true,
        data: knee.map((m) => [m.v[a], m.v[b], m.i]), itemStyle: { color: "rgba(0,0,0,0)", borderColor: "#000", borderWidth: 1.5 } });
      if (ref) series.push({ name: "reference truck", type: "scatter", xAxisIndex: g, yAxisIndex: g, symbol: "path://M0,-10L3,-3L10,-3L4,1L6,9L0,4L-6,9L-4,1L-10,-3L-3,-3Z", symbolSize: 14, data: [[ref[a], ref[b]]], itemStyle: { color: "#000" }, silent: true });
    });
    const c = T.chart(sec, "pareto", {
      grid: grids, xAxis, yAxis, series, legend: { top: 0, data: ["front", "knee", "reference truck"] },
      tooltip: T.tooltip((p) => {
        if (p.seriesName !== "front") return "reference truck";
        const m = R.pareto[p.data[2]];
        return `<b>${m.name}</b> (${m.run} #${m.evaluation})${m.knee ? " — knee" : ""}<br>` + names.map((nm) => `${nm}: ${fmt(m.objectives[nm])}`).join("<br>");
      }),
    }, names.length > 2 ? "tall" : null);
    c.on("click", (p) => {
      if (p.seriesName !== "front") return;
      const m = R.pareto[p.data[2]];
      const i = rowOf(m.run, m.evaluation);
      const facts = names.map((nm) => ["front objective " + nm, m.objectives[nm]]).concat([["tire file", m.tire_file], ["certified range (cm)", (m.certified_range_cm || []).map((x) => fmt(x)).join(" / ")]]);
      if (i >= 0) open(m.run, i, { title: "Pareto member " + m.name + (m.knee ? " (knee)" : ""), facts });
    });
    T.counts.pareto = members.length;
    sec.append(el("p", { class: "note" }, `${members.length} designs on the front` + (R.hypervolume ? `; hypervolume ${fmt(R.hypervolume.value)} against the reference point ${names.map((nm) => fmt(R.hypervolume.reference_point[nm])).join(", ")} (${R.hypervolume.reference_rule}).` : ".")));
    if (R.hypervolume && R.hypervolume.runs) {
      const hv = T.section(root, "hypervolume", "Hypervolume per evaluation", "The hypervolume of each run's feasible designs so far, against the front's reference point.");
      T.chart(hv, "hypervolume", {
        legend: { top: 0 }, grid: T.grid(), tooltip: { trigger: "axis", valueFormatter: (v) => fmt(v) },
        xAxis: T.axis("evaluation", { scale: false, nameGap: 26 }), yAxis: T.axis("hypervolume"),
        series: R.hypervolume.runs.map((r) => ({ name: r.run, type: "line", showSymbol: false, data: r.per_evaluation.map((v, i) => [i + 1, v]) })),
      }, "short");
    }
  }
})();
