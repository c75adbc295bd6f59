emulator_plugin(NAME presence_sensor SOURCES presence_sensor.cpp)
