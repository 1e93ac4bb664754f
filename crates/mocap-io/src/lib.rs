//! # mocap-io: BVH in and out, skeletons, clips and forward kinematics
//!
//! The foundation of stepwise. Map of the crate:
//!
//! - [`bvh`]: the BVH reader ([`bvh::read_file`]: never panics, errors name
//!   file and line) and writer ([`bvh::write_file`]: atomic, bit-exact).
//! - [`skeleton`]: [`Skeleton`], joints in depth-first file order with
//!   parent, rest offset and [`Channel`]s, plus [`EndSite`]s.
//! - [`clip`]: [`Clip`], a skeleton, a frame time and per-frame local
//!   translations and rotations; resampling and unit scaling.
//! - [`error`]: [`BvhError`], [`SyntaxError`] and the reader's [`Warning`]s.
//! - [`euler`]: Euler channels ↔ quaternions for every channel order.
//! - [`fk`]: forward kinematics of one frame ([`Pose`]) or a whole clip
//!   ([`fk::ClipPositions`]).
//! - [`feet`]: which joints are the ankles and toes ([`FootJoints`],
//!   [`feet::FootMapping`]).
//! - [`units`]: length-unit ([`LengthUnit`]) and up-axis detection.
//! - [`gltf`]: glTF 2.0 export ([`gltf::write_file`], `.gltf` or `.glb`).
//! - [`summary`]: the clip report behind `stepwise inspect`.
//! - [`geometry`]: the yaw convention (0° = +Z, 90° = +X), angle wrapping
//!   and the smoothstep ease every stage shares.
//! - [`atomic`]: write-to-temporary-then-rename, used by every output.
//! - [`data`]: where the capture data is found ([`data::MocapRoots`]: the
//!   folders of `--mocap`, `$STEPWISE_MOCAP`, or `../shared/mocap` and
//!   `../shared/mocap-extra`; a clip's relative path resolved against them).
//!
//! Conventions: all math is `f64` glam (`DVec3`, `DQuat`). A clip is in its
//! file's units and axes; [`Clip::scale_lengths`] with
//! [`LengthUnit::metres_per_unit`] gives metres, which everything downstream
//! of this crate uses (Y up).

#![warn(missing_docs)]

pub mod atomic;
pub mod bvh;
pub mod clip;
pub mod data;
pub mod error;
pub mod euler;
pub mod feet;
pub mod fk;
pub mod geometry;
pub mod gltf;
pub mod skeleton;
pub mod summary;
pub mod units;

pub use clip::{Clip, ClipError};
pub use error::{BvhError, SyntaxError, Warning, WarningKind};
pub use feet::{Foot, FootJoints, Side, ToePoint};
pub use fk::Pose;
pub use skeleton::{Axis, Channel, EndSite, Joint, Skeleton};
pub use units::LengthUnit;
