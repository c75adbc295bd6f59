cmake_minimum_required(VERSION 3.16)
project(emulator_msgs)
find_package(catkin REQUIRED COMPONENTS message_generation geometry_msgs std_msgs nav_msgs)
catkin_python_setup()
add_message_files(FILES Event.msg PnfStopState.msg MachineState.msg TurntableState.msg LocatedWorkpiece.msg Region.msg RegionArray.msg RobotStatus.msg Footprint.msg LockstepAck.msg
  TrackedPose.msg TrackedPoses.msg)
add_service_files(FILES Step.srv ResetDevice.srv InjectFault.srv ClearFault.srv Spawn.srv Remove.srv SetRoute.srv Produce.srv Locate.srv PlanPath.srv GoTo.srv Reserve.srv Release.srv Parked.srv AddDevices.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs nav_msgs)
catkin_package(CATKIN_DEPENDS message_runtime geometry_msgs std_msgs nav_msgs)
