// The discrepancy page: the model against a measurement set. γRMS per speed (measured, base and
// augmented model, the held-out speeds marked), the base model's residuals per speed and per band
// against the noise, the verdict with what it rests on (BIC weights, bootstrap inclusion,
// parameter intervals, identifiability), the selection path, the runs' speeds and the warnings.
"use strict";
(function () {
  const T = window.tirelab, el = T.el, fmt = T.fmt;
  const yes = (b) => (b === null || b === undefined ? "—" : T.yesno(b));
  const list = (a) => (a && a.length ? a.join(", ") : "none");
  const band = (b) => `${fmt(b[0])}–${fmt(b[1])} Hz`;
  const HELD = "#e67700"; // the held-out speeds, everywhere on the page

  /** T.table with "—" for a missing value, short cells kept on one line, and a horizontal scroll. */
  function tbl(head, rows, opts) {
    const t = T.table(head, rows.map((r) => r.map((c) => (c === null || c === undefined ? "—" : c))), opts);
    t.querySelectorAll("td").forEach((td) => td.textContent.length <= 24 && (td.style.whiteSpace = "nowrap"));
    return el("div", { style: "overflow-x: auto" }, t);
  }

  /** ± a noise level as two dashed horizontal lines, labelled once. */
  const noiseLines = (s, label) => ({
    silent: true, symbol: "none", lineStyle: { color: "#868e96", type: "dashed" },
    data: [{ yAxis: s, label: { formatter: label, position: "insideStartTop" } }, { yAxis: -s, label: { formatter: "−" + fmt(s, 3), position: "insideStartBottom" } }],
  });

  /** A value with its interval [lo, hi] as a point and whiskers (a custom series' renderItem). */
  function whisker(params, api) {
    const v = api.value(0), lo = api.value(1), hi = api.value(2), y = api.value(3);
    const c = api.coord([v, y]);
    const style = { stroke: api.visual("color"), lineWidth: 2 };
    const kids = [];
    if (Number.isFinite(lo) && Number.isFinite(hi)) {
      const a = api.coord([lo, y]), b = api.coord([hi, y]);
      kids.push({ type: "line", shape: { x1: a[0], y1: a[1], x2: b[0], y2: b[1] }, style },
        { type: "line", shape: { x1: a[0], y1: a[1] - 7, x2: a[0], y2: a[1] + 7 }, style },
        { type: "line", shape: { x1: b[0], y1: b[1] - 7, x2: b[0], y2: b[1] + 7 }, style });
    }
    kids.push({ type: "circle", shape: { cx: c[0], cy: c[1], r: 5 }, style: { fill: api.visual("color") } });
    return { type: "group", children: kids };
  }

  T.render.discrepancy = function (data, root) {
    const R = data.results;
    const C = R.compare || {};
    const speeds = C.speeds_kmh || [];
    const held = C.held_out || speeds.map(() => false);

    // The verdict and what it rests on.
    const vs = T.section(root, "verdict", "Verdict",
      "What the workflow concludes about the base model against the measurement set, and the figures the conclusion rests on.");
    vs.append(el("p", { class: "verdict" }, R.verdict));
    // A verdict the workflow itself doubts says so before its figures.
    if (R.status === "doubtful") vs.append(el("p", { class: "verdict doubtful", id: "doubtful" }, "Doubtful verdict: " + R.status_reason + "."));
    vs.append(T.facts([
      ["status", R.status || "(not stated: results of an older tirelab)"],
      ["confidence that the verdict is right (calibrated on the prior's sets)", R.confidence == null ? "(not stated: results of an older tirelab)" : el("span", { id: "verdict-confidence" }, (100 * R.confidence).toFixed(0) + " %")],
      R.verdict_stability ? ["decision replayed in bootstrap resamples", `${R.verdict_stability.replayed} of ${R.verdict_stability.resamples}`] : null,
      ["measurement set", R.measurement_set],
      ["named effect", R.named_effect || "none: no significant missing effect"],
      R.second_effect ? ["second effect", R.second_effect] : null,
      ["evidence margin over the runner-up (ΔBIC)", R.evidence_margin],
      ["indistinguishable from the winner (ΔBIC within 2)", list(R.indistinguishable)],
      ["base model consistent with the noise", yes(R.base_consistent_with_noise)],
      ["held-out γRMS gap, base → augmented", `${T.pct(R.gap_before)} → ${T.pct(R.gap_after)}`],
      ["fitted-speed γRMS gap, base → augmented", `${T.pct(R.gap_before_fit)} → ${T.pct(R.gap_after_fit)}`],
      ["interval inflation √(χ²/ν)", R.interval_inflation],
      ["traces used", yes(R.used_traces)],
      R.residual ? ["the named effect's form", el("span", { id: "residual-form" }, R.residual.structured
        ? `${R.residual.form}: a structured residual, ${(100 * R.residual.unexplained_fraction).toFixed(0)} % of the held-out gap left (noise floor ${T.pct(R.residual.gap_noise_floor)})`
        : `${R.residual.form}: the held-out residual is within the noise`)] : null,
      R.jitter ? ["speed jitter removed before the effects were compared", el("span", { id: "jitter-removed" }, `${R.jitter.removed ? "yes" : "no"}: ${R.jitter.reason}`)] : null,
      ["run speeds in the final fit", R.run_speeds],
      ["second pass", yes(R.second_pass)],
      ["augmented model file", R.model_file ? el("code", {}, R.model_file) : "—"],
    ]));
    if (R.effects && R.effects.length) {
      vs.append(el("h3", {}, "The augmented model's effects (refitted on every speed)"),
        tbl(["effect", "values"], R.effects.map((e) => {
          const ps = (R.intervals || []).filter((p) => p.effect === e.name);
          return [e.name, (e.values || []).map((x, k) => (ps.length === e.values.length ? ps[k].name + " " : "") + fmt(x)).join(", ")];
        }), { text: [0, 1] }));
    }
    if (R.unexplained) {
      const u = R.unexplained;
      vs.append(el("h3", {}, "Where the unexplained discrepancy lies"), T.facts([
        ["speeds (km/h)", list((u.speeds_kmh || []).map((x) => fmt(x)))],
        ["bands", list((u.bands_hz || []).map(band))],
        ["part of the crossing", u.crossing_part || "—"],
      ]));
    }
    if (R.warnings && R.warnings.length) {
      vs.append(el("h3", {}, "Warnings"), el("ul", { class: "warnings" }, R.warnings.map((w) => el("li", {}, w))));
    }

    // γRMS per speed.
    const gs = T.section(root, "gamma", "γRMS per speed",
      "The measured mean γRMS at each speed, the base model and the augmented model. Hollow diamonds and the orange lines mark the held-out speeds: predicted, never fitted.");
    const pts = (values) => speeds.map((v, i) => (held[i] ? { value: [v, values[i]], symbol: "emptyDiamond", symbolSize: 11 } : [v, values[i]]));
    const heldSpeeds = speeds.filter((_, i) => held[i]);
    T.chart(gs, "gamma", {
      legend: { top: 0 }, grid: T.grid({ top: 46 }),
      tooltip: { trigger: "axis", confine: true, valueFormatter: (v) => fmt(v) + " m/s²",
        formatter: (ps) => {
          const i = ps[0].dataIndex;
          return `${fmt(speeds[i])} km/h${held[i] ? " (held out)" : ""}<br>` + ps.map((p) => `${p.marker}${p.seriesName}: ${fmt(Array.isArray(p.value) ? p.value[1] : p.value)} m/s²`).join("<br>");
        } },
      xAxis: T.axis("speed (km/h)"), yAxis: T.axis("γRMS (m/s²)"),
      series: [
        { name: "measured (mean of the runs)", type: "line", symbolSize: 7, lineStyle: { width: 0 }, itemStyle: { color: "#000" }, data: pts(C.measured_mean_gamma_rms_ms2 || []), z: 5,
          markLine: heldSpeeds.length ? { silent: true, symbol: "none", lineStyle: { color: HELD, type: "dotted" }, label: { formatter: "held out", color: HELD, fontSize: 10 }, data: heldSpeeds.map((v) => ({ xAxis: v })) } : undefined },
        { name: "base model", type: "line", symbolSize: 6, data: pts(C.base_gamma_rms_ms2 || []), itemStyle: { color: T.palette[0] } },
        { name: "augmented model", type: "line", symbolSize: 6, data: pts(R.augmented_gamma_rms_ms2 || []), itemStyle: { color: T.palette[2] }, lineStyle: { type: "dashed" } },
      ],
    }, "tall");

    // The base model's residual per speed.
    if (C.relative_residual) {
      const rs = T.section(root, "residual", "Residual of the base model per speed",
        `Measured mean γRMS over the base model's, less 1, at each speed (orange: held out). The dashed lines are ± the relative scatter of one run (${fmt(C.noise_rel_gamma, 3)}, pooled over the repeated runs); a speed's mean of n runs scatters by that over √n.`);
      T.chart(rs, "residual", {
        grid: T.grid({ top: 30 }),
        tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => T.pct(v) },
        xAxis: { type: "category", name: "speed (km/h)", nameLocation: "middle", nameGap: 30, data: speeds.map((v, i) => fmt(v) + (held[i] ? "*" : "")) },
        yAxis: T.axis("measured / base − 1", { scale: false, nameGap: 48, min: (v) => Math.min(v.min, -1.3 * (C.noise_rel_gamma || 0)), axisLabel: { formatter: (v) => fmt(100 * v) + " %" } }),
        series: [{ name: "relative residual", type: "bar", barMaxWidth: 30,
          data: C.relative_residual.map((r, i) => ({ value: r, itemStyle: { color: held[i] ? HELD : T.palette[0] } })),
          markLine: Number.isFinite(C.noise_rel_gamma) ? noiseLines(C.noise_rel_gamma, "± noise of one run " + fmt(C.noise_rel_gamma, 3)) : undefined }],
      }, "short");
      rs.append(el("p", { class: "note" }, "* held-out speed."));
    }

    // Band residuals.
    if (C.band_log_residual && C.bands_hz) {
      const bs = T.section(root, "bands", "Spectral residual of the base model per band",
        `The mean over the traces of ln(measured band RMS / base band RMS) per frequency band. The dashed lines are ± the scatter of one trace's log band RMS (${fmt(C.noise_log_band, 3)}); the mean of n traces scatters by that over √n. results.json holds these residuals for the base model only.`);
      const row = el("div", { class: "row" });
      bs.append(row);
      const a = el("div");
      row.append(a);
      T.chart(a, "bands", {
        grid: T.grid({ top: 30 }),
        tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => fmt(v, 3) },
        xAxis: { type: "category", name: "band (Hz)", nameLocation: "middle", nameGap: 30, data: C.bands_hz.map((b) => `${fmt(b[0])}–${fmt(b[1])}`) },
        yAxis: T.axis("ln(measured / base)", { scale: false, nameGap: 44, min: (v) => Math.min(v.min, -1.3 * (C.noise_log_band || 0)) }),
        series: [{ name: "log band residual", type: "bar", barMaxWidth: 40, data: C.band_log_residual.slice(), itemStyle: { color: T.palette[3] },
          markLine: Number.isFinite(C.noise_log_band) ? noiseLines(C.noise_log_band, "± noise of one trace " + fmt(C.noise_log_band, 3)) : undefined }],
      });
      if (C.phase_residual) {
        const p = C.phase_residual;
        const parts = [["front-axle impact", p.front_impact], ["rear-axle impact", p.rear_impact], ["free decay", p.free_decay]];
        const b = el("div");
        row.append(b);
        T.chart(b, "phases", {
          title: { text: "Time-domain residual per part of the crossing", subtext: "RMS(measured − base) / RMS(measured), 10 Hz low-passed, mean over traces", textStyle: { fontSize: 13 }, itemGap: 2 },
          grid: T.grid({ top: 60 }),
          tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => fmt(v, 3) },
          xAxis: { type: "category", data: parts.map((q) => q[0]) }, yAxis: T.axis("relative residual", { scale: false, nameGap: 40 }),
          series: [{ name: "time-domain residual", type: "bar", barMaxWidth: 40, data: parts.map((q) => q[1]), itemStyle: { color: T.palette[5] },
            label: { show: true, position: "top", formatter: (q) => fmt(q.value, 3) } }],
        });
      }
    }

    // What the verdict rests on.
    const cs = T.section(root, "confidence", "Confidence",
      "How firmly the data choose: each effect's bootstrap inclusion probability (the share of resamples in which the model with it beats the model without it by ΔBIC > 10), the BIC weight of every candidate fitted alone, and the intervals of the named model's parameters.");
    const row = el("div", { class: "row" });
    cs.append(row);
    if (R.inclusion && R.inclusion.length) {
      const box = el("div");
      row.append(box);
      T.chart(box, "inclusion", {
        title: { text: "Bootstrap inclusion probability", textStyle: { fontSize: 13 } },
        grid: T.grid({ left: 170, top: 36 }),
        tooltip: T.tooltip((p) => { const x = R.inclusion[p.dataIndex]; return `<b>${x.effect}</b>${x.chosen ? " (chosen)" : ""}<br>${T.pct(x.probability)} of ${x.resamples} resamples`; }),
        yAxis: { type: "category", data: R.inclusion.map((x) => x.effect), inverse: true },
        xAxis: T.axis("probability", { scale: false, min: 0, max: 1 }),
        series: [{ name: "inclusion probability", type: "bar", barMaxWidth: 22,
          data: R.inclusion.map((x) => ({ value: x.probability, itemStyle: { color: x.chosen ? T.palette[2] : "#adb5bd" } })),
          label: { show: true, position: "right", formatter: (p) => T.pct(p.value) } }],
      });
    }
    if (R.ranking && R.ranking.length) {
      const box = el("div");
      row.append(box);
      T.chart(box, "delta-bic", {
        title: { text: "Evidence of each candidate fitted alone", subtext: "ΔBIC over the base model (> 10: strong); label: its BIC weight", textStyle: { fontSize: 13 }, itemGap: 2 },
        grid: T.grid({ left: 170, top: 52, right: 70 }),
        tooltip: T.tooltip((p) => { const m = R.ranking[p.dataIndex]; return `<b>${m.name}</b><br>ΔBIC over the base ${fmt(m.delta_bic)}<br>BIC weight ${fmt(m.bic_weight, 3)}`; }),
        yAxis: { type: "category", data: R.ranking.map((m) => m.name), inverse: true },
        xAxis: T.axis("ΔBIC", { scale: false }),
        series: [{ name: "ΔBIC over the base model", type: "bar", barMaxWidth: 22,
          data: R.ranking.map((m) => ({ value: m.delta_bic, itemStyle: { color: m.name === R.named_effect ? T.palette[2] : T.palette[0] } })),
          label: { show: true, position: "right", formatter: (p) => "w " + fmt(R.ranking[p.dataIndex].bic_weight, 2) } }],
      });
    }
    if (R.models && R.models.length) {
      // The models best first, so the weights that matter lead.
      const M = R.models.slice().sort((a, b) => a.bic - b.bic);
      const label = (m) => (m.effects.length ? m.effects.join(" + ") : "base model");
      const box = el("div");
      cs.append(box);
      const ch = T.chart(box, "bic-weights", {
        title: { text: "BIC weight of every model fitted", textStyle: { fontSize: 13 } },
        grid: T.grid({ left: 330, top: 36, right: 70 }),
        tooltip: T.tooltip((p) => { const m = M[p.dataIndex]; return `<b>${label(m)}</b><br>BIC ${fmt(m.bic)}, weight ${fmt(m.bic_weight, 3)}<br>held-out χ² ${fmt(m.chi2_held_out)}`; }),
        yAxis: { type: "category", data: M.map(label), inverse: true, axisLabel: { fontSize: 11 } },
        xAxis: T.axis("BIC weight", { scale: false, min: 0, max: 1 }),
        series: [{ name: "BIC weight", type: "bar", barMaxWidth: 18, data: M.map((m) => m.bic_weight),
          label: { show: true, position: "right", formatter: (p) => fmt(p.value, 2) } }],
      });
      ch.getDom().style.height = Math.max(260, 70 + 24 * M.length) + "px";
      ch.resize();
    }
    if (R.intervals && R.intervals.length) {
      const I = R.intervals;
      cs.append(el("h3", {}, "The named model's parameters (95 % interval: value ± 1.96 σ)"));
      // One row per parameter, each on its own axis: the parameters have their own units.
      const n = I.length, rowH = 64;
      const grids = [], xAxis = [], yAxis = [], series = [];
      I.forEach((p, k) => {
        grids.push({ left: 220, right: 40, top: 14 + k * rowH, height: rowH - 36 });
        xAxis.push({ type: "value", gridIndex: k, scale: true, splitLine: { lineStyle: { color: "#eef0f3" } }, axisLabel: { fontSize: 10 } });
        yAxis.push({ type: "value", gridIndex: k, min: -1, max: 1, show: true, axisLabel: { show: false }, axisTick: { show: false }, splitLine: { show: false },
          name: `${p.effect}.${p.name}`, nameLocation: "middle", nameRotate: 0, nameGap: 8, nameTextStyle: { align: "right", fontSize: 11 } });
        series.push({ name: `${p.effect}.${p.name}`, type: "custom", xAxisIndex: k, yAxisIndex: k, renderItem: whisker, encode: { x: [0, 1, 2], y: 3 },
          itemStyle: { color: p.on_bound ? "#c92a2a" : T.palette[0] }, data: [[p.value, p.lo === null ? NaN : p.lo, p.hi === null ? NaN : p.hi, 0]] });
      });
      const ch = T.chart(cs, "intervals", {
        grid: grids, xAxis, yAxis, series,
        tooltip: T.tooltip((q) => { const p = I[q.seriesIndex]; return `<b>${p.effect}.${p.name}</b><br>${fmt(p.value)} [${fmt(p.lo)}, ${fmt(p.hi)}], σ ${fmt(p.sigma)}${p.on_bound ? "<br>on a bound" : ""}`; }),
      });
      ch.getDom().style.height = 24 + n * rowH + "px";
      ch.resize();
      cs.append(tbl(["effect", "parameter", "value", "σ", "lo", "hi", "on a bound", "refitted in the plausible range"],
        I.map((p) => [p.effect, p.name, p.value, p.sigma, p.lo, p.hi, p.on_bound ? el("span", { class: "fail" }, "yes: a bound, not an estimate") : "no", p.widened ? "yes" : "no"]), { text: [0, 1, 6, 7] }));
    }
    if (R.identifiability) {
      const id = R.identifiability;
      cs.append(el("h3", {}, "Identifiability"), T.facts([
        ["condition number of the Fisher information", id.condition_number],
        ["confounded effect pairs", list((id.confounded_effects || []).map((p) => p.join(" ↔ ")))],
      ]));
      if (id.confounded && id.confounded.length) cs.append(tbl(["parameter", "parameter", "correlation"], id.confounded.map((c) => [c.a, c.b, c.correlation]), { text: [0, 1] }));
    }

    // Every candidate.
    if (R.ranking && R.ranking.length) {
      const ks = T.section(root, "candidates", "Candidates",
        "Each catalogue effect fitted alone on the fitted speeds (the named effects refitted on every speed), best first; χ² held out is on the speeds the fit never saw.");
      ks.append(tbl(["candidate", "parameters", "χ² fitted", "χ² held out", "BIC", "ΔBIC over the base", "BIC weight", "gap fitted", "gap held out", "converged", "refitted in the plausible range", "evaluations", "χ² of each start", "flexible form"],
        R.ranking.map((m) => [m.name === R.named_effect ? el("b", {}, m.name) : m.name, m.n_params, m.chi2_fit, m.chi2_held_out, m.bic, m.delta_bic, fmt(m.bic_weight, 3), T.pct(m.gap_fit), T.pct(m.gap_held_out),
          m.converged === null ? "—" : yes(m.converged), m.widened ? "yes" : "no", m.evaluations, (m.starts_chi2 || []).map((x) => fmt(x)).join(" / ") || "—",
          m.form ? `${m.form.form}: ${m.form.adopted ? "adopted" : "not adopted"} (ΔBIC ${fmt(m.form.delta_bic)}; held-out χ² ${fmt(m.form.chi2_held_out_plain)} plain, ${fmt(m.form.chi2_held_out_flexible)} flexible)` : "—"]),
        { text: [0, 12, 13], scroll: R.ranking.length > 16 }));
      const params = R.ranking.filter((m) => m.parameters && m.parameters.length);
      if (params.length) {
        ks.append(el("h3", {}, "Fitted parameters of each candidate"), tbl(["candidate", "parameter", "value", "σ", "lo", "hi", "on a bound", "refitted"],
          params.flatMap((m) => m.parameters.map((p) => [m.name, p.name, p.value, p.sigma, p.lo, p.hi, p.on_bound ? "yes" : "no", p.widened ? "yes" : "no"])), { text: [0, 1, 6, 7] }));
      }
      if (R.models && R.models.length) {
        ks.append(el("h3", {}, "Every model fitted"), tbl(["effects", "parameters", "χ² fitted", "χ² held out", "gap held out", "BIC", "BIC weight"],
          R.models.slice().sort((a, b) => a.bic - b.bic).map((m) => [m.effects.length ? m.effects.join(" + ") : "base model", m.n_params, m.chi2_fit, m.chi2_held_out, T.pct(m.gap_held_out), m.bic, fmt(m.bic_weight, 3)]),
          { text: [0], scroll: R.models.length > 16 }));
      }
    }

    // The selection path.
    if (R.selection && R.selection.length) {
      const ss = T.section(root, "selection", "Selection",
        "The forward selection and the backward check, step by step: each step's candidates and whether each pays (ΔBIC > 10 on the fitted speeds and a clearly lower χ² on the held-out speeds).");
      R.selection.forEach((s, k) => {
        ss.append(el("h3", {}, `Step ${k + 1}: ${s.action} from ${s.from.length ? s.from.join(" + ") : "the base model"} — ${s.chosen ? (s.action === "drop" ? "dropped " : "added ") + s.chosen : "no change"}`),
          el("p", { class: "note" }, s.note),
          tbl(["model", "χ² fitted", "χ² held out", "gap held out", "BIC", "ΔBIC", "pays"],
            s.tried.map((t) => [t.effects.length ? t.effects.join(" + ") : "base model", t.chi2_fit, t.chi2_held_out, T.pct(t.gap_held_out), t.bic, t.delta_bic, T.yesno(t.pays)]), { text: [0] }));
      });
    }

    // The generic hypothesis.
    if (R.generic) {
      const g = R.generic;
      const gs2 = T.section(root, "generic", "Generic discrepancy",
        "A smooth correction of ln γRMS in speed (and of the band spectra with traces), fitted on the fitted speeds: what no catalogue effect explains has to beat it to be named.");
      gs2.append(T.facts([
        ["degree in speed / in band", `${g.gamma_degree} / ${g.band_degree === null || g.band_degree === undefined ? "—" : g.band_degree}`],
        ["parameters", g.n_params], ["fitted points", g.n_fit],
        ["χ² fitted / held out", `${fmt(g.chi2_fit)} / ${fmt(g.chi2_held_out)}`], ["BIC", g.bic],
        ["gap fitted / held out", `${T.pct(g.gap_fit)} / ${T.pct(g.gap_held_out)}`],
        ["Legendre coefficients of ln(γRMS ratio)", (g.gamma_coefficients || []).map((x) => fmt(x)).join(", ")],
      ]));
    }

    // The runs' speeds.
    if (C.run_speeds && C.run_speeds.length) {
      const RS = C.run_speeds;
      const ps = T.section(root, "runs", "Runs and their speeds",
        "Each traced run's speed, estimated by cross-correlating its trace with the model's response (the first pass against the base model, the second against the fitted model), and whether the final fit uses it.");
      ps.append(tbl(["trace", "nominal (km/h)", "simulated at (km/h)", "estimated", "used", "against the base model (km/h)", "correlation", "offset (s)", "onset − cross-correlation (s)", "correlated with", "simulations"],
        RS.map((r) => [r.trace, r.nominal_speed_kmh, r.speed_kmh, T.yesno(r.estimated), T.yesno(r.used), r.base_model_speed_kmh, r.correlation, r.offset_s, r.onset_minus_xcorr_s, r.against, r.simulations]),
        { text: [0, 9], scroll: RS.length > 16 }));
    }

    // Cost.
    if (R.cost) {
      const co = T.section(root, "cost", "Cost", "Simulations the workflow ran.");
      co.append(T.facts(Object.entries(R.cost).map(([k, v]) => [k.replace(/_/g, " "), v])));
    }
  };
})();
