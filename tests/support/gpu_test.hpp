#pragma once
// Test helpers: every GPU test runs with the validation layer (and synchronisation validation)
// on, and fails on any validation message.
#include <gtest/gtest.h>

#include <memory>

#include "gpu/context.hpp"

namespace thermomap::test {

inline gpu::ContextOptions validatedOptions() {
  gpu::ContextOptions o = gpu::ContextOptions::fromEnvironment();
  o.validation = true;
  return o;
}

inline void expectNoValidationMessages(gpu::Context& context) {
  const auto messages = context.validationMessages();
  EXPECT_TRUE(messages.empty()) << messages.size() << " validation message(s), first: " << messages.front();
  context.clearValidationMessages();
}

// A fixture sharing one validated context per suite; each test checks the messages it caused.
class GpuTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { shared_ = std::make_unique<gpu::Context>(validatedOptions()); }
  static void TearDownTestSuite() { shared_.reset(); }
  void TearDown() override { expectNoValidationMessages(*shared_); }
  gpu::Context& context() { return *shared_; }

 private:
  static inline std::unique_ptr<gpu::Context> shared_;
};

}  // namespace thermomap::test
