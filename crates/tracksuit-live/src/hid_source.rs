//! [`HidSource`]: tracker readings from a HID device described by a [`HidProfile`]. A reader
//! thread reads input reports ([`decode_arrival`] turns each into an [`Arrival`]) into a
//! drop-oldest queue the engine takes them from. A device that goes away is reopened every
//! second (its trackers go lost in the engine meanwhile); dropping the source stops the thread.

use std::ffi::CString;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use hidapi::{HidApi, HidDevice};
use tracksuit_fs::escape::escaped;
use tracksuit_trackers::TrackerSample;

use crate::hid_devices::HidDeviceSummary;
use crate::hid_profile::{HidProfile, MAX_REPORT_LENGTH};
use crate::{Arrival, BoundedQueue, LiveError, SourceStats, TrackerSource};

/// Arrivals kept waiting for the engine; older ones are dropped (and counted) beyond it.
pub const HID_QUEUE_CAPACITY: usize = 64;
/// How long one read waits for a report, milliseconds (also how soon a drop stops the thread).
const READ_TIMEOUT_MS: i32 = 100;
/// How often a device that went away is looked for again.
const REOPEN_EVERY: Duration = Duration::from_secs(1);

/// A live source reading a HID device's pose reports.
pub struct HidSource {
    name: String,
    started: Instant,
    queue: Arc<BoundedQueue<Arrival>>,
    /// What the reader thread counted.
    stats: Arc<Mutex<SourceStats>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// Something reports are read from: a HID device, or a fake in tests.
trait ReportDevice: Send {
    /// Reads one report into `buf`, waiting at most `timeout_ms`; `Ok(0)` when none came.
    fn read_report(&mut self, buf: &mut [u8], timeout_ms: i32) -> Result<usize, String>;
}

/// Opens the device again after it went away.
type Opener<D> = Box<dyn FnMut() -> Result<D, LiveError> + Send>;

/// The reader thread's state.
struct Reader<D> {
    name: String,
    profile: HidProfile,
    device: Option<D>,
    opener: Opener<D>,
    reopen_every: Duration,
    started: Instant,
    queue: Arc<BoundedQueue<Arrival>>,
    stats: Arc<Mutex<SourceStats>>,
    stop: Arc<AtomicBool>,
}

impl ReportDevice for HidDevice {
    fn read_report(&mut self, buf: &mut [u8], timeout_ms: i32) -> Result<usize, String> {
        self.read_timeout(buf, timeout_ms)
            .map_err(|e| e.to_string())
    }
}

impl HidSource {
    /// Opens the profile's device (its `path`, else the first by path of those matching its
    /// ids and usage) and starts reading it. Fails when no device matches or it cannot be
    /// opened ([`crate::permission_hint`] says why that often is on Linux).
    pub fn open(profile: HidProfile) -> Result<HidSource, LiveError> {
        let api = HidApi::new().map_err(|err| LiveError::Hid {
            what: "starting hidapi".into(),
            err,
        })?;
        let (device, path) = open_device(&api, &profile)?;
        let name = format!("HID {} at {}", profile.device_ids(), escaped(&path));
        tracing::info!(source = %name, "HID device opened");
        let opener_profile = profile.clone();
        let mut api = api;
        let opener: Opener<HidDevice> = Box::new(move || {
            api.refresh_devices().map_err(|err| LiveError::Hid {
                what: "listing HID devices".into(),
                err,
            })?;
            open_device(&api, &opener_profile).map(|(device, _)| device)
        });
        HidSource::start(name, profile, device, opener, REOPEN_EVERY)
    }

    /// Starts the reader thread on an open device.
    fn start<D: ReportDevice + 'static>(
        name: String,
        profile: HidProfile,
        device: D,
        opener: Opener<D>,
        reopen_every: Duration,
    ) -> Result<HidSource, LiveError> {
        let started = Instant::now();
        let queue = Arc::new(BoundedQueue::new(HID_QUEUE_CAPACITY));
        let stats = Arc::new(Mutex::new(SourceStats::default()));
        let stop = Arc::new(AtomicBool::new(false));
        let reader = Reader {
            name: name.clone(),
            profile,
            device: Some(device),
            opener,
            reopen_every,
            started,
            queue: Arc::clone(&queue),
            stats: Arc::clone(&stats),
            stop: Arc::clone(&stop),
        };
        let thread = std::thread::Builder::new()
            .name("tracksuit-hid".into())
            .spawn(move || reader.run())
            .map_err(|e| LiveError::Config(format!("{name}: no reader thread: {e}")))?;
        Ok(HidSource {
            name,
            started,
            queue,
            stats,
            stop,
            thread: Some(thread),
        })
    }
}

impl TrackerSource for HidSource {
    fn name(&self) -> &str {
        &self.name
    }

    fn next(&mut self, timeout: Duration) -> Result<Option<Arrival>, LiveError> {
        Ok(self.queue.pop(timeout))
    }

    fn now_secs(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    fn stats(&self) -> SourceStats {
        self.stats.lock().map(|s| *s).unwrap_or_default()
    }
}

impl Drop for HidSource {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            tracing::warn!(source = %self.name, "the HID reader thread panicked");
        }
    }
}

/// One report's readings, stamped `time_secs` (the source's clock), and what it adds to the
/// source's counts: a packet; readings; malformed when it is short or of another report id;
/// non-finite for each pose refused. `None` when no pose in it is usable.
pub fn decode_arrival(
    profile: &HidProfile,
    bytes: &[u8],
    received: Instant,
    time_secs: f64,
) -> (Option<Arrival>, SourceStats) {
    let mut stats = SourceStats {
        packets: 1,
        ..SourceStats::default()
    };
    if let Err(err) = profile.check_report(bytes) {
        tracing::trace!(%err, "HID report dropped");
        stats.malformed = 1;
        return (None, stats);
    }
    let mut samples = Vec::with_capacity(profile.trackers().len());
    for layout in profile.trackers() {
        match profile.decode_tracker(layout, bytes) {
            Ok(pose) => samples.push(TrackerSample::new(time_secs, layout.role, pose)),
            Err(err) if err.is_malformed() => stats.malformed = 1,
            Err(err) => {
                tracing::trace!(%err, "HID pose refused");
                stats.non_finite += 1;
            }
        }
    }
    stats.readings = samples.len() as u64;
    let arrival = (!samples.is_empty()).then_some(Arrival { received, samples });
    (arrival, stats)
}

/// Opens the profile's device; returns it and its path.
fn open_device(api: &HidApi, profile: &HidProfile) -> Result<(HidDevice, String), LiveError> {
    let path = match profile.path() {
        Some(path) => path.to_owned(),
        None => find_path(api, profile)?,
    };
    let what = format!(
        "opening HID device {} at {}",
        profile.device_ids(),
        escaped(&path)
    );
    let c_path = CString::new(path.as_bytes())
        .map_err(|_| LiveError::Config(format!("{what}: the path holds a NUL byte")))?;
    let device = api
        .open_path(&c_path)
        .map_err(|err| LiveError::Hid { what, err })?;
    Ok((device, path))
}

/// The path of the first device (by path) matching the profile's ids and usage.
fn find_path(api: &HidApi, profile: &HidProfile) -> Result<String, LiveError> {
    api.device_list()
        .map(HidDeviceSummary::from_info)
        .filter(|device| matches(profile, device))
        .map(|device| device.path)
        .min()
        .ok_or_else(|| LiveError::HidDeviceNotFound {
            wanted: wanted(profile),
        })
}

/// Whether `device` is the profile's: its ids, and its usage page and usage where given.
fn matches(profile: &HidProfile, device: &HidDeviceSummary) -> bool {
    device.vendor_id == profile.vendor_id()
        && device.product_id == profile.product_id()
        && profile.usage_page().is_none_or(|u| u == device.usage_page)
        && profile.usage().is_none_or(|u| u == device.usage)
}

/// The device a profile wants, in words.
fn wanted(profile: &HidProfile) -> String {
    let mut text = profile.device_ids();
    if let Some(page) = profile.usage_page() {
        text += &format!(" usage page 0x{page:04x}");
    }
    if let Some(usage) = profile.usage() {
        text += &format!(" usage 0x{usage:04x}");
    }
    text
}

impl<D: ReportDevice> Reader<D> {
    fn run(mut self) {
        let mut buf = vec![0u8; MAX_REPORT_LENGTH + 1];
        while !self.stop.load(Ordering::Relaxed) {
            match self.device.take() {
                Some(device) => self.read_from(device, &mut buf),
                None => self.reopen(),
            }
        }
        tracing::debug!(source = %self.name, "HID reader stopped");
    }

    /// Reads one report (keeping the device unless it failed).
    fn read_from(&mut self, mut device: D, buf: &mut [u8]) {
        match device.read_report(buf, READ_TIMEOUT_MS) {
            Ok(0) => self.device = Some(device),
            Ok(n) => {
                self.handle(buf.get(..n).unwrap_or(buf));
                self.device = Some(device);
            }
            Err(err) => tracing::warn!(
                source = %self.name,
                err = %escaped(&err),
                "HID device gone; looking for it again every {:?}",
                self.reopen_every
            ),
        }
    }

    fn handle(&self, report: &[u8]) {
        let time_secs = self.started.elapsed().as_secs_f64();
        let (arrival, mut delta) = decode_arrival(&self.profile, report, Instant::now(), time_secs);
        if let Some(arrival) = arrival
            && self.queue.push(arrival)
        {
            delta.queue_full = 1;
        }
        if let Ok(mut stats) = self.stats.lock() {
            stats.add(&delta);
        }
    }

    /// Waits `reopen_every` (unless stopped), then tries to open the device again.
    fn reopen(&mut self) {
        let until = Instant::now() + self.reopen_every;
        while !self.stop.load(Ordering::Relaxed) && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(20).min(self.reopen_every));
        }
        if self.stop.load(Ordering::Relaxed) {
            return;
        }
        match (self.opener)() {
            Ok(device) => {
                tracing::info!(source = %self.name, "HID device back");
                self.device = Some(device);
            }
            Err(err) => tracing::debug!(source = %self.name, %err, "HID device still gone"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;
    use std::sync::Mutex;

    const PROFILE: &str = r#"
        vendor_id = "0x1209"
        product_id = 0x0001
        report_id = 2
        report_length = 29
        type = "f32"
        [[tracker]]
        role = "head"
        position = { x = 1, y = 5, z = 9 }
        rotation = { x = 13, y = 17, z = 21, w = 25 }
    "#;

    /// A report of the profile above: id 2, the head at (x, 1.5, 0) facing forward.
    fn report(x: f32) -> Vec<u8> {
        let mut bytes = vec![2];
        for v in [x, 1.5, 0.0, 0.0, 0.0, 0.0, 1.0] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes
    }

    /// A device that gives its scripted reads, then times out (`Ok(0)`) forever.
    struct FakeDevice(VecDeque<Result<Vec<u8>, String>>);

    impl ReportDevice for FakeDevice {
        fn read_report(&mut self, buf: &mut [u8], _timeout_ms: i32) -> Result<usize, String> {
            let Some(read) = self.0.pop_front() else {
                std::thread::sleep(Duration::from_millis(1));
                return Ok(0);
            };
            let bytes = read?;
            let n = bytes.len().min(buf.len());
            buf[..n].copy_from_slice(&bytes[..n]);
            Ok(n)
        }
    }

    fn profile() -> HidProfile {
        HidProfile::from_toml_str(PROFILE).unwrap()
    }

    #[test]
    fn decoding_counts_packets_readings_and_malformed_reports() {
        let now = Instant::now();
        let (arrival, stats) = decode_arrival(&profile(), &report(0.25), now, 3.5);
        let arrival = arrival.unwrap();
        assert_eq!(arrival.received, now);
        assert_eq!(arrival.samples.len(), 1);
        let sample = arrival.samples[0];
        assert_eq!(sample.time_secs, 3.5);
        assert_eq!(sample.pose.pos_world, glam::Vec3::new(0.25, 1.5, 0.0));
        assert_eq!((stats.packets, stats.readings, stats.malformed), (1, 1, 0));

        let (arrival, stats) = decode_arrival(&profile(), &report(0.25)[..20], now, 0.0);
        assert!(arrival.is_none());
        assert_eq!((stats.packets, stats.readings, stats.malformed), (1, 0, 1));
        let (arrival, stats) = decode_arrival(&profile(), &report(f32::NAN), now, 0.0);
        assert!(arrival.is_none());
        assert_eq!((stats.malformed, stats.non_finite), (0, 1));
    }

    /// The thread end to end with a fake device: reports arrive in order and are counted, a
    /// read error makes it reopen the device (here at the second try), and dropping the source
    /// stops the thread.
    #[test]
    fn the_reader_thread_delivers_reopens_a_lost_device_and_stops_on_drop() {
        let first = FakeDevice(VecDeque::from([
            Ok(report(0.1)),
            Ok(vec![9, 9]),
            Err("device disconnected".into()),
        ]));
        let tries = Arc::new(Mutex::new(0));
        let counted = Arc::clone(&tries);
        let opener: Opener<FakeDevice> = Box::new(move || {
            let mut tries = counted.lock().unwrap();
            *tries += 1;
            if *tries < 2 {
                return Err(LiveError::Config("still unplugged".into()));
            }
            Ok(FakeDevice(VecDeque::from([Ok(report(0.2))])))
        });
        let mut source = HidSource::start(
            "fake".into(),
            profile(),
            first,
            opener,
            Duration::from_millis(5),
        )
        .unwrap();
        let xs: Vec<f32> = (0..2)
            .map(|_| source.next(Duration::from_secs(5)).unwrap().unwrap())
            .map(|a| a.samples[0].pose.pos_world.x)
            .collect();
        assert_eq!(xs, [0.1, 0.2]);
        assert_eq!(*tries.lock().unwrap(), 2);
        // The thread counts just after it queues: wait for the last count.
        let waited = Instant::now();
        while source.stats().packets < 3 && waited.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(1));
        }
        let stats = source.stats();
        assert_eq!((stats.packets, stats.readings, stats.malformed), (3, 2, 1));
        assert!(source.now_secs() > 0.0);
        let started = Instant::now();
        drop(source);
        assert!(started.elapsed() < Duration::from_secs(2));
    }

    #[test]
    fn opening_a_device_that_is_not_there_fails_clearly() {
        let profile = HidProfile::from_toml_str(&PROFILE.replace("0x1209", "0xfffe")).unwrap();
        let err = HidSource::open(profile).err().unwrap();
        assert!(matches!(err, LiveError::HidDeviceNotFound { .. }), "{err}");
        assert!(err.to_string().contains("fffe:0001"), "{err}");
        let with_path = PROFILE.replace("report_id", "path = \"/nonexistent/hidraw99\"\nreport_id");
        let err = HidSource::open(HidProfile::from_toml_str(&with_path).unwrap())
            .err()
            .unwrap();
        assert!(err.to_string().contains("/nonexistent/hidraw99"), "{err}");
    }

    #[test]
    fn a_profile_matches_devices_by_ids_and_the_usage_it_gives() {
        let device = HidDeviceSummary {
            vendor_id: 0x1209,
            product_id: 1,
            usage_page: 0xff00,
            usage: 1,
            manufacturer: None,
            product: None,
            serial: None,
            path: "/dev/hidraw0".into(),
            interface: 0,
        };
        assert!(matches(&profile(), &device));
        let with_usage = |extra: &str| {
            HidProfile::from_toml_str(&PROFILE.replace("report_id", &format!("{extra}\nreport_id")))
                .unwrap()
        };
        assert!(matches(
            &with_usage("usage_page = 0xff00\nusage = 1"),
            &device
        ));
        assert!(!matches(&with_usage("usage_page = 0xff01"), &device));
        assert!(!matches(&with_usage("usage = 2"), &device));
        let other = HidDeviceSummary {
            product_id: 2,
            ..device
        };
        assert!(!matches(&profile(), &other));
    }
}
