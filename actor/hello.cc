#include "actor/hello.h"

#include <unistd.h>

#include <random>
#include <string>

#include "common/env/proto_enums.h"
#include "common/features/profile_proto.h"
#include "proto/codec.h"

namespace mimic::actor {
namespace {

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof(name) - 1) != 0) return "";
  return name;
}

// Drawn once per process. It tells the learner two processes apart that share a host name and a
// pid (containers); it decides nothing reproducible, so it comes from the OS's entropy, not a
// seed.
uint64_t ProcessInstance() {
  static const uint64_t instance = [] {
    std::random_device entropy;
    uint64_t v = 0;
    while (v == 0) v = (uint64_t{entropy()} << 32) ^ entropy();
    return v;
  }();
  return instance;
}

}  // namespace

StreamKind KindOf(const CollectorOptions& options) {
  return {env::TeacherFromName(options.teacher), env::ToProto(options.task),
          features::ToProto(options.profile),
          static_cast<uint32_t>(env::FeatureSpecOf(options.task, options.profile).Size())};
}

StreamKind KindOf(const proto::Transition& t) {
  return {t.teacher(), t.task(), t.profile(), static_cast<uint32_t>(t.features_size())};
}

proto::Hello MakeHello(uint64_t actor_id, std::string_view role, const StreamKind& kind) {
  proto::Hello hello;
  hello.set_schema_version(proto::kSchemaVersion);
  hello.set_actor_id(actor_id);
  hello.set_role(std::string(role));
  hello.set_teacher(kind.teacher);
  hello.set_task(kind.task);
  hello.set_profile(kind.profile);
  hello.set_feature_size(kind.feature_size);
  hello.set_host(HostName());
  hello.set_pid(static_cast<uint32_t>(getpid()));
  hello.set_instance(ProcessInstance());
  return hello;
}

}  // namespace mimic::actor
