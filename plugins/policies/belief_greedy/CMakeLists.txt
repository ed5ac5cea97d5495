curio_add_plugin(NAME belief_greedy KIND policy SOURCES belief_greedy_policy.cpp)
