// The calibration page of `tirelab discrepancy-calibration`: the reliability diagram (each bin's
// fraction of verdicts right against its mean stated confidence, with the bin's Clopper–Pearson
// interval), the rates, the coverage of the 90 % intervals, the verdicts per kind of hidden
// effect and every set's verdict.
"use strict";
(function () {
  const T = window.tirelab, el = T.el, fmt = T.fmt;
  const KINDS = ["absent", "exact", "paired", "alternative", "unexplained"];

  /** Vertical whiskers as a custom series: item [x, lo, hi]. */
  function whiskers(params, api) {
    const x = api.coord([api.value(0), 0])[0];
    const a = api.coord([0, api.value(1)])[1], b = api.coord([0, api.value(2)])[1];
    const line = { stroke: api.visual("color"), lineWidth: 1.5 };
    return { type: "group", children: [
      { type: "line", shape: { x1: x, y1: a, x2: x, y2: b }, style: line },
      { type: "line", shape: { x1: x - 5, y1: a, x2: x + 5, y2: a }, style: line },
      { type: "line", shape: { x1: x - 5, y1: b, x2: x + 5, y2: b }, style: line },
    ] };
  }

  T.render.calibration = function (data, root) {
    const R = data.results;
    const bins = (R.bins || []).filter((b) => b.sets > 0);
    const sets = R.results || [];
    const level = T.pct(R.level);

    const s = T.section(root, "summary", "Calibration",
      "Sets drawn from the prior (docs/guide/discrepancy.md#confidence) through the discrepancy workflow, each verdict scored right or wrong against what the set hides, and the confidence it stated.");
    s.append(el("p", { class: "verdict", id: "calibrated" }, R.calibrated
      ? "Calibrated: every bin's mean stated confidence lies in the interval of its fraction right, and the confidence scores better than the base rate."
      : "Not calibrated: a bin's mean stated confidence lies outside the interval of its fraction right, or the confidence scores no better than the base rate."));
    s.append(T.facts([
      ["seed", R.seed],
      ["sets", R.sets],
      ["verdicts right", `${R.right} (${T.pct(R.right / Math.max(R.sets, 1))})`],
      ["mean stated confidence", R.mean_confidence],
      ["Brier score (stating the base rate)", `${fmt(R.brier, 4)} (${fmt(R.brier_base_rate, 4)})`],
      ["90 % intervals covering the drawn parameter", `${R.intervals_covered} of ${R.intervals} (${T.pct(R.coverage_90)}; 95 % interval ${T.pct(R.coverage_lo)}–${T.pct(R.coverage_hi)})`],
      ["map (intercept, stability log-odds, doubtful, unexplained, no effect, no effect × best ΔBIC/10, named × margin/10)", R.map ? R.map.coefficients.map((c) => fmt(c, 4)).join(", ") : "—"],
    ]));

    const r = T.section(root, "reliability", "Reliability diagram",
      `The sets binned by stated confidence: each bin's fraction of verdicts right against the mean confidence it stated, with its Clopper–Pearson interval (${level} family-wise over the bins that hold sets). A calibrated confidence puts every point's interval across the diagonal.`);
    T.chart(r, "reliability", {
      legend: { top: 0 }, grid: T.grid({ top: 40 }),
      tooltip: T.tooltip((p) => {
        const b = bins[p.dataIndex];
        return b ? `<b>stated ${fmt(b.lo)}–${fmt(b.hi)}</b><br>${b.right} of ${b.sets} right (${fmt(b.observed, 3)})<br>mean stated ${fmt(b.mean_confidence, 3)}<br>interval ${fmt(b.observed_lo, 3)}–${fmt(b.observed_hi, 3)}` : "";
      }),
      xAxis: T.axis("stated confidence", { scale: false, min: 0, max: 1 }),
      yAxis: T.axis("fraction of verdicts right", { scale: false, min: 0, max: 1, nameGap: 40 }),
      series: [
        { name: "perfect calibration", type: "line", symbol: "none", silent: true, lineStyle: { color: "#555", type: "dashed" }, data: [[0, 0], [1, 1]] },
        { name: "fraction right", type: "scatter", symbolSize: (v, p) => 6 + Math.sqrt(bins[p.dataIndex].sets) * 2, itemStyle: { color: T.palette[0] },
          data: bins.map((b) => [b.mean_confidence, b.observed]) },
        { name: "its interval", type: "custom", renderItem: whiskers, itemStyle: { color: T.palette[0] }, encode: { x: 0, y: [1, 2] },
          data: bins.map((b) => [b.mean_confidence, b.observed_lo, b.observed_hi]) },
      ],
    });
    r.append(T.table(["stated confidence", "sets", "right", "mean stated", "observed", `interval (${level} over the bins)`, "within"],
      (R.bins || []).map((b) => [`${b.lo}–${b.hi}`, b.sets, b.right, b.sets ? b.mean_confidence : "—", b.sets ? b.observed : "—",
        b.sets ? `${fmt(b.observed_lo, 3)}–${fmt(b.observed_hi, 3)}` : "—", b.sets ? (b.within ? "yes" : "no") : "—"]),
      { text: [0, 6], digits: 3, class: "bins" }));

    const k = T.section(root, "kinds", "By what the sets hide",
      "The confidence is calibrated over the prior, not within each kind of set: a kind whose mean stated confidence is far from its fraction right shows where the verdicts' own evidence misleads.");
    k.append(T.table(["hidden", "sets", "right", "mean stated"],
      KINDS.map((n) => sets.filter((x) => x.kind === n)).filter((g) => g.length).map((g) => [g[0].kind, g.length,
        g.filter((x) => x.right).length, g.reduce((a, x) => a + x.confidence, 0) / g.length]),
      { digits: 3 }));

    const all = T.section(root, "sets", "Every set", "What each set hides, what the workflow named, and the confidence it stated.");
    all.append(T.table(["set", "hidden", "named", "right", "confidence", "status"],
      sets.map((x) => [x.index, x.hidden.length ? x.hidden.join(" + ") : "none", x.named.length ? x.named.join(" + ") : "—",
        x.right ? "yes" : "no", x.confidence, x.status]),
      { text: [1, 2, 3, 5], digits: 3, scroll: true, class: "sets" }));
  };
})();
