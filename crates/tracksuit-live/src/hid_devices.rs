//! [`list_hid_devices`]: the HID devices this process can see, as [`HidDeviceSummary`]s (what
//! a profile's `vendor_id`, `product_id`, `usage_page`, `usage` and `path` are chosen from),
//! and [`permission_hint`], what to do on Linux when the list is empty.

use std::fmt;

use hidapi::{DeviceInfo, HidApi};
use tracksuit_fs::escape::escaped;

use crate::LiveError;

/// One HID interface of one device, as the system reports it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HidDeviceSummary {
    /// USB vendor id.
    pub vendor_id: u16,
    /// USB product id.
    pub product_id: u16,
    /// HID usage page of the interface's top-level collection.
    pub usage_page: u16,
    /// HID usage of the interface's top-level collection.
    pub usage: u16,
    /// The manufacturer's name, when the device gives one.
    pub manufacturer: Option<String>,
    /// The product's name, when the device gives one.
    pub product: Option<String>,
    /// The serial number, when the device gives one.
    pub serial: Option<String>,
    /// The path to open it by (`/dev/hidraw3` on Linux).
    pub path: String,
    /// The USB interface number (-1 when not USB or not known).
    pub interface: i32,
}

impl HidDeviceSummary {
    /// The summary of what hidapi reports.
    pub fn from_info(info: &DeviceInfo) -> Self {
        HidDeviceSummary {
            vendor_id: info.vendor_id(),
            product_id: info.product_id(),
            usage_page: info.usage_page(),
            usage: info.usage(),
            manufacturer: info.manufacturer_string().map(str::to_owned),
            product: info.product_string().map(str::to_owned),
            serial: info.serial_number().map(str::to_owned),
            path: info.path().to_string_lossy().into_owned(),
            interface: info.interface_number(),
        }
    }

    /// The order the list is in: ids, then path, then usage.
    fn sort_key(&self) -> (u16, u16, &str, u16, u16) {
        (
            self.vendor_id,
            self.product_id,
            &self.path,
            self.usage_page,
            self.usage,
        )
    }
}

/// One line: `28de:2300 usage 0xff00/0x0001 interface 2 "Valve" "Watchman" serial "X" at /dev/hidraw3`
/// (the device's texts with control characters escaped).
impl fmt::Display for HidDeviceSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:04x}:{:04x} usage 0x{:04x}/0x{:04x} interface {}",
            self.vendor_id, self.product_id, self.usage_page, self.usage, self.interface
        )?;
        for text in [&self.manufacturer, &self.product].into_iter().flatten() {
            write!(f, " \"{}\"", escaped(text))?;
        }
        if let Some(serial) = &self.serial {
            write!(f, " serial \"{}\"", escaped(serial))?;
        }
        write!(f, " at {}", escaped(&self.path))
    }
}

/// The HID devices visible now, sorted by vendor id, product id, path and usage. An empty
/// list on Linux often means no access to `/dev/hidraw*` ([`permission_hint`]).
pub fn list_hid_devices() -> Result<Vec<HidDeviceSummary>, LiveError> {
    let api = HidApi::new().map_err(|err| LiveError::Hid {
        what: "listing HID devices".into(),
        err,
    })?;
    let mut devices: Vec<HidDeviceSummary> =
        api.device_list().map(HidDeviceSummary::from_info).collect();
    devices.sort_by(|a, b| a.sort_key().cmp(&b.sort_key()));
    tracing::debug!(count = devices.len(), "listed HID devices");
    Ok(devices)
}

/// What to do on Linux when a device is missing from the list or cannot be opened.
pub fn permission_hint() -> &'static str {
    "On Linux, HID devices are the files /dev/hidraw*, readable only by root unless a udev \
     rule grants access; an empty list (or a device that will not open) often means no \
     access to them. Add a rule such as\n\
     \n    KERNEL==\"hidraw*\", ATTRS{idVendor}==\"28de\", MODE=\"0660\", TAG+=\"uaccess\"\n\n\
     (your device's vendor id in place of 28de) to a file like \
     /etc/udev/rules.d/70-tracksuit-hid.rules, then run \
     `sudo udevadm control --reload-rules && sudo udevadm trigger` and plug the device in \
     again. `ls -l /dev/hidraw*` shows who may read each one."
}

#[cfg(test)]
mod tests {
    use super::*;

    /// There are no HID devices here: listing works (pure Rust hidraw backend, no libudev)
    /// and finds none or some, but never fails or panics.
    #[test]
    fn listing_works_with_no_devices_present() {
        let devices = list_hid_devices().unwrap();
        let mut sorted = devices.clone();
        sorted.sort_by(|a, b| a.sort_key().cmp(&b.sort_key()));
        assert_eq!(devices, sorted);
    }

    #[test]
    fn a_summary_line_escapes_the_devices_texts() {
        let summary = HidDeviceSummary {
            vendor_id: 0x28de,
            product_id: 0x2300,
            usage_page: 0xff00,
            usage: 1,
            manufacturer: Some("Valve".into()),
            product: Some("Tracker\u{1b}[2J".into()),
            serial: None,
            path: "/dev/hidraw3".into(),
            interface: 2,
        };
        let line = summary.to_string();
        assert!(line.starts_with("28de:2300 usage 0xff00/0x0001 interface 2 \"Valve\""));
        assert!(line.ends_with(" at /dev/hidraw3"), "{line}");
        assert!(!line.contains('\u{1b}'), "{line}");
    }

    #[test]
    fn the_hint_gives_a_udev_rule_for_hidraw() {
        let hint = permission_hint();
        assert!(hint.contains(
            r#"KERNEL=="hidraw*", ATTRS{idVendor}=="28de", MODE="0660", TAG+="uaccess""#
        ));
        assert!(hint.contains("/dev/hidraw*"));
    }
}
