# modbus_server: the point map (no sockets, unit-tested) and the device with its TCP server.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
emulator_plugin_logic(NAME modbus_point_map SOURCES point_map.cpp)
emulator_plugin(NAME modbus_server SOURCES modbus_server.cpp tcp_server.cpp LINK modbus_point_map PkgConfig::MODBUS)
