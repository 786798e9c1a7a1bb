"""A soak of `tracksuit serve`: ten minutes of 90 Hz VMC input (the sample walk looped, 54,000
bundles of six trackers), sent 10 times faster than real time by python-osc. Checks that
memory stays flat, that nothing is dropped while the engine keeps up, and the counts of
packets, readings and frames out. The input and output path alone: the body is not learnt
(`--no-calibrate`; learning it live, which takes a second engine's working memory at its first
fit, is tested in test_live_body.py and crates/tracksuit-live/tests/live_calibration.rs)."""

import json
import socket
import time

from conftest import ROOT
from vmc_peer import free_udp_port, read_log, to_unity, vmc_bundle

SAMPLE_LOG = ROOT / "assets" / "samples" / "procedural_walk_trackers.csv"
INPUT_SECS = 600
RATE_HZ = 90
SPEEDUP = 10


def test_ten_minutes_of_input_keep_memory_flat_and_lose_nothing(serve):
    moments = read_log(SAMPLE_LOG)
    datagrams = [vmc_bundle({r: to_unity(p) for r, p in poses.items()}) for _, poses in moments]
    total = INPUT_SECS * RATE_HZ
    vmc_in = free_udp_port()
    server = serve("--vmc-in", vmc_in, "--vmc-out", f"127.0.0.1:{free_udp_port()}",
                   "--stats", "--quiet", "--no-calibrate")
    rss_kib = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        start = time.monotonic()
        next_sample = start
        for k in range(total):
            wait = start + k / (RATE_HZ * SPEEDUP) - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            sock.sendto(datagrams[k % len(datagrams)], ("127.0.0.1", vmc_in))
            if time.monotonic() >= next_sample:
                rss_kib.append(server.rss_kib())
                next_sample += 1.0
        sent_secs = time.monotonic() - start
    time.sleep(0.5)
    stopped_after = time.monotonic() - server.started
    stats = json.loads(server.stop())
    print(f"sent {total} bundles in {sent_secs:.1f} s; rss KiB each second: {rss_kib}; {stats}")
    assert stats["packets"] == total
    assert stats["readings"] == 6 * total
    assert stats["dropped"] == 0, stats
    # Frames come at 30 a second of the server's clock, whatever the input rate.
    assert abs(stats["frames_out"] - 30 * stopped_after) < 0.05 * 30 * stopped_after + 10, stats
    # Flat memory: after the first quarter (start-up, the models loaded), at most 2 MB more.
    settled = rss_kib[len(rss_kib) // 4]
    assert max(rss_kib[len(rss_kib) // 4:]) - settled < 2048, rss_kib
