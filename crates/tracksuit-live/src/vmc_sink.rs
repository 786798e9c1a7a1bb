//! [`VmcSink`]: the reconstructed character sent as VMC protocol messages over UDP, one bundle
//! a frame: `/VMC/Ext/OK`, `/VMC/Ext/T`, `/VMC/Ext/Root/Pos` and a `/VMC/Ext/Bone/Pos` for each
//! of the 51 bones of [`VMC_BONES`] (fingers included), in Unity's coordinates. A bone's
//! rotation is its local rotation from the T-pose (ours is the T-pose at zero rotation, as a
//! VMC humanoid's is), its position its offset in its parent; the Hips carry the character's
//! place in the world and the root stays at the origin.

use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};

use glam::{Quat, Vec3};
use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType};
use tracksuit_engine::{EngineFrame, TrackerStatus};
use tracksuit_math::Skeleton;

use crate::unity::{pos_to_unity, rot_to_unity};
use crate::vmc_bones::VMC_BONES;
use crate::{FrameSink, LiveError};

/// The VMC protocol's usual port of a receiver (a performer app such as VSeeFace or Warudo).
pub const DEFAULT_VMC_OUT_PORT: u16 = 39540;

/// The default receiver: this computer.
pub const DEFAULT_VMC_OUT: SocketAddr =
    SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), DEFAULT_VMC_OUT_PORT);

/// VMC output to one receiver.
pub struct VmcSink {
    name: String,
    socket: UdpSocket,
    to: SocketAddr,
    /// The skeleton index of each bone of [`VMC_BONES`].
    joints: Vec<usize>,
    buffer: Vec<u8>,
}

impl VmcSink {
    /// A sink sending to `to`, for frames posed on skeletons with the joints of `skeleton`
    /// (the engine's character: every bone of [`VMC_BONES`] must be there).
    pub fn open(to: SocketAddr, skeleton: &Skeleton) -> Result<Self, LiveError> {
        let joints = VMC_BONES
            .iter()
            .map(|(joint, _)| {
                skeleton
                    .require(joint)
                    .map_err(|e| LiveError::Config(e.to_string()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let local: SocketAddr = match (to.ip(), to.ip().is_loopback()) {
            (IpAddr::V4(_), true) => (Ipv4Addr::LOCALHOST, 0).into(),
            (IpAddr::V4(_), false) => (Ipv4Addr::UNSPECIFIED, 0).into(),
            (IpAddr::V6(_), true) => (Ipv6Addr::LOCALHOST, 0).into(),
            (IpAddr::V6(_), false) => (Ipv6Addr::UNSPECIFIED, 0).into(),
        };
        let socket = UdpSocket::bind(local).map_err(|err| LiveError::Socket {
            what: format!("VMC output to {to}"),
            err,
        })?;
        Ok(Self {
            name: format!("VMC to {to}"),
            socket,
            to,
            joints,
            buffer: Vec::with_capacity(8 * 1024),
        })
    }

    /// The frame as one OSC bundle.
    pub fn bundle(&self, frame: &EngineFrame, skeleton: &Skeleton) -> OscPacket {
        let tracking = frame.trackers.iter().any(|s| *s != TrackerStatus::Lost);
        let mut content = Vec::with_capacity(VMC_BONES.len() + 3);
        content.push(message(
            "/VMC/Ext/OK",
            vec![
                OscType::Int(1),
                OscType::Int(3),
                OscType::Int(0),
                OscType::Int(i32::from(tracking)),
            ],
        ));
        content.push(message(
            "/VMC/Ext/T",
            vec![OscType::Float(frame.shown_time_secs as f32)],
        ));
        content.push(pose_message(
            "/VMC/Ext/Root/Pos",
            "root",
            Vec3::ZERO,
            Quat::IDENTITY,
        ));
        let offsets = skeleton.offsets_in_parent();
        for (&joint, (_, bone)) in self.joints.iter().zip(VMC_BONES) {
            let rot = frame.pose.rot_local.get(joint).copied().unwrap_or_default();
            let pos = if joint == 0 {
                frame.pose.root_pos_world
            } else {
                offsets.get(joint).copied().unwrap_or_default()
            };
            content.push(pose_message(
                "/VMC/Ext/Bone/Pos",
                bone,
                pos_to_unity(pos),
                rot_to_unity(rot),
            ));
        }
        OscPacket::Bundle(OscBundle {
            timetag: OscTime::from((0, 1)),
            content,
        })
    }
}

impl FrameSink for VmcSink {
    fn name(&self) -> &str {
        &self.name
    }

    fn send(&mut self, frame: &EngineFrame, skeleton: &Skeleton) -> Result<(), LiveError> {
        let packet = self.bundle(frame, skeleton);
        self.buffer.clear();
        rosc::encoder::encode_into(&packet, &mut self.buffer)
            .map_err(|e| LiveError::Config(format!("encoding a VMC bundle: {e}")))?;
        self.socket
            .send_to(&self.buffer, self.to)
            .map_err(|err| LiveError::Socket {
                what: self.name.clone(),
                err,
            })?;
        Ok(())
    }
}

/// An OSC message.
fn message(address: &str, args: Vec<OscType>) -> OscPacket {
    OscPacket::Message(OscMessage {
        addr: address.to_owned(),
        args,
    })
}

/// A VMC pose message: `(name, px, py, pz, qx, qy, qz, qw)`, Unity's coordinates.
fn pose_message(address: &str, name: &str, pos: Vec3, rot: Quat) -> OscPacket {
    let mut args = Vec::with_capacity(8);
    args.push(OscType::String(name.to_owned()));
    args.extend(
        [pos.x, pos.y, pos.z, rot.x, rot.y, rot.z, rot.w]
            .into_iter()
            .map(OscType::Float),
    );
    message(address, args)
}
