emulator_plugin(NAME plant_camera SOURCES plant_camera.cpp camera.cpp palette.cpp renderer.cpp image.cpp)
