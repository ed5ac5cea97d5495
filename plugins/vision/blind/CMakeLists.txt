curio_add_plugin(NAME blind KIND vision SOURCES blind_vision.cpp)
