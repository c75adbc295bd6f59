# The state of an emulated robot's low-level controller (plugins/robot).
string mode            # idle, running, protective_stop
string reason          # why it is in a protective stop, or ""
uint32 commands        # targets accepted so far (UDP and ROS)
uint32 rejected        # targets rejected (NaN, wrong count, during a protective stop)
uint32 udp_dropped     # datagrams dropped (malformed, short, oversized, out of order)
uint32 udp_overrun     # commands that came faster than the control rate: the oldest queued was dropped
uint32 udp_dropped_by_kernel  # datagrams the kernel dropped: the socket's buffer was full (a burst)
uint32 clamped_frames  # frames in which a target was clamped to the joint limits
uint32 collisions      # link collisions begun so far
string held            # the workpiece in the gripper, or ""
