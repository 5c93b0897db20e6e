#!/usr/bin/env python3
"""Load check of the live demo: N MJPEG viewers for T seconds against `hrisim demo` (renderer on).

Reports the session's real-time factor (sim time over wall time, from /api/state), the frame age at the
clients (arrival minus the frame's X-Capture-Time) and the frames each client got. Loopback only; it stops
by itself. Usage: scripts/viewer_load.py [--viewers 10] [--seconds 60] [--port 8090] [--binary build/bin/hrisim]
"""
import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.request


def mjpeg_client(port, stop, ages, counts, index):
    sock = socket.create_connection(("127.0.0.1", port), timeout=10)
    sock.sendall(b"GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
    buffer = b""
    counts[index] = 0
    while not stop.is_set():
        chunk = sock.recv(65536)
        if not chunk:
            break
        buffer += chunk
        while True:
            head = buffer.find(b"X-Capture-Time:")
            if head < 0:
                break
            line_end = buffer.find(b"\r\n", head)
            if line_end < 0:
                break
            capture = float(buffer[head + 15:line_end].strip())
            ages.append(time.time() - capture)
            counts[index] += 1
            buffer = buffer[line_end:]
        if len(buffer) > 4 << 20:
            buffer = buffer[-65536:]
    sock.close()


def state(port):
    with urllib.request.urlopen("http://127.0.0.1:%d/api/state" % port, timeout=5) as r:
        return json.load(r)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--viewers", type=int, default=10)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--port", type=int, default=8090)
    parser.add_argument("--domain", type=int, default=91)
    parser.add_argument("--binary", default="build/bin/hrisim")
    args = parser.parse_args()
    demo = subprocess.Popen([args.binary, "demo", "--port", str(args.port), "--domain", str(args.domain)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.time() + 30
        while time.time() < deadline:
            try:
                state(args.port)
                break
            except OSError:
                time.sleep(0.2)
        stop = threading.Event()
        ages, counts = [], [0] * args.viewers
        threads = [threading.Thread(target=mjpeg_client, args=(args.port, stop, ages, counts, i))
                   for i in range(args.viewers)]
        for t in threads:
            t.start()
        time.sleep(2.0)  # warm-up
        ages.clear()
        counts[:] = [0] * args.viewers
        s0, w0 = state(args.port)["sim_time"], time.time()
        time.sleep(args.seconds)
        s1, w1 = state(args.port)["sim_time"], time.time()
        stop.set()
        for t in threads:
            t.join(timeout=5)
        ages.sort()
        rtf = (s1 - s0) / (w1 - w0)
        fps = [c / args.seconds for c in counts]
        print("viewers %d for %.0f s: session real-time factor %.4f" % (args.viewers, args.seconds, rtf))
        if ages:
            print("frame age at the clients: p50 %.1f ms, p99 %.1f ms, max %.1f ms (%d frames)" % (
                1e3 * ages[len(ages) // 2], 1e3 * ages[int(0.99 * len(ages))], 1e3 * ages[-1], len(ages)))
        print("frames per second per client: min %.1f, mean %.1f" % (min(fps), statistics.mean(fps)))
        return 0 if rtf >= 0.99 else 1
    finally:
        demo.terminate()
        demo.wait(timeout=10)


if __name__ == "__main__":
    sys.exit(main())
