//! The BVH writer.
//!
//! Output is what Blender's and three.js's importers read: one statement per
//! line, OFFSET before CHANNELS, all three rotation channels on every joint
//! that rotates ([`Skeleton::writer_layout`]), `Frames: N` and
//! `Frame Time: x`, one frame per line. Numbers use Rust's shortest
//! round-trip formatting, so reading the output gives back every value bit for
//! bit.

use crate::atomic::write_atomic_with;
use crate::clip::Clip;
use crate::error::BvhError;
use crate::skeleton::Skeleton;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// Writes `clip` as BVH text to `w`.
pub fn write_to(clip: &Clip, w: &mut dyn Write) -> std::io::Result<()> {
    let layout = clip.skeleton().writer_layout();
    let mut buf = String::new();
    write_hierarchy(&layout, &mut buf);
    let _ = writeln!(buf, "MOTION");
    let _ = writeln!(buf, "Frames: {}", clip.frame_count());
    let _ = writeln!(buf, "Frame Time: {}", clip.frame_time());
    w.write_all(buf.as_bytes())?;
    let mut values = Vec::with_capacity(layout.channel_count());
    for frame in 0..clip.frame_count() {
        buf.clear();
        clip.frame_channels(frame, &layout, &mut values);
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                buf.push(' ');
            }
            let _ = write!(buf, "{v}");
        }
        buf.push('\n');
        w.write_all(buf.as_bytes())?;
    }
    Ok(())
}

/// The clip as BVH text.
pub fn to_string(clip: &Clip) -> String {
    let mut out = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = write_to(clip, &mut out);
    String::from_utf8_lossy(&out).into_owned()
}

/// Writes `clip` to `path` atomically (temporary file, then rename): a failed
/// write leaves any previous file untouched.
pub fn write_file(clip: &Clip, path: impl AsRef<Path>) -> Result<(), BvhError> {
    let path = path.as_ref();
    write_atomic_with(path, |w| write_to(clip, w)).map_err(|source| BvhError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn write_hierarchy(s: &Skeleton, out: &mut String) {
    let _ = writeln!(out, "HIERARCHY");
    let joints = s.joints();
    // Depth-first pre-order is index order (a Skeleton invariant), so a stack
    // of open joints is enough to place the closing braces.
    let mut open: Vec<usize> = Vec::new();
    for (i, joint) in joints.iter().enumerate() {
        while let Some(&top) = open.last() {
            if Some(top) == joint.parent {
                break;
            }
            close_joint(open.len() - 1, out);
            open.pop();
        }
        let depth = open.len();
        let tabs = "\t".repeat(depth);
        let kw = if joint.parent.is_none() {
            "ROOT"
        } else {
            "JOINT"
        };
        let _ = writeln!(out, "{tabs}{kw} {}", joint.name);
        let _ = writeln!(out, "{tabs}{{");
        let o = joint.offset;
        let _ = writeln!(out, "{tabs}\tOFFSET {} {} {}", o.x, o.y, o.z);
        // Every joint gets a CHANNELS line, `CHANNELS 0` included: three.js's
        // loader requires one after each OFFSET.
        let _ = write!(out, "{tabs}\tCHANNELS {}", joint.channels.len());
        for c in &joint.channels {
            let _ = write!(out, " {c}");
        }
        out.push('\n');
        // End Sites first, then child joints: the order `Skeleton` keeps.
        for site in s.end_sites_of(i) {
            let o = s.end_sites()[site].offset;
            let _ = writeln!(out, "{tabs}\tEnd Site");
            let _ = writeln!(out, "{tabs}\t{{");
            let _ = writeln!(out, "{tabs}\t\tOFFSET {} {} {}", o.x, o.y, o.z);
            let _ = writeln!(out, "{tabs}\t}}");
        }
        open.push(i);
    }
    while open.pop().is_some() {
        close_joint(open.len(), out);
    }
}

fn close_joint(depth: usize, out: &mut String) {
    let _ = writeln!(out, "{}}}", "\t".repeat(depth));
}
