//! Composing onto a character of the user's: a skeleton other than the
//! database's (issue 30).
//!
//! [`Character`] is the target skeleton (in metres, Y up) with the roles of
//! its joints (`retarget::Roles`). With [`crate::compose::ComposeJob`]'s
//! `character` set, the job composes on the database as always, with the
//! footprints scaled by the ratio of leg lengths (database ÷ character: a
//! shorter character's footprints are a longer one's for the database),
//! then retargets the stitched motion onto the character
//! (`retarget::BoneDirections`, which scales the root back), and runs the
//! footskate cleanup on the character's skeleton with every plant's
//! footprint at the user's position. The report is measured on the
//! character: placement, heading and drift are the character's feet on the
//! user's footprints. Why: docs/decisions/compose-character.md.

use mocap_io::units::{LengthUnit, leg_length};
use mocap_io::{Clip, FootJoints, Skeleton};
use retarget::Roles;
use std::path::Path;

/// A character to compose onto.
#[derive(Debug, Clone)]
pub struct Character {
    /// Where it came from (a file name), for messages and the report.
    pub name: String,
    /// Its skeleton, in metres (offsets only: the rest pose).
    pub skeleton: Skeleton,
    /// Which joint plays which part of the body.
    pub roles: Roles,
    /// Its feet (for the cleanup).
    pub feet: FootJoints,
}

impl Character {
    /// The skeleton of `clip` (its motion is ignored), in the clip's unit,
    /// scaled to metres by the unit its leg length gives; its roles guessed
    /// and overridden by `map` (RON, `retarget::Roles::with_overrides`).
    /// Its feet (ankle and toe point) are the roles' `Foot` and `Toe`, so a
    /// map that names them also names the feet the cleanup holds.
    pub fn from_clip(name: &str, clip: &Clip, map: Option<&str>) -> Result<Character, String> {
        let mut clip = clip.frames_in(0..1).map_err(|e| format!("{name}: {e}"))?;
        // (Scaling changes no joint or End Site index: the roles stay.)
        let roles = Roles::guess_with(clip.skeleton(), map).map_err(|e| format!("{name}: {e}"))?;
        let feet = feet_of(&roles).ok_or_else(|| {
            format!("{name}: no ankle and toe for both feet (name them in a character map)")
        })?;
        let unit = leg_length(clip.skeleton(), &feet)
            .and_then(LengthUnit::from_leg_length)
            .ok_or_else(|| format!("{name}: cannot tell the length unit from the leg length"))?;
        clip.scale_lengths(unit.metres_per_unit())
            .map_err(|e| format!("{name}: {e}"))?;
        let skeleton = clip.skeleton().clone();
        Ok(Character {
            name: name.to_owned(),
            skeleton,
            roles,
            feet,
        })
    }

    /// [`Character::from_clip`] of a BVH file (and a RON map file).
    pub fn from_file(path: &Path, map: Option<&Path>) -> Result<Character, String> {
        let clip = mocap_io::bvh::read_file(path)
            .map_err(|e| e.to_string())?
            .clip;
        let map = match map {
            Some(m) => {
                Some(std::fs::read_to_string(m).map_err(|e| format!("{}: {e}", m.display()))?)
            }
            None => None,
        };
        Character::from_clip(&path.display().to_string(), &clip, map.as_deref())
    }

    /// `skeleton` (in metres) scaled to legs (thigh plus shank) of
    /// `leg_length_m`: a character of the database's build, of another
    /// height.
    pub fn scaled(skeleton: &Skeleton, leg_length_m: f64) -> Result<Character, String> {
        let name = format!("the database's skeleton with legs of {leg_length_m} m");
        if !(leg_length_m.is_finite() && leg_length_m > 0.0) {
            return Err(format!("a leg length of {leg_length_m} m: must be above 0"));
        }
        let roles = Roles::guess(skeleton).map_err(|e| format!("{name}: {e}"))?;
        let now = retarget::bones::leg_length(skeleton, &roles);
        let n = skeleton.joint_count();
        let mut clip = Clip::from_poses(
            skeleton.clone(),
            1.0 / 30.0,
            1,
            skeleton.joints().iter().map(|j| j.offset).collect(),
            vec![glam::DQuat::IDENTITY; n],
        )
        .map_err(|e| format!("{name}: {e}"))?;
        clip.scale_lengths(leg_length_m / now)
            .map_err(|e| format!("{name}: {e}"))?;
        let feet = FootJoints::detect(clip.skeleton()).map_err(|e| format!("{name}: {e}"))?;
        let skeleton = clip.skeleton().clone();
        let roles = Roles::guess(&skeleton).map_err(|e| format!("{name}: {e}"))?;
        Ok(Character {
            name,
            skeleton,
            roles,
            feet,
        })
    }

    /// Character ÷ database leg length (thigh plus shank) for `composer`'s
    /// database: how much larger its footprints are than the database's.
    pub fn scale_for(&self, composer: &crate::compose::Composer) -> Result<f64, String> {
        self.scale_to(&composer.candidates().rig().skeleton)
    }

    /// Character ÷ database leg length for a database of skeleton
    /// `database` (in metres; its roles guessed).
    pub fn scale_to(&self, database: &Skeleton) -> Result<f64, String> {
        let roles = Roles::guess(database).map_err(|e| format!("the database's skeleton: {e}"))?;
        self.scale_against(database, &roles)
    }

    /// [`Character::scale_for`] of the database skeleton `database` with
    /// its `roles`.
    fn scale_against(&self, database: &Skeleton, roles: &Roles) -> Result<f64, String> {
        let scale = self.leg_length_m() / retarget::bones::leg_length(database, roles);
        if scale.is_finite() && scale > 0.0 {
            Ok(scale)
        } else {
            Err(format!(
                "{}: leg lengths give a scale of {scale}",
                self.name
            ))
        }
    }

    /// Thigh plus shank (m), the mean of both legs.
    pub fn leg_length_m(&self) -> f64 {
        retarget::bones::leg_length(&self.skeleton, &self.roles)
    }
}

/// The feet of `roles`: each side's `Foot` joint and its `Toe` point.
fn feet_of(roles: &Roles) -> Option<FootJoints> {
    use retarget::{Point, Role};
    let foot = |side| {
        let ankle = roles.get(Role::Foot(side))?.joint()?;
        let toe = match roles.get(Role::Toe(side))? {
            Point::Joint(j) => mocap_io::ToePoint::Joint(j),
            Point::EndSite(e) => mocap_io::ToePoint::EndSite(e),
        };
        Some(mocap_io::feet::Foot { ankle, toe })
    };
    Some(FootJoints {
        left: foot(mocap_io::Side::Left)?,
        right: foot(mocap_io::Side::Right)?,
    })
}

/// A composition's way onto a character: the scale of its footprints and
/// the retargeting.
pub(crate) struct Onto<'a> {
    pub character: &'a Character,
    /// Character ÷ database leg length.
    pub scale: f64,
    source_roles: Roles,
    database: &'a Skeleton,
}

impl<'a> Onto<'a> {
    pub fn new(
        character: &'a Character,
        composer: &'a crate::compose::Composer,
    ) -> Result<Onto<'a>, crate::compose::ComposeError> {
        let stage = |message: String| crate::compose::ComposeError::Stage {
            stage: "character",
            message,
        };
        let database = &composer.candidates().rig().skeleton;
        let source_roles =
            Roles::guess(database).map_err(|e| stage(format!("the database's skeleton: {e}")))?;
        let scale = character
            .scale_against(database, &source_roles)
            .map_err(stage)?;
        Ok(Onto {
            character,
            scale,
            source_roles,
            database,
        })
    }

    /// `footprints` (the character's) for the database's proportions.
    pub fn to_database(
        &self,
        footprints: &[step_db::footprint::Footprint],
    ) -> Vec<step_db::footprint::Footprint> {
        footprints
            .iter()
            .map(|f| step_db::footprint::Footprint {
                position: f.position.map(|x| x / self.scale),
                ..f.clone()
            })
            .collect()
    }

    /// The database-skeleton `clip` played by the character.
    pub fn retarget(&self, clip: &Clip) -> Result<Clip, crate::compose::ComposeError> {
        use retarget::Retargeter;
        debug_assert_eq!(clip.skeleton().joint_count(), self.database.joint_count());
        retarget::BoneDirections
            .retarget(
                clip,
                &self.source_roles,
                &self.character.skeleton,
                &self.character.roles,
            )
            .map_err(|e| crate::compose::ComposeError::Stage {
                stage: "character",
                message: format!("{}: {e}", self.character.name),
            })
    }

    /// The report's footprints back at the character's positions.
    pub fn to_character(&self, footprints: &mut [crate::compose::FootprintReport]) {
        for f in footprints {
            f.position = f.position.map(|x| x * self.scale);
            if let Some(c) = &mut f.corrected_from {
                *c = c.map(|x| x * self.scale);
            }
        }
    }

    /// `corrections` (of the scaled footprints) at the character's
    /// positions.
    pub fn corrections_to_character(
        &self,
        corrections: &[patterns::correct::Correction],
    ) -> Vec<patterns::correct::Correction> {
        scale_corrections(corrections, self.scale)
    }

    /// The report's note.
    pub fn note(&self) -> String {
        format!(
            "composed on the database's skeleton with the footprints scaled by {:.3} (its legs ÷ the character's) and played by {} ({} joints): placement, heading and drift are the character's; the steps' blend errors are in the database's proportions",
            1.0 / self.scale,
            self.character.name,
            self.character.skeleton.joint_count()
        )
    }
}

/// `corrections` with every position times `scale`.
pub(crate) fn scale_corrections(
    corrections: &[patterns::correct::Correction],
    scale: f64,
) -> Vec<patterns::correct::Correction> {
    corrections
        .iter()
        .map(|c| patterns::correct::Correction {
            from: c.from.map(|p| p.map(|x| x * scale)),
            to: c.to.map(|x| x * scale),
            ..c.clone()
        })
        .collect()
}
