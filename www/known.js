// The valid panelings the page has solved (or shown) for the loaded model, so that thresholds
// solved before show the cheapest paneling known for them without a solve, and a new solve
// gets the cheapest ones known at tighter-or-equal thresholds as candidates (never dearer).
// Bounded (the most recent KNOWN_MAX), keyed by every option besides the three thresholds.

export const KNOWN_MAX = 64;

export class Known {
  constructor(presets) {
    this.presets = presets; // name → cost table, to key a preset and its table alike
    this.list = [];         // {key, kink_deg, divergence_mm, deviation_mm, total_cost, paneling (JSON text)}
  }

  clear() { this.list = []; }

  key(o) {
    const costs = typeof o.costs === 'string' ? this.presets[o.costs] ?? o.costs : o.costs;
    return JSON.stringify({ costs, types: [...(o.types ?? [])].sort(), sharp_auto_deg: o.sharp_auto_deg ?? null,
      seam_samples: o.seam_samples ?? null, seed: o.seed ?? null });
  }

  /// Keeps a valid result's paneling (`paneling`: the worker's JSON text) solved at options `o`.
  remember(o, paneling, slim) {
    if (!slim?.valid || !paneling) return;
    const key = this.key(o);
    const e = { key, kink_deg: o.kink_deg, divergence_mm: o.divergence_mm, deviation_mm: o.deviation_mm, total_cost: slim.total_cost, paneling };
    this.list = this.list.filter((x) => !(x.key === key && x.paneling === paneling && x.kink_deg === e.kink_deg && x.divergence_mm === e.divergence_mm && x.deviation_mm === e.deviation_mm));
    this.list.push(e);
    while (this.list.length > KNOWN_MAX) this.list.shift();
  }

  /// The known entries valid at thresholds no looser than `o`'s, cheapest first.
  noLooser(o) {
    const key = this.key(o);
    return this.list.filter((x) => x.key === key && x.kink_deg <= o.kink_deg && x.divergence_mm <= o.divergence_mm && x.deviation_mm <= o.deviation_mm)
      .sort((a, b) => a.total_cost - b.total_cost);
  }

  /// For thresholds solved before: the cheapest paneling known at them or tighter; else null.
  solvedBefore(o) {
    const key = this.key(o);
    const exact = this.list.some((x) => x.key === key && x.kink_deg === o.kink_deg && x.divergence_mm === o.divergence_mm && x.deviation_mm === o.deviation_mm);
    return exact ? this.noLooser(o)[0] : null;
  }
}
