//! Colours: one per object, the same in both pictures, the neutral grey and the ink.

use spatula_core::model::{ObjectId, Program};
use spatula_core::plan::Plan;

/// Object colours, in program order of the objects (Tableau 10).
const PALETTE: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1", "#76b7b2", "#edc948", "#9c755f",
    "#ff9da7", "#bab0ac",
];
/// Colour of what belongs to no object.
pub(super) const NEUTRAL: &str = "#a0a0a0";
/// Outline of moved objects, and ink.
pub(super) const INK: &str = "#1a1a1a";

/// One colour per object, the same in both pictures.
pub(super) struct Colours {
    /// Each coloured object's name and colour, in program order.
    pub(super) by_name: Vec<(String, &'static str)>,
}

impl Colours {
    /// Colours the non-support objects that the plan mentions, in program order.
    pub(super) fn new(program: &Program, plan: &Plan) -> Colours {
        let mentioned = |name: &str| {
            plan.fluents
                .iter()
                .any(|f| f.args.iter().any(|a| a == name))
                || plan
                    .actions
                    .iter()
                    .any(|a| a.args.iter().any(|x| x == name))
                || plan.placements.iter().any(|p| p.object == name)
        };
        let mut by_name = Vec::new();
        for (i, o) in program.objects.iter().enumerate() {
            if !program.is_support(ObjectId(i as u32)) && mentioned(&o.name) {
                let c = PALETTE[by_name.len() % PALETTE.len()];
                by_name.push((o.name.clone(), c));
            }
        }
        Colours { by_name }
    }

    /// The object's colour, if it has one (supports have none).
    pub(super) fn of(&self, name: &str) -> Option<&'static str> {
        self.by_name
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| *c)
    }

    /// The object's colour, or the neutral grey.
    pub(super) fn or_neutral(&self, name: &str) -> &'static str {
        self.of(name).unwrap_or(NEUTRAL)
    }
}

/// `#rrggbb` scaled towards black by `k` (0 black, 1 unchanged).
pub(super) fn darker(hex: &str, k: f64) -> String {
    let v = u32::from_str_radix(hex.trim_start_matches('#'), 16).unwrap_or(0x808080);
    let ch = |shift: u32| (((v >> shift) & 0xff) as f64 * k).round() as u32;
    format!("#{:02x}{:02x}{:02x}", ch(16), ch(8), ch(0))
}
