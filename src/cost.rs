//! Cost tables: the `glass` and `metal` presets and user tables from JSON (SPEC section 3).
//!
//! Total cost = Σ molds `mold_cost[type]` + Σ panels `panel_cost[type]`; a custom panel pays one
//! custom mold and one custom panel.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A fully resolved cost table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostTable {
    pub name: String,
    pub mold_cost: BTreeMap<String, f64>,
    pub panel_cost: BTreeMap<String, f64>,
}

/// How a project names its costs: a preset name or an inline table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CostSpec {
    Preset(String),
    Table(CostTable),
}

impl Default for CostSpec {
    fn default() -> Self {
        CostSpec::Preset("glass".into())
    }
}

/// Types in ladder order (cheapest, least flexible first).
pub const TYPE_NAMES: [&str; 7] = ["plane", "cylinder", "cone", "paraboloid", "torus", "cubic", "custom"];

fn table(name: &str, mold: [f64; 7], panel: [f64; 7]) -> CostTable {
    CostTable {
        name: name.into(),
        mold_cost: TYPE_NAMES.iter().zip(mold).map(|(k, v)| (k.to_string(), v)).collect(),
        panel_cost: TYPE_NAMES.iter().zip(panel).map(|(k, v)| (k.to_string(), v)).collect(),
    }
}

impl CostTable {
    /// Glass: flat beds are free, cylinders bend on a machine, cones need a configurable mold,
    /// double-curved glass needs a real mold (relative units; a planar panel costs 1).
    pub fn glass() -> Self {
        //            plane cyl  cone parab torus cubic custom
        table("glass", [0.0, 1.0, 2.0, 4.0, 4.0, 6.0, 8.0], [1.0, 1.2, 1.5, 2.0, 2.0, 2.5, 3.0])
    }
    /// Metal: roll bending makes cylinders and cones cheap; double curvature comes from
    /// reconfigurable or milled molds.
    pub fn metal() -> Self {
        table("metal", [0.0, 0.5, 1.0, 3.0, 3.0, 4.0, 6.0], [1.0, 1.1, 1.3, 1.5, 1.5, 2.0, 2.5])
    }
    /// A preset by name.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "glass" => Some(Self::glass()),
            "metal" => Some(Self::metal()),
            _ => None,
        }
    }
    /// Resolves a spec; errors name the unknown preset or the missing/invalid entry.
    pub fn resolve(spec: &CostSpec) -> Result<Self, String> {
        match spec {
            CostSpec::Preset(n) => Self::preset(n).ok_or_else(|| format!("unknown cost preset {n:?} (use glass, metal or a table)")),
            CostSpec::Table(t) => {
                for k in TYPE_NAMES {
                    for (what, m) in [("mold_cost", &t.mold_cost), ("panel_cost", &t.panel_cost)] {
                        match m.get(k) {
                            None if k == "cone" => {}
                            None => return Err(format!("cost table {:?}: {what} has no entry for {k:?}", t.name)),
                            Some(v) if !v.is_finite() || *v < 0.0 => {
                                return Err(format!("cost table {:?}: {what}.{k} = {v} must be a finite number ≥ 0", t.name))
                            }
                            _ => {}
                        }
                    }
                }
                let mut t = t.clone();
                // A table without cones prices them as paraboloids (never cheaper than asked).
                for m in [&mut t.mold_cost, &mut t.panel_cost] {
                    if !m.contains_key("cone") {
                        let v = m["paraboloid"];
                        m.insert("cone".into(), v);
                    }
                }
                Ok(t)
            }
        }
    }
    /// Parses a user table from JSON text.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let t: CostTable = serde_json::from_str(text).map_err(|e| format!("line {}: {e}", e.line()))?;
        Self::resolve(&CostSpec::Table(t))
    }
    pub fn mold(&self, ty: &str) -> f64 {
        self.mold_cost.get(ty).copied().unwrap_or(0.0)
    }
    pub fn panel(&self, ty: &str) -> f64 {
        self.panel_cost.get(ty).copied().unwrap_or(0.0)
    }
    /// Cost of one panel of type `ty` on a mold of its own (the mold serves no other panel).
    pub fn own_mold(&self, ty: &str) -> f64 {
        self.mold(ty) + self.panel(ty)
    }
    /// Cost of making `n` panels custom.
    pub fn all_custom(&self, n: usize) -> f64 {
        n as f64 * self.own_mold("custom")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn presets_resolve_and_tables_validate() {
        assert_eq!(CostTable::resolve(&CostSpec::Preset("metal".into())).unwrap().name, "metal");
        assert!(CostTable::resolve(&CostSpec::Preset("wood".into())).unwrap_err().contains("wood"));
        let mut t = CostTable::glass();
        t.mold_cost.remove("torus");
        assert!(CostTable::resolve(&CostSpec::Table(t)).unwrap_err().contains("torus"));
        let mut t = CostTable::glass();
        t.panel_cost.insert("plane".into(), f64::NAN);
        assert!(CostTable::resolve(&CostSpec::Table(t)).is_err());
    }
}
