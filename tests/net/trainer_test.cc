// The trainer: learning (overfitting a tiny dataset), epochs and the held-out split, determinism
// (run to run and 1 vs 2 threads), bit-exact resume from a checkpoint, and refusals.
#include "common/net/trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/net/inference.h"
#include "proto/mimic.pb.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

constexpr int kFeatures = 6;

void AddRandomSamples(Dataset& data, size_t n, uint64_t seed) {
  Rng rng(seed);
  for (size_t i = 0; i < n; ++i) {
    float f[kFeatures], p[kNumParams];
    for (float& v : f) v = static_cast<float>(rng.Uniform(-1, 1));
    for (float& v : p) v = static_cast<float>(rng.Uniform(-50, 50));
    ASSERT_OK(data.Add(f, static_cast<int>(rng.UniformInt(4)), p));
  }
}

TrainerOptions SmallOptions() {
  TrainerOptions o;
  o.network = NetworkSpec::Unified(kFeatures, {40, 24});
  o.batch_size = 8;
  o.holdout_fraction = 0.1;
  o.holdout_block = 4;
  o.epochs = 0;
  o.init_stddev = 0.1f;
  return o;
}

std::unique_ptr<Trainer> MakeTrainer(const TrainerOptions& o, const Dataset* data) {
  Result<std::unique_ptr<Trainer>> t = Trainer::Create(o, data);
  EXPECT_OK(t);
  return std::move(*t);
}

std::string WeightsBytes(const Trainer& t) {
  proto::WeightSnapshot s;
  t.ExportSnapshot(1, 0, &s);
  std::string bytes;
  s.SerializeToString(&bytes);
  return bytes;
}

std::string OptimizerBytes(const Trainer& t) {
  proto::OptimizerState s;
  t.SaveOptimizer(&s);
  std::string bytes;
  s.SerializeToString(&bytes);
  return bytes;
}

void ExpectSameMetrics(const Metrics& a, const Metrics& b) {
  EXPECT_EQ(a.softmax_loss, b.softmax_loss);
  EXPECT_EQ(a.euclidean_loss, b.euclidean_loss);
  EXPECT_EQ(a.action_accuracy, b.action_accuracy);
  EXPECT_EQ(a.param_deviation, b.param_deviation);
  EXPECT_EQ(a.samples, b.samples);
}

TEST(TrainerTest, OverfitsATinyDataset) {
  Dataset data(kFeatures, 64);
  AddRandomSamples(data, 64, 1);  // random labels: only memorising gets them right
  TrainerOptions o = SmallOptions();
  o.network = NetworkSpec::Unified(kFeatures, {64, 32});
  o.holdout_fraction = 0.0;
  o.epochs = 400;
  auto t = MakeTrainer(o, &data);
  EpochReport first, last;
  for (int e = 0; e < o.epochs; ++e) {
    Result<EpochReport> r = t->TrainEpoch();
    ASSERT_OK(r);
    if (e == 0) first = *r;
    last = *r;
  }
  Result<Metrics> m = t->Evaluate(data, 0, data.size());
  ASSERT_OK(m);
  EXPECT_GE(m->accuracy, 0.98);
  EXPECT_LT(m->softmax_loss, 0.1 * first.train.softmax_loss);
  EXPECT_LT(m->euclidean_loss, 0.05 * first.train.euclidean_loss);
  for (int j = 0; j < kNumParams; ++j) EXPECT_LT(m->param_deviation[j], 5.0) << "slot " << j;
  EXPECT_EQ(last.epoch, 400u);
  EXPECT_EQ(last.samples_seen, 400u * 64u);
  Result<StepReport> after = t->TrainSteps(1);
  ASSERT_OK(after);
  EXPECT_TRUE(after->finished);
  EXPECT_EQ(after->steps, 0);
}

TEST(TrainerTest, EpochsCoverTheTrainingSplitOnceAndStopAtTheirEnd) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 203, 2);
  TrainerOptions o = SmallOptions();
  auto t = MakeTrainer(o, &data);
  size_t train = 0, heldout = 0;
  for (size_t i = 0; i < data.size(); ++i) (t->IsHeldOut(i, data.size()) ? heldout : train)++;
  ASSERT_GT(heldout, 0u);

  Result<StepReport> r = t->TrainSteps(5);
  ASSERT_OK(r);
  EXPECT_EQ(r->steps, 5);
  EXPECT_FALSE(r->epoch_done);
  const int64_t batches = t->epoch_batches();
  EXPECT_EQ(batches, static_cast<int64_t>((train + 7) / 8));
  // The epoch ends exactly at its last minibatch even when more steps were asked for.
  r = t->TrainSteps(1000);
  ASSERT_OK(r);
  EXPECT_TRUE(r->epoch_done);
  EXPECT_EQ(r->steps, batches - 5);
  EXPECT_EQ(r->epoch.epoch, 1u);
  EXPECT_EQ(r->epoch.train.samples, train);
  EXPECT_EQ(r->epoch.heldout.samples, heldout);
  EXPECT_EQ(r->epoch.samples_seen, train);
  EXPECT_EQ(r->epoch.dataset_size, 203u);
  uint64_t counted = 0;
  for (uint64_t c : r->epoch.train.action_count) counted += c;
  EXPECT_EQ(counted, train);
  EXPECT_FALSE(t->in_epoch());
}

TEST(TrainerTest, SamplesAddedDuringAnEpochJoinTheNext) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 100, 3);
  TrainerOptions o = SmallOptions();
  o.holdout_fraction = 0.0;
  auto t = MakeTrainer(o, &data);
  ASSERT_OK(t->TrainSteps(2));
  const int64_t batches = t->epoch_batches();
  AddRandomSamples(data, 60, 4);
  Result<EpochReport> e1 = t->TrainEpoch();
  ASSERT_OK(e1);
  EXPECT_EQ(e1->train.samples, 100u);
  EXPECT_EQ(batches, 13);
  Result<EpochReport> e2 = t->TrainEpoch();
  ASSERT_OK(e2);
  EXPECT_EQ(e2->train.samples, 160u);
  EXPECT_EQ(e2->dataset_size, 160u);
}

TEST(TrainerTest, HeldOutSplitIsStableContiguousAndAboutTheFraction) {
  Dataset data(kFeatures, 10);
  TrainerOptions o = SmallOptions();
  o.holdout_block = 100;
  auto t = MakeTrainer(o, &data);
  size_t held = 0;
  const size_t n = 1000000;
  for (size_t i = 0; i < n; ++i) {
    const bool h = t->IsHeldOut(i, n);
    held += h;
    if (i % 100 != 0 && h != t->IsHeldOut(i - 1, n)) ADD_FAILURE() << "block split at " << i;
  }
  EXPECT_NEAR(static_cast<double>(held) / n, 0.1, 0.002);
  // Another seed, same split.
  o.seed = 99;
  auto t2 = MakeTrainer(o, &data);
  for (size_t i = 0; i < 5000; ++i) EXPECT_EQ(t->IsHeldOut(i, n), t2->IsHeldOut(i, 5000));
  o.holdout_fraction = 0.0;
  auto none = MakeTrainer(o, &data);
  for (size_t i = 0; i < 5000; ++i) EXPECT_FALSE(none->IsHeldOut(i, n));
}

// The paper's protocol: minibatches in file order, the last 10% of the file held out.
TEST(TrainerTest, FileOrderAndTailSplitTrainTheFileInOrderAndHoldOutItsEnd) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 205, 11);
  TrainerOptions o = SmallOptions();
  o.epoch_order = EpochOrder::kFile;
  o.holdout_split = HoldoutSplit::kTail;
  auto t = MakeTrainer(o, &data);
  ASSERT_OK(t->TrainSteps(1));
  // floor(0.1 * 205) = 20 held out: samples 185..204; the rest in file order.
  ASSERT_EQ(t->epoch_samples().size(), 185u);
  for (uint32_t i = 0; i < 185; ++i) ASSERT_EQ(t->epoch_samples()[i], i);
  for (size_t i = 0; i < 205; ++i) EXPECT_EQ(t->IsHeldOut(i, 205), i >= 185) << i;
  Result<EpochReport> e1 = t->TrainEpoch();
  ASSERT_OK(e1);
  EXPECT_EQ(e1->heldout.samples, 20u);
  EXPECT_EQ(e1->train.samples, 185u);
  // The file grows: the next epoch's tail moves on, and nothing trained on is ever held out.
  AddRandomSamples(data, 95, 12);
  ASSERT_OK(t->TrainSteps(1));
  ASSERT_EQ(t->epoch_samples().size(), 270u);
  for (uint32_t i = 0; i < 270; ++i) ASSERT_EQ(t->epoch_samples()[i], i);
  for (size_t i = 0; i < 185; ++i) EXPECT_FALSE(t->IsHeldOut(i, 300)) << i;

  // Shuffled (the default) draws another order each epoch, from the seed.
  TrainerOptions shuffled = SmallOptions();
  shuffled.holdout_split = HoldoutSplit::kTail;
  auto s = MakeTrainer(shuffled, &data);
  ASSERT_OK(s->TrainSteps(1));
  std::vector<uint32_t> first = s->epoch_samples();
  ASSERT_EQ(first.size(), 270u);
  EXPECT_FALSE(std::is_sorted(first.begin(), first.end()));
  std::sort(first.begin(), first.end());
  for (uint32_t i = 0; i < 270; ++i) ASSERT_EQ(first[i], i);
}

TEST(TrainerTest, DeterministicRunToRunAndSeedMatters) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 300, 5);
  TrainerOptions o = SmallOptions();
  auto a = MakeTrainer(o, &data);
  auto b = MakeTrainer(o, &data);
  for (int e = 0; e < 2; ++e) {
    Result<EpochReport> ra = a->TrainEpoch(), rb = b->TrainEpoch();
    ASSERT_OK(ra);
    ASSERT_OK(rb);
    ExpectSameMetrics(ra->train, rb->train);
    ExpectSameMetrics(ra->heldout, rb->heldout);
  }
  EXPECT_EQ(WeightsBytes(*a), WeightsBytes(*b));
  EXPECT_EQ(OptimizerBytes(*a), OptimizerBytes(*b));
  o.seed = 2;
  auto c = MakeTrainer(o, &data);
  ASSERT_OK(c->TrainEpoch());
  ASSERT_OK(c->TrainEpoch());
  EXPECT_NE(WeightsBytes(*a), WeightsBytes(*c));
}

TEST(TrainerTest, OneAndTwoThreadsGiveTheSameBits) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 300, 6);
  for (NetworkKind kind : {NetworkKind::kUnified, NetworkKind::kSeparated}) {
    TrainerOptions o = SmallOptions();
    o.network = kind == NetworkKind::kUnified ? NetworkSpec::Unified(kFeatures, {70, 33, 20})
                                              : NetworkSpec::Separated(kFeatures, {40, 17});
    o.batch_size = 16;
    auto one = MakeTrainer(o, &data);
    o.threads = 2;
    auto two = MakeTrainer(o, &data);
    for (int e = 0; e < 2; ++e) {
      Result<EpochReport> r1 = one->TrainEpoch(), r2 = two->TrainEpoch();
      ASSERT_OK(r1);
      ASSERT_OK(r2);
      ExpectSameMetrics(r1->train, r2->train);
      ExpectSameMetrics(r1->heldout, r2->heldout);
    }
    EXPECT_EQ(WeightsBytes(*one), WeightsBytes(*two));
    EXPECT_EQ(OptimizerBytes(*one), OptimizerBytes(*two));
  }
}

// A network with binned kick directions memorises kicks all round the circle (labels in
// [-180, 180)), its deviation measured from the decoded bins; a checkpoint of it restores only into
// a trainer with the same bins.
TEST(TrainerTest, BinnedKickDirectionsLearnAndKeepTheirBins) {
  Dataset data(kFeatures, 64);
  Rng rng(3);
  for (int i = 0; i < 64; ++i) {
    float f[kFeatures], p[kNumParams] = {};
    for (float& v : f) v = static_cast<float>(rng.Uniform(-1, 1));
    p[world::kKickPower] = static_cast<float>(rng.Uniform(0, 100));
    p[world::kKickDirection] = static_cast<float>(rng.Uniform(-180, 180));
    ASSERT_OK(data.Add(f, 3, p));
  }
  TrainerOptions o = SmallOptions();
  o.network = NetworkSpec::Unified(kFeatures, {64, 32});
  o.network.kick_direction_bins = 36;
  o.holdout_fraction = 0.0;
  o.epochs = 400;
  auto t = MakeTrainer(o, &data);
  Result<Metrics> before = t->Evaluate(data, 0, data.size());
  ASSERT_OK(before);
  for (int e = 0; e < o.epochs; ++e) ASSERT_OK(t->TrainEpoch());
  Result<Metrics> m = t->Evaluate(data, 0, data.size());
  ASSERT_OK(m);
  EXPECT_GT(before->param_deviation[world::kKickDirection], 45.0);
  EXPECT_LT(m->param_deviation[world::kKickDirection], 8.0);  // 10-degree bins

  TrainerState state;
  t->SaveState(&state);
  EXPECT_EQ(state.weights.architecture().kick_direction_bins(), 36u);
  TrainerOptions regressed = o;
  regressed.network.kick_direction_bins = 0;
  auto other = MakeTrainer(regressed, &data);
  EXPECT_EQ(other->RestoreState(state).code(), Status::Code::kFailedPrecondition);
  auto same = MakeTrainer(o, &data);
  ASSERT_OK(same->RestoreState(state));
  EXPECT_EQ(WeightsBytes(*same), WeightsBytes(*t));
}

// Power bins learn the teacher's two kinds of kick, full-power shots and soft touches, which a
// regression averages; a checkpoint of them restores only into a trainer with the same bins.
TEST(TrainerTest, BinnedKickPowersLearnShotsAndTouchesAndKeepTheirBins) {
  Dataset data(kFeatures, 64);
  Rng rng(4);
  for (int i = 0; i < 64; ++i) {
    float f[kFeatures], p[kNumParams] = {};
    for (float& v : f) v = static_cast<float>(rng.Uniform(-1, 1));
    p[world::kKickPower] = i % 2 == 0 ? 100.0f : static_cast<float>(rng.Uniform(10, 30));
    ASSERT_OK(data.Add(f, 3, p));
  }
  TrainerOptions o = SmallOptions();
  o.network = NetworkSpec::Unified(kFeatures, {64, 32});
  o.network.kind = NetworkKind::kKickTower;
  o.network.kick_power_bins = 20;
  o.holdout_fraction = 0.0;
  o.epochs = 400;
  auto t = MakeTrainer(o, &data);
  Result<Metrics> before = t->Evaluate(data, 0, data.size());
  ASSERT_OK(before);
  for (int e = 0; e < o.epochs; ++e) ASSERT_OK(t->TrainEpoch());
  Result<Metrics> m = t->Evaluate(data, 0, data.size());
  ASSERT_OK(m);
  EXPECT_GT(before->param_deviation[world::kKickPower], 20.0);
  EXPECT_LT(m->param_deviation[world::kKickPower], 3.0);  // 5-unit bins

  TrainerState state;
  t->SaveState(&state);
  EXPECT_EQ(state.weights.architecture().kick_power_bins(), 20u);
  TrainerOptions regressed = o;
  regressed.network.kick_power_bins = 0;
  auto other = MakeTrainer(regressed, &data);
  EXPECT_EQ(other->RestoreState(state).code(), Status::Code::kFailedPrecondition);
}

// In the goal frame the trainer learns a kick's direction from the goal centre's (features 13 and
// 14, its angle's sine and cosine): a teacher that always shoots 20 degrees right of the goal
// centre, wherever the goal lies, is a constant to learn. The network's decisions turn it back into
// the body's frame; a checkpoint restores only into a trainer with the same frame.
TEST(TrainerTest, TheGoalFrameLearnsKicksRelativeToTheGoalCentre) {
  constexpr int kWide = 16;  // past the goal centre's features
  Dataset data(kWide, 64);
  Rng rng(5);
  for (int i = 0; i < 64; ++i) {
    float f[kWide], p[kNumParams] = {};
    for (float& v : f) v = static_cast<float>(rng.Uniform(-1, 1));
    const double goal = rng.Uniform(-180, 180);
    f[13] = static_cast<float>(std::sin(goal * M_PI / 180));
    f[14] = static_cast<float>(std::cos(goal * M_PI / 180));
    p[world::kKickPower] = 50.0f;
    p[world::kKickDirection] = static_cast<float>(WrapDegrees(goal + 20.0));
    ASSERT_OK(data.Add(f, 3, p));
  }
  TrainerOptions o = SmallOptions();
  o.network = NetworkSpec::Unified(kWide, {32, 16});
  o.network.kick_direction_frame = KickDirectionFrame::kGoal;
  o.loss.circular_directions = true;
  o.holdout_fraction = 0.0;
  o.epochs = 60;
  TrainerOptions body = o;
  body.network.kick_direction_frame = KickDirectionFrame::kBody;
  auto t = MakeTrainer(o, &data);
  auto b = MakeTrainer(body, &data);
  for (int e = 0; e < o.epochs; ++e) {
    ASSERT_OK(t->TrainEpoch());
    ASSERT_OK(b->TrainEpoch());
  }
  Result<Metrics> m = t->Evaluate(data, 0, data.size());
  Result<Metrics> mb = b->Evaluate(data, 0, data.size());
  ASSERT_OK(m);
  ASSERT_OK(mb);
  EXPECT_LT(m->param_deviation[world::kKickDirection], 1.0);  // 0.13 when written
  EXPECT_GT(mb->param_deviation[world::kKickDirection], 3.0)  // 5.5
      << "the body frame should have to learn the goal's angle";

  // The snapshot's decisions are in the body's frame, the label's.
  proto::WeightSnapshot s;
  t->ExportSnapshot(1, 0, &s);
  EXPECT_EQ(s.architecture().kick_direction_frame(), proto::KICK_FRAME_GOAL);
  Result<InferenceNet> net = InferenceNet::FromSnapshot(s, kWide, 1);
  ASSERT_OK(net);
  double worst = 0.0;
  for (size_t i = 0; i < data.size(); ++i) {
    const Decision d = net->Act(data.features(i));
    worst = std::max(worst, std::fabs(WrapDegrees(d.params[world::kKickDirection] -
                                                  data.params(i)[world::kKickDirection])));
  }
  EXPECT_LT(worst, 2.0);  // 0.35

  TrainerState state;
  t->SaveState(&state);
  auto other = MakeTrainer(body, &data);
  EXPECT_EQ(other->RestoreState(state).code(), Status::Code::kFailedPrecondition);
}

TEST(TrainerTest, ResumesBitExactlyFromACheckpoint) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 250, 7);
  TrainerOptions o = SmallOptions();
  o.seed = 17;
  auto straight = MakeTrainer(o, &data);
  std::vector<EpochReport> straight_reports;
  for (int e = 0; e < 3; ++e) straight_reports.push_back(*straight->TrainEpoch());

  auto first = MakeTrainer(o, &data);
  ASSERT_OK(first->TrainEpoch());
  ASSERT_OK(first->TrainSteps(11));  // mid-epoch
  TrainerState saved;
  first->SaveState(&saved);
  // Through bytes, as a checkpoint file carries it.
  std::string weights, optimizer, sums;
  ASSERT_TRUE(saved.weights.SerializeToString(&weights));
  ASSERT_TRUE(saved.optimizer.SerializeToString(&optimizer));
  ASSERT_TRUE(saved.epoch_train_sums.SerializeToString(&sums));
  first.reset();

  TrainerState parsed = saved;
  ASSERT_TRUE(parsed.weights.ParseFromString(weights));
  ASSERT_TRUE(parsed.optimizer.ParseFromString(optimizer));
  ASSERT_TRUE(parsed.epoch_train_sums.ParseFromString(sums));
  TrainerOptions other_seed = o;
  other_seed.seed = 12345;  // the saved seed wins
  auto resumed = MakeTrainer(other_seed, &data);
  ASSERT_OK(resumed->RestoreState(parsed));
  EXPECT_EQ(resumed->epochs_done(), 1u);
  EXPECT_EQ(resumed->epoch_position(), 11);
  Result<EpochReport> e2 = resumed->TrainEpoch();
  Result<EpochReport> e3 = resumed->TrainEpoch();
  ASSERT_OK(e2);
  ASSERT_OK(e3);
  ExpectSameMetrics(e2->train, straight_reports[1].train);
  ExpectSameMetrics(e3->train, straight_reports[2].train);
  ExpectSameMetrics(e3->heldout, straight_reports[2].heldout);
  EXPECT_EQ(e3->samples_seen, straight_reports[2].samples_seen);
  EXPECT_EQ(WeightsBytes(*resumed), WeightsBytes(*straight));
  EXPECT_EQ(OptimizerBytes(*resumed), OptimizerBytes(*straight));
}

TEST(TrainerTest, WarmRestartsStartTheStepsAgainEveryRound) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 100, 3);
  TrainerOptions o = SmallOptions();
  o.epochs = 8;
  o.lr_step_epochs = 1;
  o.lr_gamma = 0.5f;
  o.lr_restart_first = 3;  // DAgger: 3 epochs of behaviour cloning, then rounds of 2
  o.lr_restart_every = 2;
  auto t = MakeTrainer(o, &data);
  std::vector<float> rates;
  for (int e = 0; e < 8; ++e) {
    Result<EpochReport> r = t->TrainEpoch();
    ASSERT_OK(r);
    rates.push_back(r->learning_rate);
  }
  EXPECT_EQ(rates, (std::vector<float>{1.0f, 0.5f, 0.25f, 1.0f, 0.5f, 1.0f, 0.5f, 1.0f}));
  TrainerOptions bad = SmallOptions();
  bad.lr_restart_every = -1;
  EXPECT_EQ(Trainer::Create(bad, &data).status().code(), Status::Code::kInvalidArgument);
}

TEST(TrainerTest, LearningRateStepsEveryNEpochsAndResumesBitExactly) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 250, 7);
  TrainerOptions fixed = SmallOptions();
  TrainerOptions stepped = fixed;
  stepped.lr_step_epochs = 2;
  stepped.lr_gamma = 0.25f;
  auto a = MakeTrainer(fixed, &data);
  auto b = MakeTrainer(stepped, &data);
  std::vector<float> rates;
  for (int e = 0; e < 2; ++e) {
    Result<EpochReport> ra = a->TrainEpoch();
    Result<EpochReport> rb = b->TrainEpoch();
    ASSERT_OK(ra);
    ASSERT_OK(rb);
    EXPECT_EQ(ra->learning_rate, 1.0f);
    rates.push_back(rb->learning_rate);
  }
  // The first step comes after two epochs: until then the same bits as the fixed rate.
  EXPECT_EQ(WeightsBytes(*a), WeightsBytes(*b));
  auto resumed = MakeTrainer(stepped, &data);
  for (int e = 2; e < 5; ++e) {
    if (e == 3) {
      ASSERT_OK(b->TrainSteps(5));  // mid-epoch, after the step
      TrainerState saved;
      b->SaveState(&saved);
      ASSERT_OK(resumed->RestoreState(saved));
    }
    Result<EpochReport> rb = b->TrainEpoch();
    ASSERT_OK(rb);
    rates.push_back(rb->learning_rate);
    if (e >= 3) {
      Result<EpochReport> rr = resumed->TrainEpoch();
      ASSERT_OK(rr);
      EXPECT_EQ(rr->learning_rate, rb->learning_rate);
      ExpectSameMetrics(rr->train, rb->train);
    }
  }
  EXPECT_EQ(rates, (std::vector<float>{1.0f, 1.0f, 0.25f, 0.25f, 0.0625f}));
  ASSERT_OK(a->TrainEpoch());
  EXPECT_NE(WeightsBytes(*a), WeightsBytes(*b));  // the steps changed training
  EXPECT_EQ(WeightsBytes(*resumed), WeightsBytes(*b));
  EXPECT_EQ(OptimizerBytes(*resumed), OptimizerBytes(*b));
}

TEST(TrainerTest, EpochDiagnosticsDescribeEveryTensor) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 250, 7);
  TrainerOptions o = SmallOptions();
  auto t = MakeTrainer(o, &data);
  Result<EpochReport> r = t->TrainEpoch();
  ASSERT_OK(r);
  const std::vector<TensorLayout>& tensors = t->network().layout().tensors();
  const std::vector<TensorDiagnostics>& diagnostics = t->epoch_diagnostics();
  ASSERT_EQ(diagnostics.size(), tensors.size());
  for (size_t k = 0; k < tensors.size(); ++k) {
    const TensorDiagnostics& d = diagnostics[k];
    SCOPED_TRACE(d.name);
    EXPECT_EQ(d.name, tensors[k].name);
    EXPECT_EQ(d.size, tensors[k].size());
    EXPECT_GT(d.update_norm, 0.0);
    EXPECT_GT(d.grad_rms, 0.0);
    EXPECT_GT(d.delta_rms, 0.0);
    EXPECT_GT(d.rate_mean, 0.0);
    EXPECT_GE(d.rate_max, d.rate_mean);
    // Each head's loss reaches its own head and the trunk, never the other head.
    const bool action = d.name.rfind("action.", 0) == 0;
    const bool param = d.name.rfind("param.", 0) == 0;
    if (param) {
      EXPECT_EQ(d.softmax_grad_norm, 0.0);
    } else {
      EXPECT_GT(d.softmax_grad_norm, 0.0);
    }
    if (action) {
      EXPECT_EQ(d.euclidean_grad_norm, 0.0);
    } else {
      EXPECT_GT(d.euclidean_grad_norm, 0.0);
    }
  }
  // The update norm of the first epoch is the distance from the initial weights.
  auto fresh = MakeTrainer(o, &data);
  proto::WeightSnapshot w0, w1;
  fresh->ExportSnapshot(1, 0, &w0);
  t->ExportSnapshot(1, 0, &w1);
  double sum = 0.0;
  for (int k = 0; k < w1.tensors(0).data_size(); ++k) {
    const double u = double{w1.tensors(0).data(k)} - double{w0.tensors(0).data(k)};
    sum += u * u;
  }
  EXPECT_NEAR(diagnostics[0].update_norm, std::sqrt(sum), 1e-9 * (1.0 + std::sqrt(sum)));

  // The diagnostics change no bit of training.
  TrainerOptions no_probe = o;
  no_probe.probe_samples = 0;
  auto plain = MakeTrainer(no_probe, &data);
  Result<EpochReport> p = plain->TrainEpoch();
  ASSERT_OK(p);
  EXPECT_EQ(plain->epoch_diagnostics()[0].softmax_grad_norm, 0.0);
  ASSERT_OK(t->TrainEpoch());
  ASSERT_OK(plain->TrainEpoch());
  EXPECT_EQ(WeightsBytes(*plain), WeightsBytes(*t));
}

TEST(TrainerTest, RefusedCheckpointsChangeNothing) {
  Dataset data(kFeatures, 1000);
  AddRandomSamples(data, 120, 8);
  TrainerOptions o = SmallOptions();
  auto t = MakeTrainer(o, &data);
  ASSERT_OK(t->TrainSteps(3));
  TrainerState good;
  t->SaveState(&good);

  auto reference = MakeTrainer(o, &data);
  ASSERT_OK(reference->TrainSteps(3));

  // Another architecture.
  TrainerOptions wide = o;
  wide.network = NetworkSpec::Unified(kFeatures, {41, 24});
  Dataset data2(kFeatures, 1000);
  AddRandomSamples(data2, 120, 8);
  auto other = MakeTrainer(wide, &data2);
  TrainerState other_state;
  other->SaveState(&other_state);
  EXPECT_EQ(t->RestoreState(other_state).code(), Status::Code::kFailedPrecondition);
  // A dataset smaller than the epoch in progress drew from.
  TrainerState future = good;
  future.epoch_dataset_size = 5000;
  EXPECT_EQ(t->RestoreState(future).code(), Status::Code::kFailedPrecondition);
  // No weights, damaged weights, damaged optimizer, position beyond the epoch, bad sums.
  TrainerState empty = good;
  empty.weights.Clear();
  EXPECT_EQ(t->RestoreState(empty).code(), Status::Code::kInvalidArgument);
  TrainerState damaged = good;
  damaged.weights.mutable_tensors(0)->set_data(0, 3.0f);
  EXPECT_EQ(t->RestoreState(damaged).code(), Status::Code::kCorruption);
  TrainerState bad_opt = good;
  bad_opt.optimizer.set_kind("sgd");
  EXPECT_EQ(t->RestoreState(bad_opt).code(), Status::Code::kInvalidArgument);
  TrainerState far = good;
  far.epoch_position = 10000;
  EXPECT_EQ(t->RestoreState(far).code(), Status::Code::kInvalidArgument);
  TrainerState bad_sums = good;
  bad_sums.epoch_train_sums.clear_action_count();
  EXPECT_EQ(t->RestoreState(bad_sums).code(), Status::Code::kInvalidArgument);

  // After all those refusals the trainer continues exactly as one that never saw them.
  ASSERT_OK(t->TrainSteps(4));
  ASSERT_OK(reference->TrainSteps(4));
  EXPECT_EQ(WeightsBytes(*t), WeightsBytes(*reference));
  EXPECT_EQ(t->epoch_position(), reference->epoch_position());
}

TEST(TrainerTest, RefusesBadOptionsAndEmptyData) {
  Dataset data(kFeatures, 100);
  TrainerOptions o = SmallOptions();
  auto t = MakeTrainer(o, &data);
  EXPECT_EQ(t->TrainSteps(1).status().code(), Status::Code::kFailedPrecondition);

  Dataset wrong(kFeatures + 1, 10);
  EXPECT_EQ(Trainer::Create(o, &wrong).status().code(), Status::Code::kInvalidArgument);
  TrainerOptions bad = o;
  bad.batch_size = 0;
  EXPECT_FALSE(Trainer::Create(bad, &data).ok());
  bad = o;
  bad.loss.beta = 1.5f;
  EXPECT_FALSE(Trainer::Create(bad, &data).ok());
  for (float w : {-1.0f, NAN, INFINITY}) {
    bad = o;
    bad.loss.param_weight[5] = w;
    EXPECT_FALSE(Trainer::Create(bad, &data).ok()) << w;
  }
  bad = o;
  bad.holdout_fraction = 1.0;
  EXPECT_FALSE(Trainer::Create(bad, &data).ok());
  bad = o;
  bad.network.hidden_sizes = {0};
  EXPECT_FALSE(Trainer::Create(bad, &data).ok());
  bad = o;
  bad.lr_step_epochs = -1;
  EXPECT_FALSE(Trainer::Create(bad, &data).ok());
  bad = o;
  bad.lr_gamma = 0.0f;
  EXPECT_FALSE(Trainer::Create(bad, &data).ok());
  bad = o;
  bad.probe_samples = bad.eval_batch + 1;
  EXPECT_FALSE(Trainer::Create(bad, &data).ok());

  EXPECT_EQ(t->Evaluate(data, 0, 5).status().code(), Status::Code::kOutOfRange);
  EXPECT_EQ(t->Evaluate(wrong, 0, 0).status().code(), Status::Code::kInvalidArgument);
}

TEST(DatasetTest, ValidatesAndGrowsToCapacity) {
  Dataset data(2, 20000);  // more than one chunk
  const float f[2] = {0.5f, -0.5f};
  const float p[6] = {1, 2, 3, 4, 5, 6};
  EXPECT_EQ(data.Add(f, 4, p).code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(data.Add(f, -1, p).code(), Status::Code::kInvalidArgument);
  const float nan_f[2] = {NAN, 0.0f};
  EXPECT_EQ(data.Add(nan_f, 0, p).code(), Status::Code::kInvalidArgument);
  const float inf_p[6] = {1, 2, INFINITY, 4, 5, 6};
  EXPECT_EQ(data.Add(f, 0, inf_p).code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(data.size(), 0u);
  for (int i = 0; i < 20000; ++i) {
    const float fi[2] = {static_cast<float>(i), 0.0f};
    ASSERT_OK(data.Add(fi, i % 4, p));
  }
  EXPECT_EQ(data.Add(f, 0, p).code(), Status::Code::kOutOfRange);
  EXPECT_EQ(data.features(17000)[0], 17000.0f);
  EXPECT_EQ(data.action(17001), 1);
  EXPECT_EQ(data.params(19999)[5], 6.0f);
}

}  // namespace
}  // namespace mimic::net
