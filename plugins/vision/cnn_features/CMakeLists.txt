curio_add_plugin(NAME cnn_features KIND vision SOURCES cnn_features.cpp LINK curio::vision)
