curio_add_plugin(NAME learned KIND policy SOURCES learned_policy.cpp LINK curio_learned)
