#!/usr/bin/python3
"""Soak test of `beamsense serve` (docs/realtime.md, "Soak"); run through scripts/soak.sh.

`serve` runs 4 blades (examples/circular-beam.yaml, strains from `beamsense simulate`) fed at
10 kHz each by sender processes of this script: blade 1 over TCP (MBDyn stream, `?listen&time`),
blade 2 over a UNIX stream socket (the same records), blades 3 and 4 over UDP (beamsense
datagrams). While it runs:
  * every stream sender disconnects and reconnects every few seconds, every other time after
    sending half a record (a record cut mid-way); every UDP sender restarts (a new socket,
    sequence from 0), every other time without its end datagram (a crashed sender);
  * garbage arrives on every input several times a second: records with a NaN time or a strain
    of 1e300 on the streams, random bytes, wrong counts and NaN times in datagrams;
  * the shape logs rotate (--log-max-mb), and each rotated part is checked as soon as it appears.

Well-formed frames carry the time k / rate, k = 0, 1, 2, ... per blade (k counts only
well-formed frames), so the log says exactly which frames it holds. At the end (phase A) the
senders stop, serve goes idle, its /stats are read; then (phase B) the senders run a few more
seconds and serve is killed with SIGKILL under load. Checks (exit status 1 if any fails):
  * lost: every frame serve counted in /stats `frames` is in the log exactly once (all blades);
    on the streams (TCP, UNIX: reliable transports) every well-formed frame sent is logged, and
    `bad_frames` + `out_of_order` equals the garbage and cut records sent, exactly; on UDP the
    frames that never reached serve (the kernel drops datagrams when serve falls behind) are
    reported, and must equal serve's own `drops` count (sequence gaps);
  * memory: VmRSS (sampled every second) grows less than 1 MiB after the warm-up;
  * file descriptors: as many open when every sender has gone at the end as before the first
    peer came (none leaked by the reconnections, the garbage or the rotations), and never more
    during the run than that plus one connection per stream input;
  * rotation: every blade's log rotated at least twice, every part is a complete shape CSV
    (header, whole frames of P rows, every field a number);
  * kill -9: every line of the log left by SIGKILL is well-formed (the log is written in whole
    rows, docs/realtime.md: no torn line, not even the last one), the frames serve had
    reconstructed 0.3 s before the kill are all in it, and on the streams it ends with a
    gapless run of frames.
"""
import argparse
import http.client
import json
import math
import os
import random
import re
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

DT_RATE = 10000.0


# ---- senders (child processes: `soak.py --sender ...`) ----------------------------------------

class Stop(Exception):
    pass


def load_rows(strains):
    """The strain CSV of simulate: packed native doubles per row (channels only, no time)."""
    with open(strains) as f:
        header = f.readline().strip().split(',')
        rows = [line.strip().split(',') for line in f if line.strip()]
    assert header[0] == 'time'
    n = len(header) - 1
    return n, [struct.pack('=%dd' % n, *map(float, r[1:])) for r in rows], \
        [struct.pack('<%dd' % n, *map(float, r[1:])) for r in rows]


def run_sender(a):
    stop = {'now': False}
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__('now', True))
    rng = random.Random(a.seed)
    n, native_rows, le_rows = load_rows(a.strains)
    rate = a.rate
    k = a.start          # next well-formed frame index (time k / rate)
    sent = garbage = cut = restarts = 0
    udp = a.kind == 'udp'
    sock = None
    error = None
    seq = 0

    def connect():
        deadline = time.monotonic() + 30
        while True:
            try:
                if a.kind == 'tcp':
                    host, port = a.address.rsplit(':', 1)
                    s = socket.create_connection((host, int(port)), timeout=5)
                    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                else:
                    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                    s.connect(a.address)
                s.settimeout(None)
                return s
            except OSError:
                if time.monotonic() > deadline or stop['now']:
                    raise
                time.sleep(0.02)

    def udp_socket():
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        host, port = a.address.rsplit(':', 1)
        s.connect((host, int(port)))
        return s

    def datagram(sequence, t, values, flags=0, count=None):
        c = n if count is None else count
        return struct.pack('<4sHHQdII', b'BSNS', 1, flags, sequence, t, c, 0) + values

    def send(data):
        if udp:
            try:
                sock.send(data)
            except (ConnectionRefusedError, BlockingIOError):
                pass  # nobody bound yet / buffer full: lost like any datagram
        else:
            sock.sendall(data)

    def garbage_record():
        kind = rng.randrange(2)
        if udp:
            kind = rng.randrange(4)
            if kind == 0:   # random bytes, never the magic
                return b'X' + bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
            if kind == 1:   # a good header, a wrong count
                return datagram(seq, k / rate, le_rows[0][:-8], count=n - 1)
            if kind == 2:   # a good header, a NaN time
                return datagram(seq, math.nan, le_rows[0])
            return datagram(seq, k / rate, struct.pack('<d', 1e300) + le_rows[0][8:])  # a strain of 1e300
        if kind == 0:       # a NaN time
            return struct.pack('=d', math.nan) + native_rows[0]
        # random bytes with a strain of 1e300 (whatever the time, the record is dropped)
        return bytes(rng.randrange(256) for _ in range(8)) + struct.pack('=d', 1e300) + \
            bytes(rng.randrange(256) for _ in range(8 * (n - 1)))

    sock = udp_socket() if udp else connect()
    t0 = time.monotonic()
    base = 0                         # frames sent since t0
    next_restart = t0 + a.reconnect_every * (0.5 + rng.random())
    next_garbage = t0 + a.garbage_every * rng.random()
    started = time.monotonic()
    try:
        while not stop['now']:
            now = time.monotonic()
            if now >= next_restart:
                restarts += 1
                if udp:
                    if restarts % 2 == 1:
                        for _ in range(3):
                            send(datagram(seq, k / rate, b'', flags=1, count=0))
                    sock.close()
                    time.sleep(0.05 + 0.1 * rng.random())
                    sock = udp_socket()
                    seq = 0
                else:
                    if restarts % 2 == 1:  # half a record, then the connection goes
                        sock.sendall((struct.pack('=d', k / rate) + native_rows[k % len(native_rows)])[:8 * (n + 1) // 2])
                        cut += 1
                    sock.close()
                    time.sleep(0.05 + 0.1 * rng.random())
                    sock = connect()
                t0, base = time.monotonic(), 0
                next_restart = t0 + a.reconnect_every * (0.5 + rng.random())
                continue
            if now >= next_garbage:
                send(garbage_record())
                garbage += 1
                next_garbage = now + a.garbage_every * (0.5 + rng.random())
            due = min(int((now - t0) * rate) - base, 200)
            if due > 0:
                if udp:
                    for _ in range(due):
                        send(datagram(seq, k / rate, le_rows[k % len(le_rows)]))
                        seq += 1
                        k += 1
                else:
                    chunk = b''.join(struct.pack('=d', (k + i) / rate) + native_rows[(k + i) % len(native_rows)]
                                     for i in range(due))
                    sock.sendall(chunk)
                    k += due
                base += due
                sent += due
            else:
                time.sleep(0.0005)
    except OSError as e:  # serve killed (phase B) or gone: the report says so
        error = str(e)
    elapsed = time.monotonic() - started
    if udp:
        for _ in range(3):
            send(datagram(seq, k / rate, b'', flags=1, count=0))
    sock.close()
    with open(a.report, 'w') as f:
        json.dump({'start': a.start, 'next': k, 'sent': sent, 'garbage': garbage, 'cut': cut,
                   'restarts': restarts, 'seconds': elapsed, 'error': error}, f)


# ---- the log checker ---------------------------------------------------------------------------

class LogChecker:
    """Checks a blade's log parts (the live file and its rotations) as complete shape CSVs and
    records which frame indices they hold."""

    def __init__(self, path, points, rate):
        self.path, self.points, self.rate = path, points, rate
        self.seen = set()          # (inode, size, mtime) of the parts checked (inodes are reused)
        self.count = bytearray()   # frame index -> times logged (at most 255)
        self.parts = 0
        self.lines = 0
        self.errors = []
        self.header = None
        self.xi = None

    def poll_rotated(self, keep):
        """Checks every rotated part not checked yet (FILE.1 ... FILE.keep)."""
        for j in range(1, keep + 1):
            p = '%s.%d' % (self.path, j)
            try:
                st = os.stat(p)
            except FileNotFoundError:
                continue
            key = (st.st_ino, st.st_size, st.st_mtime_ns)
            if key in self.seen:
                continue
            try:
                with open(p, 'rb') as f:
                    fst = os.fstat(f.fileno())
                    if (fst.st_ino, fst.st_size, fst.st_mtime_ns) != key:
                        continue  # renamed meanwhile: next poll
                    data = f.read()
            except FileNotFoundError:
                continue
            self.seen.add(key)
            self.check(p, data, final=True)

    def check(self, name, data, final):
        self.parts += 1
        if not data:
            self.errors.append('%s: empty' % name)
            return
        if not data.endswith(b'\n'):
            cut = data.rfind(b'\n') + 1
            self.errors.append('%s: torn last line %r' % (name, data[cut:cut + 60]))
            data = data[:cut]
        lines = data.split(b'\n')[:-1]
        header = lines[0]
        if self.header is None:
            self.header = header
            if not header.startswith(b'time,xi,v,w,phi'):
                self.errors.append('%s: header %r' % (name, header))
        elif header != self.header:
            self.errors.append('%s: header %r, expected %r' % (name, header, self.header))
        rows = lines[1:]
        self.lines += len(lines)
        if not rows:
            return
        ncol = header.count(b',') + 1
        if set(map(bytes.count, rows, [b','] * len(rows))) != {ncol - 1}:
            bad = next(r for r in rows if r.count(b',') != ncol - 1)
            self.errors.append('%s: a row with %d fields: %r' % (name, bad.count(b',') + 1, bad[:80]))
            return
        try:
            fields = list(map(float, b','.join(rows).split(b',')))
        except ValueError as e:
            self.errors.append('%s: %s' % (name, e))
            return
        P = self.points
        if len(rows) % P:
            self.errors.append('%s: %d rows are not whole frames of %d points' % (name, len(rows), P))
            return
        times, xis = fields[0::ncol], fields[1::ncol]
        if self.xi is None:
            self.xi = xis[:P]
        t0 = times[0::P]
        for j in range(P):
            if times[j::P] != t0 or xis[j::P] != [self.xi[j]] * len(t0):
                self.errors.append('%s: a frame whose rows differ in time or xi (point %d)' % (name, j))
                return
        rate, count = self.rate, self.count
        for t in t0:
            k = round(t * rate)
            if k / rate != t or k < 0:
                self.errors.append('%s: time %r is not a frame time k / %g' % (name, t, rate))
                return
            if k >= len(count):
                count.extend(bytes(k + 1 - len(count) + (1 << 20)))
            count[k] = min(count[k] + 1, 255)

    def logged(self, begin, end=None):
        """Frames logged at least once among indices [begin, end)."""
        part = self.count[begin:end]
        return len(part) - part.count(0)

    def duplicates(self):
        return sum(self.count.count(v) * (v - 1) for v in range(2, 256))

    def check_all(self, keep):
        """After the kill: the rotated parts not checked yet, then the live file."""
        self.poll_rotated(keep)
        try:
            with open(self.path, 'rb') as f:
                data = f.read()
        except FileNotFoundError:
            return
        self.check(self.path, data, final=True)


# ---- the driver --------------------------------------------------------------------------------

def free_port(kind):
    s = socket.socket(socket.AF_INET, kind)
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


def get_stats(port):
    c = http.client.HTTPConnection('127.0.0.1', port, timeout=5)
    try:
        c.request('GET', '/stats', headers={'Connection': 'close'})
        r = c.getresponse()
        return json.loads(r.read())
    finally:
        c.close()


def memory_kb(pid):
    """VmRSS, RssAnon, RssFile [kB] of /proc/PID/status."""
    found = {}
    with open('/proc/%d/status' % pid) as f:
        for line in f:
            key = line.split(':', 1)[0]
            if key in ('VmRSS', 'RssAnon', 'RssFile'):
                found[key] = int(line.split()[1])
    return found.get('VmRSS', -1), found.get('RssAnon', -1), found.get('RssFile', -1)


def smaps_rss(pid):
    """Rss [kB] of each mapping of /proc/PID/smaps: {'start-end size name': rss}."""
    out, key = {}, None
    with open('/proc/%d/smaps' % pid) as f:
        for line in f:
            head = line.split()
            if re.match(r'^[0-9a-f]+-[0-9a-f]+$', head[0]):
                lo, hi = (int(x, 16) for x in head[0].split('-'))
                key = '%s %d kB %s' % (head[0], (hi - lo) // 1024, head[5] if len(head) > 5 else '(anonymous)')
            elif head[0] == 'Rss:':
                out[key] = int(head[1])
    return out


class Sampler(threading.Thread):
    """VmRSS and the open descriptors of serve, once a second, on its own thread (the log
    checker of the main thread can take longer than a second)."""

    def __init__(self, pid, started, warmup):
        super().__init__(daemon=True)
        self.pid, self.started, self.samples, self.done = pid, started, [], threading.Event()
        self.warmup, self.smaps_warm = warmup, None

    def run(self):
        n = 0
        while not self.done.is_set():
            try:
                self.samples.append((time.monotonic() - self.started,) + memory_kb(self.pid) + (fd_count(self.pid),))
                if self.smaps_warm is None and self.samples[-1][0] >= self.warmup:
                    self.smaps_warm = smaps_rss(self.pid)  # where the memory is, for a growth's report
            except OSError:
                return
            n += 1
            self.done.wait(max(0.0, self.started + n - time.monotonic()))


def fd_count(pid):
    return len(os.listdir('/proc/%d/fd' % pid))


def fd_list(pid):
    """What serve's descriptors are (sockets and files), for the report of a difference."""
    out = []
    for fd in sorted(os.listdir('/proc/%d/fd' % pid), key=int):
        try:
            out.append('%s:%s' % (fd, os.readlink('/proc/%d/fd/%s' % (pid, fd))))
        except OSError:
            pass
    return out


def main():
    ap = argparse.ArgumentParser(description='soak test of beamsense serve (docs/realtime.md)')
    ap.add_argument('--seconds', type=float, default=3600)
    ap.add_argument('--bin', default='build-test/bin', help='directory of the beamsense program')
    ap.add_argument('--config', default='examples/circular-beam.yaml')
    ap.add_argument('--rate', type=float, default=DT_RATE, help='frames/s per blade')
    ap.add_argument('--warmup', type=float, default=10)
    ap.add_argument('--reconnect-every', type=float, default=5, help='mean seconds between input restarts')
    ap.add_argument('--garbage-every', type=float, default=0.25, help='mean seconds between garbage records')
    ap.add_argument('--log-max-mb', type=float, default=8)
    ap.add_argument('--log-keep', type=int, default=40)
    ap.add_argument('--kill-after', type=float, default=5, help='seconds of phase B before kill -9')
    ap.add_argument('--work', help='work directory (default: a temporary one, removed if every check passed)')
    ap.add_argument('--sender', action='store_true', help=argparse.SUPPRESS)
    ap.add_argument('--kind', help=argparse.SUPPRESS)
    ap.add_argument('--address', help=argparse.SUPPRESS)
    ap.add_argument('--strains', help=argparse.SUPPRESS)
    ap.add_argument('--start', type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument('--seed', type=int, default=1, help=argparse.SUPPRESS)
    ap.add_argument('--report', help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.sender:
        return run_sender(a)

    exe = os.path.join(a.bin, 'beamsense')
    work = a.work or tempfile.mkdtemp(prefix='beamsense-soak.')
    os.makedirs(work, exist_ok=True)
    say = lambda *x: print('soak:', *x, flush=True)
    say('work directory', work)

    # 1 s of strains at the blade rate (a sine, two periods); the senders loop over it
    strains = os.path.join(work, 'strains.csv')
    subprocess.run([exe, 'simulate', '-c', a.config, '--load', 'Fy=150000,Fz=150000,Mt=-10000',
                    '--history', 'sin:period=0.5,duration=1', '--dt', repr(1.0 / a.rate), '--strains', strains],
                   check=True, stdout=subprocess.DEVNULL)

    tcp_port, udp3, udp4 = free_port(socket.SOCK_STREAM), free_port(socket.SOCK_DGRAM), free_port(socket.SOCK_DGRAM)
    unix_path = os.path.join(work, 'b2.sock')
    blades = [  # name, kind, serve's input URI, the sender's address
        ('b1', 'tcp', 'mbdyn://127.0.0.1:%d?listen&time' % tcp_port, '127.0.0.1:%d' % tcp_port),
        ('b2', 'unix', 'mbdyn+unix://%s?listen&time' % unix_path, unix_path),
        ('b3', 'udp', 'udp://127.0.0.1:%d' % udp3, '127.0.0.1:%d' % udp3),
        ('b4', 'udp', 'udp://127.0.0.1:%d' % udp4, '127.0.0.1:%d' % udp4),
    ]
    cmd = [exe, 'serve', '--keep-running', '--http', '127.0.0.1:0', '--log-max-mb', str(a.log_max_mb),
           '--log-keep', str(a.log_keep), '--idle-timeout', '3600', '--connect-timeout', '3600']
    for name, _, uri, _ in blades:
        cmd += ['--blade', 'config=%s,input=%s,log=%s,name=%s' % (a.config, uri, os.path.join(work, name + '.csv'), name)]
    say('+', ' '.join(cmd))
    serve_err = open(os.path.join(work, 'serve.stderr'), 'w+')
    serve = subprocess.Popen(cmd, stderr=serve_err, stdout=subprocess.DEVNULL)
    http_port = points = None
    deadline = time.monotonic() + 60
    while http_port is None:
        if serve.poll() is not None or time.monotonic() > deadline:
            serve_err.seek(0)
            sys.exit('soak: serve did not start:\n' + serve_err.read())
        time.sleep(0.05)
        serve_err.seek(0)
        text = serve_err.read()
        m = re.search(r'live view at http://[^:]+:(\d+)/', text)
        p = re.findall(r"blade '\w+': input .*?, (\d+) points", text)
        if m and len(p) == len(blades):
            http_port, points = int(m.group(1)), [int(x) for x in p]
    checkers = [LogChecker(os.path.join(work, name + '.csv'), points[i], a.rate) for i, (name, *_) in enumerate(blades)]

    def start_senders(phase, starts):
        procs = []
        for i, (name, kind, _, address) in enumerate(blades):
            report = os.path.join(work, '%s-%s.json' % (name, phase))
            procs.append((subprocess.Popen([sys.executable, __file__, '--sender', '--kind', kind, '--address', address,
                                            '--strains', strains, '--rate', str(a.rate), '--start', str(starts[i]),
                                            '--seed', str(i + (100 if phase == 'B' else 0)), '--report', report,
                                            '--reconnect-every', str(a.reconnect_every),
                                            '--garbage-every', str(a.garbage_every)]), report))
        return procs

    def stop_senders(procs):
        reports = []
        for p, _ in procs:
            p.send_signal(signal.SIGTERM)
        for p, report in procs:
            p.wait(timeout=60)
            with open(report) as f:
                reports.append(json.load(f))
        return reports

    fds_idle0 = fd_count(serve.pid)   # serve listening, no peer yet
    fd_names0 = fd_list(serve.pid)
    # ---- phase A: the soak proper ----
    say('phase A: %g s, %d blades at %g frames/s' % (a.seconds, len(blades), a.rate))
    senders = start_senders('A', [0] * len(blades))
    started = time.monotonic()
    sampler = Sampler(serve.pid, started, a.warmup)
    sampler.start()
    samples = sampler.samples   # (t, VmRSS, RssAnon, RssFile [kB], fds)
    last_print = -1e9
    while True:
        t = time.monotonic() - started
        if t >= a.seconds or serve.poll() is not None:
            break
        for c in checkers:
            c.poll_rotated(a.log_keep)
        if t - last_print >= 60 and samples:
            last_print = t
            s = get_stats(http_port)
            say('%5.0f s: frames %d, bad %d, drops %d, VmRSS %d kB, %d fds' %
                (t, s['frames'], s['bad_frames'], s['drops'], samples[-1][1], samples[-1][4]))
        time.sleep(min(0.5, max(0.0, a.seconds - t)))
    sampler.done.set()
    sampler.join()
    reports_a = stop_senders(senders)
    if serve.poll() is not None:
        serve_err.seek(0)
        sys.exit('soak: serve exited (%s) during the soak:\n%s' % (serve.returncode, serve_err.read()[-4000:]))
    # idle: until /stats stops moving, then the log's 50 ms hand-over has passed too
    prev = None
    for _ in range(100):
        s = get_stats(http_port)
        key = [b['records'] + b['bad_frames'] + b['out_of_order'] for b in s['blades']]
        if key == prev:
            break
        prev = key
        time.sleep(0.5)
    time.sleep(0.3)
    stats_a = get_stats(http_port)
    time.sleep(0.5)                   # the live view has closed that /stats connection
    fds_idle1 = fd_count(serve.pid)   # every sender gone again
    smaps_end = smaps_rss(serve.pid)
    fd_names1 = fd_list(serve.pid)
    if fds_idle1 != fds_idle0:
        try:  # diagnostics only: iproute2's ss is not in a minimal Debian
            sockets = subprocess.run(['ss', '-axtnp'], capture_output=True, text=True).stdout
        except OSError as error:
            sockets = 'ss: %s' % error
        fd_names1.append('\n' + '\n'.join(l for l in sockets.splitlines() if 'pid=%d,' % serve.pid in l or l.startswith('ss:')))
    samples.append((time.monotonic() - started,) + memory_kb(serve.pid) + (fds_idle1,))
    with open(os.path.join(work, 'samples.csv'), 'w') as f:
        f.write('t_s,vmrss_kb,rss_anon_kb,rss_file_kb,fds\n')
        for smp in samples:
            f.write('%.2f,%d,%d,%d,%d\n' % smp)

    # ---- phase B: under load, kill -9 ----
    say('phase B: %g s more, then kill -9' % a.kill_after)
    senders = start_senders('B', [r['next'] for r in reports_a])
    time.sleep(a.kill_after)
    stats_b = get_stats(http_port)
    time.sleep(0.3)
    serve.send_signal(signal.SIGKILL)
    serve.wait()
    reports_b = stop_senders(senders)
    for c in checkers:
        c.check_all(a.log_keep)

    # ---- the checks ----
    failures = []
    rows = []
    for i, (name, kind, uri, _) in enumerate(blades):
        c, ra, rb = checkers[i], reports_a[i], reports_b[i]
        sa, sb = stats_a['blades'][i], stats_b['blades'][i]
        sent_a = ra['next']
        logged_a = c.logged(0, sent_a)
        logged_b = c.logged(sent_a)
        dup = c.duplicates()
        lost_a = sent_a - logged_a
        if dup:
            failures.append('%s: %d frames logged twice' % (name, dup))
        if sa['frames'] != logged_a:
            failures.append('%s: serve counted %d frames, the log holds %d' % (name, sa['frames'], logged_a))
        if ra['error']:
            failures.append('%s: the sender of phase A failed: %s' % (name, ra['error']))
        stream = kind != 'udp'
        if stream:
            if lost_a:
                failures.append('%s: %d of %d well-formed frames sent over a reliable stream are not logged'
                                % (name, lost_a, sent_a))
            dropped = sa['bad_frames'] + sa['out_of_order']
            if dropped != ra['garbage'] + ra['cut']:
                failures.append('%s: serve dropped %d records (bad + out of order), %d garbage and %d cut were sent'
                                % (name, dropped, ra['garbage'], ra['cut']))
            # phase B: the frames after the last of phase A, gapless from its first
            if 0 in c.count[sent_a:].rstrip(b'\0'):
                failures.append('%s: the frames logged before the kill have gaps' % name)
        else:
            # lost in the kernel (serve fell behind): serve sees them as sequence gaps, except
            # at a sender's restart (a new sequence), so its drops can only be fewer
            if sa['drops'] > lost_a:
                failures.append('%s: serve counted %d drops, %d well-formed datagrams sent are not logged'
                                % (name, sa['drops'], lost_a))
            if sa['out_of_order'] + sa['duplicates']:
                failures.append('%s: %d late and %d duplicate datagrams on loopback'
                                % (name, sa['out_of_order'], sa['duplicates']))
            if sa['bad_frames'] > ra['garbage']:
                failures.append('%s: %d bad frames, only %d garbage datagrams sent' % (name, sa['bad_frames'], ra['garbage']))
        if logged_b < sb['frames'] - sa['frames']:
            failures.append('%s: kill -9: %d frames reconstructed 0.3 s before the kill, %d logged'
                            % (name, sb['frames'] - sa['frames'], logged_b))
        if c.parts - 1 < 2:
            failures.append('%s: the log rotated %d times (expected at least 2)' % (name, c.parts - 1))
        failures += ['%s: %s' % (name, e) for e in c.errors]
        rate = ra['sent'] / ra['seconds'] if ra['seconds'] else 0
        if rate < 0.9 * a.rate:  # a sender that could not keep up: the soak did not run at its rate
            failures.append('%s: the sender reached %.0f frames/s of %g' % (name, rate, a.rate))
        rows.append((name, kind, ra['sent'], rate, ra['restarts'], ra['garbage'] + ra['cut'], sa['frames'],
                     sa['bad_frames'] + sa['out_of_order'], sa['drops'], logged_a, lost_a,
                     sb['frames'] - sa['frames'], logged_b, c.parts, c.lines))
    hdr = ('blade', 'input', 'sent ok', 'frames/s', 'restarts', 'garbage', 'serve frames', 'serve dropped',
           'serve drops', 'logged', 'not logged', 'B frames', 'B logged', 'log parts', 'log lines')
    print()
    print('phase A (%g s) and phase B (%g s, then kill -9):' % (a.seconds, a.kill_after))
    fmt = '%-5s %-5s %10s %9s %8s %8s %12s %13s %11s %10s %10s %9s %9s %9s %10s'
    print(fmt % hdr)
    for r in rows:
        print(fmt % (r[:3] + ('%.0f' % r[3],) + r[4:]))

    after = [s for s in samples if s[0] >= a.warmup]
    if not after:
        failures.append('the run is shorter than the warm-up (%g s)' % a.warmup)
        after = samples[-1:]
    rss0 = after[0][1]
    rss_max = max(s[1] for s in after)
    growth = rss_max - rss0
    anon_growth = max(s[2] for s in after) - after[0][2]
    file_growth = max(s[3] for s in after) - after[0][3]
    fds = sorted(s[4] for s in after)
    median = fds[len(fds) // 2]
    streams = sum(1 for b in blades if b[1] != 'udp')
    print()
    print('VmRSS: %d kB at %g s (end of warm-up), max %d kB after it, last %d kB: growth %d kB (limit 1024)'
          % (rss0, after[0][0], rss_max, after[-1][1], growth))
    print('  of which RssAnon (heap, stacks) grew %d kB, RssFile (program text paged in) %d kB; '
          'the samples: %s' % (anon_growth, file_growth, os.path.join(work, 'samples.csv')))
    print('open fds: %d before the first peer, %d when every peer had gone at the end; after the warm-up '
          'min %d, median %d, max %d over %d samples (limit %d: one connection per stream input)'
          % (fds_idle0, fds_idle1, fds[0], median, fds[-1], len(fds), fds_idle0 + streams))
    print('serve at the end of phase A: %s' % json.dumps({k: stats_a[k] for k in stats_a if k != 'blades'}))
    grew = sorted(((smaps_end[k] - (sampler.smaps_warm or {}).get(k, 0), k) for k in smaps_end), reverse=True)
    grew = [g for g in grew[:6] if g[0] > 0]
    if grew:
        print('  the mappings (/proc/PID/smaps) whose Rss grew most from the warm-up to the end of phase A:')
        for g in grew:
            print('    %+6d kB  %s' % g)
    if growth >= 1024:
        failures.append('VmRSS grew by %d kB after the warm-up' % growth)
    if fds_idle1 != fds_idle0:
        failures.append('open file descriptors: %d before the first peer, %d after the last (before: %s; after: %s)'
                        % (fds_idle0, fds_idle1, ' '.join(fd_names0), ' '.join(fd_names1)))
    if fds[-1] > fds_idle0 + streams:
        failures.append('open file descriptors: up to %d during the run, %d without peers (%d stream inputs)'
                        % (fds[-1], fds_idle0, streams))
    print()
    if failures:
        print('soak: FAILED (work directory kept: %s)' % work)
        for f in failures:
            print('  ' + f)
        return 1
    print('soak: every check passed')
    if not a.work:
        subprocess.run(['rm', '-rf', work])
    return 0


if __name__ == '__main__':
    sys.exit(main())
