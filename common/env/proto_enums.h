// The protobuf form of the tasks, teachers and trial statuses (proto/mimic.proto), to and from,
// in one place for the actors, the learner and the evaluators. Feature profiles convert next to
// their enum (features::ToProto, features::ProfileFromProto), which snapshot readers below this
// layer need too.
#pragma once

#include <string_view>

#include "common/core/status.h"
#include "common/env/task.h"
#include "common/world/action.h"
#include "proto/mimic.pb.h"

namespace mimic::env {

proto::Task ToProto(Task task);
// kInvalidArgument for TASK_UNSPECIFIED and values this build does not know.
Result<Task> TaskFromProto(proto::Task task);

// "deterministic" | "stochastic" | "helios" -> their wire value; TEACHER_UNSPECIFIED for any other
// name.
proto::Teacher TeacherFromName(std::string_view name);
// The name of a wire value; "unspecified" for TEACHER_UNSPECIFIED and unknown values.
std::string_view TeacherName(proto::Teacher teacher);

// The wire enum is numbered as world::TrialStatus (both follow HFO's status codes).
proto::TrialStatus ToProto(world::TrialStatus status);

}  // namespace mimic::env
