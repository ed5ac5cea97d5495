curio_add_plugin(NAME clevr_features KIND vision SOURCES clevr_features.cpp LINK curio::vision)
