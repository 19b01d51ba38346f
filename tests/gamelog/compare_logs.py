#!/usr/bin/python3
"""Compares a game log (.rcg) and text log (.rcl) that mimic-server wrote with the ones a real
rcssserver 19.0.0 wrote for the same scenario (tests/data/rcss19/gamelog/).

What must hold (docs/SIMULATOR.md, "Game logs"):
  - the same header line and the same record kinds in the same order, each at the same time
    (playmode, team, show, msg; the result message's date aside);
  - server_param, player_param and the 18 player_type records carry the same parameter names and
    values (parity_test.sh gives mimic-server rcssserver's player::random_seed, so the
    heterogeneous types are drawn alike), except the parameters in KNOWN_PARAM_DIFFERENCES;
  - every show: the ball and the 22 players with the same state, counters, view mode and focus,
    positions and velocities within 1e-4 (the log's precision), angles within 1e-3 degrees,
    stamina, effort, recovery and capacity within the log's six digits;
  - the text log: the same lines from the first cycle of play on (per cycle, in any order: the
    order in which two clients' datagrams arrive within a cycle is not the scenario's; before
    the kick-off the cycle count depends on wall time).

A monitor stream (scenario.py's capture of a (dispinit version 5) monitor) is compared the same
way: the parameter datagrams, then every show from the kick-off on, once per distinct show.

Usage: compare_logs.py REFERENCE.rcg MIMIC.rcg [REFERENCE.rcl MIMIC.rcl]   (exit 1 on a mismatch)
       compare_logs.py --monitor REFERENCE.txt MIMIC.txt
Files may be gzipped (.gz).
"""
import gzip
import re
import sys

# Parameters whose values differ on purpose (each says why), or that name the run.
KNOWN_PARAM_DIFFERENCES = {
    'server_param': {
        'game_log_dir', 'text_log_dir',  # the run's folders
        'random_seed',  # the run's seed
        'port', 'coach_port', 'olcoach_port',  # the run's ports
    },

}

NUM = r'-?[0-9.e+-]+'


def records(path):
    opener = gzip.open if path.endswith('.gz') else open
    with opener(path, 'rt', encoding='latin-1') as f:
        lines = f.read().split('\n')
    if lines and lines[-1] == '':
        lines.pop()
    return lines


def params(line):
    """'(server_param (a 1)(b x)...)' -> {a: '1', b: 'x'}"""
    body = line[line.index(' ') + 1:-1]
    return dict(re.findall(r'\(([a-z_0-9]+) ([^()]*)\)', body))


def kind(line):
    return line[1:line.index(' ')] if ' ' in line else line


def parse_show(line):
    """-> (time, ball[4], {(side, unum): (state, nums[], view, focus, counts)})"""
    m = re.match(r'\(show (\d+) \(\(b\) (' + NUM + ') (' + NUM + ') (' + NUM + ') (' + NUM + r')\)', line)
    if not m:
        raise ValueError('not a show record: ' + line[:80])
    time = int(m.group(1))
    ball = [float(m.group(i)) for i in range(2, 6)]
    players = {}
    for p in re.finditer(r'\(\(([lr]) (\d+)\) (\d+) (0x[0-9a-f]+|0) ([^()]*)\(v ([hl]) (' + NUM +
                         r')\)(?: \(fp (' + NUM + ') (' + NUM + r')\))? \(s ([^()]*)\)(?: \(f ([lr]) (\d+)\))? \(c ([^()]*)\)\)',
                         line):
        nums = [float(x) for x in p.group(5).split()]
        stamina = [float(x) for x in p.group(10).split()]
        players[(p.group(1), int(p.group(2)))] = {
            'type': p.group(3), 'state': int(p.group(4), 16), 'nums': nums,
            'view': (p.group(6), float(p.group(7))),
            'fp': (p.group(8), p.group(9)), 'stamina': stamina,
            'focus': (p.group(11), p.group(12)), 'counts': p.group(13).split()}
    return time, ball, players


def close(a, b, tol):
    return abs(a - b) <= tol


def compare_rcg(ref_path, got_path, problems):
    ref, got = records(ref_path), records(got_path)
    if ref[0] != got[0]:
        problems.append(f'header: {got[0]!r}, rcssserver {ref[0]!r}')
    # The parameter records.
    def param_lines(lines, k):
        return [l for l in lines if kind(l) == k]
    for k in ('server_param', 'player_param', 'player_type'):
        rl, gl = param_lines(ref, k), param_lines(got, k)
        if len(rl) != len(gl):
            problems.append(f'{k}: {len(gl)} records, rcssserver {len(rl)}')
            continue
        for i, (r, g) in enumerate(zip(rl, gl)):
            rp, gp = params(r), params(g)
            if set(rp) != set(gp):
                problems.append(f'{k} #{i}: names differ: missing {sorted(set(rp) - set(gp))}, '
                                f'extra {sorted(set(gp) - set(rp))}')
            for name in sorted(set(rp) & set(gp)):
                if name in KNOWN_PARAM_DIFFERENCES.get(k, ()):
                    continue
                if rp[name] != gp[name]:
                    problems.append(f'{k} #{i} {name}: {gp[name]}, rcssserver {rp[name]}')
    # The game records, in order.
    body = lambda lines: [l for l in lines[1:] if kind(l) in ('playmode', 'team', 'show', 'msg')]
    rb, gb = body(ref), body(got)
    if len(rb) != len(gb):
        problems.append(f'{len(gb)} game records, rcssserver {len(rb)}')
    shows = 0
    for i, (r, g) in enumerate(zip(rb, gb)):
        if kind(r) != kind(g):
            problems.append(f'record {i}: {g[:60]}, rcssserver {r[:60]}')
            break
        if kind(r) == 'msg':
            r2 = re.sub(r'\(result \d+ ', '(result DATE ', r)
            g2 = re.sub(r'\(result \d+ ', '(result DATE ', g)
            if r2 != g2:
                problems.append(f'record {i}: {g}, rcssserver {r}')
            continue
        if kind(r) != 'show':
            if r != g:
                problems.append(f'record {i}: {g}, rcssserver {r}')
            continue
        shows += 1
        rt, rball, rp = parse_show(r)
        gt, gball, gp = parse_show(g)
        where = f'show {rt} (record {i})'
        if rt != gt:
            problems.append(f'{where}: time {gt}')
            continue
        if not all(close(a, b, 1.01e-4) for a, b in zip(rball, gball)):
            problems.append(f'{where}: ball {gball}, rcssserver {rball}')
        if set(rp) != set(gp) or len(rp) != 22:
            problems.append(f'{where}: players {sorted(gp)}, rcssserver {sorted(rp)}')
            continue
        for key in sorted(rp):
            a, b = rp[key], gp[key]
            for field in ('type', 'state', 'view', 'fp', 'focus', 'counts'):
                if a[field] != b[field]:
                    problems.append(f'{where} player {key}: {field} {b[field]}, rcssserver {a[field]}')
            if len(a['nums']) != len(b['nums']):
                problems.append(f'{where} player {key}: {b["nums"]}, rcssserver {a["nums"]}')
            else:
                # x y vx vy body neck [arm x y]
                tols = [1.01e-4] * 4 + [1.01e-3] * 2 + [1.01e-4] * 2
                for j, (x, y) in enumerate(zip(a['nums'], b['nums'])):
                    if not close(x, y, tols[j]):
                        problems.append(f'{where} player {key}: value {j} {y}, rcssserver {x}')
            for x, y in zip(a['stamina'], b['stamina']):
                if not close(x, y, max(1e-5 * abs(x), 1e-6)):
                    problems.append(f'{where} player {key}: stamina {b["stamina"]}, rcssserver {a["stamina"]}')
                    break
    return shows


def compare_rcl(ref_path, got_path, problems):
    def played(path):
        out = []
        for line in records(path):
            stamp, _, message = line.partition('\t')
            t, _, s = stamp.partition(',')
            if int(t) > 0:
                out.append((int(t), int(s), message))
        return sorted(out)
    ref, got = played(ref_path), played(got_path)
    for line in sorted(set(ref) - set(got))[:10]:
        problems.append(f'text log: missing {line}')
    for line in sorted(set(got) - set(ref))[:10]:
        problems.append(f'text log: extra {line}')
    return len(ref)


def compare_monitor(ref_path, got_path, problems):
    def stream(path):
        out = []
        for line in records(path):
            text = line.split('\t', 3)[3]
            if text.endswith('\\0'):
                text = text[:-2]
            out.append(text)
        return out
    ref, got = stream(ref_path), stream(got_path)
    for k in ('server_param', 'player_param'):
        r = [l for l in ref if kind(l) == k]
        g = [l for l in got if kind(l) == k]
        if len(r) != 1 or len(g) != 1 or set(params(r[0])) != set(params(g[0])):
            problems.append(f'monitor {k}: differs')
    if sum(kind(l) == 'player_type' for l in ref) != sum(kind(l) == 'player_type' for l in got):
        problems.append('monitor: player_type count differs')
    others = sorted({kind(l) for l in got} - {'server_param', 'player_param', 'player_type', 'show'})
    if others:
        problems.append(f'monitor: records rcssserver does not send monitors: {others}')

    def shows(lines):
        out = []
        for l in lines:
            if kind(l) != 'show' or l.startswith('(show 0 '):
                continue  # before the kick-off the number of cycles depends on wall time
            if not out or out[-1] != l:
                out.append(l)
        return out
    rs, gs = shows(ref), shows(got)
    if len(rs) != len(gs):
        problems.append(f'monitor: {len(gs)} distinct shows, rcssserver {len(rs)}')
    for r, g in zip(rs, gs):
        if r != g:
            problems.append(f'monitor show differs:\n  mimic      {g[:200]}\n  rcssserver {r[:200]}')
            break
    return len(rs)


def main():
    if len(sys.argv) == 4 and sys.argv[1] == '--monitor':
        problems = []
        shows = compare_monitor(sys.argv[2], sys.argv[3], problems)
        for p in problems[:20]:
            print('mismatch:', p)
        print(f'compare_logs: monitor_shows={shows} mismatches={len(problems)}')
        return 1 if problems else 0
    if len(sys.argv) not in (3, 5):
        print(__doc__, file=sys.stderr)
        return 2
    problems = []
    shows = compare_rcg(sys.argv[1], sys.argv[2], problems)
    text_lines = compare_rcl(sys.argv[3], sys.argv[4], problems) if len(sys.argv) == 5 else 0
    for p in problems[:40]:
        print('mismatch:', p)
    if len(problems) > 40:
        print(f'... and {len(problems) - 40} more')
    print(f'compare_logs: shows={shows} text_lines={text_lines} mismatches={len(problems)}')
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
