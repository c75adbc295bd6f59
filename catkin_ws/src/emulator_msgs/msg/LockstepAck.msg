# On /lockstep, from a controller paced by sim time: "my cycle for sim time `done` has run (its
# commands are sent); my next cycle is at done + period". In free mode the emulator runs no frame
# ending after done + period until the next ack, so the controller keeps up however fast the
# world runs (see the emulator's README, "Lockstep"). `leaving`: stop waiting for this client.
# Nobody listens on a real plant, or in realtime mode: the controller runs unchanged.
string client
time done
float64 period
bool leaving
