// The Python module mimic_hfo: LARG/HFO's `hfo` API (hfo_agent.h) and a batch of embedded
// environments stepped together from numpy (BatchEnvironment). An HFO agent runs on it by
// changing `from hfo import *` to `from mimic_hfo import *`; docs/PYTHON.md has the rest.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/env/task.h"
#include "python/dataset_arrays.h"
#include "python/hfo_agent.h"

namespace py = pybind11;
using mimic::Status;
using mimic::hfo::Agent;

namespace {

[[noreturn]] void NotImplemented(const std::string& message) {
  PyErr_SetString(PyExc_NotImplementedError, message.c_str());
  throw py::error_already_set();
}

// A refused call raises: ValueError for what the caller got wrong, NotImplementedError for what
// mimic does not have, RuntimeError for the rest (a server that is not there).
[[noreturn]] void Raise(const Status& st) {
  const std::string& m = st.message();
  if (st.code() == Status::Code::kUnimplemented) NotImplemented(m);
  if (st.code() == Status::Code::kInvalidArgument) throw py::value_error(m);
  throw std::runtime_error(st.ToString());
}

mimic::env::Task ParseTask(const std::string& name) {
  auto task = mimic::env::ParseTask(name);
  if (!task.ok()) throw py::value_error("task: " + task.status().message());
  return *task;
}

// HFO's HFOEnvironment: construct, connectToServer, then the agent loop.
class HfoEnvironment {
 public:
  HfoEnvironment(std::string task, uint64_t seed, bool noise)
      : task_(ParseTask(task)), seed_(seed), noise_(noise) {}

  void Connect(int feature_set, const std::string& /*config_dir*/, int server_port,
               const std::string& server_addr, const std::string& team_name, bool play_goalie,
               const std::string& record_dir) {
    if (!record_dir.empty()) {
      NotImplemented(
          "record_dir is not implemented (mimic-actor --record records a teacher's trials)");
    }
    mimic::hfo::ConnectOptions o;
    o.feature_set = feature_set;
    o.server_port = server_port;
    o.server_addr = server_addr;
    o.team_name = team_name;
    o.play_goalie = play_goalie;
    o.task = task_;
    o.seed = seed_;
    o.no_noise = !noise_;
    auto agent = [&] {
      py::gil_scoped_release unlocked;  // a server connection may take a while
      return Agent::Connect(o);
    }();
    if (!agent.ok()) Raise(agent.status());
    agent_ = std::move(*agent);
  }

  Agent& agent() {
    if (!agent_) throw std::runtime_error("not connected: call connectToServer first");
    return *agent_;
  }

  py::array_t<float> GetState(py::object out) {
    Agent& a = agent();
    const auto state = a.state();
    py::array_t<float> array;
    if (out.is_none()) {
      array = py::array_t<float>(static_cast<py::ssize_t>(state.size()));
    } else {
      array = py::array_t<float, py::array::c_style>::ensure(out);
      if (!array || array.ndim() != 1 || array.shape(0) != static_cast<py::ssize_t>(state.size()) ||
          !array.writeable()) {
        throw py::value_error("getState(state_data): a writeable float32 array of " +
                              std::to_string(state.size()) + " values, please");
      }
    }
    std::copy(state.begin(), state.end(), array.mutable_data());
    return array;
  }

  void Act(int action, py::args args) {
    std::vector<double> params;
    params.reserve(args.size());
    for (const py::handle& h : args) params.push_back(h.cast<double>());
    if (Status st = agent().Act(action, params); !st.ok()) Raise(st);
  }

  int Step() {
    Agent& a = agent();
    return static_cast<int>(a.Step());
  }

 private:
  mimic::env::Task task_;
  uint64_t seed_;
  bool noise_;
  std::unique_ptr<Agent> agent_;
};

// N embedded environments stepped together: trial k of environment i is trial i + k*N of the
// evaluation stream, so the batch plays the same trials as one environment (and mimic-evaluator
// --once) of the same seed, interleaved. Actions come as numpy arrays in mimic's form: an action
// id per environment (DASH, TURN, TACKLE, KICK or NOOP) and six parameters (dash power, dash
// direction, turn direction, tackle direction, kick power, kick direction), the ones of other
// actions ignored. A finished trial's row of states is already the next trial's first state.
class BatchEnvironment {
 public:
  BatchEnvironment(int num_envs, const std::string& task, uint64_t seed) {
    if (num_envs < 1 || num_envs > 65536) throw py::value_error("num_envs must be in [1, 65536]");
    mimic::hfo::ConnectOptions o;
    o.task = ParseTask(task);
    o.seed = seed;
    for (int i = 0; i < num_envs; ++i) {
      auto agent = Agent::Connect(o, static_cast<uint64_t>(i), static_cast<uint64_t>(num_envs));
      if (!agent.ok()) Raise(agent.status());
      agents_.push_back(std::move(*agent));
    }
    state_size_ = agents_.front()->state_size();
  }

  int num_envs() const { return static_cast<int>(agents_.size()); }
  int state_size() const { return state_size_; }

  py::array_t<float> States() const {
    py::array_t<float> out({num_envs(), state_size_});
    float* dst = out.mutable_data();
    for (const auto& a : agents_) {
      const auto s = a->state();
      dst = std::copy(s.begin(), s.end(), dst);
    }
    return out;
  }

  py::tuple Step(py::array_t<int32_t, py::array::c_style | py::array::forcecast> actions,
                 py::array_t<float, py::array::c_style | py::array::forcecast> params) {
    const py::ssize_t n = num_envs();
    if (actions.ndim() != 1 || actions.shape(0) != n) {
      throw py::value_error("actions: an int array of shape (" + std::to_string(n) + ",)");
    }
    if (params.ndim() != 2 || params.shape(0) != n || params.shape(1) != mimic::world::kNumParams) {
      throw py::value_error("params: a float array of shape (" + std::to_string(n) + ", 6)");
    }
    const int32_t* a = actions.data();
    const float* p = params.data();
    for (py::ssize_t i = 0; i < n; ++i) {
      if (a[i] != mimic::hfo::kDash && a[i] != mimic::hfo::kTurn && a[i] != mimic::hfo::kTackle &&
          a[i] != mimic::hfo::kKick && a[i] != mimic::hfo::kNoop) {
        throw py::value_error("actions[" + std::to_string(i) + "] = " + std::to_string(a[i]) +
                              ": DASH, TURN, TACKLE, KICK or NOOP");
      }
    }
    py::array_t<float> states({n, static_cast<py::ssize_t>(state_size_)});
    py::array_t<int32_t> statuses(n);
    float* s = states.mutable_data();
    int32_t* st = statuses.mutable_data();
    {
      py::gil_scoped_release unlocked;
      for (py::ssize_t i = 0; i < n; ++i) {
        mimic::world::Action act;
        act.type = a[i] == mimic::hfo::kNoop ? mimic::world::ActionType::kNoop
                                             : static_cast<mimic::world::ActionType>(a[i]);
        for (int k = 0; k < mimic::world::kNumParams; ++k) {
          if (mimic::world::ParamBelongsTo(act.type, k)) {
            act.params[static_cast<size_t>(k)] = p[i * mimic::world::kNumParams + k];
          }
        }
        Agent& agent = *agents_[static_cast<size_t>(i)];
        agent.ActRaw(act);
        st[i] = static_cast<int32_t>(agent.Step());
        const auto state = agent.state();
        s = std::copy(state.begin(), state.end(), s);
      }
    }
    return py::make_tuple(states, statuses);
  }

 private:
  std::vector<std::unique_ptr<Agent>> agents_;
  int state_size_ = 0;
};

// A column as a numpy array that owns a copy.
template <typename T>
py::array_t<T> Column(const std::vector<T>& v, py::ssize_t rows, py::ssize_t cols = 0) {
  py::array_t<T> a = cols > 0 ? py::array_t<T>({rows, cols}) : py::array_t<T>(rows);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// Columns of a dataset log or a recorded stream as numpy arrays (or the reader's error raised).
py::dict ToColumns(const mimic::Result<mimic::python::DatasetArrays>& read) {
  if (!read.ok()) {
    if (read.status().code() == Status::Code::kNotFound) {
      PyErr_SetString(PyExc_FileNotFoundError, read.status().message().c_str());
      throw py::error_already_set();
    }
    Raise(read.status());
  }
  const auto n = static_cast<py::ssize_t>(read->records);
  py::dict d;
  d["states"] = Column(read->features, n, read->feature_size);
  d["actions"] = Column(read->actions, n);
  d["params"] = Column(read->params, n, 6);
  d["actor_ids"] = Column(read->actor_ids, n);
  d["trial_ids"] = Column(read->trial_ids, n);
  d["steps"] = Column(read->steps, n);
  d["acting_versions"] = Column(read->acting_versions, n);
  d["executors"] = Column(read->executors, n);
  d["batch_sequences"] = Column(read->batch_sequences, n);
  d["dropped_bytes"] = read->dropped_bytes;
  return d;
}

py::dict LoadDataset(const std::string& path) {
  py::gil_scoped_release unlocked;
  auto read = mimic::python::ReadDatasetArrays(path);
  py::gil_scoped_acquire locked;
  return ToColumns(read);
}

py::dict LoadStream(const std::string& path) {
  uint64_t skipped = 0;
  py::gil_scoped_release unlocked;
  auto read = mimic::python::ReadStreamArrays(path, &skipped);
  py::gil_scoped_acquire locked;
  py::dict d = ToColumns(read);
  d["skipped_batches"] = skipped;
  return d;
}

}  // namespace

PYBIND11_MODULE(mimic_hfo, m) {
  m.doc() =
      "LARG/HFO's Python API (HFOEnvironment, the action and status enums) over mimic's "
      "simulator: embedded in-process (server_addr='embedded') or a mimic-server/rcssserver.";
  namespace h = mimic::hfo;
  m.attr("NUM_FEATURE_SETS") = 2;
  m.attr("LOW_LEVEL_FEATURE_SET") = int{h::kLowLevelFeatureSet};
  m.attr("HIGH_LEVEL_FEATURE_SET") = int{h::kHighLevelFeatureSet};
  m.attr("NUM_HFO_ACTIONS") = int{h::kNumHfoActions};
  const char* actions[] = {"DASH",        "TURN",        "TACKLE",     "KICK",
                           "KICK_TO",     "MOVE_TO",     "DRIBBLE_TO", "INTERCEPT",
                           "MOVE",        "SHOOT",       "PASS",       "DRIBBLE",
                           "CATCH",       "NOOP",        "QUIT",       "REDUCE_ANGLE_TO_GOAL",
                           "MARK_PLAYER", "DEFEND_GOAL", "GO_TO_BALL", "REORIENT"};
  for (int i = 0; i < h::kNumHfoActions; ++i) m.attr(actions[i]) = i;
  m.attr("NUM_GAME_STATUS_STATES") = 6;
  const char* statuses[] = {"IN_GAME",       "GOAL",        "CAPTURED_BY_DEFENSE",
                            "OUT_OF_BOUNDS", "OUT_OF_TIME", "SERVER_DOWN"};
  for (int i = 0; i < 6; ++i) m.attr(statuses[i]) = i;
  m.attr("RIGHT") = int{h::kRight};
  m.attr("NEUTRAL") = int{h::kNeutral};
  m.attr("LEFT") = int{h::kLeft};

  py::class_<h::OnBall>(m, "Player", "HFO's Player: side (LEFT, RIGHT, NEUTRAL) and unum")
      .def_readonly("side", &h::OnBall::side)
      .def_readonly("unum", &h::OnBall::unum);

  py::class_<HfoEnvironment>(m, "HFOEnvironment")
      .def(py::init<std::string, uint64_t, bool>(), py::arg("task") = "empty-goal",
           py::arg("seed") = 1, py::arg("noise") = true,
           "task: 'empty-goal' (1v0) or 'keeper' (1v1); seed: trial k is trial k of "
           "mimic-evaluator --once --seed SEED; noise=False: the embedded simulator without "
           "noise (mimic-evaluator --no-noise; a server's noise is the server's)")
      .def("connectToServer", &HfoEnvironment::Connect,
           py::arg("feature_set") = int{h::kLowLevelFeatureSet},
           py::arg("config_dir") = "bin/teams/base/config/formations-dt",
           py::arg("server_port") = 6000, py::arg("server_addr") = "embedded",
           py::arg("team_name") = "base_left", py::arg("play_goalie") = false,
           py::arg("record_dir") = "",
           "server_addr 'embedded' plays in-process; a host connects the trainer, the agent and "
           "the keeper to a mimic-server or rcssserver on server_port (the trainer on the next), "
           "or, when a launcher's trainer is there (mimic-hfo), the agent alone, in the "
           "launcher's task and trials")
      .def("getStateSize", [](HfoEnvironment& e) { return e.agent().state_size(); })
      .def("getState", &HfoEnvironment::GetState, py::arg("state_data") = py::none())
      .def("act", &HfoEnvironment::Act)
      .def("step", &HfoEnvironment::Step)
      .def("say",
           [](HfoEnvironment&, const std::string&) {
             NotImplemented("say() is not implemented: mimic's tasks have no teammates to hear it");
           })
      .def("hear", [](HfoEnvironment&) { return std::string(); })
      .def("playerOnBall", [](HfoEnvironment& e) { return e.agent().player_on_ball(); })
      .def("actionToString", [](HfoEnvironment&, int a) { return h::ActionToString(a); })
      .def("statusToString", [](HfoEnvironment&, int s) { return h::StatusToString(s); })
      .def("getUnum", [](HfoEnvironment& e) { return e.agent().unum(); })
      .def("getNumTeammates", [](HfoEnvironment& e) { return e.agent().num_teammates(); })
      .def("getNumOpponents", [](HfoEnvironment& e) { return e.agent().num_opponents(); })
      .def(
          "trialsDone", [](HfoEnvironment& e) { return e.agent().trials_done(); },
          "mimic: trials finished so far")
      .def(
          "trialId", [](HfoEnvironment& e) { return e.agent().trial_id(); },
          "mimic: the id of the trial in play (its seeds: trial k of the seed's evaluation "
          "stream)");
  m.def("load_dataset", &LoadDataset, py::arg("path"),
        "a learner's dataset.log as numpy arrays: states (N, F) float32, actions (N,) uint8 "
        "(0 Dash, 1 Turn, 2 Tackle, 3 Kick), params (N, 6) float32 (dash power, dash direction, "
        "turn, tackle, kick power, kick direction), actor_ids, trial_ids, steps, "
        "acting_versions, executors, batch_sequences; dropped_bytes of a torn tail cut");
  m.def("load_stream", &LoadStream, py::arg("path"),
        "a recorded stream (mimic-actor --record, mimic-replay's input) as the same arrays, every "
        "transition of every batch in file order (batch_sequences: the batch's sequence); "
        "skipped_batches: frames that are not a batch; dropped_bytes of a torn tail");
  m.def("numParams", &h::NumParams);
  m.def("actionToString", &h::ActionToString);
  m.def("statusToString", &h::StatusToString);

  py::class_<BatchEnvironment>(m, "BatchEnvironment",
                               "N embedded environments stepped together from numpy")
      .def(py::init<int, const std::string&, uint64_t>(), py::arg("num_envs"),
           py::arg("task") = "empty-goal", py::arg("seed") = 1)
      .def_property_readonly("num_envs", &BatchEnvironment::num_envs)
      .def_property_readonly("state_size", &BatchEnvironment::state_size)
      .def("states", &BatchEnvironment::States, "float32 (num_envs, state_size)")
      .def("step", &BatchEnvironment::Step, py::arg("actions"), py::arg("params"),
           "actions int (num_envs,), params float (num_envs, 6) -> (states, statuses)");
}
