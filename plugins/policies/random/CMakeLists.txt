curio_add_plugin(NAME random KIND policy SOURCES random_policy.cpp)
