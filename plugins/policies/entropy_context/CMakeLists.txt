curio_add_plugin(NAME entropy_context KIND policy SOURCES entropy_context_policy.cpp)
