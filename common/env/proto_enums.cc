#include "common/env/proto_enums.h"

#include <string>

namespace mimic::env {

proto::Task ToProto(Task task) {
  return task == Task::kKeeper ? proto::TASK_KEEPER : proto::TASK_EMPTY_GOAL;
}

Result<Task> TaskFromProto(proto::Task task) {
  switch (task) {
    case proto::TASK_EMPTY_GOAL:
      return Task::kEmptyGoal;
    case proto::TASK_KEEPER:
      return Task::kKeeper;
    default:
      return Status::InvalidArgument("unknown task " + std::to_string(task));
  }
}

proto::Teacher TeacherFromName(std::string_view name) {
  if (name == "deterministic") return proto::TEACHER_DETERMINISTIC;
  if (name == "stochastic") return proto::TEACHER_STOCHASTIC;
  if (name == "helios") return proto::TEACHER_HELIOS;
  if (name == "stochastic-decisive") return proto::TEACHER_STOCHASTIC_DECISIVE;
  return proto::TEACHER_UNSPECIFIED;
}

std::string_view TeacherName(proto::Teacher teacher) {
  switch (teacher) {
    case proto::TEACHER_DETERMINISTIC:
      return "deterministic";
    case proto::TEACHER_STOCHASTIC:
      return "stochastic";
    case proto::TEACHER_HELIOS:
      return "helios";
    case proto::TEACHER_STOCHASTIC_DECISIVE:
      return "stochastic-decisive";
    case proto::TEACHER_MIMIC:
      return "mimic";
    default:
      return "unspecified";
  }
}

proto::TrialStatus ToProto(world::TrialStatus status) {
  return static_cast<proto::TrialStatus>(static_cast<int>(status));
}

}  // namespace mimic::env
