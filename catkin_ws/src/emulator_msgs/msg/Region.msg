# A named region of the floor (a buffer or task area, ...): a box volume, no physics.
string name
string kind              # its `kind` tag, if any
geometry_msgs/Pose pose  # centre, in world
geometry_msgs/Vector3 size
