// Entry point of every test binary: tests run on Mesa's lavapipe with the validation layer on,
// whether started by ctest or by hand. Variables already set win, so the same binaries run on
// another device with VK_DRIVER_FILES / THERMOMAP_DEVICE pointing at it.
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  setenv("VK_DRIVER_FILES", THERMOMAP_LAVAPIPE_ICD, 0);
  setenv("VK_ICD_FILENAMES", THERMOMAP_LAVAPIPE_ICD, 0);  // loaders before 1.3.207
  setenv("THERMOMAP_VALIDATION", "1", 0);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
