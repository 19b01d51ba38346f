// An exponential moving average of the weights (Polyak averaging), kept beside training.
//
// Why: AdaDelta at the paper's fixed learning rate keeps the weights moving, and the policy a
// snapshot plays swings from epoch to epoch (on the empty goal, 71% to 94% goals for consecutive
// epochs of one run) although the losses barely change. Playing the average of the recent
// weights instead holds the goal rate near the top of that range. The paper published the raw
// weights; the learner's --average-decay 0 does the same.
//
// The decay grows with training as in TensorFlow's ExponentialMovingAverage(num_updates): per
// step it is min(decay, (1 + t) / (10 + t)) at step t, so early on the average follows the
// weights closely and later it spans roughly the last tenth of training, up to 1 / (1 - decay)
// steps. Folding in several steps at once applies the per-step decay of the last of them as many
// times (an approximation that keeps folds cheap: the learner folds every few hundred steps).
//
// Thread safety: none; used by the training thread.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "common/core/status.h"
#include "common/net/snapshot.h"
#include "proto/mimic.pb.h"

namespace mimic::net {

class WeightAverage {
 public:
  // decay in [0, 1); 0 keeps the latest weights (no averaging).
  explicit WeightAverage(double decay) : decay_(std::clamp(decay, 0.0, 0.999999)) {}

  bool empty() const { return average_.tensors_size() == 0; }
  uint64_t step() const { return step_; }

  // Folds in `current`, the weights after training step `step` (> the previous fold's step).
  void Update(const proto::WeightSnapshot& current, uint64_t step) {
    if (empty() || !SameShapes(current)) {
      average_ = current;
      step_ = step;
      return;
    }
    const uint64_t steps = step > step_ ? step - step_ : 1;
    const double t = static_cast<double>(step);
    const double per_step = std::min(decay_, (1.0 + t) / (10.0 + t));
    const float keep = static_cast<float>(std::pow(per_step, static_cast<double>(steps)));
    for (int i = 0; i < current.tensors_size(); ++i) {
      const auto& src = current.tensors(i).data();
      float* dst = average_.mutable_tensors(i)->mutable_data()->mutable_data();
      for (int k = 0; k < src.size(); ++k) dst[k] = keep * dst[k] + (1.0f - keep) * src[k];
    }
    step_ = step;
  }

  // The averaged weights with `current`'s architecture and bookkeeping (version, samples, epoch,
  // metrics) and a checksum over the averaged tensors. REQUIRES !empty().
  void Export(const proto::WeightSnapshot& current, proto::WeightSnapshot* out) const {
    *out = current;
    if (!SameShapes(current)) return;  // the architecture changed: nothing to average with
    for (int i = 0; i < out->tensors_size(); ++i) {
      *out->mutable_tensors(i)->mutable_data() = average_.tensors(i).data();
    }
    out->set_checksum(SnapshotChecksum(*out));
  }

  // The state a checkpoint keeps: the averaged tensors, with the step of the last fold as the
  // snapshot's version field.
  void Save(proto::WeightSnapshot* out) const {
    *out = average_;
    out->set_version(step_);
    out->set_checksum(SnapshotChecksum(*out));
  }
  // Restores what Save wrote; refuses a damaged snapshot (checksum, shapes), changing nothing.
  Status Restore(const proto::WeightSnapshot& saved) {
    if (saved.tensors_size() == 0) {
      average_.Clear();
      step_ = 0;
      return Status::Ok();
    }
    Result<Network> check = ReadSnapshot(saved);
    if (!check.ok()) return Status::Corruption("weight average: " + check.status().message());
    average_ = saved;
    step_ = saved.version();
    return Status::Ok();
  }

 private:
  bool SameShapes(const proto::WeightSnapshot& s) const {
    if (s.tensors_size() != average_.tensors_size()) return false;
    for (int i = 0; i < s.tensors_size(); ++i) {
      if (s.tensors(i).data_size() != average_.tensors(i).data_size() ||
          s.tensors(i).name() != average_.tensors(i).name()) {
        return false;
      }
    }
    return true;
  }

  double decay_;
  proto::WeightSnapshot average_;
  uint64_t step_ = 0;
};

}  // namespace mimic::net
