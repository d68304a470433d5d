// The shift page: each design's day at the seat surface (A(8) and daily VDV against the Directive
// 2002/44/EC action and limit values), the hours of the day's mix to those values, each segment's
// part of the dose, whether the report's obstacle criterion ranks the designs as the day does, and
// the drill-down of any design, part by part.
"use strict";
(function () {
  const T = window.tirelab, el = T.el, fmt = T.fmt;
  const WHEELS = ["FL", "FR", "RL", "RR"];

  /** A round axis end above x (1, 1.5, 2, 2.5, 5 × a power of ten), so the top tick is a round number. */
  const niceCeil = (x) => {
    const p = Math.pow(10, Math.floor(Math.log10(x)));
    return [1, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 10].map((m) => m * p).find((v) => v >= x);
  };
  const hours = (h) => (h === null || h === undefined ? "never" : fmt(h));
  const valueLines = (action, limit, unit) => ({
    silent: true, symbol: "none",
    data: [
      { yAxis: action, name: "action", lineStyle: { color: "#e67700", type: "dashed", width: 2 }, label: { formatter: `action value ${fmt(action)} ${unit}`, position: "insideEndTop", color: "#a35400" } },
      { yAxis: limit, name: "limit", lineStyle: { color: "#c92a2a", type: "dashed", width: 2 }, label: { formatter: `limit value ${fmt(limit)} ${unit}`, position: "insideEndTop", color: "#a61e1e" } },
    ],
  });
  const dominant = (d) => d.segments.reduce((a, g) => (!a || g.share > a.share ? g : a), null);

  T.render.shift = function (data, root) {
    const R = data.results;
    const D = (R.shift && R.shift.designs) || [];
    // The Directive 2002/44/EC whole-body values the hours are computed against, as results.json
    // states them (src/exposure.rs): the page never restates them.
    const V = R.directive;
    if (!V) throw new Error(data.results_file + " holds no directive values: rerun the shift study with this tirelab");
    const DIRECTIVE = { a8_action: V.a8_action_ms2, a8_limit: V.a8_limit_ms2, vdv_action: V.vdv_action_ms175, vdv_limit: V.vdv_limit_ms175 };
    const names = D.map((d) => d.name);
    const rk = R.ranking || null;
    const leftOut = new Set((rk && rk.left_out) || []);
    const S = (R.inputs && R.inputs.shift) || {};
    const rowMarks = []; // [row, design] of every table row that opens a design
    const open = (i) => {
      if (!D[i]) return;
      for (const [tr, k] of rowMarks) tr.classList.toggle("selected", k === i);
      T.drill(designSpec(R, D[i]));
      decorate(D[i]);
    };
    const marks = (tbl, index) => {
      tbl.querySelectorAll("tbody tr").forEach((tr, r) => rowMarks.push([tr, index(r)]));
      return tbl;
    };

    // The day as the study file defines it.
    const day = T.section(root, "day", "The day",
      "The shift every design drives: its segments, their floors, speeds and crossings. Every figure on this page is at the seat surface, vertical, Wk-weighted, unless it says the seat base.");
    day.append(T.facts([
      ["seat", R.seat],
      ["floor records", S.floor_method ? `${S.floor_method} domain, warm-up ${fmt(S.warm_up_s)} s` : null],
      R.seeds ? ["floor seeds", Object.entries(R.seeds).map(([k, v]) => `${k} ${v}`).join(", ")] : null,
      R.method ? ["integrator", `${R.method.method}, tolerance ${fmt(R.method.tolerance)}, max step ${fmt(R.method.max_step_s)} s`] : null,
      R.sample_rate_hz ? ["output sample rate (Hz)", R.sample_rate_hz] : null,
      ["Directive 2002/44/EC values", `A(8) action ${fmt(DIRECTIVE.a8_action)} m/s², limit ${fmt(DIRECTIVE.a8_limit)} m/s²; VDV action ${fmt(DIRECTIVE.vdv_action)} m/s^1.75, limit ${fmt(DIRECTIVE.vdv_limit)} m/s^1.75`],
    ].filter((p) => p && p[1] !== null && p[1] !== undefined)));
    if (S.segments && S.segments.length) {
      day.append(el("h3", {}, "Segments"), T.table(["segment", "hours", "payload (kg)", "floor", "speeds (km/h, share of floor time)", "crossings"],
        S.segments.map((g) => [g.name, g.hours, g.payload_kg, g.floor,
          (g.speeds_kmh || []).map((v, i) => fmt(v) + (g.speed_shares ? ` (${T.pct(g.speed_shares[i])})` : "")).join(", "),
          (g.events || []).length ? g.events.map((e) => `${e.name}: ${fmt(e.per_hour)} per h at ${fmt(e.speed_kmh)} km/h, ${fmt(e.height_m * 100)} × ${fmt(e.length_m * 100)} cm`).join("; ") : "none"]),
        { text: [0, 3, 4, 5] }));
      if (S.segments.some((g) => !g.speed_shares)) day.append(el("p", { class: "note" }, "A segment without speed shares splits its floor time equally between its speeds."));
    }
    if (S.floors) {
      day.append(el("h3", {}, "Floors (ISO 8608)"), T.table(["floor", "class", "waviness", "wavenumbers (cycles/m)", "length (m)", "left/right correlation", "seed"],
        Object.entries(S.floors).map(([k, f]) => [k, f.class, f.waviness, `${fmt(f.n_min_cycles_per_m)}–${fmt(f.n_max_cycles_per_m)}`, f.length_m, f.left_right_correlation, f.seed === undefined ? "—" : String(f.seed)]),
        { text: [0, 1, 3, 6] }));
    }

    // A(8) per design.
    const a8 = T.section(root, "a8", "Daily exposure A(8)",
      "A(8) of each design's day at the seat surface, and at the seat base (the same day on a rigid seat), against the Directive's action and limit values. Click a bar for the design's drill-down.");
    const cat = { type: "category", data: names, axisLabel: { interval: 0, rotate: names.length > 5 ? 15 : 0 } };
    const a8Chart = T.chart(a8, "a8", {
      legend: { top: 0 }, grid: T.grid({ top: 40, bottom: 60 }),
      tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => fmt(v) + " m/s²" },
      xAxis: cat, yAxis: T.axis("A(8) (m/s²)", { scale: false, nameGap: 44, max: (v) => niceCeil(Math.max(v.max, DIRECTIVE.a8_limit) * 1.05) }),
      series: [
        { name: "A(8) at the seat surface", type: "bar", barMaxWidth: 44, data: D.map((d) => d.a8_ms2), markLine: valueLines(DIRECTIVE.a8_action, DIRECTIVE.a8_limit, "m/s²"),
          label: { show: true, position: "top", formatter: (p) => fmt(p.value, 3) } },
        { name: "A(8) at the seat base (rigid seat)", type: "bar", barMaxWidth: 44, data: D.map((d) => d.floor_a8_ms2), itemStyle: { color: "#adb5bd" } },
      ],
    });
    a8Chart.on("click", (p) => p.componentType === "series" && open(p.dataIndex));

    // Daily VDV per design.
    const vdv = T.section(root, "vdv", "Daily VDV",
      "The day's vibration dose value at the seat surface against the Directive's action and limit values. Click a bar for the design's drill-down.");
    const vChart = T.chart(vdv, "vdv", {
      grid: T.grid({ top: 30, bottom: 60 }),
      tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => fmt(v) + " m/s^1.75" },
      xAxis: cat, yAxis: T.axis("VDV (m/s^1.75)", { scale: false, nameGap: 44, max: (v) => niceCeil(Math.max(v.max, DIRECTIVE.vdv_limit) * 1.05) }),
      series: [{ name: "daily VDV at the seat surface", type: "bar", barMaxWidth: 44, data: D.map((d) => d.vdv_day_ms175), itemStyle: { color: T.palette[2] },
        markLine: valueLines(DIRECTIVE.vdv_action, DIRECTIVE.vdv_limit, "m/s^1.75"), label: { show: true, position: "top", formatter: (p) => fmt(p.value, 3) } }],
    });
    vChart.on("click", (p) => p.componentType === "series" && open(p.dataIndex));

    // Hours to the values.
    const hs = T.section(root, "hours", "Hours to the action and limit values",
      "How many hours of this day's mix a driver could work before reaching each value (log scale; the dotted line is the 8-h reference day of A(8)). A missing bar is a value the mix never reaches.");
    const hSeries = [
      ["A(8) action", "hours_to_action_h", "#e67700"], ["A(8) limit", "hours_to_limit_h", "#c92a2a"],
      ["VDV action", "hours_to_vdv_action_h", "#74b816"], ["VDV limit", "hours_to_vdv_limit_h", "#2b8a3e"],
    ];
    const hChart = T.chart(hs, "hours", {
      legend: { top: 0 }, grid: T.grid({ left: 140, top: 40 }),
      tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => (v === null || v === undefined ? "never" : fmt(v) + " h") },
      yAxis: { type: "category", data: names, inverse: true },
      xAxis: T.axis("hours of the day's mix (h)", { type: "log", scale: false }),
      series: hSeries.map(([name, key, color], k) => ({
        name, type: "bar", data: D.map((d) => d[key]), itemStyle: { color },
        markLine: k === 0 ? { silent: true, symbol: "none", lineStyle: { color: "#555", type: "dotted" }, label: { formatter: "8-h day", position: "end" }, data: [{ xAxis: 8 }] } : undefined,
      })),
    }, "tall");
    hChart.on("click", (p) => p.componentType === "series" && open(p.dataIndex));
    hs.append(marks(T.table(["design", "seat", "A(8) (m/s²)", "daily VDV (m/s^1.75)", "h to A(8) action", "h to A(8) limit", "h to VDV action", "h to VDV limit",
      "A(8) at the seat base (m/s²)", "SEAT factor", "dominant segment (share of A(8)²)", "mean γRMS, obstacle (m/s²)"],
    D.map((d) => {
      const g = dominant(d);
      return [d.name, d.seat || R.seat, d.a8_ms2, d.vdv_day_ms175, hours(d.hours_to_action_h), hours(d.hours_to_limit_h), hours(d.hours_to_vdv_action_h), hours(d.hours_to_vdv_limit_h),
        d.floor_a8_ms2, d.seat_factor, g ? `${g.name} (${T.pct(g.share)})` : "—", d.mean_gamma_rms_ms2];
    }), { text: [0, 1, 10], onclick: open }), (r) => r));

    // Segments.
    const seg = T.section(root, "segments", "Segments",
      "Each segment's share of each design's A(8)² (the shares add to 1), and every segment's values. Click a bar or a row for the design's drill-down.");
    const segNames = [];
    for (const d of D) for (const g of d.segments) if (!segNames.includes(g.name)) segNames.push(g.name);
    const segChart = T.chart(seg, "segments", {
      legend: { top: 0 }, grid: T.grid({ left: 140, top: 40 }),
      tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (v) => T.pct(v) },
      yAxis: { type: "category", data: names, inverse: true },
      xAxis: T.axis("share of A(8)²", { scale: false, max: 1, axisLabel: { formatter: (v) => fmt(100 * v) + " %" } }),
      series: segNames.map((n) => ({
        name: n, type: "bar", stack: "share", data: D.map((d) => { const g = d.segments.find((x) => x.name === n); return g ? g.share : null; }),
        label: { show: true, formatter: (p) => (p.value >= 0.06 ? T.pct(p.value) : "") },
      })),
    });
    segChart.on("click", (p) => p.componentType === "series" && open(p.dataIndex));
    const segRows = [], segIndex = [];
    D.forEach((d, i) => d.segments.forEach((g) => {
      segRows.push([d.name, g.name, g.hours, g.aw_ms2, g.vdv_ms175, T.pct(g.share), g.floor_aw_ms2, g.seat_factor]);
      segIndex.push(i);
    }));
    seg.append(marks(T.table(["design", "segment", "hours", "a_w (m/s²)", "VDV (m/s^1.75)", "share of A(8)²", "a_w at the seat base (m/s²)", "SEAT factor"], segRows,
      { text: [0, 1], onclick: (r) => open(segIndex[r]), scroll: segRows.length > 24 }), (r) => segIndex[r]));

    // The ranking.
    if (rk) {
      const rs = T.section(root, "ranking", "Ranking: the daily dose against the obstacle criterion",
        "Whether the report's criterion (mean γRMS over 2–15 km/h on the EN 13059 obstacle, unladen, at the seat base) orders the designs as their A(8) does.");
      rs.append(el("p", { class: "verdict" }, rk.same_order ? "The two criteria rank the designs in the same order." : "The two criteria rank the designs differently.",
        ` Kendall's τ = ${fmt(rk.kendall_tau, 3)} (1: the same order, −1: reversed).`));
      if (leftOut.size) rs.append(el("p", { class: "note" }, `Left out of the ranking, with their own seat (the obstacle criterion is at the seat base and cannot see a seat): ${[...leftOut].join(", ")}.`));
      const row = el("div", { class: "row" });
      rs.append(row);
      const n = Math.max(rk.by_a8.length, rk.by_gamma_rms.length);
      const rankTable = T.table(["rank", "by A(8)", "by mean γRMS"],
        Array.from({ length: n }, (_, i) => [String(i + 1), rk.by_a8[i] || "—", rk.by_gamma_rms[i] || "—"]), { text: [0, 1, 2] });
      row.append(el("div", {}, rankTable));
      const pts = (keep) => D.map((d, i) => ({ d, i })).filter((x) => leftOut.has(x.d.name) !== keep).map((x) => ({ value: [x.d.mean_gamma_rms_ms2, x.d.a8_ms2], name: x.d.name, i: x.i }));
      const scBox = el("div");
      row.append(scBox);
      const lab = { show: true, position: "right", formatter: (p) => p.data.name, fontSize: 11 };
      const sc = T.chart(scBox, "ranking", {
        legend: { top: 0 }, grid: T.grid({ top: 40 }),
        tooltip: T.tooltip((p) => `<b>${p.data.name}</b><br>mean γRMS ${fmt(p.value[0])} m/s²<br>A(8) ${fmt(p.value[1])} m/s²`),
        xAxis: T.axis("mean γRMS, obstacle (m/s²)"), yAxis: T.axis("A(8) (m/s²)", { nameGap: 48 }),
        series: [
          { name: "ranked", type: "scatter", symbolSize: 11, data: pts(true), label: lab, labelLayout: { moveOverlap: "shiftY" } },
          { name: "left out (own seat)", type: "scatter", symbol: "emptyCircle", symbolSize: 11, data: pts(false), itemStyle: { color: T.palette[1] }, label: lab, labelLayout: { moveOverlap: "shiftY" } },
        ].filter((s) => s.data.length),
      });
      sc.on("click", (p) => p.data && open(p.data.i));
    }

    // The drill-down.
    const design = el("section", { id: "design" });
    root.append(design);
    const toc = root.querySelector("nav.toc");
    if (toc) toc.append(el("a", { href: "#design" }, "Design drill-down"));
    if (D.length) {
      // The lowest A(8) first: the design the day favours.
      const best = rk && rk.by_a8.length ? names.indexOf(rk.by_a8[0]) : 0;
      open(best >= 0 ? best : 0);
    } else design.append(el("p", { class: "note" }, "This study has no designs."));
  };

  /** Every part of a design's day: each segment's floor time per speed and each kind of crossing. */
  function partsOf(d) {
    const parts = [];
    for (const g of d.segments) {
      for (const v of g.speeds) parts.push({ segment: g.name, label: `${g.name}: floor at ${fmt(v.speed_kmh)} km/h`, kind: "floor", v });
      for (const e of g.events) parts.push({ segment: g.name, label: `${g.name}: ${e.name} × ${fmt(e.count)} at ${fmt(e.speed_kmh)} km/h`, kind: "event", v: e });
    }
    return parts;
  }

  function designSpec(R, d) {
    const g = dominant(d);
    const parts = partsOf(d);
    const perWheel = (a, scale) => (a ? a.map((x) => fmt(x * (scale || 1), 3)).join(" / ") : "—");
    return {
      title: d.name,
      subtitle: `Tire set ${d.tire}; seat ${d.seat || R.seat}. results.json names the tire file but holds no load-law coefficients for a shift design, so no law is drawn here.`,
      facts: [
        ["A(8) at the seat surface (m/s²)", d.a8_ms2],
        ["daily VDV (m/s^1.75)", d.vdv_day_ms175],
        ["hours to A(8) action / limit", `${hours(d.hours_to_action_h)} / ${hours(d.hours_to_limit_h)} h`],
        ["hours to VDV action / limit", `${hours(d.hours_to_vdv_action_h)} / ${hours(d.hours_to_vdv_limit_h)} h`],
        ["A(8) at the seat base (m/s²)", d.floor_a8_ms2],
        ["SEAT factor of the day", d.seat_factor],
        ["dominant segment", g ? `${g.name}, ${T.pct(g.share)} of A(8)²` : "—"],
        ["mean γRMS, obstacle criterion (m/s²)", d.mean_gamma_rms_ms2],
      ],
      tables: [
        { title: "Segments", head: ["segment", "hours", "a_w (m/s²)", "VDV (m/s^1.75)", "share of A(8)²", "a_w at the seat base (m/s²)", "SEAT factor"],
          rows: d.segments.map((s) => [s.name, s.hours, s.aw_ms2, s.vdv_ms175, T.pct(s.share), s.floor_aw_ms2, s.seat_factor]) },
        { title: "Floor time, speed by speed", head: ["segment", "speed (km/h)", "hours", "a_w (m/s²)", "VDV (m/s^1.75)", "a_w at the base (m/s²)", "record (s)",
          "min deflection FL / FR / RL / RR (cm)", "air time FL / FR / RL / RR (s)", "end-stop contacts"],
          rows: parts.filter((p) => p.kind === "floor").map((p) => [p.segment, p.v.speed_kmh, p.v.hours, p.v.aw_ms2, p.v.vdv_ms175, p.v.floor_aw_ms2, p.v.record_s,
            perWheel(p.v.min_deflection_m, 100), perWheel(p.v.air_time_s), p.v.end_stop_contacts === null || p.v.end_stop_contacts === undefined ? "—" : p.v.end_stop_contacts]),
          opts: { text: [0, 7, 8] } },
        { title: "Crossings", head: ["segment", "crossing", "count", "speed (km/h)", "hours", "a_w per crossing (m/s²)", "VDV of all (m/s^1.75)", "a_w at the base (m/s²)", "record (s)", "end-stop contacts per crossing"],
          rows: parts.filter((p) => p.kind === "event").map((p) => [p.segment, p.v.name, p.v.count, p.v.speed_kmh, p.v.hours, p.v.aw_ms2, p.v.vdv_ms175, p.v.floor_aw_ms2, p.v.record_s,
            p.v.end_stop_contacts === null || p.v.end_stop_contacts === undefined ? "—" : p.v.end_stop_contacts]),
          opts: { text: [0, 1] } },
      ],
      note: `Min deflection: the smallest ground deflection of each wheel in the record (negative: the wheel left the ground). Wheels ${WHEELS.join(", ")}.`,
    };
  }

  /** The drill-down's chart of the parts: a_w at the seat surface and base, and VDV. */
  function decorate(d) {
    const box = document.getElementById("design");
    if (!box) return;
    const parts = partsOf(d);
    const holder = el("div", { class: "row" });
    const first = box.querySelector("h3");
    box.insertBefore(holder, first);
    const a = el("div"), v = el("div");
    holder.append(a, v);
    // Per-wheel cells read as one token each.
    box.querySelectorAll("td").forEach((td) => td.textContent.includes(" / ") && (td.style.whiteSpace = "nowrap"));
    const cat = { type: "category", data: parts.map((p) => p.label), inverse: true, axisLabel: { fontSize: 10, width: 190, overflow: "truncate" } };
    // One bar row per part: taller than the drill-down's default chart box.
    const tall = (c) => {
      c.getDom().style.height = Math.max(280, 90 + 26 * parts.length) + "px";
      c.resize();
    };
    tall(T.chart(a, "design-parts", {
      title: { text: "a_w of each part of the day", textStyle: { fontSize: 13 } }, legend: { top: 0, right: 0 },
      grid: T.grid({ left: 200, top: 40, bottom: 44 }),
      tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (x) => fmt(x) + " m/s²" },
      yAxis: cat, xAxis: T.axis("a_w (m/s²; a crossing: over its record)", { scale: false }),
      series: [
        { name: "seat surface", type: "bar", data: parts.map((p) => p.v.aw_ms2) },
        { name: "seat base", type: "bar", data: parts.map((p) => p.v.floor_aw_ms2), itemStyle: { color: "#adb5bd" } },
      ],
    }));
    tall(T.chart(v, "design-parts-vdv", {
      title: { text: "VDV of each part", subtext: "floor time: over its hours; crossings: all of them", textStyle: { fontSize: 13 }, itemGap: 2 },
      grid: T.grid({ left: 200, top: 50, bottom: 44 }),
      tooltip: { trigger: "axis", axisPointer: { type: "shadow" }, confine: true, valueFormatter: (x) => fmt(x) + " m/s^1.75" },
      yAxis: cat, xAxis: T.axis("VDV (m/s^1.75)", { scale: false }),
      series: [{ name: "VDV at the seat surface", type: "bar", data: parts.map((p) => p.v.vdv_ms175), itemStyle: { color: T.palette[2] } }],
    }));
  }
})();
