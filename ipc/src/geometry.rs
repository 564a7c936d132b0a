//! From observed poses (metres, quaternions) to the planner's integer rectangles on a support,
//! and back to robot-frame targets.
//!
//! The support's frame has its origin at the corner `(0, 0)` of the domain's rectangle space,
//! x and y along the support's sides, z up; domain coordinates are that frame's x and y times
//! `units_per_metre` (100 for a domain in centimetres).

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::error::MessageError;
use crate::perception_to_planner::{Frame, ObservedObject, Pose};

/// Largest coordinate magnitude, in domain units, that converts exactly (2^53).
const MAX_UNITS: f64 = 9_007_199_254_740_992.0;

impl Pose {
    /// The pose as an isometry (the quaternion is renormalised).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.translation;
        let [qx, qy, qz, qw] = self.rotation;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz)),
        )
    }

    /// The pose of an isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Pose {
        let t = iso.translation.vector;
        let q = iso.rotation.quaternion();
        Pose {
            translation: [t.x, t.y, t.z],
            rotation: [q.i, q.j, q.k, q.w],
        }
    }
}

fn check_scale(units_per_metre: f64) -> Result<(), MessageError> {
    if !units_per_metre.is_finite() {
        return Err(MessageError::NotFinite {
            field: "units_per_metre",
            index: 0,
        });
    }
    if units_per_metre <= 0.0 {
        return Err(MessageError::NotPositive {
            field: "units_per_metre",
            value: units_per_metre,
        });
    }
    Ok(())
}

fn to_units(value: f64, round: fn(f64) -> f64, field: &'static str) -> Result<i64, MessageError> {
    let r = round(value);
    if !r.is_finite() || r.abs() > MAX_UNITS {
        return Err(MessageError::Unrepresentable { field, value });
    }
    Ok(r as i64)
}

/// The axis-aligned footprint `[x1, x2, y1, y2]` of `obj` on its support, in domain units.
///
/// The object's `size[0] × size[1]` rectangle, centred on its pose and turned with it, is
/// projected onto the support's plane; its bounding box is scaled by `units_per_metre` and
/// rounded to the nearest unit. (Not outwards: a sensor's noise of a fraction of a unit would
/// then grow every object by a unit, past the `size` the knowledge gives its concept.) With `frame == 1` the
/// object's pose is in the robot frame and `support_in_robot` maps the support's frame to it;
/// with `frame == 0` the pose is already in the support's frame and `support_in_robot` is not
/// used.
///
/// # Errors
/// [`MessageError::BadEnum`] for another `frame`; [`MessageError::NotFinite`],
/// [`MessageError::NotUnitQuaternion`] or [`MessageError::Negative`] for a bad pose or size
/// (`index: 0`); [`MessageError::NotPositive`] / [`MessageError::NotFinite`] for a bad
/// `units_per_metre`; [`MessageError::Unrepresentable`] for a corner beyond ±2^53 units.
pub fn footprint_on_support(
    obj: &ObservedObject,
    frame: u32,
    support_in_robot: &Pose,
    units_per_metre: f64,
) -> Result<[i64; 4], MessageError> {
    check_scale(units_per_metre)?;
    obj.pose
        .check("objects.pose.translation", "objects.pose.rotation", 0)?;
    if obj.size.iter().any(|v| !v.is_finite()) {
        return Err(MessageError::NotFinite {
            field: "objects.size",
            index: 0,
        });
    }
    if obj.size.iter().any(|&v| v < 0.0) {
        return Err(MessageError::Negative {
            field: "objects.size",
            index: 0,
        });
    }
    let in_support = match Frame::from_u32(frame)? {
        Frame::Support => obj.pose.to_isometry(),
        Frame::Robot => {
            support_in_robot.check(
                "support_in_robot.translation",
                "support_in_robot.rotation",
                0,
            )?;
            support_in_robot.to_isometry().inverse() * obj.pose.to_isometry()
        }
    };
    let (hw, hd) = (obj.size[0] / 2.0, obj.size[1] / 2.0);
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        let p = in_support * Point3::new(sx * hw, sy * hd, 0.0);
        for (k, v) in [p.x, p.y].into_iter().enumerate() {
            let u = v * units_per_metre;
            lo[k] = lo[k].min(u);
            hi[k] = hi[k].max(u);
        }
    }
    Ok([
        to_units(lo[0], f64::round, "footprint.x1")?,
        to_units(hi[0], f64::round, "footprint.x2")?,
        to_units(lo[1], f64::round, "footprint.y1")?,
        to_units(hi[1], f64::round, "footprint.y2")?,
    ])
}

/// The centre of `rect` (`[x1, x2, y1, y2]`, domain units, on the support's plane z = 0) as a
/// pose in the robot frame, oriented as the support.
///
/// `units_per_metre` must be positive and finite (as for [`footprint_on_support`]); otherwise
/// the pose is not finite and [`PlanMessage::validate`](crate::planner_to_control::PlanMessage::validate)
/// refuses it.
pub fn rect_centre_in_robot(rect: [i64; 4], support_in_robot: &Pose, units_per_metre: f64) -> Pose {
    let [x1, x2, y1, y2] = rect.map(|v| v as f64);
    let centre = Vector3::new(
        (x1 + x2) / 2.0 / units_per_metre,
        (y1 + y2) / 2.0 / units_per_metre,
        0.0,
    );
    let in_support = Isometry3::from_parts(Translation3::from(centre), UnitQuaternion::identity());
    Pose::from_isometry(&(support_in_robot.to_isometry() * in_support))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::name::Name;
    use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    fn obj(pose: Pose, w: f64, d: f64) -> ObservedObject {
        ObservedObject::new(
            Name::new("fork1").unwrap(),
            Name::new("fork").unwrap(),
            pose,
            w,
            d,
        )
    }

    const CM: f64 = 100.0;

    #[test]
    fn unrotated_in_support_frame() {
        // 4 cm x 16 cm fork centred at (42, 18) cm
        let o = obj(Pose::from_xyz_yaw(0.42, 0.18, 0.0, 0.0), 0.04, 0.16);
        assert_eq!(
            footprint_on_support(&o, 0, &Pose::IDENTITY, CM).unwrap(),
            [40, 44, 10, 26]
        );
    }

    #[test]
    fn yaw_90_swaps_width_and_depth() {
        let o = obj(Pose::from_xyz_yaw(0.42, 0.18, 0.0, FRAC_PI_2), 0.04, 0.16);
        assert_eq!(
            footprint_on_support(&o, 0, &Pose::IDENTITY, CM).unwrap(),
            [34, 50, 16, 20]
        );
        // 180° gives back the same box, -90° the swapped one
        let o = obj(Pose::from_xyz_yaw(0.42, 0.18, 0.0, PI), 0.04, 0.16);
        assert_eq!(
            footprint_on_support(&o, 0, &Pose::IDENTITY, CM).unwrap(),
            [40, 44, 10, 26]
        );
        let o = obj(Pose::from_xyz_yaw(0.42, 0.18, 0.0, -FRAC_PI_2), 0.04, 0.16);
        assert_eq!(
            footprint_on_support(&o, 0, &Pose::IDENTITY, CM).unwrap(),
            [34, 50, 16, 20]
        );
    }

    #[test]
    fn yaw_45_grows_the_box() {
        // a 10 x 10 cm square turned 45°: half-diagonal 5√2 ≈ 7.07 cm → 7 to the nearest unit
        let o = obj(Pose::from_xyz_yaw(0.30, 0.30, 0.0, FRAC_PI_4), 0.10, 0.10);
        assert_eq!(
            footprint_on_support(&o, 0, &Pose::IDENTITY, CM).unwrap(),
            [23, 37, 23, 37]
        );
    }

    #[test]
    fn non_integer_corners_round_to_the_nearest_unit() {
        let o = obj(Pose::from_xyz_yaw(0.105, 0.2, 0.0, 0.0), 0.05, 0.05);
        // x in [8.0, 13.0]; y in [17.5, 22.5] → halves round away from zero: [18, 23]
        assert_eq!(
            footprint_on_support(&o, 0, &Pose::IDENTITY, CM).unwrap(),
            [8, 13, 18, 23]
        );
    }

    #[test]
    fn sensor_noise_below_half_a_unit_does_not_grow_an_object() {
        // a 4 x 16 cm fork seen 1.5 mm off: the footprint stays 4 x 16
        let o = obj(Pose::from_xyz_yaw(0.2615, 0.1785, 0.0, 0.0), 0.04, 0.16);
        let r = footprint_on_support(&o, 0, &Pose::IDENTITY, CM).unwrap();
        assert_eq!((r[1] - r[0], r[3] - r[2]), (4, 16));
    }

    #[test]
    fn robot_frame_with_translated_support() {
        // support origin 1 m ahead, 0.5 m left of the robot, 0.7 m up, not rotated
        let support = Pose::from_xyz_yaw(1.0, 0.5, 0.7, 0.0);
        let o = obj(Pose::from_xyz_yaw(1.42, 0.68, 0.72, 0.0), 0.04, 0.16);
        assert_eq!(
            footprint_on_support(&o, 1, &support, CM).unwrap(),
            [40, 44, 10, 26]
        );
        // with frame 0 the same pose is read as support coordinates
        assert_eq!(
            footprint_on_support(&o, 0, &support, CM).unwrap(),
            [140, 144, 60, 76]
        );
    }

    #[test]
    fn robot_frame_with_rotated_support() {
        // support turned 90° in the robot frame: support x = robot y, support y = -robot x
        let support = Pose::from_xyz_yaw(2.0, 0.0, 0.0, FRAC_PI_2);
        // object at support (0.42, 0.18), yaw 0 in the support's frame → yaw 90° in the robot's
        let in_robot =
            support.to_isometry() * Pose::from_xyz_yaw(0.42, 0.18, 0.0, 0.0).to_isometry();
        let o = obj(Pose::from_isometry(&in_robot), 0.04, 0.16);
        assert_eq!(
            footprint_on_support(&o, 1, &support, CM).unwrap(),
            [40, 44, 10, 26]
        );
        assert!((o.pose.translation[0] - (2.0 - 0.18)).abs() < 1e-12);
        assert!((o.pose.translation[1] - 0.42).abs() < 1e-12);
    }

    #[test]
    fn tilted_object_projects() {
        // a 10 cm square rolled 90° about its x: its depth stands up, footprint 10 x 0
        let s = FRAC_PI_4.sin();
        let pose = Pose {
            translation: [0.5, 0.5, 0.0],
            rotation: [s, 0.0, 0.0, s],
        };
        let o = obj(pose, 0.10, 0.10);
        assert_eq!(
            footprint_on_support(&o, 0, &Pose::IDENTITY, CM).unwrap(),
            [45, 55, 50, 50]
        );
    }

    #[test]
    fn centre_round_trip() {
        let support = Pose::from_xyz_yaw(1.0, -0.25, 0.7, 0.3);
        let rect = [40, 44, 10, 26];
        let target = rect_centre_in_robot(rect, &support, CM);
        target.validate().unwrap();
        // an object of the rect's size at that target, in the robot frame, lands on rect
        let mut pose = target;
        pose.rotation = support.rotation;
        let o = obj(pose, 0.04, 0.16);
        assert_eq!(footprint_on_support(&o, 1, &support, CM).unwrap(), rect);
        // and back to the support frame: the centre (42, 18) cm at z 0
        let back = support.to_isometry().inverse() * target.to_isometry();
        let t = back.translation.vector;
        assert!((t.x - 0.42).abs() < 1e-12 && (t.y - 0.18).abs() < 1e-12 && t.z.abs() < 1e-12);
        assert!(back.rotation.angle() < 1e-12);
    }

    #[test]
    fn isometry_round_trip() {
        let p = Pose::from_xyz_yaw(0.1, 0.2, 0.3, 1.0);
        let q = Pose::from_isometry(&p.to_isometry());
        for k in 0..3 {
            assert!((p.translation[k] - q.translation[k]).abs() < 1e-15);
        }
        for k in 0..4 {
            assert!((p.rotation[k] - q.rotation[k]).abs() < 1e-15);
        }
    }

    #[test]
    fn faults() {
        let good = obj(Pose::from_xyz_yaw(0.4, 0.2, 0.0, 0.0), 0.04, 0.16);
        assert!(matches!(
            footprint_on_support(&good, 2, &Pose::IDENTITY, CM),
            Err(MessageError::BadEnum {
                field: "frame",
                value: 2,
                ..
            })
        ));
        assert!(matches!(
            footprint_on_support(&good, 0, &Pose::IDENTITY, 0.0),
            Err(MessageError::NotPositive { .. })
        ));
        assert!(matches!(
            footprint_on_support(&good, 0, &Pose::IDENTITY, f64::NAN),
            Err(MessageError::NotFinite {
                field: "units_per_metre",
                ..
            })
        ));
        // frame 1 needs a valid support pose
        assert!(matches!(
            footprint_on_support(&good, 1, &bytemuck::Zeroable::zeroed(), CM),
            Err(MessageError::NotUnitQuaternion {
                field: "support_in_robot.rotation",
                ..
            })
        ));
        let mut bad = good;
        bad.pose.translation[1] = f64::INFINITY;
        assert!(matches!(
            footprint_on_support(&bad, 0, &Pose::IDENTITY, CM),
            Err(MessageError::NotFinite {
                field: "objects.pose.translation",
                ..
            })
        ));
        let mut bad = good;
        bad.size[0] = -0.1;
        assert!(matches!(
            footprint_on_support(&bad, 0, &Pose::IDENTITY, CM),
            Err(MessageError::Negative { .. })
        ));
        let mut far = good;
        far.pose.translation[0] = 1e20;
        assert!(matches!(
            footprint_on_support(&far, 0, &Pose::IDENTITY, CM),
            Err(MessageError::Unrepresentable { .. })
        ));
    }
}
