//! [`HidProfile`]: a small TOML file that says which HID device sends 6-DoF poses and where
//! each tracker's position and rotation sit in its input report (docs/hid-profile.md).
//! Loading checks everything it can up front (ids, lengths, every field within the report,
//! one layout per role), so decoding a report ([`crate::hid_report`]) only checks the bytes.

use std::io::Read;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;
use toml::Value;
use tracksuit_fs::escape::escaped;
use tracksuit_trackers::TrackerRole;

use crate::hid_axes::Axes;
use crate::hid_field::{Endian, Field, FieldType};
use crate::hid_profile_error::HidProfileError;

/// Largest profile file read, bytes.
pub const MAX_HID_PROFILE_BYTES: u64 = 64 * 1024;
/// Most `[[tracker]]` entries a profile holds.
pub const MAX_PROFILE_TRACKERS: usize = 16;
/// Longest report a profile describes, bytes (report id included).
pub const MAX_REPORT_LENGTH: usize = 1024;
/// Longest device path kept, bytes.
const MAX_PATH_BYTES: usize = 4096;

/// A device and the layout of its 6-DoF pose report.
#[derive(Debug, Clone, PartialEq)]
pub struct HidProfile {
    vendor_id: u16,
    product_id: u16,
    usage_page: Option<u16>,
    usage: Option<u16>,
    path: Option<String>,
    report_id: Option<u8>,
    report_length: usize,
    axes: Axes,
    trackers: Vec<TrackerLayout>,
}

/// Where one tracker's pose sits in the report.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerLayout {
    /// The role the tracker drives.
    pub role: TrackerRole,
    /// Position x, y, z in the device's axes, scaled to metres.
    pub position: [Field; 3],
    /// Rotation quaternion x, y, z, w in the device's axes.
    pub rotation: [Field; 4],
}

/// A value with where it is in the file.
type Item = Spanned<Value>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProfile {
    vendor_id: Item,
    product_id: Item,
    usage_page: Option<Item>,
    usage: Option<Item>,
    path: Option<Item>,
    report_id: Option<Item>,
    report_length: Item,
    axes: Option<Item>,
    #[serde(rename = "type")]
    kind: Option<Item>,
    endian: Option<Item>,
    position_scale: Option<Item>,
    rotation_scale: Option<Item>,
    #[serde(default)]
    tracker: Vec<RawTracker>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTracker {
    role: Item,
    #[serde(rename = "type")]
    kind: Option<Item>,
    endian: Option<Item>,
    position_scale: Option<Item>,
    rotation_scale: Option<Item>,
    position: RawVec3,
    rotation: RawQuat,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVec3 {
    x: Item,
    y: Item,
    z: Item,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawQuat {
    x: Item,
    y: Item,
    z: Item,
    w: Item,
}

/// Field settings given at the profile's or a tracker's level.
#[derive(Debug, Clone, Copy, Default)]
struct Defaults {
    kind: Option<FieldType>,
    endian: Option<Endian>,
    position_scale: Option<f64>,
    rotation_scale: Option<f64>,
}

/// The text being parsed, for line numbers, and the report's shape, for offset checks.
struct Parser<'a> {
    text: &'a str,
    report_length: usize,
    numbered: bool,
}

impl HidProfile {
    /// Reads a profile file (at most [`MAX_HID_PROFILE_BYTES`]).
    pub fn load(path: &Path) -> Result<HidProfile, HidProfileError> {
        let shown = escaped(&path.display().to_string());
        let read_error = |err| HidProfileError::Read {
            path: shown.clone(),
            err,
        };
        let file = std::fs::File::open(path).map_err(read_error)?;
        let mut bytes = Vec::new();
        file.take(MAX_HID_PROFILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(read_error)?;
        if bytes.len() as u64 > MAX_HID_PROFILE_BYTES {
            return Err(HidProfileError::TooLarge {
                path: shown,
                limit: MAX_HID_PROFILE_BYTES,
            });
        }
        let in_file = |err| HidProfileError::InFile {
            path: shown.clone(),
            err: Box::new(err),
        };
        let text = std::str::from_utf8(&bytes)
            .map_err(|_| in_file(HidProfileError::Toml("not UTF-8 text".into())))?;
        Self::from_toml_str(text).map_err(in_file)
    }

    /// Parses a profile's text.
    pub fn from_toml_str(text: &str) -> Result<HidProfile, HidProfileError> {
        let raw: RawProfile = toml::from_str(text).map_err(|e| toml_error(&e))?;
        let mut parser = Parser {
            text,
            report_length: 0,
            numbered: false,
        };
        parser.profile(raw)
    }

    /// The device's USB vendor id.
    pub fn vendor_id(&self) -> u16 {
        self.vendor_id
    }

    /// The device's USB product id.
    pub fn product_id(&self) -> u16 {
        self.product_id
    }

    /// The HID usage page of the interface to open, when the device has several.
    pub fn usage_page(&self) -> Option<u16> {
        self.usage_page
    }

    /// The HID usage of the interface to open, when the device has several.
    pub fn usage(&self) -> Option<u16> {
        self.usage
    }

    /// The device path to open (e.g. `/dev/hidraw3`) instead of searching by ids.
    pub fn path(&self) -> Option<&str> {
        self.path.as_deref()
    }

    /// The pose report's id (its first byte), or `None` for a device without numbered reports.
    pub fn report_id(&self) -> Option<u8> {
        self.report_id
    }

    /// The pose report's length as read, bytes (the report id byte included).
    pub fn report_length(&self) -> usize {
        self.report_length
    }

    /// The device's coordinate convention.
    pub fn axes(&self) -> Axes {
        self.axes
    }

    /// The trackers the report carries, in the file's order.
    pub fn trackers(&self) -> &[TrackerLayout] {
        &self.trackers
    }

    /// `vvvv:pppp`, the ids as `lsusb` shows them.
    pub fn device_ids(&self) -> String {
        format!("{:04x}:{:04x}", self.vendor_id, self.product_id)
    }
}

impl Parser<'_> {
    fn profile(&mut self, raw: RawProfile) -> Result<HidProfile, HidProfileError> {
        let report_id = raw
            .report_id
            .as_ref()
            .map(|item| self.report_id(item))
            .transpose()?;
        self.report_length = self.report_length(&raw.report_length)?;
        self.numbered = report_id.is_some();
        let defaults = self.defaults(
            "",
            [
                &raw.kind,
                &raw.endian,
                &raw.position_scale,
                &raw.rotation_scale,
            ],
        )?;
        Ok(HidProfile {
            vendor_id: self.id(&raw.vendor_id, "vendor_id")?,
            product_id: self.id(&raw.product_id, "product_id")?,
            usage_page: self.optional_id(&raw.usage_page, "usage_page")?,
            usage: self.optional_id(&raw.usage, "usage")?,
            path: raw.path.as_ref().map(|item| self.path(item)).transpose()?,
            report_id,
            report_length: self.report_length,
            axes: raw.axes.as_ref().map_or(Ok(Axes::OURS), |a| self.axes(a))?,
            trackers: self.trackers(&raw.tracker, defaults)?,
        })
    }

    fn trackers(
        &self,
        raw: &[RawTracker],
        defaults: Defaults,
    ) -> Result<Vec<TrackerLayout>, HidProfileError> {
        if raw.is_empty() {
            return Err(HidProfileError::Field {
                line: 1,
                field: "tracker".into(),
                message: "no [[tracker]] entries: the profile must describe at least one".into(),
            });
        }
        if let Some(extra) = raw.get(MAX_PROFILE_TRACKERS) {
            return Err(self.error(
                &extra.role,
                "tracker",
                format!("more than {MAX_PROFILE_TRACKERS} [[tracker]] entries"),
            ));
        }
        let mut trackers: Vec<TrackerLayout> = Vec::with_capacity(raw.len());
        for (i, tracker) in raw.iter().enumerate() {
            let layout = self.tracker(i, tracker, defaults)?;
            if trackers.iter().any(|t| t.role == layout.role) {
                return Err(self.error(
                    &tracker.role,
                    &format!("tracker {}: role", i + 1),
                    format!("a second tracker for {}", layout.role),
                ));
            }
            trackers.push(layout);
        }
        Ok(trackers)
    }

    fn tracker(
        &self,
        i: usize,
        raw: &RawTracker,
        outer: Defaults,
    ) -> Result<TrackerLayout, HidProfileError> {
        let mut name = format!("tracker {}", i + 1);
        let role = self.role(&raw.role, &name)?;
        name = format!("{name} ({role})");
        let own = [
            &raw.kind,
            &raw.endian,
            &raw.position_scale,
            &raw.rotation_scale,
        ];
        let d = self.defaults(&format!("{name}: "), own)?.over(outer);
        let (pos, rot) = (&raw.position, &raw.rotation);
        let field = |item: &Item, part: &str, scale: Option<f64>| {
            self.field(item, &format!("{name}: {part}"), d, scale)
        };
        Ok(TrackerLayout {
            role,
            position: [
                field(&pos.x, "position.x", d.position_scale)?,
                field(&pos.y, "position.y", d.position_scale)?,
                field(&pos.z, "position.z", d.position_scale)?,
            ],
            rotation: [
                field(&rot.x, "rotation.x", d.rotation_scale)?,
                field(&rot.y, "rotation.y", d.rotation_scale)?,
                field(&rot.z, "rotation.z", d.rotation_scale)?,
                field(&rot.w, "rotation.w", d.rotation_scale)?,
            ],
        })
    }

    /// One field: an offset (the rest from the defaults) or a table
    /// `{ offset, type, endian, scale }`.
    fn field(
        &self,
        item: &Item,
        name: &str,
        defaults: Defaults,
        scale: Option<f64>,
    ) -> Result<Field, HidProfileError> {
        let (offset, kind, endian, scale) = match item.get_ref() {
            Value::Table(table) => {
                self.refuse_unknown_keys(
                    item,
                    name,
                    table,
                    &["offset", "type", "endian", "scale"],
                )?;
                let Some(offset) = table.get("offset") else {
                    return Err(self.error(item, name, "no offset".into()));
                };
                let kind = table.get("type").map(|v| self.kind(item, name, v));
                let endian = table.get("endian").map(|v| self.endian(item, name, v));
                let own_scale = table.get("scale").map(|v| self.scale(item, name, v));
                (
                    self.offset(item, name, offset)?,
                    kind.transpose()?.or(defaults.kind),
                    endian.transpose()?.or(defaults.endian),
                    own_scale.transpose()?.or(scale),
                )
            }
            value => (
                self.offset(item, name, value)?,
                defaults.kind,
                defaults.endian,
                scale,
            ),
        };
        let kind = kind.ok_or_else(|| {
            self.error(
                item,
                name,
                "no type: give `type` in the field, its tracker or the profile".into(),
            )
        })?;
        let scale = match scale {
            Some(scale) => scale,
            None if kind.is_integer() => {
                return Err(self.error(
                    item,
                    name,
                    "an integer field needs a scale (e.g. rotation_scale = 3.0518509e-5, \
                     1/32767; position_scale = 0.001 for millimetres)"
                        .into(),
                ));
            }
            None => 1.0,
        };
        let field = Field {
            offset,
            kind,
            endian: endian.unwrap_or_default(),
            scale,
        };
        self.check_within_report(item, name, &field)?;
        Ok(field)
    }

    fn check_within_report(
        &self,
        item: &Item,
        name: &str,
        field: &Field,
    ) -> Result<(), HidProfileError> {
        if field.end() > self.report_length {
            return Err(self.error(
                item,
                name,
                format!(
                    "bytes {}..{} lie beyond the report's {} bytes (report_length)",
                    field.offset,
                    field.end(),
                    self.report_length
                ),
            ));
        }
        if self.numbered && field.offset == 0 {
            return Err(self.error(
                item,
                name,
                "offset 0 is the report id byte (offsets count from the report id)".into(),
            ));
        }
        Ok(())
    }

    fn defaults(
        &self,
        prefix: &str,
        items: [&Option<Item>; 4],
    ) -> Result<Defaults, HidProfileError> {
        let [kind, endian, position_scale, rotation_scale] = items;
        let named = |key: &str| format!("{prefix}{key}");
        let scale = |item: &Option<Item>, key: &str| {
            item.as_ref()
                .map(|i| self.scale(i, &named(key), i.get_ref()))
                .transpose()
        };
        Ok(Defaults {
            kind: kind
                .as_ref()
                .map(|i| self.kind(i, &named("type"), i.get_ref()))
                .transpose()?,
            endian: endian
                .as_ref()
                .map(|i| self.endian(i, &named("endian"), i.get_ref()))
                .transpose()?,
            position_scale: scale(position_scale, "position_scale")?,
            rotation_scale: scale(rotation_scale, "rotation_scale")?,
        })
    }

    fn offset(&self, item: &Item, name: &str, value: &Value) -> Result<usize, HidProfileError> {
        value
            .as_integer()
            .and_then(|n| usize::try_from(n).ok())
            .ok_or_else(|| {
                self.error(
                    item,
                    name,
                    format!(
                        "{} is not a byte offset (a whole number from 0), nor a table \
                         {{ offset, type, endian, scale }}",
                        shown(value)
                    ),
                )
            })
    }

    fn kind(&self, item: &Item, name: &str, value: &Value) -> Result<FieldType, HidProfileError> {
        value
            .as_str()
            .and_then(FieldType::from_name)
            .ok_or_else(|| {
                self.error(
                    item,
                    name,
                    format!(
                        "{} is not a field type (one of \"i16\", \"u16\", \"i32\", \"u32\", \
                         \"f32\", \"f16\")",
                        shown(value)
                    ),
                )
            })
    }

    fn endian(&self, item: &Item, name: &str, value: &Value) -> Result<Endian, HidProfileError> {
        value.as_str().and_then(Endian::from_name).ok_or_else(|| {
            self.error(
                item,
                name,
                format!("{} is not a byte order (\"le\" or \"be\")", shown(value)),
            )
        })
    }

    fn scale(&self, item: &Item, name: &str, value: &Value) -> Result<f64, HidProfileError> {
        let number = match value {
            Value::Float(f) => Some(*f),
            Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        number
            .filter(|s| s.is_finite() && *s != 0.0)
            .ok_or_else(|| {
                self.error(
                    item,
                    name,
                    format!("{} is not a scale (a finite number, not 0)", shown(value)),
                )
            })
    }

    fn role(&self, item: &Item, name: &str) -> Result<TrackerRole, HidProfileError> {
        item.get_ref()
            .as_str()
            .and_then(TrackerRole::from_name)
            .ok_or_else(|| {
                self.error(
                    item,
                    &format!("{name}: role"),
                    format!(
                        "{} is not a tracker role (one of head, pelvis, left_wrist, \
                         right_wrist, left_ankle, right_ankle)",
                        shown(item.get_ref())
                    ),
                )
            })
    }

    fn axes(&self, item: &Item) -> Result<Axes, HidProfileError> {
        let result = match item.get_ref() {
            Value::String(name) => Axes::from_name(name).ok_or_else(|| {
                format!(
                    "\"{}\" is not a convention (one of \"ours\", \"unity\", \
                     \"z_up_right_handed\", \"openvr\", or three signed axes like \
                     [\"-x\", \"y\", \"z\"])",
                    escaped(name)
                )
            }),
            Value::Array(names) => {
                let names: Option<Vec<&str>> = names.iter().map(Value::as_str).collect();
                names
                    .ok_or_else(|| "the axes must be strings like \"-x\"".to_owned())
                    .and_then(|names| Axes::from_signed(&names))
            }
            other => Err(format!("{} is not a convention", shown(other))),
        };
        result.map_err(|message| self.error(item, "axes", message))
    }

    fn id(&self, item: &Item, name: &str) -> Result<u16, HidProfileError> {
        let number = match item.get_ref() {
            Value::Integer(n) => u16::try_from(*n).ok(),
            Value::String(s) => s
                .strip_prefix("0x")
                .or_else(|| s.strip_prefix("0X"))
                .and_then(|hex| u16::from_str_radix(hex, 16).ok()),
            _ => None,
        };
        number.ok_or_else(|| {
            self.error(
                item,
                name,
                format!(
                    "{} is not a 16-bit id (a number, or hex text like \"0x28de\")",
                    shown(item.get_ref())
                ),
            )
        })
    }

    fn optional_id(&self, item: &Option<Item>, name: &str) -> Result<Option<u16>, HidProfileError> {
        item.as_ref().map(|i| self.id(i, name)).transpose()
    }

    fn report_id(&self, item: &Item) -> Result<u8, HidProfileError> {
        let id = self.id(item, "report_id")?;
        u8::try_from(id).ok().filter(|id| *id != 0).ok_or_else(|| {
            self.error(
                item,
                "report_id",
                format!(
                    "{id} is not a report id (1 to 255; leave report_id out for a device \
                     without numbered reports)"
                ),
            )
        })
    }

    fn report_length(&self, item: &Item) -> Result<usize, HidProfileError> {
        item.get_ref()
            .as_integer()
            .and_then(|n| usize::try_from(n).ok())
            .filter(|n| (1..=MAX_REPORT_LENGTH).contains(n))
            .ok_or_else(|| {
                self.error(
                    item,
                    "report_length",
                    format!(
                        "{} is not a report length (1 to {MAX_REPORT_LENGTH} bytes)",
                        shown(item.get_ref())
                    ),
                )
            })
    }

    fn path(&self, item: &Item) -> Result<String, HidProfileError> {
        item.get_ref()
            .as_str()
            .filter(|p| !p.is_empty() && p.len() <= MAX_PATH_BYTES && !p.contains('\0'))
            .map(str::to_owned)
            .ok_or_else(|| {
                self.error(
                    item,
                    "path",
                    format!(
                        "{} is not a device path (text like \"/dev/hidraw3\")",
                        shown(item.get_ref())
                    ),
                )
            })
    }

    fn refuse_unknown_keys(
        &self,
        item: &Item,
        name: &str,
        table: &toml::Table,
        known: &[&str],
    ) -> Result<(), HidProfileError> {
        match table.keys().find(|k| !known.contains(&k.as_str())) {
            Some(key) => Err(self.error(
                item,
                name,
                format!(
                    "unknown key \"{}\" (a field has offset, type, endian, scale)",
                    escaped(key)
                ),
            )),
            None => Ok(()),
        }
    }

    fn error(&self, item: &Item, field: &str, message: String) -> HidProfileError {
        HidProfileError::Field {
            line: line_at(self.text, item.span().start),
            field: field.to_owned(),
            message,
        }
    }
}

impl Defaults {
    /// These settings, the `outer` ones where these have none.
    fn over(self, outer: Defaults) -> Defaults {
        Defaults {
            kind: self.kind.or(outer.kind),
            endian: self.endian.or(outer.endian),
            position_scale: self.position_scale.or(outer.position_scale),
            rotation_scale: self.rotation_scale.or(outer.rotation_scale),
        }
    }
}

/// The line (1 for the first) that byte `offset` of `text` is on.
fn line_at(text: &str, offset: usize) -> usize {
    let before = text.as_bytes().get(..offset).unwrap_or(text.as_bytes());
    before.iter().filter(|&&b| b == b'\n').count() + 1
}

/// A value as the file wrote it, for a message (control characters escaped; long values cut).
fn shown(value: &Value) -> String {
    let text = value.to_string();
    let cut: String = text.chars().take(60).collect();
    let more = if cut.len() < text.len() { "..." } else { "" };
    format!("{}{more}", escaped(&cut))
}

/// toml's message (line, column, the line quoted), each line's control characters escaped.
fn toml_error(err: &toml::de::Error) -> HidProfileError {
    let lines: Vec<String> = err.to_string().lines().map(escaped).collect();
    HidProfileError::Toml(lines.join("\n"))
}
