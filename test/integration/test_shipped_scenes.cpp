// Every scene the project ships loads with the real plugins and runs two seconds of sim time
// with no device faulted: a device that breaks a rule of the frame (a post_step that changes the
// world, say) on a scene its own tests do not load is caught here.
#include <gtest/gtest.h>

#include "plant.hpp"

namespace {

const char* const kScenes[] = {
    "agv/agv_floor.yaml",
    "agv/agv_floor_differential.yaml",
    "agv/agv_floor_noise.yaml",
    "agv/crossing.yaml",
    "cells/cnc_cell.yaml",
    "cells/robot_cell.yaml",
    "cells/vision_test.yaml",
    "conveyor/pnf_two_trolleys.yaml",
    "demonstrator/demonstrator.yaml",
    "example.yaml",
    "feeder/feeder.yaml",
};

}  // namespace

TEST(ShippedScenes, EachRunsTwoSecondsWithNoDeviceFaulted) {
  for (const char* scene : kScenes) {
    SCOPED_TRACE(scene);
    emu::testing::Plant plant(std::string(EMULATOR_MODELS_DIR) + "/" + scene);
    plant.run(2.0);
    for (const auto& d : plant.emu->device_infos()) EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
  }
}
