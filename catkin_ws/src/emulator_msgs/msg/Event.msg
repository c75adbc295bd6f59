# One entry of the emulator's event log, as published on /emulator/events.
float64 sim_time      # seconds of simulated time
uint64 frame          # frame in which the event happened
string device         # device name, or "emulator" for the core
string event          # what happened, a short snake_case word
string fields_json    # the event's fields as one JSON object
