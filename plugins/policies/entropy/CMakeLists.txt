curio_add_plugin(NAME entropy KIND policy SOURCES entropy_policy.cpp)
