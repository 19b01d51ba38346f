// EXPECT_OK(expr) and ASSERT_OK(expr) for a Status or a Result<T>: expr is evaluated once, and a
// failure prints the expression and its status ("Open(path) is corruption: ..."). More context
// streams in as with any GoogleTest assertion: ASSERT_OK(log->Commit()) << "batch " << i;
#pragma once

#include <gtest/gtest.h>

#include "common/core/status.h"

namespace mimic::test {

inline const Status& StatusOf(const Status& status) {
  return status;
}
template <typename T>
const Status& StatusOf(const Result<T>& result) {
  return result.status();
}

template <typename T>
::testing::AssertionResult IsOk(const char* expression, const T& value) {
  const Status& status = StatusOf(value);
  if (status.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << expression << " is " << status.ToString();
}

}  // namespace mimic::test

#define EXPECT_OK(expr) EXPECT_PRED_FORMAT1(::mimic::test::IsOk, expr)
#define ASSERT_OK(expr) ASSERT_PRED_FORMAT1(::mimic::test::IsOk, expr)
