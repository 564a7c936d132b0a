//! The recording's `/spatula/<robot>/scene` channel: `foxglove.SceneUpdate` messages (JSON),
//! so that Foxglove's 3D panel shows the tables without a plugin. Each bounded support is a
//! grey slab the size its `at` declares, each object last seen on it a blue box, and the
//! placements of the last plan translucent orange boxes; all in one frame, `spatula`, the
//! domain's space in metres. One update after every observation taken in and every plan.
//!
//! The channel's schema ([`schema`]) is ours, written from Foxglove's definition of the message:
//! the fields this channel fills, typed as Foxglove's JSON encoding has them (times as `sec`
//! and `nsec`). The tests also read every message into Foxglove's published protobuf
//! definition of `SceneUpdate` (the `foxglove-schemas-protobuf` wheel).

use std::collections::BTreeMap;

use serde_json::{json, Value};
use spatula_core::model::Program;

use super::{Item, Received, What};
use crate::geometry::footprint_on_support;

/// The frame every entity is drawn in.
pub const FRAME: &str = "spatula";

/// The JSON Schema of the channel's `foxglove.SceneUpdate` messages.
pub fn schema() -> Value {
    let number = json!({"type": "number"});
    let object = |props: &[(&str, Value)]| {
        let properties: serde_json::Map<String, Value> = props
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        let required: Vec<&str> = props.iter().map(|(k, _)| *k).collect();
        json!({"type": "object", "properties": properties, "required": required})
    };
    let xyz = object(&[
        ("x", number.clone()),
        ("y", number.clone()),
        ("z", number.clone()),
    ]);
    let time = object(&[
        ("sec", json!({"type": "integer", "minimum": 0})),
        (
            "nsec",
            json!({"type": "integer", "minimum": 0, "maximum": 999_999_999}),
        ),
    ]);
    let quaternion = object(&[
        ("x", number.clone()),
        ("y", number.clone()),
        ("z", number.clone()),
        ("w", number.clone()),
    ]);
    let unit = json!({"type": "number", "minimum": 0, "maximum": 1});
    let color = object(&[
        ("r", unit.clone()),
        ("g", unit.clone()),
        ("b", unit.clone()),
        ("a", unit),
    ]);
    let cube = object(&[
        (
            "pose",
            object(&[("position", xyz.clone()), ("orientation", quaternion)]),
        ),
        ("size", xyz),
        ("color", color),
    ]);
    let none = json!({"type": "array", "maxItems": 0});
    let entity = object(&[
        ("timestamp", time.clone()),
        ("frame_id", json!({"type": "string"})),
        ("id", json!({"type": "string"})),
        ("lifetime", time),
        ("frame_locked", json!({"type": "boolean"})),
        ("metadata", none.clone()),
        ("arrows", none.clone()),
        ("cubes", json!({"type": "array", "items": cube})),
        ("spheres", none.clone()),
        ("cylinders", none.clone()),
        ("lines", none.clone()),
        ("triangles", none.clone()),
        ("texts", none.clone()),
        ("models", none.clone()),
    ]);
    let mut s = object(&[
        ("deletions", none),
        ("entities", json!({"type": "array", "items": entity})),
    ]);
    s["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    s["title"] = json!("foxglove.SceneUpdate");
    s
}

type Rgba = [f64; 4];
const TABLE: Rgba = [0.6, 0.6, 0.6, 1.0];
const SEEN: Rgba = [0.2, 0.4, 0.9, 1.0];
const PLANNED: Rgba = [1.0, 0.6, 0.1, 0.6];
const TABLE_THICKNESS: f64 = 0.02;
const OBJECT_HEIGHT: f64 = 0.05;

/// What the scene shows so far.
#[derive(Clone, Debug)]
pub struct Scene {
    units_per_metre: f64,
    /// The bounded supports with their extent, by name.
    supports: BTreeMap<String, [i64; 4]>,
    /// The objects last seen on each support: name, rectangle.
    seen: BTreeMap<String, Vec<(String, [i64; 4])>>,
    /// The last plan's placements: object, rectangle.
    planned: Vec<(String, [i64; 4])>,
}

impl Scene {
    /// An empty scene of `program`'s supports.
    pub fn new(program: &Program, units_per_metre: f64) -> Scene {
        let supports = program
            .objects
            .iter()
            .filter_map(|o| {
                let id = program.object(&o.name)?;
                if !program.is_bounded_support(id) {
                    return None;
                }
                let extent = crate::serve::inputs::support_extent(program, id)?;
                Some((o.name.clone(), extent))
            })
            .collect();
        Scene {
            units_per_metre,
            supports,
            seen: BTreeMap::new(),
            planned: Vec::new(),
        }
    }

    /// The update `item` makes, if it changes the scene.
    pub fn update(&mut self, item: &Item) -> Option<Value> {
        match &item.what {
            What::Input {
                message: Received::Observation(o),
                refused: None,
                ..
            } => {
                let objects = o
                    .objects()
                    .iter()
                    .filter_map(|x| {
                        let rect = footprint_on_support(
                            x,
                            o.frame,
                            &o.support_in_robot,
                            self.units_per_metre,
                        )
                        .ok()?;
                        Some((x.name.to_string(), rect))
                    })
                    .collect();
                self.seen.insert(o.support.to_string(), objects);
            }
            What::Plan(p) => {
                self.planned = p
                    .actions()
                    .iter()
                    .filter(|a| a.has_placement == 1)
                    .map(|a| {
                        let object = a
                            .args()
                            .first()
                            .map_or_else(String::new, ToString::to_string);
                        (object, a.rect)
                    })
                    .collect();
            }
            _ => return None,
        }
        Some(self.message(item.t_ns))
    }

    /// The whole scene as one `foxglove.SceneUpdate`.
    fn message(&self, t_ns: u64) -> Value {
        let stamp = json!({"sec": t_ns / 1_000_000_000, "nsec": t_ns % 1_000_000_000});
        let entity = |id: &str, cubes: Vec<Value>| {
            json!({
                "timestamp": stamp, "frame_id": FRAME, "id": id,
                "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": [],
                "arrows": [], "cubes": cubes, "spheres": [], "cylinders": [], "lines": [],
                "triangles": [], "texts": [], "models": [],
            })
        };
        let mut entities = Vec::new();
        for (name, extent) in &self.supports {
            let mut cubes =
                vec![self.cube(*extent, -TABLE_THICKNESS / 2.0, TABLE_THICKNESS, TABLE)];
            for (_, rect) in self.seen.get(name).into_iter().flatten() {
                cubes.push(self.cube(*rect, OBJECT_HEIGHT / 2.0, OBJECT_HEIGHT, SEEN));
            }
            entities.push(entity(name, cubes));
        }
        let planned = self
            .planned
            .iter()
            .map(|(_, rect)| self.cube(*rect, OBJECT_HEIGHT / 2.0, OBJECT_HEIGHT * 1.1, PLANNED))
            .collect();
        entities.push(entity("plan", planned));
        json!({"deletions": [], "entities": entities})
    }

    /// A box over `rect` (domain units), centred at height `z`, `height` tall.
    fn cube(&self, rect: [i64; 4], z: f64, height: f64, [r, g, b, a]: Rgba) -> Value {
        let m = |v: i64| v as f64 / self.units_per_metre;
        let [x1, x2, y1, y2] = rect;
        json!({
            "pose": {
                "position": {"x": (m(x1) + m(x2)) / 2.0, "y": (m(y1) + m(y2)) / 2.0, "z": z},
                "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            },
            "size": {"x": m(x2 - x1), "y": m(y2 - y1), "z": height},
            "color": {"r": r, "g": g, "b": b, "a": a},
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schema_names_foxgloves_message_and_requires_its_parts() {
        let s = schema();
        assert_eq!(s["title"], "foxglove.SceneUpdate");
        assert_eq!(s["required"], json!(["deletions", "entities"]));
        let entity = &s["properties"]["entities"]["items"];
        assert!(entity["required"]
            .as_array()
            .is_some_and(|r| r.iter().any(|k| k == "frame_id")));
    }
}
