# What an external tracker saw in one picture: stamped when the picture was taken (it arrives
# the tracker's latency later), in the world frame. AGVs out of view or occluded are absent.
Header header
TrackedPose[] poses
