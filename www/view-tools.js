// The view's tools over the canvas (colour mode, overlays, material, reflection-line stripes,
// ground): their state as the autosave keeps it, setting them from it, and applying them to the
// View.
const $ = (id) => document.getElementById(id);

/// The inputs of the view's tools: a change applies them and autosaves.
export const VIEW_TOOL_IDS = ['color-mode', 'show-ghost', 'show-seams', 'show-axes', 'material', 'stripes', 'show-ground'];

/// The tools' state, as the autosave keeps it.
export function viewToolState() {
  return {
    mode: $('color-mode').value, ghost: $('show-ghost').checked, seams: $('show-seams').checked, axes: $('show-axes').checked,
    material: $('material').value, stripes: $('stripes').value, ground: $('show-ground').checked,
  };
}

/// Sets the tools from an autosaved state (a missing field takes the tool's default).
export function setViewTools(saved) {
  $('color-mode').value = saved.mode ?? 'type';
  $('show-ghost').checked = !!saved.ghost;
  $('show-seams').checked = saved.seams !== false;
  $('show-axes').checked = !!saved.axes;
  $('material').value = saved.material ?? 'auto';
  $('stripes').value = saved.stripes ?? 20;
  $('show-ground').checked = !!saved.ground;
}

/// Applies the tools to `view` (nothing while there is none); a stripe count the view refuses
/// is reported through `onError`.
export function applyViewTools(view, onError) {
  if (!view) return;
  view.setMode($('color-mode').value);
  view.setGhost($('show-ghost').checked);
  view.setSeams($('show-seams').checked);
  view.setAxes($('show-axes').checked);
  view.setMaterial($('material').value);
  view.setGround($('show-ground').checked);
  try { view.setStripes($('stripes').value); } catch (e) { onError(e.message); }
}
