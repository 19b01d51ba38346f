"""mimic-hfo, used as bin/HFO is: the launcher starts mimic-server, its trainer and (1v1) the keeper
NPC and waits; a Python agent (mimic_hfo, server back end) connects as a player and plays the
launcher's trials; the launcher ends after --trials. And the HFO options it refuses.

What is compared with the embedded back end, and why not more: with the server's noise off
(--deterministic) and the embedded simulator's off (noise=False), the same seed and the same
scripted actions give the same statuses, trial for trial, and the same first state of every trial
(within fullstate's printed precision: the agent reads the server's text, the embedded back end
its numbers). With noise on, mimic-server draws from its own generator while the embedded back end
seeds a fresh simulator per trial (common/env/task.h), so trajectories part after a few cycles and
only the placements (each trial's first state) are the same; the statuses are then only checked to
be valid.

Run by ctest (tests/hfo/CMakeLists.txt): MIMIC_HFO_LAUNCHER and the binaries' paths in the
environment, PYTHONPATH at the built module."""
import math
import os
import signal
import socket
import subprocess
import tempfile
import threading
import time
import unittest

import numpy as np

from mimic_hfo import *  # noqa: F401,F403  (what an HFO agent does)

LAUNCHER = os.environ.get("MIMIC_HFO_LAUNCHER", "build/hfo/mimic-hfo")
TERMINAL = {GOAL: "GOAL", CAPTURED_BY_DEFENSE: "CAPTURED_BY_DEFENSE", OUT_OF_BOUNDS: "OUT_OF_BOUNDS",
            OUT_OF_TIME: "OUT_OF_TIME"}


def scripted_action(state):
    """Run at the ball, kick it at the goal (tests/python/hfo_test.py's policy)."""
    if state[12] > 0:
        return KICK, 100.0, math.degrees(math.atan2(state[13], state[14]))
    return DASH, 80.0, math.degrees(math.atan2(state[51], state[52]))


def play(env, trials=None):
    """HFO's agent loop until SERVER_DOWN (or `trials` trials): statuses, first states, trial ids."""
    statuses, firsts, ids = [], [], []
    while trials is None or len(statuses) < trials:
        firsts.append(env.getState().copy())
        ids.append(env.trialId())
        status = IN_GAME
        while status == IN_GAME:
            action, *params = scripted_action(env.getState())
            env.act(action, *params)
            status = env.step()
        if status == SERVER_DOWN:
            firsts.pop()
            ids.pop()
            break
        statuses.append(status)
    return statuses, firsts, ids


def free_port():
    """A port p with p, p+1 and p+2 free for UDP (players, trainer, online coach)."""
    for attempt in range(100):
        port = 21000 + (os.getpid() * 13 + attempt * 101 + int(time.time() * 1000)) % 30000
        socks = []
        try:
            for p in (port, port + 1, port + 2):
                s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                socks.append(s)
                s.bind(("127.0.0.1", p))
            return port
        except OSError:
            continue
        finally:
            for s in socks:
                s.close()
    raise RuntimeError("no free UDP ports")


class Launcher:
    """mimic-hfo in the background; its stdout collected; start() returns once it asks for the agent."""

    def __init__(self, *args):
        self.port = free_port()
        self.proc = subprocess.Popen([LAUNCHER, "--port", str(self.port), *args], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.lines, self.errors = [], []
        self.asking = threading.Event()
        self.readers = [threading.Thread(target=self._read, daemon=True),
                        threading.Thread(target=lambda: self.errors.extend(self.proc.stderr), daemon=True)]
        for t in self.readers:
            t.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line)
            if "start the agent" in line:
                self.asking.set()

    def start(self):
        if not self.asking.wait(30):
            self.proc.kill()
            raise AssertionError("the launcher never asked for the agent: " + "".join(self.lines + self.errors))
        return self

    def wait(self, timeout=30):
        code = self.proc.wait(timeout)
        for t in self.readers:  # their last lines
            t.join(5)
        self.proc.stdout.close()
        self.proc.stderr.close()
        return code

    def output(self):
        return "".join(self.lines)

    def end_words(self):
        return [line.split()[-1].split("-")[0] for line in self.lines if line.startswith("EndOfTrial:")]


class Refusals(unittest.TestCase):
    def refused(self, args, pattern):
        r = subprocess.run([LAUNCHER, *args], capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 2, (args, r.stdout, r.stderr))
        self.assertRegex(r.stderr, pattern)
        self.assertNotIn("start the agent", r.stdout)  # nothing was started

    def test_unsupported_hfo_options_are_refused_with_the_reason(self):
        ok = ["--offense-agents", "1", "--fullstate", "--headless"]
        self.refused(["--fullstate"], r"--offense-agents 0: .*exactly one offense agent")
        self.refused(["--offense-agents", "2", "--fullstate"], r"--offense-agents 2")
        self.refused(ok + ["--offense-npcs", "1"], r"--offense-npcs 1: not supported")
        self.refused(ok + ["--defense-agents", "1"], r"--defense-agents 1: not supported")
        self.refused(ok + ["--defense-npcs", "2"], r"--defense-npcs 2: 0 .* or 1")
        self.refused(ok + ["--defense-npcs", "1", "--agent-play-goalie"], r"--agent-play-goalie: not supported")
        self.refused(ok + ["--defense-team", "helios"], r"--defense-team helios: not supported")
        self.refused(ok + ["--no-sync"], r"--no-sync: not supported: .*synch mode only")
        self.refused(ok + ["--hfo-logging"], r"--hfo-logging: not supported")
        self.refused(["--offense-agents", "1", "--headless"], r"--fullstate is required: .*fullstate only")
        self.refused(ok + ["--port", "70000"], r"--port 70000")
        # Several at once: each is named.
        r = subprocess.run([LAUNCHER, "--offense-agents", "1", "--no-sync", "--hfo-logging"], capture_output=True,
                           text=True, timeout=30)
        self.assertEqual(r.returncode, 2)
        for flag in ("--no-sync", "--hfo-logging", "--fullstate"):
            self.assertIn(flag, r.stderr)
        # argparse's own refusals (a misspelt option) exit 2 as well.
        r = subprocess.run([LAUNCHER, "--ofense-agents", "1"], capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 2)

    def test_help_names_hfos_options_and_the_refusals(self):
        r = subprocess.run([LAUNCHER, "--help"], capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 0)
        for flag in ("--offense-agents", "--defense-npcs", "--trials", "--frames-per-trial", "--untouched-time",
                     "--seed", "--port", "--headless", "--no-sync", "--record", "Refused"):
            self.assertIn(flag, r.stdout)


class Games(unittest.TestCase):
    def run_game(self, trials, seed, keeper, deterministic):
        args = ["--offense-agents", "1", "--trials", str(trials), "--fullstate", "--headless", "--seed", str(seed)]
        if keeper:
            args += ["--defense-npcs", "1"]
        if deterministic:
            args.append("--deterministic")
        launcher = Launcher(*args).start()
        try:
            env = HFOEnvironment(seed=seed)  # HFO's constructor: the launcher decides the task
            env.connectToServer(LOW_LEVEL_FEATURE_SET, "bin/teams/base/config/formations-dt", launcher.port,
                                "localhost", "base_left", False)
            self.assertEqual((env.getStateSize(), env.getNumOpponents()), (66, 1) if keeper else (58, 0))
            statuses, firsts, ids = play(env)
            self.assertEqual(env.step(), SERVER_DOWN)  # and it stays down
            env.act(QUIT)
            code = launcher.wait()
        finally:
            if launcher.proc.poll() is None:
                launcher.proc.kill()
        self.assertEqual(code, 0, launcher.output() + "".join(launcher.errors))
        # The launcher ended after --trials, and the agent saw exactly those trials' statuses.
        self.assertEqual(len(statuses), trials, statuses)
        valid = {GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS, OUT_OF_TIME} if keeper else {GOAL, OUT_OF_BOUNDS,
                                                                                        OUT_OF_TIME}
        self.assertTrue(set(statuses) <= valid, statuses)
        self.assertEqual(ids, list(range(trials)))
        self.assertEqual(launcher.end_words(), [TERMINAL[s] for s in statuses], launcher.output())
        out = launcher.output()
        self.assertIn("Waiting for player-controlled agent base_left-0", out)
        self.assertIn(f"Trials             : {trials}", out)
        self.assertIn(f"Goals              : {statuses.count(GOAL)}", out)
        self.assertIn("Cleaning up server and other processes", out)
        self.assertFalse([e for e in launcher.errors if "disagreement" in e or "status_late" in e],
                         launcher.errors)
        # The same trials in the embedded back end.
        embedded = HFOEnvironment(task="keeper" if keeper else "empty-goal", seed=seed, noise=not deterministic)
        embedded.connectToServer(LOW_LEVEL_FEATURE_SET, server_addr="embedded")
        e_statuses, e_firsts, e_ids = play(embedded, trials)
        self.assertEqual(e_ids, ids)
        for k, (a, b) in enumerate(zip(firsts, e_firsts)):
            np.testing.assert_allclose(a, b, atol=1e-4, err_msg=f"first state of trial {k}")
        return statuses, e_statuses

    def test_empty_goal_deterministic_same_statuses_as_embedded(self):
        statuses, embedded = self.run_game(8, 5, keeper=False, deterministic=True)
        self.assertEqual(statuses, embedded)
        self.assertGreaterEqual(statuses.count(GOAL), 6, statuses)

    def test_keeper_deterministic_same_statuses_as_embedded(self):
        statuses, embedded = self.run_game(8, 7, keeper=True, deterministic=True)
        self.assertEqual(statuses, embedded)

    def test_keeper_with_noise_same_placements(self):
        self.run_game(6, 3, keeper=True, deterministic=False)

    def test_record_writes_the_games_logs(self):
        with tempfile.TemporaryDirectory() as logs:
            launcher = Launcher("--offense-agents", "1", "--defense-npcs", "1", "--trials", "2", "--fullstate",
                                "--headless", "--seed", "4", "--record", "--log-dir", logs).start()
            env = HFOEnvironment()
            env.connectToServer(LOW_LEVEL_FEATURE_SET, server_port=launcher.port, server_addr="localhost")
            statuses, _, _ = play(env)
            self.assertEqual(len(statuses), 2)
            self.assertEqual(launcher.wait(), 0, launcher.output() + "".join(launcher.errors))
            # rcssserver's names once the server closed them: START-base_left_S-vs-base_right_S.
            names = sorted(os.listdir(logs))
            self.assertEqual([n.rsplit(".", 1)[1] for n in names], ["rcg", "rcl"], names)
            self.assertIn("-base_left_", names[0])
            with open(os.path.join(logs, names[0])) as f:
                self.assertTrue(f.read(4).startswith("ULG"))

    def test_sigterm_stops_everything(self):
        launcher = Launcher("--offense-agents", "1", "--defense-npcs", "1", "--fullstate", "--headless",
                            "--seed", "2").start()  # --trials -1: unlimited, as HFO's default
        env = HFOEnvironment()
        env.connectToServer(LOW_LEVEL_FEATURE_SET, server_port=launcher.port, server_addr="localhost")
        for _ in range(30):
            env.act(DASH, 50.0, 0.0)
            self.assertNotEqual(env.step(), SERVER_DOWN)
        launcher.proc.send_signal(signal.SIGTERM)
        # The agent keeps stepping (synch mode waits for it) until the trainer's HFO_FINISHED.
        deadline = time.time() + 20
        status = IN_GAME
        while status != SERVER_DOWN and time.time() < deadline:
            env.act(DASH, 50.0, 0.0)
            status = env.step()
        self.assertEqual(status, SERVER_DOWN)
        self.assertEqual(launcher.wait(), 0, launcher.output() + "".join(launcher.errors))
        self.assertIn("signal 15 received; stopping", launcher.output())
        # Everything it started is gone: the ports are free again.
        for p in (launcher.port, launcher.port + 1):
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
                s.bind(("127.0.0.1", p))


if __name__ == "__main__":
    unittest.main(verbosity=2)
