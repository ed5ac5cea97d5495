curio_add_plugin(NAME arid_features KIND vision SOURCES arid_features.cpp LINK curio::vision)
