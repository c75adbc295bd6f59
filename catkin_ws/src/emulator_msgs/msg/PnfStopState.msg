# State of a power-and-free stop (latched on /<stop>/state).
bool beam_in            # the beam is in the track
bool insert_pending     # asked in while a trolley straddled it: drops in when that one is past
bool holding            # a trolley is held at the beam
string held_trolley
bool releasing          # release_one let a trolley through and waits for it to be fully past
uint32 releases         # release_one calls accepted so far
