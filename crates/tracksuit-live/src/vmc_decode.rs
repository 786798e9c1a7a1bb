//! The VMC protocol's tracker messages (Virtual Motion Capture protocol 2.x, OSC over UDP)
//! decoded from one packet: `/VMC/Ext/Hmd/Pos`, `/VMC/Ext/Con/Pos` and `/VMC/Ext/Tra/Pos`, each
//! `(serial: string, px, py, pz, qx, qy, qz, qw: float)` in Unity's coordinates, bundles
//! included. Hostile packets are dropped and counted in [`SourceStats`], never a panic:
//! oversized, not OSC, truncated, bundles nested deeper than [`MAX_BUNDLE_DEPTH`], wrong argument
//! counts or types, NaN or out-of-range values, serials longer than [`MAX_SERIAL_BYTES`].

use glam::{Quat, Vec3};
use rosc::{OscMessage, OscPacket, OscType};
use tracksuit_trackers::{MAX_POSITION_M, TrackerPose};

use crate::SourceStats;
use crate::role_map::MAX_SERIAL_BYTES;
use crate::unity::pose_from_unity;

/// Largest packet decoded, bytes (a VMC sender's bundles are a few kB).
pub const MAX_PACKET_BYTES: usize = 32 * 1024;

/// Deepest nesting of bundles decoded (senders nest none or one).
pub const MAX_BUNDLE_DEPTH: usize = 4;

/// Which VMC message a reading came in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VmcDevice {
    /// `/VMC/Ext/Hmd/Pos`: the headset.
    Hmd,
    /// `/VMC/Ext/Con/Pos`: a controller.
    Controller,
    /// `/VMC/Ext/Tra/Pos`: a tracker.
    Tracker,
}

impl VmcDevice {
    /// The device a message address names, if it is one of the three pose messages.
    pub fn of_address(address: &str) -> Option<Self> {
        match address {
            "/VMC/Ext/Hmd/Pos" => Some(Self::Hmd),
            "/VMC/Ext/Con/Pos" => Some(Self::Controller),
            "/VMC/Ext/Tra/Pos" => Some(Self::Tracker),
            _ => None,
        }
    }

    /// The message address.
    pub fn address(self) -> &'static str {
        match self {
            Self::Hmd => "/VMC/Ext/Hmd/Pos",
            Self::Controller => "/VMC/Ext/Con/Pos",
            Self::Tracker => "/VMC/Ext/Tra/Pos",
        }
    }
}

/// One device pose read from a packet, in our world.
#[derive(Debug, Clone, PartialEq)]
pub struct VmcReading {
    /// The message it came in.
    pub device: VmcDevice,
    /// The sender's name for the device (a role name, or e.g. a SteamVR serial).
    pub serial: String,
    /// Its pose, converted from Unity's coordinates to ours.
    pub pose: TrackerPose,
}

/// Decodes one UDP packet, appending its readings to `out` and counting it (and whatever in it
/// is dropped) in `stats`.
pub fn decode_vmc_packet(bytes: &[u8], stats: &mut SourceStats, out: &mut Vec<VmcReading>) {
    stats.packets += 1;
    if bytes.len() > MAX_PACKET_BYTES {
        stats.oversized += 1;
        return;
    }
    if !nesting_within(bytes, MAX_BUNDLE_DEPTH) {
        stats.malformed += 1;
        return;
    }
    // The decoder stops a bundle at its first bad element and hands back the rest: bytes left
    // over mean a truncated or garbled packet, dropped whole.
    match rosc::decoder::decode_udp(bytes) {
        Ok(([], packet)) => visit(&packet, stats, out),
        _ => stats.malformed += 1,
    }
}

/// Walks a packet's messages.
fn visit(packet: &OscPacket, stats: &mut SourceStats, out: &mut Vec<VmcReading>) {
    match packet {
        OscPacket::Message(message) => read_message(message, stats, out),
        OscPacket::Bundle(bundle) => {
            for inner in &bundle.content {
                visit(inner, stats, out);
            }
        }
    }
}

/// One message: a reading, or a count of why not.
fn read_message(message: &OscMessage, stats: &mut SourceStats, out: &mut Vec<VmcReading>) {
    let Some(device) = VmcDevice::of_address(&message.addr) else {
        stats.unknown_address += 1;
        return;
    };
    let Some((serial, values)) = pose_arguments(&message.args) else {
        stats.wrong_arguments += 1;
        return;
    };
    if serial.is_empty() || serial.len() > MAX_SERIAL_BYTES {
        stats.wrong_arguments += 1;
        return;
    }
    let Some(pose) = pose_of(values) else {
        stats.non_finite += 1;
        return;
    };
    out.push(VmcReading {
        device,
        serial: serial.to_owned(),
        pose,
    });
}

/// `(serial, 7 numbers)` from a pose message's arguments (floats; doubles accepted).
fn pose_arguments(args: &[OscType]) -> Option<(&str, [f64; 7])> {
    let [OscType::String(serial), rest @ ..] = args else {
        return None;
    };
    if rest.len() != 7 {
        return None;
    }
    let mut values = [0.0; 7];
    for (value, arg) in values.iter_mut().zip(rest) {
        *value = match arg {
            OscType::Float(v) => f64::from(*v),
            OscType::Double(v) => *v,
            _ => return None,
        };
    }
    Some((serial, values))
}

/// The pose of `[px, py, pz, qx, qy, qz, qw]` (Unity), if finite, within
/// [`MAX_POSITION_M`] and with a quaternion of plausible length (0.5..2, normalised).
fn pose_of(v: [f64; 7]) -> Option<TrackerPose> {
    if v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let pos = Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
    if pos.abs().max_element() > MAX_POSITION_M {
        return None;
    }
    let rot = Quat::from_xyzw(v[3] as f32, v[4] as f32, v[5] as f32, v[6] as f32);
    let length = rot.length();
    if !(0.5..=2.0).contains(&length) {
        return None;
    }
    Some(pose_from_unity(pos, rot / length))
}

/// Whether the bundles in `bytes` nest at most `depth` deep (checked before the OSC decoder
/// runs, whose recursion a crafted packet could otherwise drive). Anything that is not a
/// well-formed bundle header is left to the decoder.
fn nesting_within(bytes: &[u8], depth: usize) -> bool {
    const BUNDLE_TAG: &[u8] = b"#bundle\0";
    const HEADER_BYTES: usize = 16;
    if !bytes.starts_with(BUNDLE_TAG) {
        return true;
    }
    if depth == 0 {
        return false;
    }
    let mut rest = bytes.get(HEADER_BYTES..).unwrap_or_default();
    while let Some((size, after)) = rest.split_first_chunk::<4>() {
        let size = u32::from_be_bytes(*size) as usize;
        let Some(element) = after.get(..size) else {
            return true;
        };
        if !nesting_within(element, depth - 1) {
            return false;
        }
        rest = &after[size..];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use rosc::{OscBundle, OscTime, encoder};

    fn pose_message(address: &str, serial: &str, v: [f32; 7]) -> OscPacket {
        let mut args = vec![OscType::String(serial.into())];
        args.extend(v.iter().map(|x| OscType::Float(*x)));
        OscPacket::Message(OscMessage {
            addr: address.into(),
            args,
        })
    }

    fn bundle(content: Vec<OscPacket>) -> OscPacket {
        OscPacket::Bundle(OscBundle {
            timetag: OscTime::from((0, 1)),
            content,
        })
    }

    fn decode(bytes: &[u8]) -> (Vec<VmcReading>, SourceStats) {
        let mut stats = SourceStats::default();
        let mut out = Vec::new();
        decode_vmc_packet(bytes, &mut stats, &mut out);
        (out, stats)
    }

    #[test]
    fn a_bundle_of_the_three_pose_messages_is_read_in_our_coordinates() {
        let packet = bundle(vec![
            pose_message(
                "/VMC/Ext/Hmd/Pos",
                "HMD",
                [0.1, 1.6, 0.2, 0.0, 0.0, 0.0, 1.0],
            ),
            pose_message(
                "/VMC/Ext/Con/Pos",
                "LHR-CON",
                [0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 2.0],
            ),
            pose_message(
                "/VMC/Ext/Tra/Pos",
                "left_ankle",
                [-0.1, 0.1, 0.0, 0.0, 0.6, 0.0, 0.8],
            ),
        ]);
        let (readings, stats) = decode(&encoder::encode(&packet).unwrap());
        assert_eq!(stats.packets, 1);
        assert_eq!(stats.dropped(), 0);
        assert_eq!(readings.len(), 3);
        assert_eq!(readings[0].device, VmcDevice::Hmd);
        assert_eq!(readings[0].pose.pos_world, Vec3::new(-0.1, 1.6, 0.2));
        // A quaternion of length 2 is normalised.
        assert!(readings[1].pose.rot_world.abs_diff_eq(Quat::IDENTITY, 1e-6));
        assert_eq!(readings[2].serial, "left_ankle");
        assert!(
            readings[2]
                .pose
                .rot_world
                .abs_diff_eq(Quat::from_xyzw(0.0, -0.6, 0.0, 0.8), 1e-6)
        );
    }

    #[test]
    fn bad_messages_are_counted_by_reason_and_the_good_ones_kept() {
        let good = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let wrong_type = OscPacket::Message(OscMessage {
            addr: "/VMC/Ext/Tra/Pos".into(),
            args: vec![OscType::String("x".into()), OscType::Int(1)],
        });
        let packet = bundle(vec![
            pose_message("/VMC/Ext/Tra/Pos", "pelvis", good),
            pose_message("/VMC/Ext/Nope", "pelvis", good),
            wrong_type,
            pose_message(
                "/VMC/Ext/Tra/Pos",
                "nan",
                [f32::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            ),
            pose_message(
                "/VMC/Ext/Tra/Pos",
                "far",
                [2e4, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            ),
            pose_message("/VMC/Ext/Tra/Pos", "zero", [0.0; 7]),
            pose_message("/VMC/Ext/Tra/Pos", &"s".repeat(MAX_SERIAL_BYTES + 1), good),
        ]);
        let (readings, stats) = decode(&encoder::encode(&packet).unwrap());
        assert_eq!(readings.len(), 1);
        assert_eq!(stats.unknown_address, 1);
        assert_eq!(stats.wrong_arguments, 2);
        assert_eq!(stats.non_finite, 3);
    }

    #[test]
    fn truncated_garbled_oversized_and_deeply_nested_packets_are_dropped() {
        let bytes = encoder::encode(&bundle(vec![pose_message(
            "/VMC/Ext/Tra/Pos",
            "head",
            [0.0, 1.7, 0.0, 0.0, 0.0, 0.0, 1.0],
        )]))
        .unwrap();
        for cut in 1..bytes.len() {
            let (readings, stats) = decode(&bytes[..cut]);
            assert!(readings.is_empty(), "cut at {cut}");
            assert_eq!(stats.packets, 1);
        }
        // A bundle of two cut inside its second message loses both.
        let two = encoder::encode(&bundle(vec![
            pose_message(
                "/VMC/Ext/Tra/Pos",
                "head",
                [0.0, 1.7, 0.0, 0.0, 0.0, 0.0, 1.0],
            ),
            pose_message(
                "/VMC/Ext/Tra/Pos",
                "pelvis",
                [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            ),
        ]))
        .unwrap();
        let (readings, stats) = decode(&two[..two.len() - 8]);
        assert!(readings.is_empty());
        assert_eq!(stats.malformed, 1);
        let (_, stats) = decode(b"hello, not OSC at all");
        assert_eq!(stats.malformed, 1);
        let (_, stats) = decode(&vec![0u8; MAX_PACKET_BYTES + 1]);
        assert_eq!(stats.oversized, 1);
        let mut nested = pose_message("/VMC/Ext/Tra/Pos", "head", [0.0; 7]);
        for _ in 0..=MAX_BUNDLE_DEPTH {
            nested = bundle(vec![nested]);
        }
        let (readings, stats) = decode(&encoder::encode(&nested).unwrap());
        assert!(readings.is_empty());
        assert_eq!(stats.malformed, 1);
    }

    #[test]
    fn doubles_are_accepted_as_floats() {
        let mut args = vec![OscType::String("head".into())];
        args.extend([0.0, 1.7, 0.0, 0.0, 0.0, 0.0, 1.0].map(OscType::Double));
        let packet = OscPacket::Message(OscMessage {
            addr: "/VMC/Ext/Tra/Pos".into(),
            args,
        });
        let (readings, _) = decode(&encoder::encode(&packet).unwrap());
        assert_eq!(readings.len(), 1);
    }
}
