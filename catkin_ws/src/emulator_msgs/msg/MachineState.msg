# State of a CNC machine (latched on /<cnc>/state).
string state            # idle | machining | outlet_blocked
string order_id
string workpiece_type
float64 remaining       # s of sim time left machining
uint32 produced         # workpieces dropped so far
