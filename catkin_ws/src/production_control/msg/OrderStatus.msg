# The order list's progress (the order manager, latched).
uint32 total                   # workpieces ordered
uint32 released                # handed to CNC cells
uint32 done                    # on a carrier
bool finished
string current_type
uint32 changeovers
