"""mimic_hfo, tried as an HFO user would: HFO's constants and errors, the agent loop of HFO's
examples on the embedded back end and on a real mimic-server, determinism by seed, and the batch
environment playing the same trials as one environment, a learner's dataset read into numpy.

Run by ctest (tests/python/CMakeLists.txt) with PYTHONPATH at the built module and MIMIC_SERVER_BIN
at mimic-server."""
import math
import os
import socket
import subprocess
import tempfile
import time
import unittest

import numpy as np

import mimic_hfo as hfo
from mimic_hfo import *  # noqa: F401,F403  (what an HFO agent does)


def scripted_action(state):
    """Run at the ball, kick it at the goal: a policy of the low-level features alone."""
    if state[12] > 0:  # kickable
        return KICK, 100.0, math.degrees(math.atan2(state[13], state[14]))  # goal angle
    return DASH, 80.0, math.degrees(math.atan2(state[51], state[52]))  # ball angle


def play(env, episodes):
    """HFO's example loop; returns the statuses and every state seen."""
    statuses, states = [], []
    for _ in range(episodes):
        status = IN_GAME
        while status == IN_GAME:
            state = env.getState()
            states.append(state.copy())
            action, *params = scripted_action(state)
            env.act(action, *params)
            status = env.step()
        statuses.append(status)
    return statuses, states


class Constants(unittest.TestCase):
    def test_hfo_values(self):
        # LARG/HFO hfo/hfo.py.
        self.assertEqual((LOW_LEVEL_FEATURE_SET, HIGH_LEVEL_FEATURE_SET), (0, 1))
        self.assertEqual((DASH, TURN, TACKLE, KICK, KICK_TO, MOVE_TO, DRIBBLE_TO, INTERCEPT), tuple(range(8)))
        self.assertEqual((MOVE, SHOOT, PASS, DRIBBLE, CATCH, NOOP, QUIT), tuple(range(8, 15)))
        self.assertEqual((REDUCE_ANGLE_TO_GOAL, MARK_PLAYER, DEFEND_GOAL, GO_TO_BALL, REORIENT), tuple(range(15, 20)))
        self.assertEqual(NUM_HFO_ACTIONS, 20)
        self.assertEqual((IN_GAME, GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS, OUT_OF_TIME, SERVER_DOWN), tuple(range(6)))
        self.assertEqual((RIGHT, NEUTRAL, LEFT), (-1, 0, 1))
        self.assertEqual([hfo.numParams(a) for a in (DASH, TURN, TACKLE, KICK, KICK_TO, PASS, NOOP)], [2, 1, 1, 2, 3, 1, 0])
        env = HFOEnvironment()
        self.assertEqual(env.statusToString(CAPTURED_BY_DEFENSE), "CapturedByDefense")
        self.assertEqual(env.actionToString(NOOP), "No-op")
        self.assertEqual(hfo.statusToString(99), "Unknown")


class Embedded(unittest.TestCase):
    def test_agent_loop_scores_and_starts_the_next_trial(self):
        env = HFOEnvironment(seed=5)
        env.connectToServer(LOW_LEVEL_FEATURE_SET, server_addr="embedded")
        self.assertEqual(env.getStateSize(), 58)
        state = env.getState()
        self.assertEqual(state.dtype, np.float32)
        self.assertEqual(state.shape, (58,))
        self.assertTrue(np.all(np.abs(state) <= 1.0))
        self.assertEqual((env.getUnum(), env.getNumTeammates(), env.getNumOpponents()), (1, 0, 0))
        statuses, states = play(env, 20)
        self.assertTrue(all(s in (GOAL, OUT_OF_BOUNDS, OUT_OF_TIME) for s in statuses), statuses)
        self.assertGreaterEqual(statuses.count(GOAL), 15, statuses)  # the empty goal
        self.assertEqual(env.trialsDone(), 20)
        # A new trial: nobody on the ball yet; after the agent's kick, the agent.
        self.assertEqual((env.playerOnBall().side, env.playerOnBall().unum), (NEUTRAL, 0))
        kicked = False
        for _ in range(500):
            state = env.getState()
            action, *params = scripted_action(state)
            env.act(action, *params)
            if env.step() != IN_GAME:
                continue
            if action == KICK:
                kicked = True
                break
        self.assertTrue(kicked)
        self.assertEqual((env.playerOnBall().side, env.playerOnBall().unum), (LEFT, 1))
        # getState(state_data) fills the caller's array, as HFO's does.
        buf = np.zeros(58, dtype=np.float32)
        env.getState(buf)
        np.testing.assert_array_equal(buf, env.getState())

    def test_same_seed_same_trajectory_bit_for_bit(self):
        runs = []
        for _ in range(2):
            env = HFOEnvironment(seed=11)
            env.connectToServer()
            runs.append(play(env, 6))
        self.assertEqual(runs[0][0], runs[1][0])
        self.assertEqual(len(runs[0][1]), len(runs[1][1]))
        for a, b in zip(runs[0][1], runs[1][1]):
            self.assertEqual(a.tobytes(), b.tobytes())
        other = HFOEnvironment(seed=12)
        other.connectToServer()
        self.assertNotEqual(other.getState().tobytes(), runs[0][1][0].tobytes())

    def test_keeper_task(self):
        env = HFOEnvironment(task="keeper", seed=2)
        env.connectToServer()
        self.assertEqual((env.getStateSize(), env.getNumOpponents()), (66, 1))
        statuses, _ = play(env, 10)
        self.assertTrue(all(s in (GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS, OUT_OF_TIME) for s in statuses), statuses)

    def test_refusals_name_what_is_wrong(self):
        env = HFOEnvironment()
        with self.assertRaisesRegex(RuntimeError, "connectToServer"):
            env.step()
        with self.assertRaisesRegex(NotImplementedError, "HIGH_LEVEL_FEATURE_SET"):
            env.connectToServer(HIGH_LEVEL_FEATURE_SET)
        with self.assertRaisesRegex(NotImplementedError, "play_goalie"):
            env.connectToServer(play_goalie=True)
        with self.assertRaisesRegex(ValueError, "task"):
            HFOEnvironment(task="3v3")
        env.connectToServer()
        with self.assertRaisesRegex(ValueError, "Required 2, provided 1"):
            env.act(DASH, 50.0)
        with self.assertRaisesRegex(NotImplementedError, "Shoot"):
            env.act(SHOOT)
        with self.assertRaisesRegex(ValueError, "not a number"):
            env.act(TURN, float("nan"))
        with self.assertRaisesRegex(ValueError, "no HFO action"):
            env.act(42)
        self.assertEqual(env.step(), IN_GAME)  # nothing refused reached the game
        env.act(QUIT)
        self.assertEqual(env.step(), SERVER_DOWN)


class Batch(unittest.TestCase):
    def test_the_batch_plays_one_environments_trials_interleaved(self):
        n, trials = 4, 8
        single = HFOEnvironment(seed=9)
        single.connectToServer()
        statuses, states = play(single, trials)
        env_statuses = {}
        batch = BatchEnvironment(n, seed=9)
        self.assertEqual((batch.num_envs, batch.state_size), (n, 58))
        obs = batch.states()
        np.testing.assert_array_equal(obs[0], states[0])
        done = [0] * n
        while min(done) < trials // n:
            actions = np.zeros(n, dtype=np.int32)
            params = np.zeros((n, 6), dtype=np.float32)
            for i in range(n):
                a, *p = scripted_action(obs[i])
                actions[i] = a
                if a == DASH:
                    params[i, 0:2] = p
                else:
                    params[i, 4:6] = p
            obs, st = batch.step(actions, params)
            for i in range(n):
                if st[i] != IN_GAME:
                    env_statuses[i + n * done[i]] = int(st[i])
                    done[i] += 1
        self.assertEqual([env_statuses[t] for t in range(trials)], statuses)
        with self.assertRaisesRegex(ValueError, "shape"):
            batch.step(np.zeros(n - 1, dtype=np.int32), np.zeros((n, 6), dtype=np.float32))
        with self.assertRaisesRegex(ValueError, "DASH, TURN, TACKLE, KICK or NOOP"):
            batch.step(np.full(n, SHOOT, dtype=np.int32), np.zeros((n, 6), dtype=np.float32))


def free_udp_port():
    for _ in range(50):
        port = 20000 + (os.getpid() * 7 + int(time.time() * 1000)) % 12000
        ok = True
        for p in (port, port + 1):
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
                try:
                    s.bind(("127.0.0.1", p))
                except OSError:
                    ok = False
        if ok:
            return port
        time.sleep(0.01)
    raise RuntimeError("no free UDP ports")


@unittest.skipUnless(os.environ.get("MIMIC_SERVER_BIN"), "MIMIC_SERVER_BIN not set")
class Server(unittest.TestCase):
    def test_agent_loop_on_mimic_server(self):
        port = free_udp_port()
        with tempfile.TemporaryDirectory() as work:
            log = open(os.path.join(work, "server.log"), "w")
            server = subprocess.Popen(
                [os.environ["MIMIC_SERVER_BIN"], f"server::port={port}", f"server::coach_port={port + 1}",
                 "server::synch_mode=true", "server::coach=true", "server::fullstate_l=true",
                 "server::fullstate_r=true", "--spin-us", "0"], stdout=log, stderr=subprocess.STDOUT)
            try:
                # Connect once it listens (a datagram sent before the bind would be lost).
                for _ in range(200):
                    with open(os.path.join(work, "server.log")) as f:
                        if "event=start " in f.read():
                            break
                    time.sleep(0.05)
                env = HFOEnvironment(task="keeper", seed=3)
                env.connectToServer(LOW_LEVEL_FEATURE_SET, "bin/teams/base/config/formations-dt", port,
                                    "localhost", "base_left", False)
                self.assertEqual(env.getStateSize(), 66)
                statuses, _ = play(env, 3)
                self.assertTrue(all(s in (GOAL, CAPTURED_BY_DEFENSE, OUT_OF_BOUNDS, OUT_OF_TIME) for s in statuses))
                env.act(QUIT)
                self.assertEqual(env.step(), SERVER_DOWN)
                time.sleep(0.3)
            finally:
                server.terminate()
                server.wait(10)
                log.close()
            with open(os.path.join(work, "server.log")) as f:
                text = f.read()
            self.assertIn("event=trainer_left reason=bye", text)
            self.assertEqual(text.count("reason=bye"), 3, text[-2000:])  # trainer, agent, keeper

        # No server there: a clear error, not a hang.
        env = HFOEnvironment()
        with self.assertRaises(RuntimeError):
            env.connectToServer(server_port=free_udp_port(), server_addr="127.0.0.1")


def free_tcp_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@unittest.skipUnless(os.environ.get("MIMIC_LEARNER_BIN") and os.environ.get("MIMIC_ACTOR_BIN"),
                     "MIMIC_LEARNER_BIN or MIMIC_ACTOR_BIN not set")
class Dataset(unittest.TestCase):
    def test_a_learners_dataset_as_numpy_arrays(self):
        with tempfile.TemporaryDirectory() as work:
            ingest, publish = free_tcp_port(), free_tcp_port()
            learner = subprocess.run(
                ["bash", "-c",
                 f"'{os.environ['MIMIC_LEARNER_BIN']}' --dir {work}/learner --ingest tcp://127.0.0.1:{ingest} "
                 f"--publish tcp://127.0.0.1:{publish} --reports '' --hidden 16 --threads 1 "
                 f"--stop-after-tuples 3000 --epochs 1 --final-wait 0 --no-fsync > {work}/learner.log 2>&1 & "
                 f"'{os.environ['MIMIC_ACTOR_BIN']}' --learner tcp://127.0.0.1:{ingest} --batch-size 100 "
                 f"--log-level warn --connect-timeout 60 --record {work}/stream.rec && wait"],
                timeout=240)
            self.assertEqual(learner.returncode, 0)
            with open(f"{work}/learner.log") as f:
                said = f.read()
            stored = int(said.split("event=stopped dataset=")[1].split()[0])
            d = hfo.load_dataset(f"{work}/learner/dataset.log")
            n = len(d["actions"])
            self.assertEqual(n, stored)
            self.assertGreaterEqual(n, 3000)
            self.assertEqual(d["states"].shape, (n, 58))
            self.assertEqual(d["states"].dtype, np.float32)
            self.assertEqual(d["params"].shape, (n, 6))
            self.assertTrue(np.all(np.abs(d["states"]) <= 1.0))
            self.assertTrue(set(np.unique(d["actions"])) <= {0, 1, 2, 3})
            dash = d["actions"] == DASH
            self.assertTrue(np.all((d["params"][dash, 0] >= 0) & (d["params"][dash, 0] <= 100)))
            self.assertEqual(d["dropped_bytes"], 0)
            # One actor's trials in order, each from step 0, one step at a time.
            self.assertEqual(len(np.unique(d["actor_ids"])), 1)
            for t in np.unique(d["trial_ids"]):
                steps = d["steps"][d["trial_ids"] == t]
                np.testing.assert_array_equal(steps, np.arange(len(steps)))
            # A torn tail, as a crash leaves it, is cut and reported; the records stay.
            torn = f"{work}/torn.log"
            with open(f"{work}/learner/dataset.log", "rb") as src, open(torn, "wb") as dst:
                dst.write(src.read() + b"\x4d\x49\x4d\x43\x01\x02")
            t = hfo.load_dataset(torn)
            self.assertGreater(t["dropped_bytes"], 0)
            np.testing.assert_array_equal(t["states"], d["states"])
            # The actor's recorded stream: every transition it sent, in order, so the learner's
            # records are its first n (one actor, one connection); the learner refused the rest.
            s = hfo.load_stream(f"{work}/stream.rec")
            self.assertGreaterEqual(len(s["actions"]), n)
            self.assertEqual(s["skipped_batches"], 0)
            self.assertEqual(s["dropped_bytes"], 0)
            for column in ("states", "actions", "params", "trial_ids", "steps"):
                np.testing.assert_array_equal(s[column][:n], d[column])
            with self.assertRaises(ValueError):
                hfo.load_stream(f"{work}/learner/dataset.log")  # a record file of other content
        with self.assertRaises(FileNotFoundError):
            hfo.load_dataset("/nonexistent/dataset.log")
        with self.assertRaises(FileNotFoundError):
            hfo.load_stream("/nonexistent/stream.rec")


if __name__ == "__main__":
    unittest.main(verbosity=2)
