curio_add_plugin(NAME clevr KIND oracle SOURCES clevr_oracle.cpp LINK curio::clevr)
