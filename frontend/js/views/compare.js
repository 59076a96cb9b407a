// Compare: a baseline ride (bare handle) against rides with isolators. The paper's Table 3 for any set of rides
// (RMS, reduction %), the Wh-weighted values, a bar chart, and the measured third-octave transmissibility (isolator
// ride over bare ride) side by side with the simulated handle-to-fingers transmissibility of the 5-DOF model with
// each material and of the bare 4-DOF model (fingers = handle, ratio 1).

import * as api from "../api.js";
import { registerView } from "../router.js";
import { isSynthetic } from "../firstrun.js";
import { figureBlock, barFigure, purgeAll, COLORS } from "../plots.js";
import { materialLabel } from "./recordings.js";
import { withIsolator } from "./models.js";
import { h, replace, append, dataTable, field, num, loading, empty, errorBox, note, select, radioGroup, syntheticBadge } from "../util.js";

function pick(obj, keys) {
  for (const k of keys) if (obj && obj[k] !== undefined && obj[k] !== null) return obj[k];
  return null;
}

function asList(v) {
  if (v === undefined || v === null || v === "") return [];
  return [].concat(v).flatMap((x) => String(x).split(",")).filter(Boolean);
}

/** Rows of the comparison's Table 3, whatever the exact field names. */
export function tableRows(ans) {
  return ans.rows || ans.table || ans.recordings || [];
}

function simulatedFigure(bandsHz, measured, simulated) {
  const data = [];
  measured.forEach((m, i) => data.push({ type: "scatter", mode: "lines+markers", x: m.x, y: m.y, name: `measured: ${m.name}`, line: { color: COLORS[i % COLORS.length], width: 2 }, marker: { size: 6 } }));
  simulated.forEach((s, i) => data.push({ type: "scatter", mode: "lines", x: s.x, y: s.y, name: `model: ${s.name}`, line: { color: s.bare ? "#495057" : COLORS[i % COLORS.length], width: 1.5, dash: s.bare ? "dot" : "dash" } }));
  return {
    data,
    layout: {
      xaxis: { title: { text: "frequency [Hz] (third-octave band centres)" }, type: "log" },
      yaxis: { title: { text: "transmissibility handle → fingers [1]" }, type: "log" },
      shapes: [{ type: "line", xref: "paper", x0: 0, x1: 1, y0: 1, y1: 1, line: { color: "#adb5bd", width: 1 } }],
    },
  };
}

/** |T| handle -> fingers from a frequency-response answer for set `index`. */
export function fingersTransmissibility(resp, index) {
  const f = resp.frequencies_hz || [];
  const sets = resp.parameter_sets || resp.results || resp.sets || null;
  const one = sets ? sets[index] : resp;
  const names = one.segment_names || [];
  let mag = one.transmissibility_magnitude || (one.transmissibility && one.transmissibility.magnitude) || one.transmissibility_abs || null;
  if (!mag && Array.isArray(one.transmissibility)) mag = one.transmissibility;
  const i = Math.max(0, names.indexOf("fingers"));
  return { x: one.frequencies_hz || f, y: mag ? mag[i] : [] };
}

async function render(root, ctx) {
  const head = h("div", { class: "view-head" }, h("div", { class: "view-head-text" }, h("h1", { text: "Compare rides" }),
    h("p", { class: "lead", text: "Pick a bare-handle ride as the baseline and rides with isolators made under the same conditions. The reduction is (1 − RMS_with / RMS_without) × 100 %, as in the paper's Table 3." })));
  const pickPanel = h("section", { class: "panel", "aria-label": "Rides to compare" }, loading("Loading recordings…"));
  const results = h("div", { class: "stack", id: "compare-results" });
  append(root, head, h("div", { class: "grid-side" }, pickPanel, results));

  let recordings = [];
  let materials = [];
  try {
    [recordings, materials] = await Promise.all([api.listAll("/api/recordings"), api.listAll("/api/materials")]);
  } catch (err) {
    replace(pickPanel, errorBox(err, "Recordings could not be loaded"));
    return null;
  }
  const byId = new Map(materials.map((m) => [m.id, m]));
  if (recordings.length < 2) {
    replace(pickPanel, empty("Two recordings are needed", "Upload a bare-handle ride and at least one ride with an isolator (or create the synthetic example set).", h("a", { class: "btn btn-primary", href: ctx.href("recordings"), text: "Go to Recordings" })));
    return null;
  }
  const bare = recordings.filter((r) => !r.material_id);
  const withIso = recordings.filter((r) => r.material_id);
  let baseline = ctx.params.baseline || "";
  if (!recordings.some((r) => String(r.id) === String(baseline))) baseline = String((bare[0] || recordings[0]).id);
  let chosen = asList(ctx.params.with).filter((id) => recordings.some((r) => String(r.id) === id && String(r.id) !== baseline));
  if (!chosen.length) chosen = withIso.filter((r) => String(r.id) !== baseline).map((r) => String(r.id));
  let weighting = ctx.params.w || "none";

  const label = (r) => `${r.name} · ${materialLabel(r, byId)}${isSynthetic(r) ? " · synthetic" : ""}`;
  const baseSelect = select([...bare, ...withIso].map((r) => ({ value: r.id, label: label(r) })), baseline, { id: "baseline" });
  const list = h("div", { class: "choice-list", role: "group", "aria-label": "Rides with isolators" });
  function drawChoices() {
    replace(list, recordings.filter((r) => String(r.id) !== baseSelect.value).map((r) => {
      const id = `cmp-${r.id}`;
      const box = h("input", { type: "checkbox", id, value: String(r.id), checked: chosen.includes(String(r.id)) });
      box.addEventListener("change", () => {
        chosen = [...list.querySelectorAll("input:checked")].map((b) => b.value);
      });
      return h("label", { for: id }, box, h("span", { text: r.name }), h("span", { class: "muted", text: ` · ${materialLabel(r, byId)}` }), isSynthetic(r) ? [" ", syntheticBadge()] : null);
    }));
  }
  baseSelect.addEventListener("change", () => {
    chosen = chosen.filter((id) => id !== baseSelect.value);
    drawChoices();
  });
  drawChoices();
  const wGroup = radioGroup("cmp-w", "RMS of the table", [{ value: "none", label: "unweighted (as the paper)" }, { value: "wh", label: "Wh-weighted" }], weighting, (v) => {
    weighting = v;
  });
  const runBtn = h("button", { type: "submit", class: "btn btn-primary", id: "run-compare", text: "Compare" });
  const msg = h("div", { "aria-live": "polite" });
  const form = h("form", { novalidate: true }, field("Baseline (bare handle)", baseSelect), h("div", { class: "field" }, h("span", { class: "field-label", text: "Rides with isolators" }), list), wGroup, msg, h("div", { class: "form-actions" }, runBtn));
  replace(pickPanel, h("h2", { text: "Rides" }), form);

  async function run() {
    replace(msg);
    if (!chosen.length) {
      replace(msg, note("error", "Tick at least one ride with an isolator."));
      return;
    }
    ctx.setParams({ baseline: baseSelect.value, with: chosen.join(","), w: weighting });
    runBtn.disabled = true;
    purgeAll(results);
    replace(results, loading("Comparing the rides…"));
    const body = { baseline_id: Number(baseSelect.value), recording_ids: chosen.map(Number), weighting };
    try {
      const ans = await api.post("/api/comparisons", body);
      let fig = null;
      try {
        fig = await api.post("/api/comparisons", body, { query: { format: "plotly" } });
      } catch {
        fig = null;
      }
      await showResults(ans, fig);
    } catch (err) {
      replace(results, errorBox(err, "The comparison failed"));
    } finally {
      runBtn.disabled = false;
    }
  }
  form.addEventListener("submit", (ev) => {
    ev.preventDefault();
    run();
  });

  async function showResults(ans, fig) {
    const rows = tableRows(ans);
    const rms = (r) => pick(r, ["rms_m_per_s2", "rms", "rms_unweighted_m_per_s2"]);
    const whRms = (r) => pick(r, ["rms_wh_m_per_s2", "a_hw_m_per_s2", "weighted_rms_m_per_s2"]);
    const red = (r) => pick(r, ["reduction_percent", "reduction_pct", "reduction"]);
    const redWh = (r) => pick(r, ["reduction_wh_percent", "weighted_reduction_percent"]);
    const out = [];
    out.push(h("section", { class: "panel", "aria-labelledby": "t3-title" }, h("h2", { id: "t3-title", text: "Table 3 for these rides" }),
      dataTable([
        { key: "name", label: "Recording", value: (r) => r.name || r.recording_name || `#${r.recording_id}`, render: (r) => h("span", {}, h("a", { href: ctx.href("recording", r.recording_id ?? r.id), text: r.name || r.recording_name || `#${r.recording_id}` }), r.is_synthetic ? [" ", syntheticBadge()] : null) },
        { key: "material", label: "Material", value: (r) => r.material_name || (r.material && r.material.name) || (r.material_id ? byId.get(r.material_id)?.name : "without isolator") || "without isolator" },
        { key: "rms", label: "RMS", unit: "m/s^2", numeric: true, value: rms, render: (r) => num(rms(r)) },
        { key: "reduction", label: "Reduction", unit: "%", numeric: true, value: red, render: (r) => (red(r) === null ? "(baseline)" : num(red(r), 4)), class: "cell-reduction" },
        { key: "wh", label: "a_hw (Wh RMS)", unit: "m/s^2", numeric: true, value: whRms, render: (r) => num(whRms(r)) },
        { key: "reduction_wh", label: "Reduction Wh", unit: "%", numeric: true, value: redWh, render: (r) => (redWh(r) === null ? "–" : num(redWh(r), 4)) },
        { key: "tr_m", label: "TR_M 25–200 Hz", unit: "1", numeric: true, value: (r) => pick(r, ["tr_m", "TR_M"]), render: (r) => num(pick(r, ["tr_m", "TR_M"]), 3) },
        { key: "tr_h", label: "TR_H 200–1250 Hz", unit: "1", numeric: true, value: (r) => pick(r, ["tr_h", "TR_H"]), render: (r) => num(pick(r, ["tr_h", "TR_H"]), 3) },
      ], rows, { filename: "havlab-comparison-table3", caption: `Baseline: ${ans.baseline_name || baseSelect.selectedOptions[0].textContent} · ${weighting === "wh" ? "Wh-weighted" : "unweighted"}` })));

    const cats = rows.map((r) => r.name || r.recording_name || `#${r.recording_id}`);
    out.push(figureBlock(barFigure(cats, [
      { name: "RMS unweighted", y: rows.map(rms), text: rows.map((r) => (red(r) === null ? "" : `−${num(red(r), 3)} %`)) },
      { name: "a_hw (Wh)", y: rows.map(whRms) },
    ], { yTitle: "RMS acceleration [m/s²]" }), { title: "RMS acceleration per ride", filename: "havlab-comparison-rms", height: 340 }));

    // Measured per-band transmissibility vs the models.
    const trPanel = h("section", { class: "panel", "aria-labelledby": "tr-cmp-title" }, h("h2", { id: "tr-cmp-title", text: "Transmissibility: measured vs. model" }), loading("Computing the models…"));
    out.push(trPanel);
    replace(results, out);

    const bands = ans.bands_hz || ans.band_centres_hz || ans.frequencies_hz || (ans.bands && ans.bands.center_hz) || [];
    const measured = [];
    for (const r of rows) {
      const tr = pick(r, ["band_transmissibility", "transmissibility", "transmissibility_bands"]);
      if (Array.isArray(tr) && tr.length) measured.push({ name: r.name || `#${r.recording_id}`, x: r.bands_hz || bands, y: tr });
    }
    const hand = await api.listAll("/api/parameter-sets").then((s) => s.find((x) => x.name === "paper-4dof") || s.find((x) => x.n_dof === 4)).catch(() => null);
    const models = [];
    const seen = new Set();
    for (const r of rows) {
      const m = r.material_id ? byId.get(r.material_id) : null;
      if (m && !seen.has(m.id) && m.mass_kg && m.stiffness_n_per_m && m.damping_ns_per_m !== null) {
        seen.add(m.id);
        models.push({ name: `5-DOF with ${m.name}`, set: withIsolator(hand, m) });
      }
    }
    const missing = rows.filter((r) => r.material_id && !(byId.get(r.material_id) || {}).stiffness_n_per_m).map((r) => byId.get(r.material_id)?.name).filter(Boolean);
    const simulated = [];
    if (hand) {
      simulated.push({ name: "4-DOF bare hand (fingers move with the handle)", bare: true, x: [1, 2000], y: [1, 1] });
      if (models.length) {
        try {
          const resp = await api.post("/api/simulations/frequency-response", { parameter_sets: models.map((m) => m.set), start_hz: 1, stop_hz: 2000, n_frequencies: 300 });
          models.forEach((m, i) => simulated.push({ name: m.name, ...fingersTransmissibility(resp, i) }));
        } catch (err) {
          trPanel.appendChild(errorBox(err, "The model transmissibility could not be computed"));
        }
      }
    }
    const block = fig && fig.data ? figureBlock(fig, { title: "Server figure: comparison", filename: "havlab-comparison", height: 420 }) : null;
    replace(trPanel, h("h2", { id: "tr-cmp-title", text: "Transmissibility: measured vs. model" }),
      h("p", { class: "muted", text: "Measured: third-octave band RMS of each isolator ride over that of the baseline ride. Model: |X_fingers / X_handle| of the 5-DOF chain with the material's m5, k5, c5; the bare 4-DOF hand grips the handle directly, so its ratio is 1." }),
      missing.length ? note("info", `No model curve for ${[...new Set(missing)].join(", ")}: the material has no mass, stiffness and damping yet.`) : null,
      measured.length || simulated.length ? figureBlock(simulatedFigure(bands, measured, simulated), { title: "Transmissibility handle → fingers per third-octave band", filename: "havlab-comparison-transmissibility", height: 420 }) : empty("No per-band values", "The comparison answer carried no band transmissibility."),
      block);
  }

  if (ctx.params.baseline && ctx.params.with) run();
  return () => purgeAll(root);
}

registerView({ name: "compare", title: "Compare", order: 30, render });
