# State of a turntable with two boxes (latched on /<turntable>/state).
bool turning
float64 angle           # rad, the table's yaw now
uint32 turns            # 180-degree turns done
string box_at_cnc       # the box under the machine outlet now
string box_at_robot     # the box the robot serves now
