//! Foxglove's `foxglove.SceneUpdate` message: its JSON Schema and the part
//! of its types this crate writes and reads back.
//!
//! `foxglove/SceneUpdate.json` is Foxglove's own schema, copied unchanged
//! from <https://github.com/foxglove/schemas>, file
//! `schemas/jsonschema/SceneUpdate.json` at commit
//! `dd8b4f38df88908e05f3ddee18ffddfa5ef7a4cd` (2025-02-19; generated there
//! by foxglove-sdk; MIT licence, Copyright (c) Foxglove Technologies Inc).
//! It inlines every nested type (SceneEntity, the primitives, Pose,
//! Vector3, Quaternion, Color, Point3, time, duration), so it is the whole
//! schema record. The structs below mirror its field names exactly; the
//! test `tests/record_schema.rs` checks our messages against it.

use serde::{Deserialize, Serialize};

/// Schema name Foxglove's 3D panel recognises.
pub const SCENE_UPDATE_SCHEMA_NAME: &str = "foxglove.SceneUpdate";

/// Foxglove's JSON Schema text for `foxglove.SceneUpdate`.
pub const SCENE_UPDATE_SCHEMA: &str = include_str!("foxglove/SceneUpdate.json");

/// MCAP schema encoding of [`SCENE_UPDATE_SCHEMA`].
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// MCAP message encoding of every channel we write.
pub const MESSAGE_ENCODING: &str = "json";

/// Foxglove `time`: seconds and nanoseconds since an epoch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Timestamp {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds, 0..1e9.
    pub nsec: u32,
}

impl Timestamp {
    /// Splits nanoseconds into `{sec, nsec}`; `None` past the year 2106.
    pub fn from_ns(ns: u64) -> Option<Timestamp> {
        let sec = u32::try_from(ns / 1_000_000_000).ok()?;
        let nsec = u32::try_from(ns % 1_000_000_000).ok()?;
        Some(Timestamp { sec, nsec })
    }

    /// Back to nanoseconds.
    pub fn to_ns(self) -> u64 {
        u64::from(self.sec) * 1_000_000_000 + u64::from(self.nsec)
    }
}

/// Foxglove `duration`; we only ever write zero (entity lives until replaced).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, 0..1e9.
    pub nsec: u32,
}

/// Foxglove `Vector3` (also used for `Point3`, which has the same fields).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl Vector3 {
    /// From an `[x, y, z]` array.
    pub fn from_array(v: [f64; 3]) -> Vector3 {
        Vector3 {
            x: v[0],
            y: v[1],
            z: v[2],
        }
    }

    /// To an `[x, y, z]` array.
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

/// Foxglove `Quaternion` (x, y, z, w order of fields).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w (scalar part).
    pub w: f64,
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };
}

/// Foxglove `Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

/// Foxglove `Color`, components in 0..1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Opacity.
    pub a: f64,
}

/// Foxglove `KeyValuePair` (entity metadata).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// Foxglove `CubePrimitive`: a box of `size` centred at `pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CubePrimitive {
    /// Centre and orientation.
    pub pose: Pose,
    /// Edge lengths along the box's axes.
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// Foxglove `SpherePrimitive`: an ellipsoid of diameters `size`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpherePrimitive {
    /// Centre and orientation.
    pub pose: Pose,
    /// Diameters along each axis.
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// Foxglove `CylinderPrimitive`: axis along the pose's local z.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CylinderPrimitive {
    /// Centre and orientation (local z is the axis).
    pub pose: Pose,
    /// Bounding box: x, y diameters, z height.
    pub size: Vector3,
    /// Bottom face diameter as a fraction of the box (1 = cylinder).
    pub bottom_scale: f64,
    /// Top face diameter as a fraction of the box (1 = cylinder).
    pub top_scale: f64,
    /// Colour.
    pub color: Color,
}

/// Foxglove `SceneEntity`: a named group of primitives in one frame.
///
/// Primitive kinds this crate never writes are kept as raw JSON so files
/// from other tools still decode, and are written as empty arrays so every
/// field of the schema is present.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneEntity {
    /// Time the entity's state refers to.
    pub timestamp: Timestamp,
    /// Coordinate frame of all primitives.
    pub frame_id: String,
    /// Stable id: a later entity with the same id replaces this one.
    pub id: String,
    /// Zero: visible until replaced.
    pub lifetime: Duration,
    /// Whether the entity moves with its frame (false: fixed in world).
    pub frame_locked: bool,
    /// Free-form annotations.
    #[serde(default)]
    pub metadata: Vec<KeyValuePair>,
    /// Arrows (unused).
    #[serde(default)]
    pub arrows: Vec<serde_json::Value>,
    /// Boxes.
    #[serde(default)]
    pub cubes: Vec<CubePrimitive>,
    /// Spheres.
    #[serde(default)]
    pub spheres: Vec<SpherePrimitive>,
    /// Cylinders.
    #[serde(default)]
    pub cylinders: Vec<CylinderPrimitive>,
    /// Lines (unused).
    #[serde(default)]
    pub lines: Vec<serde_json::Value>,
    /// Triangle lists (unused).
    #[serde(default)]
    pub triangles: Vec<serde_json::Value>,
    /// Texts (unused).
    #[serde(default)]
    pub texts: Vec<serde_json::Value>,
    /// Meshes (unused).
    #[serde(default)]
    pub models: Vec<serde_json::Value>,
}

/// Foxglove `SceneUpdate`: entities to add or replace (and deletions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneUpdate {
    /// Deletions (we never delete: ids are stable and replaced each step).
    #[serde(default)]
    pub deletions: Vec<serde_json::Value>,
    /// Entities to add or replace.
    #[serde(default)]
    pub entities: Vec<SceneEntity>,
}
