// The published demo's layout (SPEC section 9), shared by the page (publish.js, boot.js) and
// Node (scripts/publish.mjs): the names of its model and frontier files, the marker that makes
// its index.html open in presentation mode on them, and the checks a site's files get before
// the page trusts them. No DOM here.

/// The model (a project JSON with its `presentation` object) and its frontier (FRONTIER.json).
export const MODEL_FILE = 'model.paneling.json';
export const FRONTIER_FILE = 'frontier.json';
/// The built page's file list (scripts/build.sh writes it); a site copies every file it names.
export const FILES_LIST = 'files.json';
const MARKER = '<meta name="paneling-site" content="published">';

/// The index.html of a published site: the app's, with the marker and the title (as text).
export function publishedIndex(html, title) {
  if (!html.includes('<head>')) throw new Error('publish: index.html has no <head>');
  let out = html.includes(MARKER) ? html : html.replace('<head>', `<head>\n${MARKER}`);
  if (title) out = out.replace(/<title>[^<]*<\/title>/, `<title>${escapeHtml(title)} · Paneling</title>`);
  return out;
}

export function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
}

/// True in a published site (its index.html carries the marker).
export function isPublished(doc = globalThis.document) {
  return !!doc?.querySelector?.('meta[name="paneling-site"][content="published"]');
}

/// Parses a site file's text as JSON; a missing, empty or truncated file gets a message that
/// says which file and what is wrong with it.
export function parseSiteJson(name, text) {
  if (text == null) throw new Error(`${name} is missing from this site`);
  if (!text.trim()) throw new Error(`${name} is empty`);
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new Error(`${name} ${unclosed(text) ? 'is truncated (it ends too early)' : `is not valid JSON (${e.message})`}`);
  }
}

/// Whether JSON text ends inside a string, an array or an object: cut off, whatever the JSON
/// parser's message (it differs between engines) says.
function unclosed(text) {
  let depth = 0, str = false;
  for (let i = 0; i < text.length; i++) {
    const c = text[i];
    if (str) { if (c === '\\') i++; else if (c === '"') str = false; }
    else if (c === '"') str = true;
    else if (c === '{' || c === '[') depth++;
    else if (c === '}' || c === ']') depth--;
  }
  return str || depth > 0;
}

/// Light checks of a frontier object (the worker checks it fully on loadFrontier).
export function checkFrontier(f, name = FRONTIER_FILE) {
  if (!f || typeof f !== 'object') throw new Error(`${name} is not a frontier (not an object)`);
  if (f.format !== 'paneling-frontier') throw new Error(`${name} is not a frontier (format ${JSON.stringify(f.format)})`);
  if (!Array.isArray(f.points) || !f.points.length) throw new Error(`${name} has no points`);
  if (!Array.isArray(f.panelings)) throw new Error(`${name} holds no panelings, so its points cannot be shown`);
  return f;
}

/// The frontier's points ordered for the quality slider: finest (strictest thresholds, most
/// expensive) first, cheapest last — by cost, descending; ties by kink then divergence.
export function sliderOrder(points) {
  return [...points].filter((p) => p.valid !== false)
    .sort((a, b) => b.total_cost - a.total_cost || a.kink_deg - b.kink_deg || a.divergence_mm - b.divergence_mm);
}

/// The point to open on: the one at `want`'s thresholds if on the grid, else the middle of the
/// slider.
export function pickPoint(points, want) {
  const order = sliderOrder(points);
  if (want) {
    const p = order.find((q) => q.kink_deg === want.kink_deg && q.divergence_mm === want.divergence_mm);
    if (p) return p;
  }
  return order[Math.floor(order.length / 2)] ?? null;
}
