#!/usr/bin/python3
"""Deterministic, noise-free synch-mode scenario for rcssserver 19 (or a
compatible server such as mimic-server).  Python stdlib only.

Clients (all UDP):
  monitor(s)  -> player port  : (dispinit version N)   (records every datagram)
  trainer     -> coach port   : (init (version 15)), later (eye on)
  player A 1  -> player port  : (init A (version 15))           left side
  goalie B 1  -> player port  : (init B (version 15) (goalie))  right side

Rounds: one "round" = one (think) sent by the server (synch mode).  Round 0 is
the first (think) player A receives.  B is connected while A's round-0 think
is being handled (so B's k-th think is round k+1), the trainer's (eye on) is
sent while A's round-3 think is handled (so the trainer's k-th think is round
k+4).  Every client answers a (think) with its commands for that round and
then (done).  Because the script never sends (done) for a round before the
server has acknowledged anything that must be in that round, the mapping
think -> round is deterministic.

At round END the players send (bye).  The next trainer (think) is not answered;
if --server-pid is given the script sends SIGINT to that pid there, waits for
it to exit, then sends the trainer (bye) and the monitors (dispbye).
"""

import argparse
import os
import select
import signal
import socket
import sys
import time

P = argparse.ArgumentParser(description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter)
P.add_argument('--host', default='127.0.0.1')
P.add_argument('--port', type=int, default=16000, help='player/monitor port')
P.add_argument('--coach-port', type=int, default=16001, help='trainer (offline coach) port')
P.add_argument('--olcoach-port', type=int, default=16002, help='online coach port (unused)')
P.add_argument('--team-l', default='A')
P.add_argument('--team-r', default='B')
P.add_argument('--monitor', action='append', default=[],
               metavar='VER:FILE',
               help='connect a monitor; VER is 1..5, -1 (json) or "plain" for (dispinit); '
                    'every datagram is written to FILE (text, one per line) and FILE.raw '
                    '(4-byte big-endian length + bytes). Repeatable.')
P.add_argument('--outdir', default='.', help='where to write client dumps (clients_*.txt)')
P.add_argument('--end', type=int, default=215, help='round at which the players send (bye)')
P.add_argument('--server-pid', type=int, default=0,
               help='send SIGINT to this pid at the end (while the trainer holds its (done))')
P.add_argument('--log-dir', default='', help='if given, list this directory (server log dir) just before the end')
P.add_argument('--only-left', action='store_true', help='do not connect the right goalie')
P.add_argument('--timeout', type=float, default=30.0, help='give up if nothing arrives for this long')
args = P.parse_args()

SERVER = args.host
T0 = time.time()
SEQ = [0]


def esc(b):
    """bytes -> one text line; \\ -> \\\\, newline -> \\n, NUL -> \\0, other
    control/non-ASCII bytes -> \\xHH."""
    out = []
    for c in b:
        if c == 0x5c:
            out.append('\\\\')
        elif c == 0x0a:
            out.append('\\n')
        elif c == 0:
            out.append('\\0')
        elif 0x20 <= c < 0x7f or c == 0x09:
            out.append(chr(c))
        else:
            out.append('\\x%02x' % c)
    return ''.join(out)


class Client:
    def __init__(self, name, port, logf):
        self.name = name
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(('0.0.0.0', 0))
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 * 1024 * 1024)
        self.sock.setblocking(False)
        self.init_addr = (SERVER, port)
        self.addr = self.init_addr      # replaced by the dedicated port of the first reply
        self.inbox = []
        self.thinks = 0
        self.logf = logf
        self.closed = False

    def send(self, msg, rnd=None):
        data = msg.encode() + b'\0'
        self.sock.sendto(data, self.addr)
        self.logf.write('SEND %s r=%s -> %d: %s\n' % (self.name, rnd, self.addr[1], msg))

    def on_datagram(self, data, src):
        if self.addr == self.init_addr and src[1] != self.init_addr[1]:
            self.addr = (SERVER, src[1])
        txt = data.rstrip(b'\0').decode('latin-1')
        self.logf.write('RECV %s %d <- %d: %s\n' % (self.name, SEQ[0], src[1], esc(data)))
        SEQ[0] += 1
        self.inbox.append(txt)


class Monitor(Client):
    def __init__(self, ver, path, logf):
        Client.__init__(self, 'mon' + ver, args.port, logf)
        self.ver = ver
        self.path = path
        self.txt = open(path, 'w')
        self.raw = open(path + '.raw', 'wb')
        self.n = 0
        self.binary = ver in ('1', '2', 'plain')

    def on_datagram(self, data, src):
        if self.addr == self.init_addr and src[1] != self.init_addr[1]:
            self.addr = (SERVER, src[1])
        self.raw.write(len(data).to_bytes(4, 'big') + data)
        payload = data.hex() if self.binary else esc(data)
        self.txt.write('%d\t%d\t%d\t%s\n' % (self.n, src[1], len(data), payload))
        self.n += 1

    def close(self):
        self.txt.close()
        self.raw.close()


os.makedirs(args.outdir, exist_ok=True)
LOG = open(os.path.join(args.outdir, 'clients_log.txt'), 'w')

monitors = []
for spec in args.monitor:
    ver, path = spec.split(':', 1)
    monitors.append(Monitor(ver, path, LOG))

T = Client('T', args.coach_port, LOG)
A = Client('A', args.port, LOG)
B = Client('B', args.port, LOG)
CLIENTS = monitors + [T, A, B]


def pump(timeout):
    """Read every datagram that is available (waiting up to timeout for the first)."""
    socks = [c.sock for c in CLIENTS]
    r, _, _ = select.select(socks, [], [], timeout)
    got = False
    while r:
        for s in r:
            c = next(c for c in CLIENTS if c.sock is s)
            while True:
                try:
                    data, src = s.recvfrom(65536)
                except BlockingIOError:
                    break
                got = True
                c.on_datagram(data, src)
        r, _, _ = select.select(socks, [], [], 0)
    return got


def wait_for(client, prefix, timeout=5.0):
    """Pump until client got a message starting with prefix; remove and return it."""
    t_end = time.time() + timeout
    while True:
        for i, m in enumerate(client.inbox):
            if m.startswith(prefix):
                del client.inbox[i]
                return m
        if time.time() > t_end:
            sys.exit('timeout waiting for %r on %s' % (prefix, client.name))
        pump(0.05)


# ----------------------------------------------------------------------------
# scenario tables: round -> list of commands
# ----------------------------------------------------------------------------
END = args.end


def cmds_A(r):
    c = []
    if r == 1:
        c = ['(move -5 0)']                  # before_kick_off
    elif r == 2:
        c = ['(turn 45)']                    # before_kick_off: turns are executed
    elif r == 5:
        c = ['(dash 100)', '(turn_neck 30)']
    elif r == 6:
        c = ['(dash 100)', '(change_view narrow high)']
    elif r == 7:
        c = ['(dash 100)', '(say hello)']
    elif r in (8, 9):
        c = ['(dash 100)']
    elif r == 10:
        c = ['(kick 100 10)']
    elif r == 12:
        c = ['(pointto 40 10)']
    elif r == 14:
        c = ['(attentionto opp 1)']
    elif r == 16:
        c = ['(change_view normal low)']
    elif 82 <= r < 99 or 110 <= r < 149:
        # slow circles: turn every 6th round, dash 50 otherwise
        c = ['(turn 60)'] if (r - 82) % 6 == 0 else ['(dash 50)']
    elif r == 101:
        c = ['(kick 60 0)']                  # trainer put A at (0,30) facing +y, ball at (0,30.7)
    elif r == 150:
        c = ['(pointto off)', '(attentionto off)']
    elif r == 152:
        c = ['(kick 10 0)']                  # ball not kickable -> kick fault flag
    elif r == 155:
        c = ['(tackle 0)']                   # ball far away -> tackle fault flag
    elif r == 160:
        c = ['(turn_neck -60)', '(change_view wide high)']
    elif r == 170:
        c = ['(say bye_soon)']
    return c


def cmds_B(r):
    c = []
    if r == 1:
        c = ['(move -50 0)']                 # right side: own coordinates -> global (50,0)
    elif r == 8:
        c = ['(catch 0)']                    # ball far away -> catch fault flag
    elif r == 9:
        c = ['(dash -20)']
    elif r == 120:
        c = ['(turn 90)']
    return c


def cmds_T(r):
    c = []
    if r == 4:
        c = ['(change_mode play_on)', '(move (ball) 30 0)', '(move (player %s 1) 25 0 0 0 0)' % args.team_l]
    elif r == 5:
        c = ['(change_mode free_kick_l)']
    elif r == 6:
        c = ['(change_mode play_on)']
    elif r == 80:
        c = ['(change_mode play_on)']        # after kick_off_r
    elif r == 100:
        c = ['(move (player %s 1) 0 30 90 0 0)' % args.team_l, '(move (ball) 0 30.7)']
    elif r == 108:
        # A kicked the ball over the side line at r101 -> kick_in_r
        c = ['(change_mode play_on)', '(move (player %s 1) -20 0 0 0 0)' % args.team_l]
    elif r == 130:
        c = ['(move (ball) 0 33 0 0 2)']     # ball moved out by the trainer, last toucher = A
    elif r == 140:
        c = ['(look)']
    return c


# ----------------------------------------------------------------------------
# connect
# ----------------------------------------------------------------------------
for m in monitors:
    if m.ver == 'plain':
        m.send('(dispinit)')
    else:
        m.send('(dispinit version %s)' % m.ver)
pump(0.3)

T.send('(init (version 15))')
wait_for(T, '(init ok)')

A.send('(init %s (version 15))' % args.team_l)
wait_for(A, '(init l 1')

done_players = set()
last_activity = time.time()
holding = False

while True:
    if pump(0.2):
        last_activity = time.time()
    elif time.time() - last_activity > args.timeout:
        sys.exit('timeout: nothing received for %.0f s' % args.timeout)

    for c in (A, B, T):
        while True:
            try:
                i = c.inbox.index('(think)')
            except ValueError:
                break
            del c.inbox[i]
            k = c.thinks
            c.thinks += 1
            if c is A:
                r = k
                if r == 0 and not args.only_left:
                    B.send('(init %s (version 15) (goalie))' % args.team_r, r)
                    wait_for(B, '(init r 1')
                if r == 3:
                    T.send('(eye on)', r)
                    wait_for(T, '(ok eye on)')
                cmds = cmds_A(r)
            elif c is B:
                r = k + 1
                cmds = cmds_B(r)
            else:
                r = k + 4
                cmds = cmds_T(r)

            if c is not T and r >= END:
                c.send('(bye)', r)
                done_players.add(c.name)
                continue
            if c is T and r > END and len(done_players) == (1 if args.only_left else 2):
                holding = True
                break
            for cmd in cmds:
                c.send(cmd, r)
            c.send('(done)', r)
        if holding:
            break
    if holding:
        break

LOG.write('HOLD trainer at round %d\n' % (T.thinks + 3))
if args.log_dir:
    with open(os.path.join(args.outdir, 'logs_before_sigint.txt'), 'w') as f:
        for n in sorted(os.listdir(args.log_dir)):
            f.write('%s %d\n' % (n, os.path.getsize(os.path.join(args.log_dir, n))))
if args.server_pid:
    os.kill(args.server_pid, signal.SIGINT)
    t_end = time.time() + 10
    while time.time() < t_end:
        pump(0.1)
        try:
            os.kill(args.server_pid, 0)
        except ProcessLookupError:
            break
        # reap if it is our child (it is not, normally)
        try:
            if os.waitpid(args.server_pid, os.WNOHANG)[0]:
                break
        except ChildProcessError:
            pass
else:
    pump(1.0)

T.send('(bye)')
for m in monitors:
    m.send('(dispbye)')
pump(0.3)
for m in monitors:
    m.close()
LOG.close()
print('scenario finished: A thinks=%d B thinks=%d T thinks=%d' % (A.thinks, B.thinks, T.thinks))
