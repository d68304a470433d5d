// The sensitivity page: Sobol first-order and total indices, or Morris μ* and σ, of every design
// variable with their bootstrap intervals, the numbers in a table, and what the analysis ran on
// (settings, region, evaluations, projection and failures, notes).
"use strict";
(function () {
  const T = window.tirelab, el = T.el, fmt = T.fmt;
  const num = (x) => (x === null || x === undefined || !Number.isFinite(x) ? null : x);

  /**
   * Bars with error whiskers as a custom series: item [category, value, lo, hi]; `slot` of
   * `slots` places the series' bar within the category, as grouped bars would be.
   */
  function barsWithWhiskers(slot, slots) {
    return function (params, api) {
      const i = api.value(0), v = num(api.value(1)), lo = num(api.value(2)), hi = num(api.value(3));
      if (v === null) return null;
      const band = api.size([1, 0])[0];
      const w = Math.min(36, (band * 0.7) / slots);
      const x = api.coord([i, 0])[0] + (slot - (slots - 1) / 2) * w * 1.1;
      const y0 = api.coord([i, 0])[1], y1 = api.coord([i, v])[1];
      const color = api.visual("color");
      const kids = [{ type: "rect", shape: { x: x - w / 2, y: Math.min(y0, y1), width: w, height: Math.abs(y1 - y0) }, style: { fill: color, opacity: 0.85 } }];
      if (lo !== null && hi !== null) {
        const a = api.coord([i, lo])[1], b = api.coord([i, hi])[1];
        const line = { stroke: "#212529", lineWidth: 1.5 };
        kids.push({ type: "line", shape: { x1: x, y1: a, x2: x, y2: b }, style: line },
          { type: "line", shape: { x1: x - w / 4, y1: a, x2: x + w / 4, y2: a }, style: line },
          { type: "line", shape: { x1: x - w / 4, y1: b, x2: x + w / 4, y2: b }, style: line });
      }
      return { type: "group", children: kids };
    };
  }

  /** One custom series of indices with their intervals, one item per variable. */
  function indexSeries(name, values, ci, slot, slots, color) {
    return {
      name, type: "custom", renderItem: barsWithWhiskers(slot, slots), itemStyle: { color },
      encode: { x: 0, y: [1, 2, 3], tooltip: [1, 2, 3] },
      dimensions: ["variable", name, "interval low", "interval high"],
      data: values.map((v, i) => [i, num(v), ci && ci[i] ? num(ci[i][0]) : null, ci && ci[i] ? num(ci[i][1]) : null]),
    };
  }

  const interval = (ci, i) => (ci && ci[i] && num(ci[i][0]) !== null ? `[${fmt(ci[i][0], 3)}, ${fmt(ci[i][1], 3)}]` : "—");

  T.render.sensitivity = function (data, root) {
    const R = data.results;
    const A = R.analysis || {};
    const V = R.variables || [];
    const names = R.variable_names || V.map((v) => v.name);
    const label = names.map((n, i) => (V[i] && V[i].unit ? `${n} (${V[i].unit})` : n));
    const pinned = new Set(R.pinned_variables || []);
    const conf = A.confidence ? T.pct(A.confidence) : "";
    const S = R.settings || {};

    // What the analysis ran on.
    const an = T.section(root, "analysis", "Analysis",
      `A ${A.method === "morris" ? "Morris elementary-effects screening" : "Sobol variance decomposition"} of the objective over the design variables' region.`);
    const region = R.region || {};
    const facts = [
      ["study run", R.run],
      ["objective", R.objective],
      ["method", A.method || S.method],
      A.method === "morris"
        ? ["settings", `${S.trajectories} trajectories, ${S.levels} levels, step Δ ${A.morris ? fmt(A.morris.delta, 3) : "—"} of each range, ${S.bootstrap} bootstrap replicates, seed ${S.seed}`]
        : ["settings", `N = ${S.samples} base samples, ${S.bootstrap} bootstrap replicates, seed ${S.seed}`],
      ["region", region.around === "box" ? "the study's whole design box" : `around ${region.around}` + (region.radius !== null && region.radius !== undefined ? `, half-width ${T.pct(region.radius)} of each range` : "")],
      ["evaluations", `${R.evaluations} (${A.failed_evaluations ?? R.failed_evaluations} failed; ${A.excluded ?? 0} ${A.method === "morris" ? "elementary effects" : "rows"} left out)`],
      ["projected designs", `${R.projected_evaluations} (${T.pct(R.projected_fraction)}), of which ${R.infeasible_evaluations} still infeasible`],
      pinned.size ? ["pinned variables (indices undefined)", [...pinned].join(", ")] : null,
      ["objective over the sample", `mean ${fmt(A.mean)}, variance ${fmt(A.variance)}`],
      ["intervals", conf ? `${conf} bootstrap percentile intervals` : "—"],
    ];
    if (A.sobol) {
      const s = A.sobol;
      facts.push(["estimators", `S1: ${s.first_order_estimator}; ST: ${s.total_estimator}`],
        ["rows used", `${s.rows_used} of ${s.samples}`],
        ["Σ S1", `${fmt(s.sum_s1, 3)} (≤ 1 up to sampling error; 1 − Σ S1 is the share of interactions)`],
        ["degenerate bootstrap replicates", s.degenerate_replicates]);
    }
    an.append(T.facts(facts));
    if (R.treatment) an.append(el("p", { class: "note" }, "Treatment: " + R.treatment + "."));
    if (R.notes && R.notes.length) an.append(el("h3", {}, "Notes"), el("ul", {}, R.notes.map((n) => el("li", {}, n))));
    if (A.failures && A.failures.length) {
      an.append(el("h3", {}, `Failed evaluations (the first ${A.failures.length})`),
        T.table(["point (unit cube)", "reason"], A.failures.map((f) => [(f.u || []).map((x) => fmt(x, 3)).join(", "), f.reason]), { text: [0, 1] }));
    }
    if (V.length) {
      an.append(el("h3", {}, "Variables and their range in the region"),
        T.table(["variable", "unit", "low", "high", "centre"], V.map((v) => [v.name, v.unit, v.lo, v.hi, v.centre === null || v.centre === undefined ? "—" : v.centre]), { text: [0, 1] }));
    }

    const cat = { type: "category", data: label, axisLabel: { interval: 0, rotate: names.length > 6 ? 25 : 0 } };
    const tip = (fields) => T.tooltip((p) => `<b>${label[p.value[0]]}</b><br>` + fields(p.value[0]));

    if (A.sobol) {
      const s = A.sobol;
      const ss = T.section(root, "sobol", "Sobol indices",
        `First-order (S1: the variable alone) and total (ST: with all its interactions) indices of each variable, with their ${conf} bootstrap intervals as whiskers. With N = ${s.samples} an index whose interval crosses zero cannot be told from zero, and sampling error can put an S1 above its ST or Σ S1 above 1.`);
      T.chart(ss, "sobol", {
        legend: { top: 0 }, grid: T.grid({ top: 40, bottom: 80 }),
        tooltip: tip((i) => `S1 ${fmt(s.S1[i], 3)} ${interval(s.S1_ci, i)}<br>ST ${fmt(s.ST[i], 3)} ${interval(s.ST_ci, i)}`),
        xAxis: cat, yAxis: T.axis("index", { scale: false, nameGap: 40 }),
        series: [indexSeries("S1 (first order)", s.S1, s.S1_ci, 0, 2, T.palette[0]), indexSeries("ST (total)", s.ST, s.ST_ci, 1, 2, T.palette[1])].map((x, k) => (k === 0 ? Object.assign(x, {
          markLine: { silent: true, symbol: "none", lineStyle: { color: "#555" }, label: { show: false }, data: [{ yAxis: 0 }] },
        }) : x)),
      }, "tall");
      ss.append(T.table(["variable", "unit", "S1", `S1 interval (${conf})`, "ST", `ST interval (${conf})`],
        names.map((n, i) => [n, V[i] ? V[i].unit : "", pinned.has(n) ? "pinned" : num(s.S1[i]), interval(s.S1_ci, i), pinned.has(n) ? "pinned" : num(s.ST[i]), interval(s.ST_ci, i)]),
        { text: [0, 1], digits: 3 }));
    }

    if (A.morris) {
      const m = A.morris;
      const ms = T.section(root, "morris", "Morris measures",
        `μ* (the mean absolute elementary effect: how much the variable matters) with its ${conf} bootstrap interval, and σ (their spread: non-linearity or interactions), in the objective's unit per step Δ = ${fmt(m.delta, 3)} of each range.`);
      T.chart(ms, "morris", {
        legend: { top: 0 }, grid: T.grid({ top: 40, bottom: 80 }),
        tooltip: tip((i) => `μ* ${fmt(m.mu_star[i], 3)} ${interval(m.mu_star_ci, i)}<br>σ ${fmt(m.sigma[i], 3)}<br>μ ${fmt(m.mu[i], 3)}<br>${m.effects[i]} elementary effects`),
        xAxis: cat, yAxis: T.axis("elementary effect (objective per step)", { scale: false, nameGap: 44 }),
        series: [indexSeries("μ*", m.mu_star, m.mu_star_ci, 0, 2, T.palette[0]), indexSeries("σ", m.sigma, null, 1, 2, T.palette[3])],
      }, "tall");
      const sc = el("div");
      ms.append(sc);
      T.chart(sc, "morris-plane", {
        title: { text: "σ against μ*", subtext: "far right: influential; high: non-linear or interacting", textStyle: { fontSize: 13 }, itemGap: 2 },
        grid: T.grid({ top: 64 }),
        tooltip: T.tooltip((p) => `<b>${label[p.data.i]}</b><br>μ* ${fmt(p.value[0], 3)}, σ ${fmt(p.value[1], 3)}`),
        xAxis: T.axis("μ*", { scale: false }), yAxis: T.axis("σ", { scale: false, nameGap: 40 }),
        series: [{ name: "variables", type: "scatter", symbolSize: 10, labelLayout: { moveOverlap: "shiftX" },
          label: { show: true, position: "top", fontSize: 10, formatter: (p) => names[p.data.i] },
          data: names.map((n, i) => ({ value: [num(m.mu_star[i]), num(m.sigma[i])], i })) }],
      });
      ms.append(T.table(["variable", "unit", "μ", "μ*", `μ* interval (${conf})`, "σ", "elementary effects"],
        names.map((n, i) => [n, V[i] ? V[i].unit : "", pinned.has(n) ? "pinned" : num(m.mu[i]), pinned.has(n) ? "pinned" : num(m.mu_star[i]), interval(m.mu_star_ci, i), num(m.sigma[i]), m.effects[i]]),
        { text: [0, 1], digits: 3 }));
    }

    if (!A.sobol && !A.morris) root.append(el("p", { class: "fail" }, "This sensitivity.json holds neither Sobol nor Morris indices."));
  };
})();
