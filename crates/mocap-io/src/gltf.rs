//! glTF 2.0 export of a [`Clip`]: the skeleton as a node tree with a skin and
//! the motion as one animation, so that Blender, Godot, Unity, Unreal and
//! three.js import an armature with its action even without a mesh.
//!
//! What is written:
//!
//! - **Nodes.** Node `j` is joint `j` (same name, same depth-first order,
//!   the BVH hierarchy as `children`), its rest `translation` the joint's
//!   OFFSET, its rest rotation the identity. With [`GltfOptions::end_sites`]
//!   (the default) every End Site becomes a leaf node named `<parent>_end`
//!   (`_end2`, … when taken) after the joints, so importers get bone tips.
//!   The scene holds the root node.
//! - **Skin.** One skin listing every node above (joints, then end sites),
//!   `skeleton` the root, and their inverse bind matrices: the inverse of
//!   each node's world transform in the rest pose of the OFFSETs (a pure
//!   translation). There is no mesh, so no node refers to the skin (the spec
//!   allows `node.skin` only with a mesh); the Khronos validator reports it
//!   as `UNUSED_OBJECT`, an information, not an error.
//! - **Animation.** One animation: a `rotation` channel for every joint and
//!   a `translation` channel for the root and every joint whose translation
//!   leaves its OFFSET in some frame (position channels that replace the
//!   OFFSET, as the BVH reader does; `all_translations` writes one for every
//!   joint). `LINEAR` interpolation (slerp for rotations), key `i` at
//!   `i × frame_time` seconds, one shared input accessor with the `min` and
//!   `max` the spec requires. Quaternions are unit length in `f32` and
//!   sign-continuous from frame to frame, so interpolation takes the short
//!   way. A clip without frames has no animation.
//! - **Numbers.** Lengths are the clip's units (the composer writes metres,
//!   which is what glTF means); node rest translations are JSON doubles, the
//!   buffer is little-endian `f32`. World positions from the file match
//!   [`crate::fk`] to about `1e-6` relative.
//! - **Containers** ([`Container`], chosen by extension in [`write_file`]):
//!   `.gltf` is the JSON with the buffer embedded as a base64 data URI (one
//!   self-contained file); `.glb` is the binary container (12-byte header,
//!   a JSON chunk padded with spaces, a BIN chunk padded with zeros, every
//!   length a multiple of 4). Files are written atomically
//!   ([`crate::atomic`]).
//!
//! Every buffer view is 4-byte aligned and holds one accessor, without
//! `byteStride` (the spec forbids it for animation and skin data).

use crate::atomic::write_atomic;
use crate::clip::Clip;
use crate::skeleton::Skeleton;
use glam::{DQuat, DVec3};
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};

/// How the glTF is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    /// `.gltf`: JSON, the binary buffer embedded as a base64 data URI.
    Gltf,
    /// `.glb`: the binary container, JSON chunk then BIN chunk.
    Glb,
}

impl Container {
    /// The container a path's extension names (`.gltf` or `.glb`, any case).
    pub fn from_path(path: &Path) -> Option<Container> {
        let ext = path.extension()?.to_str()?;
        if ext.eq_ignore_ascii_case("gltf") {
            Some(Container::Gltf)
        } else if ext.eq_ignore_ascii_case("glb") {
            Some(Container::Glb)
        } else {
            None
        }
    }
}

/// What to write besides the joints and their motion.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GltfOptions {
    /// End Sites as leaf nodes named `<parent>_end` that are also skin
    /// joints, so importers have bone tips. Default: true.
    pub end_sites: bool,
    /// A translation channel for every joint, not only the root and the
    /// joints whose translation varies. Default: false.
    pub all_translations: bool,
    /// The animation's name (Blender calls the action after it). Default:
    /// `"animation"`.
    pub animation_name: String,
}

impl Default for GltfOptions {
    fn default() -> Self {
        GltfOptions {
            end_sites: true,
            all_translations: false,
            animation_name: "animation".into(),
        }
    }
}

/// Why a clip could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    /// The output path ends in neither `.gltf` nor `.glb`.
    #[error("{}: the output must be a .gltf or .glb file", path.display())]
    UnknownExtension {
        /// The output path.
        path: PathBuf,
    },
    /// A value that becomes infinite as an `f32`.
    #[error("{what} does not fit a 32-bit float")]
    OutOfRange {
        /// Which value, in words.
        what: String,
    },
    /// Two key times that are equal in `f32`, so the keys would not increase.
    #[error(
        "frame {frame}: its time is not after the previous frame's in 32-bit floats \
         (frame time {frame_time} s); resample the clip"
    )]
    Times {
        /// The first frame whose time does not increase.
        frame: usize,
        /// The clip's frame time in seconds.
        frame_time: f64,
    },
    /// The GLB file would be 4 GiB or more.
    #[error("the glTF data is {bytes} bytes, more than a GLB file can hold (4 GiB)")]
    TooLarge {
        /// The GLB's total size in bytes.
        bytes: usize,
    },
    /// The JSON could not be serialised.
    #[error("cannot encode the glTF JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// The file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The output path.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// The glTF JSON and its binary buffer. In the JSON, buffer 0 has no `uri`,
/// as in a GLB file: [`glb`] packs the two as they are, and
/// [`to_bytes`] with [`Container::Gltf`] embeds the buffer instead.
pub fn to_gltf(clip: &Clip, options: &GltfOptions) -> Result<(String, Vec<u8>), GltfError> {
    let (doc, bin) = build(clip, options)?;
    Ok((serde_json::to_string(&doc)?, bin))
}

/// The bytes of a `.gltf` (JSON with the buffer as a data URI) or `.glb` file.
pub fn to_bytes(
    clip: &Clip,
    container: Container,
    options: &GltfOptions,
) -> Result<Vec<u8>, GltfError> {
    let (mut doc, bin) = build(clip, options)?;
    match container {
        Container::Glb => glb(&serde_json::to_string(&doc)?, &bin),
        Container::Gltf => {
            if let Some(buffer) = doc.pointer_mut("/buffers/0").and_then(Value::as_object_mut) {
                let uri = format!("{DATA_URI_PREFIX}{}", base64(&bin));
                buffer.insert("uri".into(), Value::String(uri));
            }
            Ok(serde_json::to_vec(&doc)?)
        }
    }
}

/// Writes `clip` as glTF to `path`, `.gltf` or `.glb` by its extension, with
/// the default options. Atomic: a failure leaves any previous file intact.
pub fn write_file(clip: &Clip, path: impl AsRef<Path>) -> Result<(), GltfError> {
    write_file_with(clip, path, &GltfOptions::default())
}

/// [`write_file`] with explicit options.
pub fn write_file_with(
    clip: &Clip,
    path: impl AsRef<Path>,
    options: &GltfOptions,
) -> Result<(), GltfError> {
    let path = path.as_ref();
    let container = Container::from_path(path).ok_or_else(|| GltfError::UnknownExtension {
        path: path.to_path_buf(),
    })?;
    let bytes = to_bytes(clip, container, options)?;
    write_atomic(path, &bytes).map_err(|source| GltfError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The media type the spec names for embedded buffers.
pub(crate) const DATA_URI_PREFIX: &str = "data:application/octet-stream;base64,";

const GLB_MAGIC: &[u8; 4] = b"glTF";
const GLB_VERSION: u32 = 2;
const CHUNK_JSON: &[u8; 4] = b"JSON";
const CHUNK_BIN: &[u8; 4] = b"BIN\0";

/// Packs glTF JSON (whose buffer 0 has no `uri`) and its binary buffer into
/// a GLB container: header (magic `glTF`, version 2, total length), the JSON
/// chunk padded with spaces, the BIN chunk (left out when `bin` is empty)
/// padded with zeros; all little-endian, every chunk a multiple of 4 bytes.
pub fn glb(json: &str, bin: &[u8]) -> Result<Vec<u8>, GltfError> {
    let json_len = json.len().next_multiple_of(4);
    let bin_len = bin.len().next_multiple_of(4);
    let total = 12 + 8 + json_len + if bin.is_empty() { 0 } else { 8 + bin_len };
    let too_large = || GltfError::TooLarge { bytes: total };
    let total32 = u32::try_from(total).map_err(|_| too_large())?;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&GLB_VERSION.to_le_bytes());
    out.extend_from_slice(&total32.to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(CHUNK_JSON);
    out.extend_from_slice(json.as_bytes());
    out.resize(20 + json_len, b' ');
    if !bin.is_empty() {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(CHUNK_BIN);
        out.extend_from_slice(bin);
        out.resize(total, 0);
    }
    Ok(out)
}

/// Standard base64 (RFC 4648, with `=` padding).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

const FLOAT: u32 = 5126;

/// The binary buffer and the accessors laid out in it, one buffer view each.
#[derive(Default)]
struct Buffer {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Buffer {
    /// Appends `values` (`count` elements of `kind`) as a new buffer view and
    /// accessor; returns the accessor's index.
    fn push(
        &mut self,
        values: &[f32],
        count: usize,
        kind: &str,
        extra: Map<String, Value>,
    ) -> usize {
        // Every value is 4 bytes, so every view starts 4-byte aligned.
        let offset = self.bin.len();
        for v in values {
            self.bin.extend_from_slice(&v.to_le_bytes());
        }
        let view = self.views.len();
        self.views.push(json!({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": values.len() * 4,
        }));
        let mut accessor = Map::new();
        accessor.insert("bufferView".into(), json!(view));
        accessor.insert("componentType".into(), json!(FLOAT));
        accessor.insert("count".into(), json!(count));
        accessor.insert("type".into(), json!(kind));
        accessor.extend(extra);
        self.accessors.push(Value::Object(accessor));
        self.accessors.len() - 1
    }
}

fn to_f32(v: f64, what: impl FnOnce() -> String) -> Result<f32, GltfError> {
    let f = v as f32;
    if f.is_finite() {
        Ok(f)
    } else {
        Err(GltfError::OutOfRange { what: what() })
    }
}

fn vec3_f32(v: DVec3, what: impl Fn() -> String) -> Result<[f32; 3], GltfError> {
    Ok([
        to_f32(v.x, &what)?,
        to_f32(v.y, &what)?,
        to_f32(v.z, &what)?,
    ])
}

/// Names of the end-site nodes: `<parent>_end`, then `_end2`, `_end3`, …
/// when the name is already used by a joint or an earlier end site.
fn end_site_names(skeleton: &Skeleton) -> Vec<String> {
    let mut used: std::collections::HashSet<String> =
        skeleton.joints().iter().map(|j| j.name.clone()).collect();
    skeleton
        .end_sites()
        .iter()
        .map(|site| {
            let base = format!("{}_end", skeleton.joints()[site.parent].name);
            let mut name = base.clone();
            let mut k = 2;
            while used.contains(&name) {
                name = format!("{base}{k}");
                k += 1;
            }
            used.insert(name.clone());
            name
        })
        .collect()
}

fn build(clip: &Clip, options: &GltfOptions) -> Result<(Value, Vec<u8>), GltfError> {
    let skeleton = clip.skeleton();
    let joints = skeleton.joints();
    let n = joints.len();
    let sites: &[crate::skeleton::EndSite] = if options.end_sites {
        skeleton.end_sites()
    } else {
        &[]
    };
    let frames = clip.frame_count();

    // Nodes: joints in file order, then end sites.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (j, joint) in joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p].push(j);
        }
    }
    for (e, site) in sites.iter().enumerate() {
        children[site.parent].push(n + e);
    }
    let mut nodes = Vec::with_capacity(n + sites.len());
    let mut rest_world = Vec::with_capacity(n + sites.len());
    for (j, joint) in joints.iter().enumerate() {
        let mut node = Map::new();
        node.insert("name".into(), json!(joint.name));
        if !children[j].is_empty() {
            node.insert("children".into(), json!(children[j]));
        }
        let o = joint.offset;
        vec3_f32(o, || format!("the OFFSET of joint `{}`", joint.name))?;
        node.insert("translation".into(), json!([o.x, o.y, o.z]));
        nodes.push(Value::Object(node));
        let parent = joint.parent.map_or(DVec3::ZERO, |p| rest_world[p]);
        rest_world.push(parent + o);
    }
    let names = if options.end_sites {
        end_site_names(skeleton)
    } else {
        Vec::new()
    };
    for (site, name) in sites.iter().zip(&names) {
        let o = site.offset;
        vec3_f32(o, || format!("the End Site offset `{name}`"))?;
        nodes.push(json!({"name": name, "translation": [o.x, o.y, o.z]}));
        rest_world.push(rest_world[site.parent] + o);
    }

    let mut buffer = Buffer::default();

    // Inverse bind matrices (column-major): the rest pose has identity
    // rotations, so each is the translation by minus the rest position.
    let mut ibm = Vec::with_capacity(16 * rest_world.len());
    for (i, p) in rest_world.iter().enumerate() {
        let what = || format!("the rest position of node {i}");
        let [x, y, z] = vec3_f32(-*p, what)?;
        ibm.extend_from_slice(&[
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, x, y, z, 1.0,
        ]);
    }
    let ibm_accessor = buffer.push(&ibm, rest_world.len(), "MAT4", Map::new());
    let skin_joints: Vec<usize> = (0..rest_world.len()).collect();

    let mut doc = json!({
        "asset": {
            "version": "2.0",
            "generator": concat!("stepwise mocap-io ", env!("CARGO_PKG_VERSION")),
        },
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "skins": [{
            "name": "skeleton",
            "inverseBindMatrices": ibm_accessor,
            "skeleton": 0,
            "joints": skin_joints,
        }],
    });

    if frames > 0 {
        let animation = animation(clip, options, &mut buffer)?;
        doc["animations"] = json!([animation]);
    }
    doc["buffers"] = json!([{"byteLength": buffer.bin.len()}]);
    doc["bufferViews"] = Value::Array(buffer.views);
    doc["accessors"] = Value::Array(buffer.accessors);
    Ok((doc, buffer.bin))
}

fn animation(clip: &Clip, options: &GltfOptions, buffer: &mut Buffer) -> Result<Value, GltfError> {
    let skeleton = clip.skeleton();
    let joints = skeleton.joints();
    let frames = clip.frame_count();
    let frame_time = clip.frame_time();

    let mut times = Vec::with_capacity(frames);
    for f in 0..frames {
        let t = to_f32(f as f64 * frame_time, || format!("the time of frame {f}"))?;
        if times.last().is_some_and(|&last| t <= last) {
            return Err(GltfError::Times {
                frame: f,
                frame_time,
            });
        }
        times.push(t);
    }
    // The spec requires min and max on animation inputs; they are the f32
    // values themselves, written exactly as doubles.
    let mut time_bounds = Map::new();
    time_bounds.insert("min".into(), json!([f64::from(times[0])]));
    time_bounds.insert("max".into(), json!([f64::from(times[frames - 1])]));
    let input = buffer.push(&times, frames, "SCALAR", time_bounds);

    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let mut add = |output: usize, node: usize, path: &str| {
        channels.push(json!({
            "sampler": samplers.len(),
            "target": {"node": node, "path": path},
        }));
        samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
    };

    let mut values: Vec<f32> = Vec::with_capacity(4 * frames);
    for (j, joint) in joints.iter().enumerate() {
        // Translations: the root always, others when they leave the OFFSET.
        values.clear();
        let offset = vec3_f32(joint.offset, String::new)?;
        let mut varies = j == 0 || options.all_translations;
        for f in 0..frames {
            let t = clip.frame_translations(f)[j];
            let t = vec3_f32(t, || {
                format!("frame {f}, joint `{}`: translation", joint.name)
            })?;
            varies |= t != offset;
            values.extend_from_slice(&t);
        }
        if varies {
            let output = buffer.push(&values, frames, "VEC3", Map::new());
            add(output, j, "translation");
        }

        // Rotations: unit length in f32, each on the side of the previous.
        values.clear();
        let mut previous = DQuat::IDENTITY;
        for f in 0..frames {
            let mut q = clip.frame_rotations(f)[j].normalize();
            if f > 0 && q.dot(previous) < 0.0 {
                q = -q;
            }
            previous = q;
            let v = [q.x as f32, q.y as f32, q.z as f32, q.w as f32];
            let len = v.iter().map(|c| c * c).sum::<f32>().sqrt();
            values.extend(v.iter().map(|c| c / len));
        }
        let output = buffer.push(&values, frames, "VEC4", Map::new());
        add(output, j, "rotation");
    }
    Ok(json!({
        "name": options.animation_name,
        "samplers": samplers,
        "channels": channels,
    }))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // test code

    use super::*;
    use crate::fk::ClipPositions;
    use crate::skeleton::{Channel, EndSite, Joint};
    use glam::DMat4;

    fn clip() -> Clip {
        let rot = vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
        let mut pos_rot = vec![Channel::Xposition, Channel::Yposition, Channel::Zposition];
        pos_rot.extend(&rot);
        let joints = vec![
            Joint {
                name: "Hips".into(),
                parent: None,
                offset: DVec3::new(0.0, 0.9, 0.0),
                channels: pos_rot.clone(),
            },
            Joint {
                name: "LeftUpLeg".into(),
                parent: Some(0),
                offset: DVec3::new(0.1, -0.05, 0.0),
                channels: rot.clone(),
            },
            Joint {
                name: "LeftLeg".into(),
                parent: Some(1),
                offset: DVec3::new(0.0, -0.4, 0.0),
                // A non-root joint with position channels.
                channels: pos_rot.clone(),
            },
            Joint {
                name: "Spine".into(),
                parent: Some(0),
                offset: DVec3::new(0.0, 0.1, 0.0),
                channels: vec![Channel::Yrotation],
            },
        ];
        let sites = vec![
            EndSite {
                parent: 2,
                offset: DVec3::new(0.0, -0.4, 0.05),
            },
            EndSite {
                parent: 3,
                offset: DVec3::new(0.0, 0.3, 0.0),
            },
        ];
        let skeleton = Skeleton::new(joints, sites).unwrap();
        let frames = 7;
        let mut values = Vec::new();
        for f in 0..frames {
            let t = f as f64;
            values.extend([
                0.1 * t,
                0.9 + 0.01 * t,
                0.3 * t,
                170.0 + 5.0 * t,
                20.0,
                -30.0 * t,
            ]);
            values.extend([10.0 * t, -5.0, 3.0]);
            values.extend([0.0, -0.4 - 0.01 * t, 0.0, 0.0, 45.0 + t, 0.0]);
            values.extend([90.0 * t]);
        }
        Clip::from_channels(skeleton, 1.0 / 30.0, frames, values).unwrap()
    }

    fn f32s(bin: &[u8], view: &Value) -> Vec<f32> {
        let offset = view["byteOffset"].as_u64().unwrap() as usize;
        let len = view["byteLength"].as_u64().unwrap() as usize;
        bin[offset..offset + len]
            .chunks(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    }

    fn accessor_data(doc: &Value, bin: &[u8], accessor: usize) -> Vec<f32> {
        let a = &doc["accessors"][accessor];
        let view = &doc["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
        f32s(bin, view)
    }

    #[test]
    fn world_positions_from_the_gltf_match_fk() {
        let clip = clip();
        let (json, bin) = to_gltf(&clip, &GltfOptions::default()).unwrap();
        let doc: Value = serde_json::from_str(&json).unwrap();
        assert_eq!(doc["asset"]["version"], "2.0");
        let nodes = doc["nodes"].as_array().unwrap();
        assert_eq!(nodes.len(), 6);
        assert_eq!(nodes[4]["name"], "LeftLeg_end");
        assert_eq!(nodes[5]["name"], "Spine_end");
        assert_eq!(nodes[0]["children"], json!([1, 3]));
        assert_eq!(nodes[2]["children"], json!([4]));
        assert_eq!(doc["skins"][0]["joints"], json!([0, 1, 2, 3, 4, 5]));

        // Per node and frame: the rest TRS overridden by the channels.
        let frames = clip.frame_count();
        let mut local_t: Vec<Vec<DVec3>> = nodes
            .iter()
            .map(|node| {
                let t = &node["translation"];
                let v = DVec3::new(
                    t[0].as_f64().unwrap(),
                    t[1].as_f64().unwrap(),
                    t[2].as_f64().unwrap(),
                );
                vec![v; frames]
            })
            .collect();
        let mut local_r = vec![vec![DQuat::IDENTITY; frames]; nodes.len()];
        let animation = &doc["animations"][0];
        let mut paths = Vec::new();
        for channel in animation["channels"].as_array().unwrap() {
            let sampler = &animation["samplers"][channel["sampler"].as_u64().unwrap() as usize];
            assert_eq!(sampler["interpolation"], "LINEAR");
            let times = accessor_data(&doc, &bin, sampler["input"].as_u64().unwrap() as usize);
            assert_eq!(times.len(), frames);
            let out = accessor_data(&doc, &bin, sampler["output"].as_u64().unwrap() as usize);
            let node = channel["target"]["node"].as_u64().unwrap() as usize;
            let path = channel["target"]["path"].as_str().unwrap();
            paths.push((node, path.to_string()));
            for f in 0..frames {
                match path {
                    "translation" => {
                        let v = &out[3 * f..3 * f + 3];
                        local_t[node][f] = DVec3::new(v[0].into(), v[1].into(), v[2].into());
                    }
                    "rotation" => {
                        let v = &out[4 * f..4 * f + 4];
                        let q =
                            DQuat::from_xyzw(v[0].into(), v[1].into(), v[2].into(), v[3].into());
                        assert!((q.length() - 1.0).abs() < 1e-6);
                        local_r[node][f] = q;
                    }
                    other => panic!("unexpected path {other}"),
                }
            }
        }
        // Rotation for every joint; translation for the root and LeftLeg.
        let mut want: Vec<(usize, String)> = vec![
            (0, "translation".into()),
            (0, "rotation".into()),
            (1, "rotation".into()),
            (2, "translation".into()),
            (2, "rotation".into()),
            (3, "rotation".into()),
        ];
        want.sort();
        paths.sort();
        assert_eq!(paths, want);

        let mut parent = vec![None; nodes.len()];
        for (i, node) in nodes.iter().enumerate() {
            for c in node["children"].as_array().into_iter().flatten() {
                parent[c.as_u64().unwrap() as usize] = Some(i);
            }
        }
        let fk = ClipPositions::compute(&clip);
        for f in 0..frames {
            let mut world = vec![DMat4::IDENTITY; nodes.len()];
            for i in 0..nodes.len() {
                let local = DMat4::from_rotation_translation(local_r[i][f], local_t[i][f]);
                world[i] = parent[i].map_or(DMat4::IDENTITY, |p| world[p]) * local;
            }
            for (j, m) in world.iter().take(4).enumerate() {
                let p = m.w_axis.truncate();
                assert!((p - fk.joint(f, j)).length() < 1e-5, "frame {f} joint {j}");
            }
            for e in 0..2 {
                let p = world[4 + e].w_axis.truncate();
                assert!(
                    (p - fk.end_site(f, e)).length() < 1e-5,
                    "frame {f} site {e}"
                );
            }
        }

        // Inverse bind matrices undo the rest pose.
        let ibm = accessor_data(
            &doc,
            &bin,
            doc["skins"][0]["inverseBindMatrices"].as_u64().unwrap() as usize,
        );
        let rest = [
            DVec3::new(0.0, 0.9, 0.0),
            DVec3::new(0.1, 0.85, 0.0),
            DVec3::new(0.1, 0.45, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.1, 0.05, 0.05),
            DVec3::new(0.0, 1.3, 0.0),
        ];
        for (i, p) in rest.iter().enumerate() {
            let m = &ibm[16 * i..16 * i + 16];
            let t = DVec3::new(m[12].into(), m[13].into(), m[14].into());
            assert!((t + *p).length() < 1e-6, "node {i}");
        }
    }

    #[test]
    fn time_accessor_has_exact_bounds_and_views_are_aligned() {
        let clip = clip();
        let (json, bin) = to_gltf(&clip, &GltfOptions::default()).unwrap();
        let doc: Value = serde_json::from_str(&json).unwrap();
        let sampler = &doc["animations"][0]["samplers"][0];
        let input = sampler["input"].as_u64().unwrap() as usize;
        let times = accessor_data(&doc, &bin, input);
        let a = &doc["accessors"][input];
        assert_eq!(a["min"][0].as_f64().unwrap(), f64::from(times[0]));
        assert_eq!(a["max"][0].as_f64().unwrap(), f64::from(times[6]));
        assert_eq!(times[6], (6.0f64 / 30.0) as f32);
        assert_eq!(
            doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
            bin.len()
        );
        assert!(doc["buffers"][0].get("uri").is_none());
        for view in doc["bufferViews"].as_array().unwrap() {
            assert_eq!(view["byteOffset"].as_u64().unwrap() % 4, 0);
            assert!(view.get("byteStride").is_none());
        }
    }

    #[test]
    fn glb_container_layout() {
        let clip = clip();
        let (json, bin) = to_gltf(&clip, &GltfOptions::default()).unwrap();
        let bytes = to_bytes(&clip, Container::Glb, &GltfOptions::default()).unwrap();
        let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        assert_eq!(&bytes[0..4], b"glTF");
        assert_eq!(u32_at(4), 2);
        assert_eq!(u32_at(8), bytes.len());
        let json_len = u32_at(12);
        assert_eq!(&bytes[16..20], b"JSON");
        assert_eq!(json_len % 4, 0);
        let chunk = std::str::from_utf8(&bytes[20..20 + json_len]).unwrap();
        assert_eq!(chunk.trim_end_matches(' '), json);
        let at = 20 + json_len;
        let bin_len = u32_at(at);
        assert_eq!(&bytes[at + 4..at + 8], b"BIN\0");
        assert_eq!(bin_len % 4, 0);
        assert_eq!(&bytes[at + 8..at + 8 + bin.len()], &bin[..]);
        assert_eq!(at + 8 + bin_len, bytes.len());

        // Padding: spaces after the JSON, zeros after the binary data.
        let odd = glb("{\"a\":1}", &[1, 2, 3, 4, 5]).unwrap();
        assert_eq!(odd.len(), 12 + 8 + 8 + 8 + 8);
        assert_eq!(&odd[20..28], b"{\"a\":1} ");
        assert_eq!(&odd[36..44], &[1, 2, 3, 4, 5, 0, 0, 0]);
        // No BIN chunk for an empty buffer.
        assert_eq!(glb("{}  ", &[]).unwrap().len(), 24);
    }

    #[test]
    fn embedded_gltf_carries_the_buffer_as_a_data_uri() {
        let clip = clip();
        let (_, bin) = to_gltf(&clip, &GltfOptions::default()).unwrap();
        let bytes = to_bytes(&clip, Container::Gltf, &GltfOptions::default()).unwrap();
        let doc: Value = serde_json::from_slice(&bytes).unwrap();
        let uri = doc["buffers"][0]["uri"].as_str().unwrap();
        assert_eq!(
            uri.strip_prefix(DATA_URI_PREFIX),
            Some(base64(&bin).as_str())
        );
    }

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (input, want) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), want);
        }
        assert_eq!(base64(&[0xff, 0xfe, 0xfd]), "//79");
    }

    #[test]
    fn options_and_edge_cases() {
        let clip = clip();
        let options = GltfOptions {
            end_sites: false,
            all_translations: true,
            animation_name: "walk".into(),
        };
        let (json, _) = to_gltf(&clip, &options).unwrap();
        let doc: Value = serde_json::from_str(&json).unwrap();
        assert_eq!(doc["nodes"].as_array().unwrap().len(), 4);
        assert_eq!(doc["animations"][0]["name"], "walk");
        assert_eq!(
            doc["animations"][0]["channels"].as_array().unwrap().len(),
            8
        );

        // No frames: the skeleton and its skin, no animation.
        let empty = Clip::from_channels(clip.skeleton().clone(), 1.0 / 30.0, 0, vec![]).unwrap();
        let (json, _) = to_gltf(&empty, &GltfOptions::default()).unwrap();
        let doc: Value = serde_json::from_str(&json).unwrap();
        assert!(doc.get("animations").is_none());
        assert_eq!(doc["skins"][0]["joints"].as_array().unwrap().len(), 6);

        assert_eq!(
            Container::from_path(Path::new("a/b.GLB")),
            Some(Container::Glb)
        );
        assert_eq!(
            Container::from_path(Path::new("b.gltf")),
            Some(Container::Gltf)
        );
        assert_eq!(Container::from_path(Path::new("b.bvh")), None);
        let err = write_file(&clip, "nowhere/out.bvh").unwrap_err();
        assert!(matches!(err, GltfError::UnknownExtension { .. }), "{err}");
    }

    #[test]
    fn end_site_names_avoid_existing_names() {
        let joints = vec![
            Joint {
                name: "A".into(),
                parent: None,
                offset: DVec3::ZERO,
                channels: vec![],
            },
            Joint {
                name: "A_end".into(),
                parent: Some(0),
                offset: DVec3::X,
                channels: vec![],
            },
        ];
        let sites = vec![
            EndSite {
                parent: 0,
                offset: DVec3::Y,
            },
            EndSite {
                parent: 0,
                offset: DVec3::Z,
            },
            EndSite {
                parent: 1,
                offset: DVec3::Z,
            },
        ];
        let s = Skeleton::new(joints, sites).unwrap();
        assert_eq!(end_site_names(&s), ["A_end2", "A_end3", "A_end_end"]);
    }
}
