"""Robot motion control outside the emulator: kinematics, interpolation, the UDP robot link, the joint data
controller."""
