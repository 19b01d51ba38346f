#include "common/net/snapshot.h"

#include <bit>
#include <cstring>
#include <string>

#include "common/net/tensor_io.h"
#include "common/storage/coding.h"
#include "proto/mimic.pb.h"

namespace mimic::net {
namespace {

uint32_t CrcBytes(uint32_t crc, const void* data, size_t n) {
  return storage::Crc32(std::string_view(static_cast<const char*>(data), n), crc);
}

uint32_t CrcU32(uint32_t crc, uint32_t v) {
  char le[4];
  storage::EncodeFixed32(le, v);
  return CrcBytes(crc, le, 4);
}

}  // namespace

uint32_t SnapshotChecksum(const proto::WeightSnapshot& snapshot) {
  uint32_t crc = 0;
  for (const proto::Tensor& t : snapshot.tensors()) {
    crc = CrcBytes(crc, t.name().data(), t.name().size());
    for (uint32_t d : t.shape()) crc = CrcU32(crc, d);
    if constexpr (std::endian::native == std::endian::little) {
      crc = CrcBytes(crc, t.data().data(), static_cast<size_t>(t.data_size()) * sizeof(float));
    } else {
      for (float v : t.data()) crc = CrcU32(crc, std::bit_cast<uint32_t>(v));
    }
  }
  return crc;
}

void WriteSnapshot(const Network& network, const SnapshotInfo& info, proto::WeightSnapshot* out) {
  out->Clear();
  out->set_schema_version(kSnapshotSchemaVersion);
  SpecToArchitecture(network.spec(), out->mutable_architecture());
  const ParamLayout& layout = network.layout();
  for (const TensorLayout& t : layout.tensors()) {
    WriteTensor(layout, t, network.parameters(), t.name, out->add_tensors());
  }
  out->set_version(info.version);
  out->set_samples_seen(info.samples_seen);
  out->set_epoch(info.epoch);
  out->set_created_unix_ms(info.created_unix_ms);
  out->set_checksum(SnapshotChecksum(*out));
}

SnapshotInfo InfoOf(const proto::WeightSnapshot& snapshot) {
  SnapshotInfo info;
  info.version = snapshot.version();
  info.samples_seen = snapshot.samples_seen();
  info.epoch = snapshot.epoch();
  info.created_unix_ms = snapshot.created_unix_ms();
  return info;
}

Result<Network> ReadSnapshot(const proto::WeightSnapshot& snapshot) {
  if (snapshot.schema_version() != kSnapshotSchemaVersion) {
    return Status::InvalidArgument("snapshot: schema version " +
                                   std::to_string(snapshot.schema_version()) + ", expected " +
                                   std::to_string(kSnapshotSchemaVersion));
  }
  if (!snapshot.has_architecture()) return Status::InvalidArgument("snapshot: no architecture");
  Result<NetworkSpec> spec = SpecFromArchitecture(snapshot.architecture());
  if (!spec.ok()) return Prefixed("snapshot: ", spec.status());
  // The layout only (no allocation of the parameters yet).
  const ParamLayout layout(*spec);
  const auto& expected = layout.tensors();
  if (static_cast<size_t>(snapshot.tensors_size()) != expected.size()) {
    return Status::InvalidArgument("snapshot: " + std::to_string(snapshot.tensors_size()) +
                                   " tensors, the architecture needs " +
                                   std::to_string(expected.size()));
  }
  // Structure first (names, shapes, counts), so a checksum mismatch means damaged values.
  for (size_t i = 0; i < expected.size(); ++i) {
    Status st =
        CheckTensorShape(expected[i], expected[i].name, snapshot.tensors(static_cast<int>(i)));
    if (!st.ok()) return Prefixed("snapshot: ", st);
  }
  const uint32_t crc = SnapshotChecksum(snapshot);
  if (crc != snapshot.checksum()) {
    return Status::Corruption("snapshot: checksum " + std::to_string(snapshot.checksum()) +
                              " does not match the tensors (" + std::to_string(crc) + ")");
  }
  for (size_t i = 0; i < expected.size(); ++i) {
    Status st = CheckTensorValues(expected[i].name, snapshot.tensors(static_cast<int>(i)), false);
    if (!st.ok()) return Prefixed("snapshot: ", st);
  }
  Result<Network> net = Network::Create(*spec);
  if (!net.ok()) return net.status();
  for (size_t i = 0; i < expected.size(); ++i) {
    ReadTensor(layout, expected[i], snapshot.tensors(static_cast<int>(i)), net->parameters());
  }
  return net;
}

Result<proto::WeightSnapshot> ParseSnapshot(std::string_view bytes) {
  proto::WeightSnapshot snapshot;
  if (!snapshot.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())) ||
      bytes.size() > static_cast<size_t>(INT32_MAX)) {
    return Status::Corruption("snapshot: " + std::to_string(bytes.size()) +
                              " bytes do not parse as a WeightSnapshot (truncated or corrupt)");
  }
  return snapshot;
}

}  // namespace mimic::net
