//! [`VmcSource`]: VMC tracker messages received over UDP on a thread of their own, each
//! packet's readings mapped to roles ([`RoleMap`]) and queued for the engine
//! ([`BoundedQueue`]: when the engine falls behind, the oldest packets go).

use std::collections::BTreeMap;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tracksuit_trackers::{TrackerPose, TrackerSample};

use crate::role_map::{MAX_SERIALS, auto_assign};
use crate::vmc_decode::{VmcDevice, VmcReading, decode_vmc_packet};
use crate::{Arrival, BoundedQueue, LiveError, RoleMap, SourceStats, TrackerSource};

/// The VMC protocol's usual port for motion going to a performer app.
pub const DEFAULT_VMC_IN_PORT: u16 = 39539;

/// Packets waiting for the engine at most: 0.7 s of a 90 Hz sender's bundles, so a moment's
/// stall of the machine loses nothing, while a sender far faster than the engine only ever
/// leaves it the newest 64.
pub const DEFAULT_QUEUE_PACKETS: usize = 64;

/// How long the receiving thread waits before looking whether it should stop.
const RECEIVE_POLL: Duration = Duration::from_millis(50);

/// How recently a device must have been seen to take part in an auto-assign, seconds.
const ASSIGN_MAX_AGE_SECS: f32 = 0.5;

/// Where and from whom a [`VmcSource`] receives.
#[derive(Debug, Clone)]
pub struct VmcSourceConfig {
    /// The address to bind (default 127.0.0.1:39539: only this computer can send).
    pub bind: SocketAddr,
    /// Accept packets from this address only (any when `None`).
    pub allow_from: Option<IpAddr>,
    /// Serial to role, for the serials that are not role names.
    pub roles: RoleMap,
    /// Packets queued for the engine at most.
    pub queue_packets: usize,
}

impl Default for VmcSourceConfig {
    fn default() -> Self {
        Self {
            bind: SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), DEFAULT_VMC_IN_PORT),
            allow_from: None,
            roles: RoleMap::default(),
            queue_packets: DEFAULT_QUEUE_PACKETS,
        }
    }
}

/// The address a `--vmc-in` argument names: `PORT` (on 127.0.0.1) or `ADDRESS:PORT`.
pub fn parse_vmc_in(text: &str) -> Result<SocketAddr, String> {
    if let Ok(port) = text.parse::<u16>() {
        return Ok(SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port));
    }
    text.parse().map_err(|_| {
        format!(
            "--vmc-in `{}`: expected a port (39539) or ADDRESS:PORT (0.0.0.0:39539)",
            tracksuit_fs::escape::escaped(text)
        )
    })
}

/// A device a sender has sent, as last seen.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenDevice {
    /// The sender's name for it.
    pub serial: String,
    /// The message it came in.
    pub device: VmcDevice,
    /// Its newest pose, our world.
    pub pose: TrackerPose,
    /// Seconds since it was last seen.
    pub age_secs: f32,
    /// The role it drives, if any.
    pub role: Option<tracksuit_trackers::TrackerRole>,
}

/// What the receiving thread and the engine side share.
struct Shared {
    stats: Mutex<SourceStats>,
    roles: Mutex<RoleMap>,
    /// Serial to (device, pose, when seen), at most [`MAX_SERIALS`].
    seen: Mutex<BTreeMap<String, (VmcDevice, TrackerPose, Instant)>>,
    queue: BoundedQueue<Arrival>,
    stop: AtomicBool,
    started: Instant,
}

/// VMC tracker input on a UDP port.
pub struct VmcSource {
    name: String,
    local_addr: SocketAddr,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl VmcSource {
    /// Binds the socket and starts receiving. Binding to anything but a loopback address logs
    /// a warning: anyone who can reach it can drive the avatar.
    pub fn open(config: VmcSourceConfig) -> Result<Self, LiveError> {
        let what = format!("VMC input on {}", config.bind);
        let socket_error = |err| LiveError::Socket {
            what: what.clone(),
            err,
        };
        let socket = UdpSocket::bind(config.bind).map_err(socket_error)?;
        socket
            .set_read_timeout(Some(RECEIVE_POLL))
            .map_err(socket_error)?;
        let local_addr = socket.local_addr().map_err(socket_error)?;
        if !local_addr.ip().is_loopback() {
            tracing::warn!(
                "VMC input listens on {local_addr}: anyone who can reach it can drive the avatar \
                 (--allow-from ADDR accepts one sender only)"
            );
        }
        let shared = Arc::new(Shared {
            stats: Mutex::new(SourceStats::default()),
            roles: Mutex::new(config.roles),
            seen: Mutex::new(BTreeMap::new()),
            queue: BoundedQueue::new(config.queue_packets),
            stop: AtomicBool::new(false),
            started: Instant::now(),
        });
        let receiver = Arc::clone(&shared);
        let allow_from = config.allow_from;
        let thread = std::thread::Builder::new()
            .name("tracksuit-vmc-in".into())
            .spawn(move || receive_loop(&socket, allow_from, &receiver))
            .map_err(socket_error)?;
        Ok(Self {
            name: format!("VMC on {local_addr}"),
            local_addr,
            shared,
            thread: Some(thread),
        })
    }

    /// The address the socket is bound to (the port chosen when 0 was asked for).
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Replaces the serial-to-role map (e.g. after an auto-assign).
    pub fn set_roles(&self, roles: RoleMap) {
        if let Ok(mut current) = self.shared.roles.lock() {
            *current = roles;
        }
    }

    /// The devices seen so far, newest pose each, sorted by serial.
    pub fn seen_devices(&self) -> Vec<SeenDevice> {
        let roles = self
            .shared
            .roles
            .lock()
            .map(|r| r.clone())
            .unwrap_or_default();
        let Ok(seen) = self.shared.seen.lock() else {
            return Vec::new();
        };
        seen.iter()
            .map(|(serial, (device, pose, at))| SeenDevice {
                serial: serial.clone(),
                device: *device,
                pose: *pose,
                age_secs: at.elapsed().as_secs_f32(),
                role: roles.role_of(serial),
            })
            .collect()
    }

    /// Assigns roles to the six devices seen in the last half second, the user standing in a
    /// T-pose ([`auto_assign`]; the headset, when one sends, is the head), and uses them.
    pub fn auto_assign(&self) -> Result<RoleMap, String> {
        let fresh: Vec<SeenDevice> = self
            .seen_devices()
            .into_iter()
            .filter(|d| d.age_secs < ASSIGN_MAX_AGE_SECS)
            .collect();
        let head = fresh.iter().find(|d| d.device == VmcDevice::Hmd);
        let poses: Vec<(String, TrackerPose)> =
            fresh.iter().map(|d| (d.serial.clone(), d.pose)).collect();
        let roles = auto_assign(&poses, head.map(|d| d.serial.as_str()))?;
        self.set_roles(roles.clone());
        Ok(roles)
    }
}

impl TrackerSource for VmcSource {
    fn name(&self) -> &str {
        &self.name
    }

    fn next(&mut self, timeout: Duration) -> Result<Option<Arrival>, LiveError> {
        Ok(self.shared.queue.pop(timeout))
    }

    fn now_secs(&self) -> f64 {
        self.shared.started.elapsed().as_secs_f64()
    }

    fn stats(&self) -> SourceStats {
        self.shared.stats.lock().map(|s| *s).unwrap_or_default()
    }
}

impl Drop for VmcSource {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The receiving thread: packets in until told to stop.
fn receive_loop(socket: &UdpSocket, allow_from: Option<IpAddr>, shared: &Shared) {
    // One byte more than a datagram can hold, so nothing is cut unseen.
    let mut buffer = vec![0u8; 65_536];
    let mut readings = Vec::new();
    while !shared.stop.load(Ordering::Relaxed) {
        let (size, from) = match socket.recv_from(&mut buffer) {
            Ok(received) => received,
            Err(e) if is_timeout(&e) => continue,
            Err(e) => {
                // E.g. an ICMP "port unreachable" reported on a later receive: not fatal.
                tracing::debug!("VMC input: {e}");
                continue;
            }
        };
        let received = Instant::now();
        let Ok(mut stats) = shared.stats.lock() else {
            return;
        };
        if allow_from.is_some_and(|allowed| allowed != from.ip()) {
            stats.packets += 1;
            stats.not_allowed += 1;
            continue;
        }
        readings.clear();
        decode_vmc_packet(&buffer[..size], &mut stats, &mut readings);
        let samples = to_samples(&readings, received, shared, &mut stats);
        if samples.is_empty() {
            continue;
        }
        stats.readings += samples.len() as u64;
        let arrival = Arrival { received, samples };
        if shared.queue.push(arrival) {
            stats.queue_full += 1;
        }
    }
}

/// The readings of a packet as samples of their roles (stamped with the arrival time), each
/// device remembered for auto-assign; readings of unmapped devices are counted.
fn to_samples(
    readings: &[VmcReading],
    received: Instant,
    shared: &Shared,
    stats: &mut SourceStats,
) -> Vec<TrackerSample> {
    let time_secs = received.duration_since(shared.started).as_secs_f64();
    let roles = shared.roles.lock().ok();
    let mut seen = shared.seen.lock().ok();
    let mut samples = Vec::with_capacity(readings.len());
    for reading in readings {
        if let Some(seen) = seen.as_mut()
            && (seen.len() < MAX_SERIALS || seen.contains_key(&reading.serial))
        {
            seen.insert(
                reading.serial.clone(),
                (reading.device, reading.pose, received),
            );
        }
        let role = match roles.as_deref() {
            Some(roles) => roles.role_of(&reading.serial),
            None => RoleMap::default().role_of(&reading.serial),
        };
        match role {
            Some(role) => samples.push(TrackerSample::new(time_secs, role, reading.pose)),
            None => stats.unmapped += 1,
        }
    }
    samples
}

/// Whether a receive error is only the read timeout.
fn is_timeout(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
    )
}
