// Network specs: validation limits, the parameter layout and its naming, architecture messages.
#include "common/net/spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "common/net/network.h"
#include "proto/mimic.pb.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

TEST(SpecTest, PaperNetworksHaveTheExpectedSizes) {
  const NetworkSpec uni = NetworkSpec::Unified(58, {1000, 512, 200, 64});
  // 58*1000+1000 + 1000*512+512 + 512*200+200 + 200*64+64 + 64*10+10
  EXPECT_EQ(ParamLayout(uni).num_parameters(), 687626u);
  // Per sample: forward 685,840 MACs; backward the same to the weights and all but the first
  // layer's to the inputs; 2 FLOPs each.
  EXPECT_DOUBLE_EQ(ForwardMacsPerSample(uni), 685840.0);
  EXPECT_DOUBLE_EQ(TrainFlopsPerSample(uni), 2.0 * (3 * 685840.0 - 58000.0));
  const NetworkSpec sep = NetworkSpec::Separated(58, {1000, 512, 200, 64});
  EXPECT_EQ(ParamLayout(sep).num_parameters(), 7u * 686976u + 4u * 65u + 6u * 65u);
  EXPECT_EQ(ParamLayout(sep).towers().size(), 7u);
}

TEST(SpecTest, LayoutIsAlignedDisjointAndNamedInOrder) {
  for (const NetworkSpec& spec :
       {NetworkSpec::Unified(13, {33, 7}), NetworkSpec::Separated(13, {9})}) {
    const ParamLayout layout(spec);
    std::set<size_t> used;
    std::set<std::string> names;
    for (const TensorLayout& t : layout.tensors()) {
      EXPECT_TRUE(names.insert(t.name).second) << "duplicate " << t.name;
      for (int r = 0; r < t.rows; ++r) {
        for (int c = 0; c < (t.is_bias ? 1 : t.cols); ++c) {
          const size_t off = layout.Offset(t, r, c);
          EXPECT_LT(off, layout.total_floats());
          EXPECT_TRUE(used.insert(off).second) << t.name << " overlaps";
        }
      }
    }
    EXPECT_EQ(used.size(), layout.num_parameters());
    for (const TowerLayout& tower : layout.towers()) {
      for (const LayerLayout& l : tower.layers) {
        EXPECT_EQ(l.weight_offset % 16, 0u);
        EXPECT_EQ(l.bias_offset % 16, 0u);
      }
      EXPECT_FALSE(tower.layers.back().hidden);
    }
  }
  const ParamLayout sep(NetworkSpec::Separated(13, {9}));
  // Tower k > 0 writes output 4 + k - 1 (parameter slot k - 1).
  EXPECT_EQ(sep.towers()[3].spec.output_offset, 6);
  EXPECT_EQ(sep.towers()[0].layers.back().out, 4);
  EXPECT_EQ(sep.towers()[6].layers.back().out, 1);
}

TEST(SpecTest, ValidationRefusesOutOfLimits) {
  EXPECT_OK(ValidateSpec(NetworkSpec::Unified(58, {1000, 512, 200, 64})));
  EXPECT_OK(ValidateSpec(NetworkSpec::Unified(3, {})));
  EXPECT_FALSE(ValidateSpec(NetworkSpec::Unified(0, {4})).ok());
  EXPECT_FALSE(ValidateSpec(NetworkSpec::Unified(5000, {4})).ok());
  EXPECT_FALSE(ValidateSpec(NetworkSpec::Unified(5, {4, 0})).ok());
  EXPECT_FALSE(ValidateSpec(NetworkSpec::Unified(5, std::vector<int>(17, 4))).ok());
  EXPECT_FALSE(ValidateSpec(NetworkSpec::Unified(5, {16384, 16384})).ok());  // too many parameters
  NetworkSpec slope = NetworkSpec::Unified(5, {4});
  slope.leaky_slope = 1.5f;
  EXPECT_FALSE(ValidateSpec(slope).ok());
  slope.leaky_slope = NAN;
  EXPECT_FALSE(ValidateSpec(slope).ok());
  EXPECT_EQ(Network::Create(NetworkSpec::Unified(0, {4})).status().code(),
            Status::Code::kInvalidArgument);
}

TEST(SpecTest, ArchitectureRoundTrip) {
  NetworkSpec spec = NetworkSpec::Separated(66, {256, 100, 32});
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  spec.num_opponents = 1;
  proto::Architecture arch;
  SpecToArchitecture(spec, &arch);
  EXPECT_EQ(arch.kind(), proto::NETWORK_SEPARATED);
  Result<NetworkSpec> back = SpecFromArchitecture(arch);
  ASSERT_OK(back);
  EXPECT_EQ(back->kind, spec.kind);
  EXPECT_EQ(back->input_size, 66);
  EXPECT_EQ(back->hidden_sizes, spec.hidden_sizes);
  EXPECT_EQ(back->leaky_slope, 0.01f);
  EXPECT_EQ(back->feature_profile, proto::FEATURE_PROFILE_PAPER);
  EXPECT_EQ(back->num_opponents, 1);
  arch.set_kind(static_cast<proto::NetworkKind>(9));
  EXPECT_FALSE(SpecFromArchitecture(arch).ok());
}

TEST(SpecTest, KickDirectionBins) {
  NetworkSpec spec = NetworkSpec::Unified(58, {16});
  for (int bad : {-1, 1, 361}) {
    spec.kick_direction_bins = bad;
    EXPECT_FALSE(ValidateSpec(spec).ok()) << bad;
  }
  spec.kick_direction_bins = 72;
  EXPECT_OK(ValidateSpec(spec));
  // Unified: a third head of 144 outputs after the paper's 10.
  const std::vector<MlpSpec> unified = TowersOf(spec);
  ASSERT_EQ(unified.size(), 1u);
  EXPECT_EQ(unified[0].head_sizes, (std::vector<int>{4, 6, 144}));
  EXPECT_EQ(unified[0].head_names.back(), "kick_bins");
  EXPECT_EQ(spec.outputs().size(), 154);
  const ParamLayout layout(spec);
  EXPECT_EQ(layout.num_parameters(),
            ParamLayout(NetworkSpec::Unified(58, {16})).num_parameters() + (16u + 1u) * 144u);
  // Separated: the kick direction's tower (6) carries them, landing right after output 9.
  spec.kind = NetworkKind::kSeparated;
  const std::vector<MlpSpec> separated = TowersOf(spec);
  ASSERT_EQ(separated.size(), 7u);
  EXPECT_EQ(separated[6].output_offset, 9);
  EXPECT_EQ(separated[6].head_sizes, (std::vector<int>{1, 144}));
  for (int t = 0; t < 6; ++t) EXPECT_EQ(separated[t].head_sizes.size(), 1u);
  // Through an Architecture and back; more than 360 bins are refused.
  proto::Architecture arch;
  SpecToArchitecture(spec, &arch);
  EXPECT_EQ(arch.kick_direction_bins(), 72u);
  Result<NetworkSpec> back = SpecFromArchitecture(arch);
  ASSERT_OK(back);
  EXPECT_EQ(back->kick_direction_bins, 72);
  arch.set_kick_direction_bins(4'000'000'000u);
  EXPECT_FALSE(SpecFromArchitecture(arch).ok());
  arch.set_kick_direction_bins(1);
  EXPECT_FALSE(SpecFromArchitecture(arch).ok());
}

// Power bins follow the direction bins on the same trunk or tower; the separated network, whose
// kick power tower lands at output 8, refuses them.
TEST(SpecTest, KickPowerBins) {
  NetworkSpec spec = NetworkSpec::Unified(58, {16});
  for (int bad : {-1, 1, 101}) {
    spec.kick_power_bins = bad;
    EXPECT_FALSE(ValidateSpec(spec).ok()) << bad;
  }
  spec.kick_power_bins = 20;
  ASSERT_OK(ValidateSpec(spec));
  EXPECT_EQ(TowersOf(spec)[0].head_sizes, (std::vector<int>{4, 6, 40}));
  EXPECT_EQ(TowersOf(spec)[0].head_names.back(), "kick_power_bins");
  EXPECT_EQ(spec.outputs().size(), 50);
  EXPECT_EQ(spec.outputs().power_bin_logits(), 10);
  EXPECT_EQ(spec.outputs().power_bin_residuals(), 30);
  EXPECT_DOUBLE_EQ(spec.outputs().power_bin_width(), 5.0);
  spec.kick_direction_bins = 72;
  EXPECT_EQ(TowersOf(spec)[0].head_sizes, (std::vector<int>{4, 6, 144, 40}));
  EXPECT_EQ(spec.outputs().size(), 194);
  EXPECT_EQ(spec.outputs().power_bin_logits(), 154);
  spec.kind = NetworkKind::kKickTower;
  const std::vector<MlpSpec> towers = TowersOf(spec);
  EXPECT_EQ(towers[0].head_sizes, (std::vector<int>{4, 5}));
  EXPECT_EQ(towers[1].head_sizes, (std::vector<int>{1, 144, 40}));
  EXPECT_EQ(towers[1].head_names.back(), "kick_tower.power_bins");
  spec.kind = NetworkKind::kSeparated;
  const Status sep = ValidateSpec(spec);
  EXPECT_FALSE(sep.ok());
  EXPECT_NE(sep.message().find("not separated"), std::string::npos) << sep.message();
  // Through an Architecture and back; more than 100 are refused.
  spec.kind = NetworkKind::kKickTower;
  proto::Architecture arch;
  SpecToArchitecture(spec, &arch);
  EXPECT_EQ(arch.kick_power_bins(), 20u);
  Result<NetworkSpec> back = SpecFromArchitecture(arch);
  ASSERT_OK(back);
  EXPECT_EQ(back->kick_power_bins, 20);
  arch.set_kick_power_bins(4'000'000'000u);
  EXPECT_FALSE(SpecFromArchitecture(arch).ok());
  arch.set_kick_power_bins(1);
  EXPECT_FALSE(SpecFromArchitecture(arch).ok());
  arch.set_kick_power_bins(20);
  arch.set_kind(proto::NETWORK_SEPARATED);
  EXPECT_FALSE(SpecFromArchitecture(arch).ok());
}

// The kick direction's frame: named, validated (the goal frame needs the goal centre's features),
// through an Architecture and back; an unknown frame is refused. The towers do not change.
TEST(SpecTest, KickDirectionFrame) {
  EXPECT_STREQ(KickDirectionFrameName(KickDirectionFrame::kBody), "body");
  EXPECT_STREQ(KickDirectionFrameName(KickDirectionFrame::kGoal), "goal");
  Result<KickDirectionFrame> goal = ParseKickDirectionFrame("goal");
  ASSERT_OK(goal);
  EXPECT_EQ(*goal, KickDirectionFrame::kGoal);
  const Result<KickDirectionFrame> bad = ParseKickDirectionFrame("head");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'head' is not body or goal"), std::string::npos)
      << bad.status().message();

  NetworkSpec spec = NetworkSpec::Unified(58, {16});
  spec.kind = NetworkKind::kKickTower;
  spec.kick_direction_bins = 72;
  const std::vector<MlpSpec> body_towers = TowersOf(spec);
  spec.kick_direction_frame = KickDirectionFrame::kGoal;
  ASSERT_OK(ValidateSpec(spec));
  EXPECT_EQ(spec.outputs().kick_direction_frame, KickDirectionFrame::kGoal);
  ASSERT_EQ(TowersOf(spec).size(), body_towers.size());
  EXPECT_EQ(TowersOf(spec)[1].head_sizes, body_towers[1].head_sizes);
  proto::Architecture arch;
  SpecToArchitecture(spec, &arch);
  EXPECT_EQ(arch.kick_direction_frame(), proto::KICK_FRAME_GOAL);
  Result<NetworkSpec> back = SpecFromArchitecture(arch);
  ASSERT_OK(back);
  EXPECT_EQ(back->kick_direction_frame, KickDirectionFrame::kGoal);
  arch.set_kick_direction_frame(static_cast<proto::KickDirectionFrame>(7));
  const Result<NetworkSpec> unknown = SpecFromArchitecture(arch);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("unknown kick direction frame 7"), std::string::npos)
      << unknown.status().message();
  // An input too short to hold the goal centre's cosine (feature 14).
  spec.input_size = 14;
  const Status narrow = ValidateSpec(spec);
  EXPECT_FALSE(narrow.ok());
  EXPECT_NE(narrow.message().find("feature 14"), std::string::npos) << narrow.message();
  spec.input_size = 15;
  EXPECT_OK(ValidateSpec(spec));
  spec.kick_direction_frame = static_cast<KickDirectionFrame>(2);
  EXPECT_FALSE(ValidateSpec(spec).ok());
}

// The kick tower: the unified trunk gives outputs 0-8, a tower of its own output 9 (and the bins).
TEST(SpecTest, KickTowerNetwork) {
  NetworkSpec spec = NetworkSpec::Unified(58, {16, 8});
  spec.kind = NetworkKind::kKickTower;
  ASSERT_OK(ValidateSpec(spec));
  std::vector<MlpSpec> towers = TowersOf(spec);
  ASSERT_EQ(towers.size(), 2u);
  EXPECT_EQ(towers[0].head_sizes, (std::vector<int>{4, 5}));
  EXPECT_EQ(towers[0].output_offset, 0);
  EXPECT_EQ(towers[1].name, "kick_tower");
  EXPECT_EQ(towers[1].head_sizes, (std::vector<int>{1}));
  EXPECT_EQ(towers[1].output_offset, 9);
  spec.kick_direction_bins = 10;
  towers = TowersOf(spec);
  EXPECT_EQ(towers[0].head_sizes, (std::vector<int>{4, 5}));
  EXPECT_EQ(towers[1].head_sizes, (std::vector<int>{1, 20}));
  EXPECT_EQ(towers[1].head_names.back(), "kick_tower.bins");
  // Twice the unified trunk's hidden weights, less one head row, plus the bins.
  const ParamLayout layout(spec);
  const size_t hidden = 58 * 16 + 16 + 16 * 8 + 8;
  EXPECT_EQ(layout.num_parameters(), 2 * hidden + (8 + 1) * (9 + 1 + 20));
  proto::Architecture arch;
  SpecToArchitecture(spec, &arch);
  EXPECT_EQ(arch.kind(), proto::NETWORK_KICK_TOWER);
  Result<NetworkSpec> back = SpecFromArchitecture(arch);
  ASSERT_OK(back);
  EXPECT_EQ(back->kind, NetworkKind::kKickTower);
  // Names both ways; a wrong one is refused naming the three.
  for (NetworkKind k : {NetworkKind::kUnified, NetworkKind::kSeparated, NetworkKind::kKickTower}) {
    Result<NetworkKind> parsed = ParseNetworkKind(NetworkKindName(k));
    ASSERT_OK(parsed);
    EXPECT_EQ(*parsed, k);
  }
  Result<NetworkKind> bad = ParseNetworkKind("sep");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("kick-tower"), std::string::npos);
}

TEST(PartRowsTest, PartsTileTheRowsOnMultiplesOfSixteen) {
  for (int rows : {1, 4, 10, 16, 33, 58, 64, 200, 512, 1000, 1001}) {
    int next = 0;
    for (int p = 0; p < kParts; ++p) {
      const RowRange r = PartRows(rows, p);
      EXPECT_EQ(r.begin, next);
      EXPECT_LE(r.begin, r.end);
      if (p + 1 < kParts) {
        EXPECT_TRUE(r.end % 16 == 0 || r.end == rows);
      }
      next = r.end;
    }
    EXPECT_EQ(next, rows);
  }
  EXPECT_EQ(PartRows(1000, 0).end, 496);
  EXPECT_EQ(PartRows(512, 0).end, 256);
}

}  // namespace
}  // namespace mimic::net
