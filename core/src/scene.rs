//! What the problem puts on each bounded support: the observations seen there and the goals
//! that ask for objects there. The checker and the planner build their layouts from it.

use crate::model::{ConceptId, ObjectId, Program};
use crate::spatial::layout::{Layout, RectVars};
use crate::spatial::repair::Sighting;
use crate::temporal::stn::Inconsistent;

/// One bounded support and the spatial fluents of the problem on it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SupportScene {
    /// The support.
    pub support: ObjectId,
    /// Observed fluents on it: (index into `program.fluents`, object).
    pub observed: Vec<(usize, ObjectId)>,
    /// Goals on it: (index into `program.goals`, object).
    pub goals: Vec<(usize, ObjectId)>,
}

impl SupportScene {
    /// The concepts of every object of the scene.
    pub fn concepts(&self, program: &Program) -> Vec<ConceptId> {
        self.observed
            .iter()
            .chain(&self.goals)
            .map(|(_, o)| program.objects[o.ix()].concept)
            .collect()
    }
}

/// Every bounded support that some observation or goal is on, in object order.
pub fn scenes(program: &Program) -> Vec<SupportScene> {
    let mut out: Vec<SupportScene> = Vec::new();
    let scene_of = |support: ObjectId, out: &mut Vec<SupportScene>| -> usize {
        if let Some(i) = out.iter().position(|s| s.support == support) {
            return i;
        }
        out.push(SupportScene {
            support,
            observed: Vec::new(),
            goals: Vec::new(),
        });
        out.len() - 1
    };
    for (i, f) in program.fluents.iter().enumerate() {
        if let Some((obj, support)) = program.spatial_args(&f.atom) {
            if program.is_bounded_support(support) && f.at.is_some() {
                let k = scene_of(support, &mut out);
                out[k].observed.push((i, obj));
            }
        }
    }
    for (i, g) in program.goals.iter().enumerate() {
        if let Some((obj, support)) = program.spatial_args(&g.atom) {
            if program.is_bounded_support(support) && !satisfied(program, i) {
                let k = scene_of(support, &mut out);
                out[k].goals.push((i, obj));
            }
        }
    }
    out.sort_by_key(|s| s.support);
    out
}

/// As [`scenes`], with an empty scene for every other bounded support (where an object may be
/// put down in transit), in object order.
pub fn every_scene(program: &Program) -> Vec<SupportScene> {
    let mut out = scenes(program);
    for o in 0..program.objects.len() {
        let support = ObjectId(o as u32);
        if program.is_bounded_support(support) && !out.iter().any(|s| s.support == support) {
            out.push(SupportScene {
                support,
                observed: Vec::new(),
                goals: Vec::new(),
            });
        }
    }
    out.sort_by_key(|s| s.support);
    out
}

/// Whether goal `i` is a placement `on(x, s)` on a bounded support where `x` is already seen:
/// it holds as things are, and the object takes part in the layout like any other observation
/// (re-placed on `s` if it breaks the knowledge).
pub fn satisfied(program: &Program, i: usize) -> bool {
    let Some((obj, support)) = program
        .goals
        .get(i)
        .and_then(|g| program.spatial_args(&g.atom))
    else {
        return false;
    };
    program.is_bounded_support(support)
        && program
            .fluents
            .iter()
            .any(|f| f.at.is_some() && program.spatial_args(&f.atom) == Some((obj, support)))
}

/// Whether some goal not yet satisfied asks for `obj` somewhere: the object leaves where it is.
pub fn has_goal(program: &Program, obj: ObjectId) -> bool {
    program.goals.iter().enumerate().any(|(i, g)| {
        program.spatial_args(&g.atom).is_some_and(|(o, _)| o == obj) && !satisfied(program, i)
    })
}

/// The layout of a scene's support with one rectangle per observation, pinned where it was
/// seen. Sightings are in the scene's order; an object that a goal asks for is not movable
/// here (it moves because of its goal, not to repair the layout).
pub fn build_layout(
    program: &Program,
    scene: &SupportScene,
) -> Result<(Layout, Vec<Sighting>), Inconsistent> {
    let mut layout = Layout::new(program, scene.support, &scene.concepts(program))?;
    let mut sightings = Vec::with_capacity(scene.observed.len());
    for &(fi, obj) in &scene.observed {
        let rect: RectVars = layout.add_rect();
        if let Some(at) = &program.fluents[fi].at {
            layout.pin(rect, at)?;
        }
        let concept = program.objects[obj.ix()].concept;
        let Some(place) = layout.place(concept) else {
            continue; // every scene concept has a place (Layout::new made them)
        };
        sightings.push(Sighting {
            object: obj,
            concept,
            group: program.group_of(concept),
            rect,
            place,
            movable: program.is_movable(obj) && !has_goal(program, obj),
        });
    }
    Ok((layout, sightings))
}
