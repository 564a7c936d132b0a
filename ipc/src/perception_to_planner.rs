//! Perception → planner: what is on a support, and where.
//!
//! Service `spatula/<robot>/observation` (see [`crate::services`]).

use iceoryx2::prelude::ZeroCopySend;

use crate::error::MessageError;
use crate::limits::MAX_OBJECTS;
use crate::name::Name;

/// Tolerance on a quaternion's norm.
pub const UNIT_TOLERANCE: f64 = 1e-6;

/// A rigid transform: translation in metres, rotation as a unit quaternion `x, y, z, w`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_Pose_v1")]
pub struct Pose {
    /// `x, y, z`, metres.
    pub translation: [f64; 3],
    /// Unit quaternion `x, y, z, w`.
    pub rotation: [f64; 4],
}

const _: () = assert!(core::mem::size_of::<Pose>() == 56);
const _: () = assert!(core::mem::align_of::<Pose>() == 8);

impl Pose {
    /// No translation, no rotation.
    pub const IDENTITY: Pose = Pose {
        translation: [0.0; 3],
        rotation: [0.0, 0.0, 0.0, 1.0],
    };

    /// A pose with translation `(x, y, z)` metres and a rotation of `yaw` radians about z.
    pub fn from_xyz_yaw(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
        let (s, c) = (yaw / 2.0).sin_cos();
        Pose {
            translation: [x, y, z],
            rotation: [0.0, 0.0, s, c],
        }
    }

    /// Whether every number is zero (a pose that was never filled in).
    pub fn is_zero(&self) -> bool {
        self.translation
            .iter()
            .chain(&self.rotation)
            .all(|&v| v == 0.0)
    }

    /// Checks the pose as element `index`: finite numbers, unit quaternion; faults name
    /// `translation_field` or `rotation_field`.
    pub(crate) fn check(
        &self,
        translation_field: &'static str,
        rotation_field: &'static str,
        index: usize,
    ) -> Result<(), MessageError> {
        if self.translation.iter().any(|v| !v.is_finite()) {
            return Err(MessageError::NotFinite {
                field: translation_field,
                index,
            });
        }
        if self.rotation.iter().any(|v| !v.is_finite()) {
            return Err(MessageError::NotFinite {
                field: rotation_field,
                index,
            });
        }
        let norm = self.rotation.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > UNIT_TOLERANCE {
            return Err(MessageError::NotUnitQuaternion {
                field: rotation_field,
                index,
                norm,
            });
        }
        Ok(())
    }

    /// Checks the pose on its own: finite numbers, unit quaternion (`field: "pose"`).
    ///
    /// # Errors
    /// [`MessageError::NotFinite`], [`MessageError::NotUnitQuaternion`].
    pub fn validate(&self) -> Result<(), MessageError> {
        self.check("pose.translation", "pose.rotation", 0)
    }
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

/// In which frame an [`Observation`]'s object poses are given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Frame {
    /// Poses are in the support's frame (its origin is the corner `(0, 0)` of the domain's
    /// rectangle space, x and y along its sides).
    Support = 0,
    /// Poses are in the robot frame; [`Observation::support_in_robot`] maps support to robot.
    Robot = 1,
}

impl Frame {
    /// The frame for a wire value.
    ///
    /// # Errors
    /// [`MessageError::BadEnum`] (`field: "frame"`).
    pub fn from_u32(value: u32) -> Result<Frame, MessageError> {
        match value {
            0 => Ok(Frame::Support),
            1 => Ok(Frame::Robot),
            _ => Err(MessageError::BadEnum {
                field: "frame",
                index: 0,
                value,
            }),
        }
    }
}

/// One object seen on the support.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_ObservedObject_v1")]
pub struct ObservedObject {
    /// The object's name (as in the domain, e.g. `fork1`).
    pub name: Name,
    /// Its concept (e.g. `Fork`).
    pub concept: Name,
    /// Its pose, in the frame the observation says.
    pub pose: Pose,
    /// Footprint width (along the object's x) and depth (along its y), metres.
    pub size: [f64; 2],
}

const _: () = assert!(core::mem::size_of::<ObservedObject>() == 136);
const _: () = assert!(core::mem::align_of::<ObservedObject>() == 8);

impl ObservedObject {
    /// An object of footprint `width × depth` metres at `pose`.
    pub fn new(name: Name, concept: Name, pose: Pose, width: f64, depth: f64) -> Self {
        ObservedObject {
            name,
            concept,
            pose,
            size: [width, depth],
        }
    }

    /// Checks the object as `objects[index]`.
    fn check(&self, index: usize) -> Result<(), MessageError> {
        self.name.check("objects.name", index, true)?;
        self.concept.check("objects.concept", index, true)?;
        self.pose
            .check("objects.pose.translation", "objects.pose.rotation", index)?;
        if self.size.iter().any(|v| !v.is_finite()) {
            return Err(MessageError::NotFinite {
                field: "objects.size",
                index,
            });
        }
        if self.size.iter().any(|&v| v < 0.0) {
            return Err(MessageError::Negative {
                field: "objects.size",
                index,
            });
        }
        Ok(())
    }
}

/// What perception saw on one support at one instant.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("spatula_Observation_v1")]
pub struct Observation {
    /// Domain fingerprint ([`crate::fingerprint::fingerprint`]).
    pub fingerprint: u64,
    /// Sequence number of the sending publisher: one more for every observation it sends (any
    /// start; wraps). The planner counts the gaps as observations lost in transport.
    pub seq: u64,
    /// Capture time, nanoseconds (sender's monotonic or wall clock, as the deployment agrees).
    pub capture_ns: u64,
    /// The support the objects stand on (e.g. `table1`).
    pub support: Name,
    /// [`Frame`] of the object poses: 0 = support frame, 1 = robot frame.
    pub frame: u32,
    /// How many entries of `objects` are used.
    pub n_objects: u32,
    /// The support's frame in the robot frame. Used to read the poses when `frame == 1`; also
    /// what the planner uses to express targets in the robot frame. All zero = unknown (allowed
    /// only when `frame == 0`).
    pub support_in_robot: Pose,
    /// The objects; entries past `n_objects` are ignored.
    pub objects: [ObservedObject; MAX_OBJECTS],
}

const _: () = assert!(core::mem::size_of::<Observation>() == 4472);
const _: () = assert!(core::mem::align_of::<Observation>() == 8);

impl Observation {
    /// An observation with no objects, poses in the support's frame, `support_in_robot`
    /// unknown (zero).
    pub fn new(fingerprint: u64, seq: u64, capture_ns: u64, support: Name) -> Self {
        let mut o: Observation = bytemuck::Zeroable::zeroed();
        o.fingerprint = fingerprint;
        o.seq = seq;
        o.capture_ns = capture_ns;
        o.support = support;
        o
    }

    /// The used objects (at most [`MAX_OBJECTS`] even if `n_objects` says more).
    pub fn objects(&self) -> &[ObservedObject] {
        let n = (self.n_objects as usize).min(MAX_OBJECTS);
        &self.objects[..n]
    }

    /// Appends an object.
    ///
    /// # Errors
    /// [`MessageError::TooMany`] when [`MAX_OBJECTS`] are already there.
    pub fn push(&mut self, object: ObservedObject) -> Result<(), MessageError> {
        let n = self.n_objects as usize;
        if n >= MAX_OBJECTS {
            return Err(MessageError::TooMany {
                field: "n_objects",
                index: 0,
                count: n as u64 + 1,
                max: MAX_OBJECTS,
            });
        }
        self.objects[n] = object;
        self.n_objects += 1;
        Ok(())
    }

    /// The frame of the object poses.
    ///
    /// # Errors
    /// [`MessageError::BadEnum`] for an unknown value.
    pub fn frame(&self) -> Result<Frame, MessageError> {
        Frame::from_u32(self.frame)
    }

    /// Checks the observation: fingerprint, `frame`, `n_objects`, the support's name,
    /// `support_in_robot` (when `frame == 1` or when it is not all zero), and for each used
    /// object its names (non-empty, distinct object names), pose (finite, unit quaternion) and
    /// size (finite, `>= 0`).
    ///
    /// # Errors
    /// The first fault found, as a [`MessageError`].
    pub fn validate(&self, expected_fingerprint: u64) -> Result<(), MessageError> {
        check_fingerprint(expected_fingerprint, self.fingerprint)?;
        let frame = self.frame()?;
        if self.n_objects as usize > MAX_OBJECTS {
            return Err(MessageError::TooMany {
                field: "n_objects",
                index: 0,
                count: self.n_objects.into(),
                max: MAX_OBJECTS,
            });
        }
        self.support.check("support", 0, true)?;
        if frame == Frame::Robot || !self.support_in_robot.is_zero() {
            self.support_in_robot.check(
                "support_in_robot.translation",
                "support_in_robot.rotation",
                0,
            )?;
        }
        let objects = self.objects();
        for (i, o) in objects.iter().enumerate() {
            o.check(i)?;
            if objects[..i].iter().any(|p| p.name == o.name) {
                return Err(MessageError::DuplicateName {
                    field: "objects.name",
                    index: i,
                });
            }
        }
        Ok(())
    }
}

/// [`MessageError::WrongFingerprint`] unless they are equal.
pub(crate) fn check_fingerprint(expected: u64, found: u64) -> Result<(), MessageError> {
    if expected == found {
        Ok(())
    } else {
        Err(MessageError::WrongFingerprint { expected, found })
    }
}
