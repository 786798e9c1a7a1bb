//! [`RoleMap`]: which tracker role a VMC serial (or any source's device name) drives. A serial
//! that is a role name (`head`, `pelvis`, `left_wrist`, ... in any case) maps to that role with
//! no configuration; other serials map through a tracker map file
//! (`{"format": "tracksuit-tracker-map", "version": 1, "trackers": {"LHR-1A2B3C4D": "left_wrist"}}`),
//! which [`auto_assign`] writes from one moment of a T-pose.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use tracksuit_fs::escape::escaped;
use tracksuit_trackers::{TrackerPose, TrackerRole};

use crate::LiveError;

/// The file's `format` field.
const FORMAT: &str = "tracksuit-tracker-map";
/// The file's `version` field.
const VERSION: u32 = 1;
/// Largest tracker map file read, bytes.
pub const MAX_TRACKER_MAP_BYTES: u64 = 64 * 1024;
/// Most serials a map holds.
pub const MAX_SERIALS: usize = 64;
/// Longest serial kept, bytes (longer ones are refused by the decoder too).
pub const MAX_SERIAL_BYTES: usize = 128;

/// Serial to role, for the serials that are not role names.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RoleMap {
    by_serial: BTreeMap<String, TrackerRole>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackerMapJson {
    format: String,
    version: u32,
    trackers: BTreeMap<String, String>,
}

impl RoleMap {
    /// A map of `serial -> role` pairs (a later pair for the same serial wins).
    pub fn from_pairs(pairs: impl IntoIterator<Item = (String, TrackerRole)>) -> Self {
        Self {
            by_serial: pairs.into_iter().collect(),
        }
    }

    /// The role `serial` drives: the map's, else the role it names, else none.
    pub fn role_of(&self, serial: &str) -> Option<TrackerRole> {
        if let Some(role) = self.by_serial.get(serial) {
            return Some(*role);
        }
        TrackerRole::from_name(&serial.to_ascii_lowercase())
    }

    /// The mapped serials and their roles.
    pub fn pairs(&self) -> impl Iterator<Item = (&str, TrackerRole)> {
        self.by_serial.iter().map(|(s, r)| (s.as_str(), *r))
    }

    /// Reads a tracker map file (at most [`MAX_TRACKER_MAP_BYTES`]).
    pub fn load(path: &Path) -> Result<Self, LiveError> {
        let shown = escaped(&path.display().to_string());
        let error = |what: String| LiveError::Config(format!("{shown}: {what}"));
        let file = std::fs::File::open(path).map_err(|e| error(e.to_string()))?;
        let mut bytes = Vec::new();
        file.take(MAX_TRACKER_MAP_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| error(e.to_string()))?;
        if bytes.len() as u64 > MAX_TRACKER_MAP_BYTES {
            return Err(error(format!(
                "larger than {MAX_TRACKER_MAP_BYTES} bytes: not a tracker map"
            )));
        }
        let text = std::str::from_utf8(&bytes).map_err(|_| error("not UTF-8 text".into()))?;
        Self::from_json_str(text).map_err(error)
    }

    /// Parses the file's text; the error says what is wrong (quoted input escaped).
    pub fn from_json_str(text: &str) -> Result<Self, String> {
        let file: TrackerMapJson =
            serde_json::from_str(text).map_err(|e| escaped(&e.to_string()))?;
        if file.format != FORMAT || file.version != VERSION {
            return Err(format!(
                "not a {FORMAT} file of version {VERSION} (format \"{}\", version {})",
                escaped(&file.format),
                file.version
            ));
        }
        if file.trackers.len() > MAX_SERIALS {
            return Err(format!("more than {MAX_SERIALS} trackers"));
        }
        let mut by_serial = BTreeMap::new();
        for (serial, role) in file.trackers {
            if serial.is_empty() || serial.len() > MAX_SERIAL_BYTES {
                return Err(format!(
                    "serial \"{}\": empty or longer than {MAX_SERIAL_BYTES} bytes",
                    escaped(&serial)
                ));
            }
            let role = TrackerRole::from_name(&role).ok_or_else(|| {
                format!(
                    "serial \"{}\": unknown role \"{}\" (one of head, pelvis, left_wrist, \
                     right_wrist, left_ankle, right_ankle)",
                    escaped(&serial),
                    escaped(&role)
                )
            })?;
            by_serial.insert(serial, role);
        }
        Ok(Self { by_serial })
    }

    /// The map as the file's JSON text.
    pub fn to_json_string(&self) -> String {
        let file = TrackerMapJson {
            format: FORMAT.into(),
            version: VERSION,
            trackers: self
                .by_serial
                .iter()
                .map(|(s, r)| (s.clone(), r.name().to_owned()))
                .collect(),
        };
        serde_json::to_string_pretty(&file).unwrap_or_default() + "\n"
    }

    /// Writes the map atomically.
    pub fn save(&self, path: &Path) -> Result<(), LiveError> {
        tracksuit_fs::write_atomically(path, self.to_json_string().as_bytes()).map_err(|e| {
            LiveError::Config(format!("{}: {e}", escaped(&path.display().to_string())))
        })
    }
}

/// Assigns roles to six trackers seen in one moment of a T-pose (positions in our world, the
/// head's rotation for its facing): the highest is the head, the lowest two the ankles, of the
/// other three the two farthest apart the wrists and the last the pelvis; left and right by
/// the side of the head's facing they are on (our character faces +Z with its left toward +X,
/// so a head tracker's local +Z is its forward: an HMD's is). `head_serial` forces the head
/// (e.g. the VMC `Hmd` message's serial), else the highest is taken. Fails unless exactly six
/// trackers are given, or when the pose is not a T-pose (wrists not out to the sides, ankles
/// not apart).
pub fn auto_assign(
    seen: &[(String, TrackerPose)],
    head_serial: Option<&str>,
) -> Result<RoleMap, String> {
    if seen.len() != TrackerRole::COUNT {
        return Err(format!(
            "auto-assign needs exactly {} trackers in view, {} are",
            TrackerRole::COUNT,
            seen.len()
        ));
    }
    let mut by_height: Vec<&(String, TrackerPose)> = seen.iter().collect();
    by_height.sort_by(|a, b| b.1.pos_world.y.total_cmp(&a.1.pos_world.y));
    if let Some(head) = head_serial.and_then(|h| by_height.iter().position(|(s, _)| s == h)) {
        let head = by_height.remove(head);
        by_height.insert(0, head);
    }
    let [head, a, b, c, ankle_1, ankle_2] = by_height[..] else {
        return Err("six trackers expected".into());
    };
    let forward = flat(head.1.rot_world * Vec3::Z);
    let left = Vec3::Y.cross(forward);
    if forward.length_squared() < 0.25 {
        return Err("the head tracker points up or down: face forward in the T-pose".into());
    }
    // The wrists: the pair of the middle three farthest apart.
    let middle = [a, b, c];
    let (i, j) = [(0, 1), (0, 2), (1, 2)]
        .into_iter()
        .max_by(|&(i, j), &(k, l)| {
            apart(middle[i], middle[j]).total_cmp(&apart(middle[k], middle[l]))
        })
        .unwrap_or((0, 1));
    let pelvis = middle[3 - i - j];
    let (left_wrist, right_wrist) = by_side(middle[i], middle[j], head.1.pos_world, left);
    let (left_ankle, right_ankle) = by_side(ankle_1, ankle_2, head.1.pos_world, left);
    if apart(left_wrist, right_wrist) < 0.8 {
        return Err("the wrists are less than 80 cm apart: stand in a T-pose, arms out".into());
    }
    if apart(left_ankle, right_ankle) < 0.05 {
        return Err("the ankles are less than 5 cm apart: stand with the feet apart".into());
    }
    Ok(RoleMap::from_pairs([
        (head.0.clone(), TrackerRole::Head),
        (pelvis.0.clone(), TrackerRole::Pelvis),
        (left_wrist.0.clone(), TrackerRole::LeftWrist),
        (right_wrist.0.clone(), TrackerRole::RightWrist),
        (left_ankle.0.clone(), TrackerRole::LeftAnkle),
        (right_ankle.0.clone(), TrackerRole::RightAnkle),
    ]))
}

/// A direction on the floor plane, unit length (zero when vertical).
fn flat(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z).normalize_or_zero()
}

/// Horizontal distance between two trackers, metres.
fn apart(a: &(String, TrackerPose), b: &(String, TrackerPose)) -> f32 {
    let d = a.1.pos_world - b.1.pos_world;
    Vec3::new(d.x, 0.0, d.z).length()
}

/// The two trackers as (left, right) of `centre` along the body's `left` direction.
fn by_side<'a>(
    a: &'a (String, TrackerPose),
    b: &'a (String, TrackerPose),
    centre: Vec3,
    left: Vec3,
) -> (&'a (String, TrackerPose), &'a (String, TrackerPose)) {
    let side = |t: &(String, TrackerPose)| (t.1.pos_world - centre).dot(left);
    if side(a) >= side(b) { (a, b) } else { (b, a) }
}
