#!/usr/bin/env python3
"""Measures pelletcelld (fake devices) from outside: exec -> READY=1, the status round trip over
the operator socket against a Python echo over a socketpair as the baseline in the same run, and
one `pelletctl status` including its process start. Usage: measure_socket.py BUILD_DIR"""
import os, socket, subprocess, sys, tempfile, threading, time

build = sys.argv[1] if len(sys.argv) > 1 else "build"
source = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
N = 2000


def round_trips(reader_writer):
    samples = []
    for i in range(N):
        t = time.perf_counter()
        reader_writer.write(b'{"id":%d,"cmd":"status"}\n' % i)
        reader_writer.flush()
        reader_writer.readline()
        samples.append(time.perf_counter() - t)
    samples.sort()
    return samples[N // 2] * 1e6, samples[int(N * 0.99)] * 1e6


with tempfile.TemporaryDirectory(prefix="pcm-", dir="/tmp") as d:
    notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    notify.bind(d + "/notify")
    env = dict(os.environ, NOTIFY_SOCKET=d + "/notify", WATCHDOG_USEC="2000000")
    t0 = time.monotonic()
    daemon = subprocess.Popen([build + "/daemon/pelletcelld", "--config", source + "/config/sim-cell.yaml",
                               "--devices", "fake", "--state-dir", d + "/state", "--socket", d + "/s.sock"],
                              env=env, stderr=open(d + "/log", "w"))
    while not notify.recv(4096).startswith(b"READY=1"):
        pass
    print("exec -> READY=1                       %8.1f ms" % ((time.monotonic() - t0) * 1e3))
    client = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    client.connect(d + "/s.sock")
    median, p99 = round_trips(client.makefile("rwb"))
    print("status round trip (daemon)            median %6.0f us  p99 %6.0f us" % (median, p99))
    a, b = socket.socketpair()
    echo_side = b.makefile("rwb")

    def echo():
        for _ in range(N):
            echo_side.write(echo_side.readline())
            echo_side.flush()

    thread = threading.Thread(target=echo)
    thread.start()
    median, p99 = round_trips(a.makefile("rwb"))
    thread.join()
    print("baseline: Python echo, socketpair     median %6.0f us  p99 %6.0f us" % (median, p99))
    t = time.monotonic()
    subprocess.run([build + "/tools/pelletctl/pelletctl", "status", "--json", "--socket", d + "/s.sock"],
                   capture_output=True, check=True)
    print("pelletctl status incl. process start  %8.1f ms" % ((time.monotonic() - t) * 1e3))
    daemon.terminate()
    print("SIGTERM -> exit code", daemon.wait())
