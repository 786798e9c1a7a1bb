"""Measures `tracksuit serve`'s latency, from a VMC packet arriving to its bone bundle leaving
(p50, p99 over every frame), with python-osc sending the sample walk's six trackers at 90 Hz
in real time and receiving the bones. Prints the server's final counts.

    .venv/bin/python tests/live/measure_latency.py --bin target/release/tracksuit --secs 60
"""

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from conftest import Serve  # noqa: E402
from test_vmc_interop import SAMPLE_LOG, send_log  # noqa: E402
from vmc_peer import BoneReceiver, free_udp_port, read_log  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", required=True, help="the tracksuit binary (a release build)")
    parser.add_argument("--secs", type=float, default=60)
    parser.add_argument("--no-receiver", action="store_true",
                        help="receive nothing (the bones go to a closed port): no Python work "
                             "beside the server but the sender's")
    parser.add_argument("serve_args", nargs="*", help="more arguments for tracksuit serve")
    args = parser.parse_args()
    import os
    os.environ["TRACKSUIT_BIN"] = args.bin
    vmc_in, vmc_out = free_udp_port(), free_udp_port()
    receiver = None if args.no_receiver else BoneReceiver(vmc_out)
    server = Serve(["--vmc-in", vmc_in, "--vmc-out", f"127.0.0.1:{vmc_out}", "--stats", "--quiet",
                    *args.serve_args])
    moments = read_log(SAMPLE_LOG)
    started = time.monotonic()
    while time.monotonic() - started < args.secs:
        send_log(moments, vmc_in)
    time.sleep(0.3)
    stats = json.loads(server.stop())
    if receiver is not None:
        receiver.close()
        stats = {"frames_received": len(receiver.frames), **stats}
    print(json.dumps(stats, indent=1))


if __name__ == "__main__":
    main()
