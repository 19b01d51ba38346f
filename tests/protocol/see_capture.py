#!/usr/bin/python3
"""Records what players see, from a server in synch mode (rcssserver 19 or mimic-server).

Python standard library only. Clients, all on 127.0.0.1 over UDP:
  T   trainer  (init (version 15)), then (eye on); moves players and the ball
  A1  (init A (version 15))           left 1
  A2  (init A (version 16))           left 2
  A3  (init A (version 17))           left 3
  B1  (init B (version 18) (goalie))  right 1, goalie
  B2  (init B (version 19))           right 2
  B3  (init B (version 19))           right 3, sends (gaussian_see) in its first cycle

A "round" is one (think) to every connected client. Each client answers its (think) with the
round's commands and (done) in one datagram; the trainer sends one command per datagram and
waits for each reply. Players connect one at a time: each init is sent while the players
already connected hold their (think), and answered before their (done), so the server takes it
in a known cycle.

Output, one line per datagram in the order this process got or sent it:
  S <client> <text>   sent (without the NUL)
  R <client> <text>   received (without the NUL); the parameter messages (server_param,
                      player_param, player_type) are left out, everything else is kept
  # ...               comments
"""

import argparse
import select
import socket
import sys
import time

P = argparse.ArgumentParser(description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter)
P.add_argument('--port', type=int, default=16100)
P.add_argument('--coach-port', type=int, default=16101)
P.add_argument('--rounds', type=int, default=60)
P.add_argument('--out', required=True)
P.add_argument('--focus', action='store_true',
               help='players also move their focus points (change_focus, protocol 18)')
args = P.parse_args()

HOST = '127.0.0.1'
OUT = open(args.out, 'w')
SKIP = ('(server_param', '(player_param', '(player_type')


class Client:
    def __init__(self, name, port):
        self.name = name
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((HOST, 0))
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
        self.sock.setblocking(False)
        self.addr = (HOST, port)
        self.fresh = True
        self.inbox = []

    def send(self, text):
        self.sock.sendto(text.encode() + b'\0', self.addr)
        OUT.write('S %s %s\n' % (self.name, text))

    def read(self):
        while True:
            try:
                data, src = self.sock.recvfrom(65536)
            except BlockingIOError:
                return
            if self.fresh:  # replies come from the client's own port
                self.addr = (HOST, src[1])
                self.fresh = False
            text = data.rstrip(b'\0').decode('latin-1')
            if not text.startswith(SKIP):
                OUT.write('R %s %s\n' % (self.name, text))
            self.inbox.append(text)


T = Client('T', args.coach_port)
PLAYERS = [
    (Client('A1', args.port), '(init A (version 15))'),
    (Client('A2', args.port), '(init A (version 16))'),
    (Client('A3', args.port), '(init A (version 17))'),
    (Client('B1', args.port), '(init B (version 18) (goalie))'),
    (Client('B2', args.port), '(init B (version 19))'),
    (Client('B3', args.port), '(init B (version 19))'),
]
ALL = [T] + [c for c, _ in PLAYERS]


def pump(timeout):
    socks = [c.sock for c in ALL]
    r, _, _ = select.select(socks, [], [], timeout)
    for c in ALL:
        if c.sock in r:
            c.read()


def take(client, prefix, timeout=5.0):
    end = time.time() + timeout
    while True:
        for i, m in enumerate(client.inbox):
            if m.startswith(prefix):
                del client.inbox[i]
                return m
        if time.time() > end:
            sys.exit('timeout waiting for %r on %s' % (prefix, client.name))
        pump(0.02)


def answer_thinks(connected):
    """Answers every (think) already received with a bare (done)."""
    for c in connected:
        while '(think)' in c.inbox:
            c.inbox.remove('(think)')
            c.send('(done)')


T.send('(init (version 15))')
take(T, '(init ok)')
connected = []
for c, init in PLAYERS:
    # After the first, each init goes out while every connected player holds its (think), so
    # the server takes it in that cycle's think phase, before the (done)s.
    end = time.time() + 5
    while not all('(think)' in p.inbox for p in connected):
        if time.time() > end:
            sys.exit('no (think) before connecting ' + c.name)
        pump(0.02)
    c.send(init)
    take(c, '(init ')
    connected.append(c)
    answer_thinks(connected[:-1])
# The trainer's (eye on) the same way, so that it waits for the trainer from the next cycle on.
end = time.time() + 5
while not all('(think)' in p.inbox for p in connected):
    if time.time() > end:
        sys.exit('no (think) before (eye on)')
    pump(0.02)
T.send('(eye on)')
take(T, '(ok eye on)')
answer_thinks(connected)
connected.append(T)

# The scenario: round -> trainer commands, and round -> {player: commands}.
TRAINER = {
    0: ['(start)', '(change_mode play_on)',
        '(move (player A 1) -10 0 0 0 0)', '(move (player A 2) 5 8 -90 0 0)',
        '(move (player A 3) -20 -15 30 0 0)', '(move (player B 1) 45 0 180 0 0)',
        '(move (player B 2) 15 -5 150 0 0)', '(move (player B 3) -30 20 45 0 0)',
        '(move (ball) 2 1)'],
    10: ['(move (ball) -5 3 0 1.5 -0.5)'],
    16: ['(move (player A 1) -54 -35.5 180 0 0)', '(move (player B 2) -52 -37 -20 0 0)'],
    20: ['(move (ball) 5.6 8.2)'],
    24: ['(move (player A 1) 0 34 90 0 0)', '(move (player A 3) 52.5 0 -90 0 0)'],
    30: ['(move (player A 1) -20 0 0 0 0)', '(move (player B 2) 10 2 45 0.5 0.2)',
         '(move (player B 3) 0 -10 -135 0 0)', '(move (player A 3) -5 -3 10 0 0)'],
    40: ['(move (player A 1) 60 40 -140 0 0)', '(move (ball) 40 20 0 -1 -0.6)'],
    48: ['(move (player A 1) -36 0 0 0 0)', '(move (player B 1) 30 5 170 0 0)'],
}
PLAYER = {
    0: {'B3': ['(gaussian_see)']},
    2: {'A1': ['(turn_neck 40)'], 'B2': ['(turn_neck -60)'], 'A3': ['(dash 60)']},
    4: {'A1': ['(change_view narrow high)'], 'B1': ['(change_view wide)'],
        'B2': ['(change_view narrow)']},
    8: {'A1': ['(change_view wide low)'], 'B2': ['(change_view normal low)'],
        'A2': ['(change_view wide high)']},
    10: {'A2': ['(dash 80)'], 'B3': ['(turn 20)']},
    12: {'A1': ['(change_view normal low)'], 'A2': ['(change_view narrow low)']},
    14: {'A1': ['(change_view normal high)'], 'B1': ['(change_view normal high)'],
         'A2': ['(change_view normal)']},
    18: {'A1': ['(turn_neck -80)']},
    21: {'A2': ['(kick 40 30)']},
    23: {'B2': ['(tackle 50)']},
    26: {'A3': ['(turn_neck 90)'], 'B1': ['(change_view narrow high)']},
    32: {'A1': ['(dash 100)'], 'A2': ['(change_view wide)'], 'B2': ['(turn 60)']},
    34: {'A1': ['(dash 100)'], 'A3': ['(dash 100 90)']},
    42: {'A1': ['(turn 45)'], 'B1': ['(change_view wide high)']},
    50: {'A3': ['(change_view narrow)'], 'B3': ['(change_view wide)']},
}
# With --focus: focus points moved, bounded (40 m, half the cone) and bounded again by a
# narrower view; A1 (v15) sends one too.
FOCUS = {
    3: {'B2': ['(change_focus 10 20)'], 'B1': ['(change_focus 5 -30)']},
    6: {'B2': ['(change_focus 50 0)'], 'B3': ['(change_focus 8 10)']},
    9: {'A1': ['(change_focus 5 5)'], 'B1': ['(change_focus 12.5 15)']},
    15: {'B2': ['(change_focus -20 -100)']},
    27: {'B1': ['(change_focus 3 200)'], 'B3': ['(change_focus -8 -10)']},
    36: {'B2': ['(change_focus 15 45)']},
}
if args.focus:
    for rnd, cmds in FOCUS.items():
        for name, extra in cmds.items():
            PLAYER.setdefault(rnd, {}).setdefault(name, [])
            PLAYER[rnd][name] = PLAYER[rnd][name] + extra

for rnd in range(args.rounds):
    # wait until every client has its (think)
    end = time.time() + 5
    while not all('(think)' in c.inbox for c in connected):
        if time.time() > end:
            sys.exit('round %d: no (think) for every client' % rnd)
        pump(0.02)
    OUT.write('# round %d\n' % rnd)
    for c in connected:
        c.inbox.remove('(think)')
    for cmd in TRAINER.get(rnd, []):
        T.send(cmd)
        end = time.time() + 5
        while not any(m.startswith(('(ok', '(error', '(warning')) for m in T.inbox):
            if time.time() > end:
                sys.exit('no reply to ' + cmd)
            pump(0.02)
        T.inbox = [m for m in T.inbox if not m.startswith(('(ok', '(error', '(warning'))]
    T.send('(done)')
    for c, _ in PLAYERS:
        c.send(''.join(PLAYER.get(rnd, {}).get(c.name, [])) + '(done)')
    for c in connected:
        c.inbox = [m for m in c.inbox if m == '(think)']

# Collect the rest of the last round, then leave.
end = time.time() + 0.5
while time.time() < end:
    pump(0.05)
for c, _ in PLAYERS:
    c.send('(bye)')
OUT.write('# end\n')
OUT.close()
