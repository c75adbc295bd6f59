// Every scene the project ships loads with the real plugins and runs two seconds of sim time
// with no device faulted: a device that breaks a rule of the frame (a post_step that changes the
// world, say) on a scene its own tests do not load is caught here.
#include <gtest/gtest.h>

#include "plant.hpp"

TEST(ShippedScenes, EachRunsTwoSecondsWithNoDeviceFaulted) {
  for (const char* scene : emu::testing::kShippedScenes) {
    SCOPED_TRACE(scene);
    emu::testing::Plant plant(std::string(EMULATOR_MODELS_DIR) + "/" + scene);
    plant.run(2.0);
    for (const auto& d : plant.emu->device_infos()) EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
  }
}
